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

#[test]
fn retrieve_out_writes_the_layout_the_dir_source_reads() {
    use modnav_retrieve::ImageSource;
    let dir = tempfile::tempdir().unwrap();
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 63, rooms: 2, floors: 1, detail: 1 },
        &dir.path().join("scenes"),
    )
    .unwrap();
    let scene = modnav_scene::load_scene(&r.scene_instance, None).unwrap();
    let query = scene.objects[0].name.clone();
    let out = modnav()
        .args(["retrieve", &query, "--n", "3", "--source", "catalog", "--scene"])
        .arg(&r.scene_instance)
        .arg("--out")
        .arg(dir.path().join("imgs"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // Held-out provenance printed; the files read back through the `dir` source, in order.
    assert!(String::from_utf8_lossy(&out.stdout).contains("heldout:"));
    let got = modnav_retrieve::folder::FolderSource { root: dir.path().join("imgs") }.fetch(&query, 10).unwrap();
    assert_eq!(got.images.len(), 3, "{:?}", got.errors);
    assert!(got.images[0].provenance.ends_with("00.png"));
}

/// A tiny CLIP-style two-tower model (generated here): image = mean colour · W, text = Σ of the
/// words' rows (colour words map near the colours' image embeddings).
fn tiny_two_tower(dir: &std::path::Path) -> std::path::PathBuf {
    let words = ["red", "blue", "green", "white", "grey", "oak", "walnut", "pine", "sofa", "chair", "table"];
    let dim = 4;
    let w: Vec<f32> = vec![1.0, 0.0, 0.0, 0.2, 0.0, 1.0, 0.0, 0.2, 0.0, 0.0, 1.0, 0.2];
    let table: Vec<f32> = (0..(words.len() + 1) * dim).map(|i| ((i * 5 % 7) as f32 - 3.0) / 3.0).collect();
    std::fs::write(dir.join("image.onnx"), modnav_embed::tiny::image_model(dim, &w)).unwrap();
    std::fs::write(dir.join("text.onnx"), modnav_embed::tiny::text_model(words.len() + 1, dim, &table)).unwrap();
    std::fs::write(dir.join("tokenizer.json"), modnav_embed::tiny::word_tokenizer(&words)).unwrap();
    let toml = "name = \"tiny-two-tower\"\ndim = 4\nnavigate_threshold = { image = 0.9, text = 0.5, both = 0.7 }\n\n[image]\nfile = \"image.onnx\"\noutput = \"image_embeds\"\nsize = 32\nmean = [0.5, 0.5, 0.5]\nstd = [0.25, 0.25, 0.25]\n\n[text]\nfile = \"text.onnx\"\ntokenizer = \"tokenizer.json\"\noutput = \"text_embeds\"\nmax_length = 16\npad = \"longest\"\n";
    let p = dir.join("model.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

#[test]
fn text_image_and_both_queries_run_with_a_two_tower_model() {
    if modnav_testkit::available("ONNX Runtime (libonnxruntime.so)", modnav_embed::onnx::runtime_library()).is_none() {
        return;
    }
    let d = tempfile::tempdir().unwrap();
    let p = |s: &str| d.path().join(s);
    std::fs::create_dir_all(p("model")).unwrap();
    let model = tiny_two_tower(&p("model"));
    let ok = |c: &mut std::process::Command| {
        let out = c.output().unwrap();
        assert!(out.status.success(), "{:?}: {}", c, String::from_utf8_lossy(&out.stderr));
    };
    common::rare_world(d.path(), 34, 2, Some(4));
    let runs = [
        ("imprint", "text", "mean", "the goal's description as text"),
        ("imprint", "both", "mean", "text and 2 images from held-out catalogue renders"),
        ("imprint-static", "both", "hybrid", "text and 2 images"),
        ("frontier", "text", "mean", "VLFM's text prompt"),
    ];
    for (policy, mode, reduction, label) in runs {
        let out = p(&format!("{policy}-{mode}-{reduction}"));
        let set = |k: &str, v: String| ["--set".to_string(), format!("{k}={v}")];
        let mut c = modnav();
        c.arg("eval");
        for (k, v) in [
            ("dataset", format!("{:?}", p("ds/val.json.gz").display().to_string())),
            ("scenes", format!("{:?}", p("scenes").display().to_string())),
            ("cache", format!("{:?}", p("cache").display().to_string())),
            ("out", format!("{:?}", out.display().to_string())),
            ("policy", format!("{policy:?}")),
            ("encoder", format!("{{onnx = {:?}}}", model.display().to_string())),
            ("explore.query_mode", format!("{mode:?}")),
            ("explore.reduction", format!("{reduction:?}")),
            ("explore.images", "2".into()),
            ("limit", "2".into()),
            ("max_steps", "10".into()),
            ("agent.width", "48".into()),
            ("agent.image_height", "36".into()),
        ] {
            c.args(set(k, v));
        }
        ok(&mut c);
        let summary = std::fs::read_to_string(out.join("summary.md")).unwrap();
        assert!(summary.starts_with("Query: ") && summary.contains(label), "{policy}/{mode}: {summary}");
        assert!(summary.contains("tiny-two-tower"), "{summary}");
        if policy == "imprint" {
            // The threshold used and where it came from: the model.toml's entry for the mode.
            let t = if mode == "text" { "0.500" } else { "0.700" };
            assert!(
                summary.contains(&format!("navigate threshold {t} (")) && summary.contains("model.toml"),
                "{summary}"
            );
        }
        let res = std::fs::read_to_string(out.join("results.jsonl")).unwrap();
        assert_eq!(res.lines().count(), 2);
        assert!(res.lines().all(|l| l.contains("\"error\":null")), "{res}");
    }
}
