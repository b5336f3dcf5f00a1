//! The ONNX backend on tiny models generated here (same contract as CLIP exports), values checked
//! against hand computation; manifests and their errors; the content-hash cache; and, where the
//! set-up step installed it, the real EfficientNet-Lite0 classifying Debian's darknet photos.

use modnav_core::cosine;
use modnav_core::Rgb8;
use modnav_embed::{CachedEncoder, Encoder, OnnxEncoder};
use std::path::{Path, PathBuf};

/// Whether ONNX Runtime can be loaded (else the test reports itself skipped, or fails under
/// MODNAV_REQUIRE_TOOLS=1: see modnav_testkit).
fn runtime_available() -> bool {
    modnav_testkit::available("ONNX Runtime (libonnxruntime.so)", modnav_embed::onnx::runtime_library()).is_some()
}

const DIM: usize = 4;
const W: [f32; 12] = [1.0, 0.0, 0.5, -1.0, 0.0, 2.0, 0.5, 0.0, 0.0, 0.0, 1.0, 3.0];
const MEAN: [f32; 3] = [0.5, 0.4, 0.3];
const STD: [f32; 3] = [0.25, 0.5, 0.2];
const WORDS: [&str; 4] = ["red", "mug", "teal", "vase"];

fn table() -> Vec<f32> {
    (0..(WORDS.len() + 1) * DIM).map(|i| ((i * 7 % 11) as f32 - 5.0) / 3.0).collect()
}

fn write_model(dir: &Path, with_text: bool, dim_in_manifest: usize) -> PathBuf {
    std::fs::write(dir.join("image.onnx"), modnav_embed::tiny::image_model(DIM, &W)).unwrap();
    let mut toml = format!(
        "name = \"tiny\"\ndim = {dim_in_manifest}\n\n[image]\nfile = \"image.onnx\"\noutput = \"image_embeds\"\nsize = 32\nresize = 40\nmean = {MEAN:?}\nstd = {STD:?}\n"
    );
    if with_text {
        std::fs::write(dir.join("text.onnx"), modnav_embed::tiny::text_model(WORDS.len() + 1, DIM, &table())).unwrap();
        std::fs::write(dir.join("tokenizer.json"), modnav_embed::tiny::word_tokenizer(&WORDS)).unwrap();
        toml += "\n[text]\nfile = \"text.onnx\"\ntokenizer = \"tokenizer.json\"\noutput = \"text_embeds\"\nmax_length = 8\n";
    }
    let p = dir.join("model.toml");
    std::fs::write(&p, toml).unwrap();
    p
}

fn solid(w: u32, h: u32, c: [u8; 3]) -> Rgb8 {
    Rgb8 { width: w, height: h, data: vec![c; (w * h) as usize] }
}

fn unit(mut v: Vec<f32>) -> Vec<f32> {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    v.iter_mut().for_each(|x| *x /= n);
    v
}

/// By hand: the normalised channel values of a solid colour, times W, unit length.
fn expected_image(c: [u8; 3]) -> Vec<f32> {
    let x: Vec<f32> = (0..3).map(|k| (c[k] as f32 / 255.0 - MEAN[k]) / STD[k]).collect();
    unit((0..DIM).map(|j| (0..3).map(|k| x[k] * W[k * DIM + j]).sum()).collect())
}

#[test]
fn image_tower_matches_hand_computation_and_batches() {
    if !runtime_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let enc = OnnxEncoder::open(&write_model(dir.path(), false, DIM)).unwrap();
    assert_eq!(enc.dim(), DIM);
    assert!(!enc.supports_text());
    let colours = [[200u8, 30, 30], [10, 120, 240], [128, 128, 128]];
    let imgs: Vec<Rgb8> = colours.iter().enumerate().map(|(i, c)| solid(50 + 10 * i as u32, 45, *c)).collect();
    let batch = enc.embed_images(&imgs).unwrap();
    for (i, c) in colours.iter().enumerate() {
        let want = expected_image(*c);
        for (a, b) in batch[i].iter().zip(&want) {
            assert!((a - b).abs() < 1e-4, "colour {c:?}: {:?} vs {want:?}", batch[i]);
        }
        let single = enc.embed_images(std::slice::from_ref(&imgs[i])).unwrap();
        assert_eq!(single[0], batch[i], "batch of 3 equals one at a time");
    }
    let e = enc.embed_text(&["red mug"]).unwrap_err().to_string();
    assert!(e.contains("no text tower"), "{e}");
}

