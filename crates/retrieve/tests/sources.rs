//! The folder and catalogue sources.

use modnav_retrieve::catalog::{CatalogMode, CatalogSource, HeldOutIndex};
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
fn own_model_catalogue_renders_the_object_alone_from_seeded_views() {
    let dir = tempfile::tempdir().unwrap();
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 61, rooms: 2, floors: 1, detail: 1 },
        dir.path(),
    )
    .unwrap();
    let scene = Arc::new(modnav_scene::load_scene(&r.scene_instance, None).unwrap());
    let target = scene.objects.iter().find(|o| o.category == "chair").or(scene.objects.first()).unwrap().clone();
    let cat = CatalogSource::new(scene.clone(), 96, 4, CatalogMode::OwnModel).unwrap();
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
    let again =
        CatalogSource::new(scene.clone(), 96, 4, CatalogMode::OwnModel).unwrap().fetch(&target.name, 4).unwrap();
    assert_eq!(
        got.images.iter().map(|r| &r.sha256).collect::<Vec<_>>(),
        again.images.iter().map(|r| &r.sha256).collect::<Vec<_>>()
    );
    // By main category too; unknown queries are errors.
    assert!(!cat.fetch(&target.category, 1).unwrap().images.is_empty());
    assert!(cat.fetch("flying saucer", 1).is_err());
}

/// The vertex positions of every mesh of a GLB (its asset frame), rounded to 0.1 mm.
fn positions(path: &std::path::Path) -> Vec<[i64; 3]> {
    let s = modnav_scene::load_scene(path, None).unwrap();
    s.meshes
        .iter()
        .flat_map(|m| m.positions.iter().map(|p| [p.x, p.y, p.z].map(|v| (v * 1e4).round() as i64)))
        .collect()
}

#[test]
fn held_out_catalogue_never_renders_a_goal_template_or_mesh() {
    let dir = tempfile::tempdir().unwrap();
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 62, rooms: 3, floors: 1, detail: 1 },
        dir.path(),
    )
    .unwrap();
    let scene = Arc::new(modnav_scene::load_scene(&r.scene_instance, None).unwrap());
    let index = HeldOutIndex::find(&r.scene_instance).unwrap().expect("the generator writes heldout/index.json");
    // Every template placed in the scene, as the generator wrote it (objects/<c>/<id>.glb).
    let templates: Vec<(String, Vec<[i64; 3]>)> = {
        let mut t: Vec<String> = scene.objects.iter().map(|o| o.template.clone()).collect();
        t.sort();
        t.dedup();
        t.into_iter()
            .map(|id| {
                let p = dir.path().join("objects").join(&id[..1]).join(format!("{id}.glb"));
                (id, positions(&p))
            })
            .collect()
    };
    let cat = CatalogSource::new(scene.clone(), 64, 9, CatalogMode::HeldOut).unwrap();
    let mut descriptions: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
    descriptions.sort();
    descriptions.dedup();
    assert!(descriptions.len() >= 8);
    for d in descriptions {
        let got = cat.fetch(d, 4).unwrap();
        assert_eq!(got.images.len(), 4);
        let entry = &index.descriptions[d];
        for im in &got.images {
            let file = im.provenance.strip_prefix("heldout:").expect("held-out provenance").rsplit_once('/').unwrap().0;
            assert!(entry.models.iter().any(|m| m.file.to_str() == Some(file)), "{file} is {d:?}'s");
            for (id, _) in &templates {
                assert!(
                    !file.contains(&format!("objects/{}/{id}", &id[..1])),
                    "{d:?} rendered the scene template {id}"
                );
            }
            let lit = im.image.data.iter().filter(|p| p.iter().any(|c| *c > 8)).count();
            assert!(lit > 50, "{d:?}: the model is in view");
        }
        // No held-out model has the mesh of any template placed in the scene (goal or not).
        for m in &entry.models {
            let mine = positions(&index.root.join(&m.file));
            for (id, theirs) in &templates {
                assert_ne!(&mine, theirs, "{d:?}: held-out {} is the mesh of template {id}", m.file.display());
            }
        }
        // The goal's own templates are recorded in the index as the ones never to render.
        let goals: Vec<&str> = scene.objects.iter().filter(|o| o.name == d).map(|o| o.template.as_str()).collect();
        assert!(goals.iter().all(|g| entry.templates.iter().any(|t| t == g)));
    }
    // Own-model mode renders the goal itself (the upper bound): its provenance names the object.
    let own = CatalogSource::new(scene.clone(), 64, 9, CatalogMode::OwnModel).unwrap();
    assert!(own.fetch(&scene.objects[0].name, 1).unwrap().images[0].provenance.starts_with("catalog:"));

    // Without a held-out catalogue (HSSD-style): other templates of the category, never the goal's.
    std::fs::remove_file(dir.path().join("heldout/index.json")).unwrap();
    let hssd = CatalogSource::new(scene.clone(), 64, 9, CatalogMode::HeldOut).unwrap();
    for o in &scene.objects {
        for i in hssd.same_category_others(&o.name) {
            let other = &scene.objects[i];
            assert_eq!(other.category, o.category);
            assert!(scene.objects.iter().filter(|g| g.name == o.name).all(|g| g.template != other.template));
        }
        match hssd.fetch(&o.name, 2) {
            Ok(f) => {
                for im in &f.images {
                    let id: u32 = im.provenance.rsplit_once('#').unwrap().1.split('/').next().unwrap().parse().unwrap();
                    let shown = scene.objects.iter().find(|x| x.id == id).unwrap();
                    assert_ne!(shown.name, o.name, "rendered an object with the goal's description");
                }
            }
            Err(e) => assert!(e.to_string().contains("no other template"), "{e}"),
        }
    }
}
