//! The folder and catalogue sources.

use modnav_retrieve::catalog::CatalogSource;
use modnav_retrieve::folder::FolderSource;
use modnav_retrieve::ImageSource;
use std::sync::Arc;

#[test]
fn folder_source_reads_sorted_images_and_reports_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let q = dir.path().join("red mug");
    std::fs::create_dir_all(&q).unwrap();
    image::RgbImage::from_pixel(4, 4, image::Rgb([200, 0, 0])).save(q.join("b.png")).unwrap();
    image::RgbImage::from_pixel(6, 6, image::Rgb([0, 200, 0])).save(q.join("a.jpg")).unwrap();
    std::fs::write(q.join("c.png"), b"not a png").unwrap();
    std::fs::write(q.join("notes.txt"), b"ignored").unwrap();
    let src = FolderSource { root: dir.path().into() };
    let got = src.fetch("red mug", 15).unwrap();
    let names: Vec<&str> = got.images.iter().map(|r| r.provenance.rsplit('/').next().unwrap()).collect();
    assert_eq!(names, ["a.jpg", "b.png"]);
    assert_eq!(got.errors.len(), 1);
    assert!(got.errors[0].source.ends_with("c.png") && got.errors[0].reason.contains("not a PNG or JPEG"));
    assert_eq!(src.fetch("red mug", 1).unwrap().images.len(), 1);
    assert!(src.fetch("blue vase", 3).unwrap_err().to_string().contains("blue vase"));
}

#[test]
fn catalogue_renders_the_object_alone_from_seeded_views() {
    let dir = tempfile::tempdir().unwrap();
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 61, rooms: 2, floors: 1, detail: 1 },
        dir.path(),
    )
    .unwrap();
    let scene = Arc::new(modnav_scene::load_scene(&r.scene_instance, None).unwrap());
    let target = scene.objects.iter().find(|o| o.category == "chair").or(scene.objects.first()).unwrap().clone();
    let cat = CatalogSource::new(scene.clone(), 96, 4).unwrap();
    let got = cat.fetch(&target.name, 4).unwrap();
    assert_eq!(got.images.len(), 4);
    for im in &got.images {
        // The object fills a good part of the frame; the rest is the plain black background.
        let lit = im.image.data.iter().filter(|p| p.iter().any(|c| *c > 8)).count() as f32 / im.image.data.len() as f32;
        assert!((0.05..0.95).contains(&lit), "object coverage {lit}");
        let corner = im.image.data[0];
        assert_eq!(corner, [0, 0, 0], "plain background");
    }
    let hashes: std::collections::BTreeSet<String> = got.images.iter().map(|r| r.sha256.clone()).collect();
    assert_eq!(hashes.len(), 4, "four different views");
    let again = CatalogSource::new(scene.clone(), 96, 4).unwrap().fetch(&target.name, 4).unwrap();
    assert_eq!(
        got.images.iter().map(|r| &r.sha256).collect::<Vec<_>>(),
        again.images.iter().map(|r| &r.sha256).collect::<Vec<_>>()
    );
    // By main category too; unknown queries are errors.
    assert!(!cat.fetch(&target.category, 1).unwrap().images.is_empty());
    assert!(cat.fetch("flying saucer", 1).is_err());
}
