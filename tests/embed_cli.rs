//! End-to-end: `modnav embed` prints what an encoder sees, as JSON; the real ConSE encoder (where
//! the set-up step installed it) puts Debian darknet's dog photo nearer "dog" than "car".

mod common;

use common::modnav;
use serde_json::Value;

#[test]
fn embed_image_json_is_a_symmetric_cosine_matrix() {
    let dir = tempfile::tempdir().unwrap();
    let (a, b) = (dir.path().join("a.png"), dir.path().join("b.png"));
    image::RgbImage::from_fn(24, 24, |x, _| image::Rgb([(x * 10) as u8, 40, 90])).save(&a).unwrap();
    image::RgbImage::from_pixel(24, 24, image::Rgb([30, 200, 30])).save(&b).unwrap();
    let out = modnav().args(["embed", "image", "--encoder", "appearance", "--json"]).arg(&a).arg(&b).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let items = v["items"].as_array().unwrap();
    assert_eq!(items.len(), 2);
    let vec =
        |i: usize| -> Vec<f64> { items[i]["vector"].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect() };
    let (x, y) = (vec(0), vec(1));
    assert_eq!(x.len(), v["dim"].as_u64().unwrap() as usize);
    let dot: f64 = x.iter().zip(&y).map(|(p, q)| p * q).sum();
    let cos = dot / (x.iter().map(|p| p * p).sum::<f64>().sqrt() * y.iter().map(|q| q * q).sum::<f64>().sqrt());
    let s = &v["similarity"];
    assert!((s[0][1].as_f64().unwrap() - cos).abs() < 1e-4);
    assert_eq!(s[0][1], s[1][0]);
    assert!((s[1][1].as_f64().unwrap() - 1.0).abs() < 1e-5);
    // No text tower: a clear error, non-zero exit.
    let out = modnav().args(["embed", "text", "a red mug", "--encoder", "appearance"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no text tower"));
}

#[test]
fn conse_puts_the_dog_photo_nearest_dog() {
    let (Some(_), Some(photos)) = (modnav_testkit::model("conse"), modnav_testkit::darknet_photos()) else {
        return;
    };
    let out = modnav()
        .args([
            "embed",
            "image",
            "--encoder",
            "conse",
            "--json",
            "--text",
            "a photo of a dog",
            "--text",
            "a photo of a car",
        ])
        .arg(photos.join("dog.jpg"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let s = &v["similarity"][2];
    assert!(s[0].as_f64().unwrap() > s[1].as_f64().unwrap() + 0.1, "dog.jpg: dog {} vs car {}", s[0], s[1]);
    assert_eq!(v["items"][2]["classes"][0][0], "malamute");
}