#[test]
fn text_tower_tokenises_pads_and_masks() {
    if !runtime_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let enc = OnnxEncoder::open(&write_model(dir.path(), true, DIM)).unwrap();
    assert!(enc.supports_text());
    let t = table();
    let row = |i: usize| &t[i * DIM..(i + 1) * DIM];
    let got = enc.embed_text(&["Red mug", "vase", "red zebra"]).unwrap();
    // By hand: "red mug" = E[0] + E[1]; "vase" = E[3]; unknown "zebra" = [UNK] (id 4).
    let want = [
        unit(row(0).iter().zip(row(1)).map(|(a, b)| a + b).collect()),
        unit(row(3).to_vec()),
        unit(row(0).iter().zip(row(4)).map(|(a, b)| a + b).collect()),
    ];
    for (g, w) in got.iter().zip(&want) {
        assert!(cosine(g, w) > 0.99999, "{g:?} vs {w:?}");
    }
}

#[test]
fn manifest_errors_name_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("model.toml");
    std::fs::write(&p, "name = \"x\"\ndim = 4\n[image]\nfile = \"missing.onnx\"\noutput = \"y\"\nsize = 8\nmean = [0,0,0]\nstd = [1,1,1]\n").unwrap();
    let e = modnav_embed::Manifest::read(&p).unwrap_err().to_string();
    assert!(e.contains("model.toml") && e.contains("image.file") && e.contains("missing.onnx"), "{e}");
    std::fs::write(
        &p,
        "name = \"x\"\ndim = 4\n[image]\nfile = \"m.onnx\"\noutput = \"y\"\nsize = 8\nmean = [0,0]\nstd = [1,1,1]\n",
    )
    .unwrap();
    let e = modnav_embed::Manifest::read(&p).unwrap_err().to_string();
    assert!(e.contains("model.toml") && e.contains("line"), "{e}");
    if runtime_available() {
        let enc = OnnxEncoder::open(&write_model(dir.path(), false, 7)).unwrap();
        let e = enc.embed_images(&[solid(8, 8, [1, 2, 3])]).unwrap_err().to_string();
        assert!(e.contains("dim = 7") && e.contains("4 values"), "{e}");
    }
}

#[test]
fn cache_serves_repeated_images() {
    let enc = CachedEncoder::new(modnav_embed::AppearanceEncoder);
    let a = solid(20, 20, [1, 2, 3]);
    let b = solid(20, 20, [200, 2, 3]);
    let first = enc.embed_images(&[a.clone(), b.clone(), a.clone()]).unwrap();
    assert_eq!(enc.stats(), (1, 2), "the duplicate inside the batch is embedded once");
    let again = enc.embed_images(&[b, a]).unwrap();
    assert_eq!(enc.stats(), (3, 2));
    assert_eq!(again[0], first[1]);
    assert_eq!(again[1], first[0]);
}

fn load_jpeg(p: &Path) -> Rgb8 {
    let im = image::open(p).unwrap().to_rgb8();
    Rgb8 { width: im.width(), height: im.height(), data: im.pixels().map(|p| p.0).collect() }
}

#[test]
fn efficientnet_lite0_classifies_the_darknet_photos() {
    let (Some(model), Some(photos)) = (modnav_testkit::model("efficientnet-lite0"), modnav_testkit::darknet_photos())
    else {
        return;
    };
    let enc = OnnxEncoder::open(&model).unwrap();
    let imgs: Vec<Rgb8> =
        ["dog", "eagle", "kite"].iter().map(|n| load_jpeg(&photos.join(format!("{n}.jpg")))).collect();
    let logits = enc.image_output(&imgs, "logits").unwrap();
    let top5 = |l: &[f32]| {
        let mut idx: Vec<usize> = (0..l.len()).collect();
        idx.sort_by(|a, b| l[*b].total_cmp(&l[*a]));
        idx.truncate(5);
        idx
    };
    // ImageNet-1k: dog breeds are classes 151–268; 21 = kite (the bird of prey), 22 = bald eagle.
    let dog = top5(&logits[0]);
    assert!(dog.iter().any(|c| (151..=268).contains(c)), "dog.jpg top-5 {dog:?}");
    assert_eq!(dog[0], 249, "Alaskan Malamute, as PyTorch gives (vlm-offline.md §2.1)");
    let eagle = top5(&logits[1]);
    assert!(eagle.contains(&21) || eagle.contains(&22), "eagle.jpg top-5 {eagle:?}");
    assert_eq!(eagle[0], 21);
    // The pooled features are the 1280-d embedding, unit length.
    let f = enc.embed_images(&imgs[..1]).unwrap();
    assert_eq!(f[0].len(), 1280);
    assert!((f[0].iter().map(|x| x * x).sum::<f32>() - 1.0).abs() < 1e-4);
    let _ = imgs;
}

