//! The ConSE surrogate encoder (EfficientNet-Lite0 ImageNet probabilities × all-MiniLM-L6-v2 class
//! name embeddings), where the set-up step installed it (`.tools/models/conse/`):
//! * the MiniLM ONNX graph written by scripts/convert_minilm.py against an independent float64
//!   NumPy forward pass of the same safetensors weights and a pure-Python WordPiece tokenizer
//!   (`check.json`, written by the converter): equal token ids, cosine ≥ 0.9999;
//! * Debian darknet's real photos: each photo's most similar text among 24 candidate labels.
//!
//! Tiny generated models cover the ConSE arithmetic itself in tests/onnx.rs.

use modnav_core::cosine;
use modnav_core::Rgb8;
use modnav_embed::{Encoder, OnnxEncoder};
use std::path::Path;

fn load_jpeg(p: &Path) -> Rgb8 {
    let im = image::open(p).unwrap().to_rgb8();
    Rgb8 { width: im.width(), height: im.height(), data: im.pixels().map(|p| p.0).collect() }
}

#[test]
fn minilm_onnx_matches_the_numpy_forward_pass() {
    let Some(model) = modnav_testkit::model("conse") else { return };
    let dir = model.parent().unwrap();
    let check: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("check.json")).unwrap()).unwrap();
    let sentences = check["sentences"].as_array().unwrap();
    assert!(sentences.len() >= 20);
    let tok = tokenizers::Tokenizer::from_file(dir.join("tokenizer.json")).unwrap();
    let texts: Vec<&str> = sentences.iter().map(|s| s["text"].as_str().unwrap()).collect();
    let enc = OnnxEncoder::open(&model).unwrap();
    // One batch: padding to the longest sentence and masking must not change any embedding.
    let got = enc.embed_text(&texts).unwrap();
    let mut worst = 1.0f32;
    for (s, g) in sentences.iter().zip(&got) {
        let ids: Vec<u32> = s["ids"].as_array().unwrap().iter().map(|v| v.as_u64().unwrap() as u32).collect();
        let rust_ids = tok.encode(s["text"].as_str().unwrap(), true).unwrap();
        let n = ids.len();
        assert_eq!(&rust_ids.get_ids()[..n], &ids[..], "token ids of {:?}", s["text"]);
        let want: Vec<f32> = s["embedding"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap() as f32).collect();
        let c = cosine(g, &want);
        worst = worst.min(c);
        assert!(c >= 0.9999, "{:?}: cosine {c}", s["text"]);
    }
    eprintln!("MiniLM ONNX vs NumPy: worst cosine {worst:.7} over {} sentences", texts.len());
}

/// Candidate labels for the darknet photos (24): the photos' subjects and distractors.
const LABELS: [&str; 24] = [
    "dog",
    "horse",
    "eagle",
    "bird",
    "giraffe",
    "person",
    "kite",
    "zebra",
    "bicycle",
    "truck",
    "car",
    "cat",
    "sofa",
    "chair",
    "bed",
    "toilet",
    "television",
    "potted plant",
    "table",
    "lamp",
    "painting",
    "boat",
    "airplane",
    "elephant",
];

#[test]
fn conse_finds_the_darknet_photos_subjects() {
    let (Some(model), Some(photos)) = (modnav_testkit::model("conse"), modnav_testkit::darknet_photos()) else {
        return;
    };
    let enc = OnnxEncoder::open(&model).unwrap();
    assert!(enc.supports_text());
    assert_eq!(enc.dim(), 384);
    let prompts: Vec<String> = LABELS.iter().map(|l| format!("a photo of a {l}")).collect();
    let texts = enc.embed_text(&prompts.iter().map(String::as_str).collect::<Vec<_>>()).unwrap();
    // photo → the labels that name its subject
    let cases: [(&str, &[&str]); 7] = [
        ("dog", &["dog"]),
        ("eagle", &["eagle", "bird"]),
        ("giraffe", &["giraffe"]),
        ("horses", &["horse"]),
        ("kite", &["kite"]),
        ("person", &["person"]),
        ("scream", &["painting"]),
    ];
    let imgs: Vec<Rgb8> = cases.iter().map(|(n, _)| load_jpeg(&photos.join(format!("{n}.jpg")))).collect();
    let emb = enc.embed_images(&imgs).unwrap();
    let classes = enc.top_classes(&imgs, 3).unwrap().unwrap();
    let mut hits = 0;
    for (((photo, want), e), cls) in cases.iter().zip(&emb).zip(&classes) {
        let mut sims: Vec<(f32, &str)> = texts.iter().zip(LABELS).map(|(t, l)| (cosine(e, t), l)).collect();
        sims.sort_by(|a, b| b.0.total_cmp(&a.0));
        let hit = want.contains(&sims[0].1);
        if ["dog", "eagle", "horses"].contains(photo) {
            assert!(hit, "{photo}.jpg: the most similar label is {:?}, not {want:?}", sims[0].1);
        }
        hits += hit as usize;
        eprintln!(
            "{photo}.jpg: {} ({:.3}), {} ({:.3}), {} ({:.3}) | classes {cls:?} | {}",
            sims[0].1,
            sims[0].0,
            sims[1].1,
            sims[1].0,
            sims[2].1,
            sims[2].0,
            if hit { "hit" } else { "MISS" }
        );
    }
    eprintln!("ConSE darknet hit rate: {hits}/{}", cases.len());
    // Measured at the conversion's settings (top 5, class name + 2 hypernyms): dog, eagle → bird
    // and horses hit; giraffe (ImageNet-1k has no giraffe: zebra), kite (parachute → airplane),
    // person (no person class) and scream (book jacket → person) miss. docs/encoders.md.
    assert!(hits >= 3, "hit rate {hits}/7 fell below the documented 3/7");
}