/// A ConSE model on the tiny towers: the image tower's 4 outputs are class logits over 4 labels
/// whose text embeddings are written beside it (2-d rows); top = 2.
fn write_conse(dir: &Path, pad: &str) -> PathBuf {
    let p = write_model(dir, true, 2);
    let rows: [[f32; 2]; 4] = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.6, 0.8]];
    std::fs::write(dir.join("labels.txt"), "red\nmug\nteal\nvase\n").unwrap();
    std::fs::write(dir.join("labels.f32"), rows.iter().flatten().flat_map(|v| v.to_le_bytes()).collect::<Vec<u8>>())
        .unwrap();
    let toml =
        std::fs::read_to_string(&p).unwrap().replace("max_length = 8\n", &format!("max_length = 8\npad = \"{pad}\"\n"));
    std::fs::write(&p, toml + "\n[conse]\nlabels = \"labels.txt\"\nlabel_embeddings = \"labels.f32\"\ntop = 2\n")
        .unwrap();
    p
}

#[test]
fn conse_image_embedding_is_the_probability_weighted_label_sum() {
    if !runtime_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let enc = OnnxEncoder::open(&write_conse(dir.path(), "max_length")).unwrap();
    assert_eq!(enc.dim(), 2);
    let rows: [[f32; 2]; 4] = [[1.0, 0.0], [0.0, 1.0], [-1.0, 0.0], [0.6, 0.8]];
    for c in [[200u8, 30, 30], [10, 120, 240], [90, 200, 60]] {
        // By hand: logits = normalised colour · W (not normalised), softmax, the two largest.
        let x: Vec<f32> = (0..3).map(|k| (c[k] as f32 / 255.0 - MEAN[k]) / STD[k]).collect();
        let logits: Vec<f32> = (0..DIM).map(|j| (0..3).map(|k| x[k] * W[k * DIM + j]).sum()).collect();
        let z: f32 = logits.iter().map(|l| l.exp()).sum();
        let mut order: Vec<usize> = (0..4).collect();
        order.sort_by(|a, b| logits[*b].total_cmp(&logits[*a]));
        let mut want = [0f32; 2];
        for &i in &order[..2] {
            let p = logits[i].exp() / z;
            want[0] += p * rows[i][0];
            want[1] += p * rows[i][1];
        }
        let want = unit(want.to_vec());
        let got = &enc.embed_images(&[solid(40, 40, c)]).unwrap()[0];
        assert!((got[0] - want[0]).abs() < 1e-4 && (got[1] - want[1]).abs() < 1e-4, "{c:?}: {got:?} vs {want:?}");
        let top = enc.top_classes(&[solid(40, 40, c)], 2).unwrap().unwrap();
        assert_eq!(top[0][0].0, ["red", "mug", "teal", "vase"][order[0]]);
    }
}

#[test]
fn longest_padding_gives_the_same_text_embeddings_as_max_length() {
    if !runtime_available() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let p = write_model(dir.path(), true, DIM);
    let fixed = OnnxEncoder::open(&p).unwrap();
    let toml = std::fs::read_to_string(&p).unwrap().replace("max_length = 8\n", "max_length = 8\npad = \"longest\"\n");
    std::fs::write(&p, toml).unwrap();
    let longest = OnnxEncoder::open(&p).unwrap();
    let texts = ["red mug vase", "teal", "mug mug mug mug mug mug mug mug mug mug"];
    assert_eq!(fixed.embed_text(&texts).unwrap(), longest.embed_text(&texts).unwrap());
}

#[test]
fn conse_label_matrix_of_the_wrong_size_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let p = write_conse(dir.path(), "longest");
    std::fs::write(dir.path().join("labels.f32"), [0u8; 12]).unwrap();
    let Err(e) = OnnxEncoder::open(&p) else { panic!("a 12-byte matrix for 4 labels × 2 was accepted") };
    let e = e.to_string();
    assert!(e.contains("labels.f32") && e.contains("32 bytes"), "{e}");
}
