//! `model.toml`: what a user writes to run any CLIP, SigLIP or BLIP-2 feature export.
//!
//! ```toml
//! name = "clip-vit-b32"
//! dim = 512
//! normalize = true                 # L2-normalise outputs (default true)
//!
//! [image]
//! file = "visual.onnx"             # relative to the manifest
//! input = "pixel_values"           # default
//! output = "image_embeds"
//! size = 224
//! resize = 224                     # short side before a centre crop; omit to squash to size×size
//! mean = [0.48145466, 0.4578275, 0.40821073]   # on [0, 1] values
//! std = [0.26862954, 0.26130258, 0.27577711]
//!
//! navigate_threshold = { image = 0.77, text = 0.30, both = 0.73 }  # optional (or one number: image)
//!
//! [text]                           # optional
//! file = "textual.onnx"
//! tokenizer = "tokenizer.json"     # Hugging Face tokenizers format
//! input_ids = "input_ids"          # default
//! attention_mask = "attention_mask" # default; "" when the model has none
//! output = "text_embeds"
//! max_length = 77
//! pad_id = 0
//! pad = "max_length"               # or "longest": pad a batch to its longest text (BERT-style models)
//!
//! [conse]                          # optional: a ConSE zero-shot surrogate (see docs/encoders.md)
//! labels = "imagenet_labels.txt"   # one class name per line, in the classifier's output order
//! label_embeddings = "imagenet_labels.f32"  # rows × dim little-endian f32: text(prompt(label)), normalised
//! prompt = "a photo of a {}"       # documents how the rows were made
//! top = 5                          # classes per image
//! ```
//!
//! With `[conse]`, `image.output` names the classifier's logits: an image's embedding is
//! `normalise(Σ over its top classes of p_c · label_embeddings[c])` with `p = softmax(logits)`.

use modnav_core::InputError;
use serde::Deserialize;
use std::path::{Path, PathBuf};

fn yes() -> bool {
    true
}
fn pixel_values() -> String {
    "pixel_values".into()
}
fn input_ids() -> String {
    "input_ids".into()
}
fn attention_mask() -> String {
    "attention_mask".into()
}
fn seventy_seven() -> usize {
    77
}

/// The image tower.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ImageTower {
    /// ONNX file, relative to the manifest.
    pub file: PathBuf,
    /// Input name.
    #[serde(default = "pixel_values")]
    pub input: String,
    /// Output name.
    pub output: String,
    /// Input side, pixels.
    pub size: u32,
    /// Short side before the centre crop; absent: squash.
    #[serde(default)]
    pub resize: Option<u32>,
    /// Crop (only `"center"` is supported; kept for readability).
    #[serde(default)]
    pub crop: Option<String>,
    /// Mean per channel on [0, 1].
    pub mean: [f32; 3],
    /// Standard deviation per channel on [0, 1].
    pub std: [f32; 3],
}

/// The text tower.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TextTower {
    /// ONNX file, relative to the manifest.
    pub file: PathBuf,
    /// `tokenizer.json`, relative to the manifest.
    pub tokenizer: PathBuf,
    /// Token ids input.
    #[serde(default = "input_ids")]
    pub input_ids: String,
    /// Attention mask input (empty: none).
    #[serde(default = "attention_mask")]
    pub attention_mask: String,
    /// Output name.
    pub output: String,
    /// Sequence length (padded / truncated).
    #[serde(default = "seventy_seven")]
    pub max_length: usize,
    /// Padding token id.
    #[serde(default)]
    pub pad_id: i64,
    /// How texts are padded: to `max_length` (CLIP exports with a fixed length) or to the longest
    /// text of the batch (models with a dynamic sequence axis).
    #[serde(default)]
    pub pad: Padding,
}

/// How a text batch is padded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Padding {
    /// Every text to `max_length` tokens.
    #[default]
    MaxLength,
    /// To the longest text of the batch (at most `max_length`).
    Longest,
}

/// Navigate thresholds: one for image queries, or one per query mode.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum Thresholds {
    /// Image queries only.
    Image(f32),
    /// Per query mode.
    PerMode {
        /// Image queries.
        #[serde(default)]
        image: Option<f32>,
        /// Text queries.
        #[serde(default)]
        text: Option<f32>,
        /// Text and images.
        #[serde(default)]
        both: Option<f32>,
    },
}

impl Thresholds {
    /// The threshold of `mode` (`image`, `text`, `both`).
    pub fn for_mode(&self, mode: &str) -> Option<f32> {
        match (self, mode) {
            (Thresholds::Image(t), "image") => Some(*t),
            (Thresholds::Image(_), _) => None,
            (Thresholds::PerMode { image, .. }, "image") => *image,
            (Thresholds::PerMode { text, .. }, "text") => *text,
            (Thresholds::PerMode { both, .. }, "both") => *both,
            _ => None,
        }
    }
}

fn five() -> usize {
    5
}

/// A ConSE zero-shot surrogate (Norouzi et al. 2014): image embeddings are probability-weighted
/// sums of the text embeddings of the classifier's class names.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Conse {
    /// Class names, one per line, in the classifier's output order.
    pub labels: PathBuf,
    /// `labels × dim` little-endian f32 rows: the text tower's embeddings of `prompt(label)`.
    pub label_embeddings: PathBuf,
    /// The prompt the rows were made with (`{}` = the class name); for reports.
    #[serde(default)]
    pub prompt: String,
    /// Classes weighted per image.
    #[serde(default = "five")]
    pub top: usize,
}

/// A model manifest.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Model name.
    pub name: String,
    /// Embedding dimension.
    pub dim: usize,
    /// L2-normalise the outputs.
    #[serde(default = "yes")]
    pub normalize: bool,
    /// Image tower.
    pub image: ImageTower,
    /// Text tower.
    #[serde(default)]
    pub text: Option<TextTower>,
    /// ConSE label space (the image tower then outputs class logits).
    #[serde(default)]
    pub conse: Option<Conse>,
    /// IMPRINT's navigate threshold calibrated for this model (see `Encoder::navigate_threshold`):
    /// one number (image queries), or `{ image = …, text = …, both = … }`.
    #[serde(default)]
    pub navigate_threshold: Option<Thresholds>,
    /// Where the thresholds came from (data and rule; `modnav calibrate --write` records it).
    #[serde(default)]
    pub navigate_threshold_source: Option<String>,
    /// The folder the manifest is in (set when read).
    #[serde(skip)]
    pub dir: PathBuf,
    /// The manifest file (set when read).
    #[serde(skip)]
    pub path: PathBuf,
}

impl Manifest {
    /// Reads and checks `model.toml`; errors name the file and field.
    pub fn read(path: &Path) -> Result<Self, InputError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| InputError::new(path, "", "a readable model.toml").found(e))?;
        let mut m: Manifest = toml::from_str(&text).map_err(|e| {
            let span = e.span().map(|s| text[..s.start.min(text.len())].lines().count()).unwrap_or(0);
            InputError::new(path, format!("line {span}"), "a model manifest (see docs/encoders.md)").found(e.message())
        })?;
        m.dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        m.path = path.to_path_buf();
        if m.dim == 0 {
            return Err(InputError::new(path, "dim", "a positive embedding dimension").found(0));
        }
        if m.image.size == 0 || m.image.resize.is_some_and(|r| r < m.image.size) {
            return Err(InputError::new(path, "image.size / image.resize", "size > 0 and resize ≥ size")
                .found(format!("{} / {:?}", m.image.size, m.image.resize)));
        }
        if m.image.std.iter().any(|s| *s <= 0.0) {
            return Err(InputError::new(path, "image.std", "positive values").found(format!("{:?}", m.image.std)));
        }
        if let Some(c) = &m.image.crop {
            if c != "center" {
                return Err(InputError::new(path, "image.crop", "\"center\"").found(c));
            }
        }
        let files = std::iter::once(("image.file", &m.image.file))
            .chain(m.text.iter().flat_map(|t| [("text.file", &t.file), ("text.tokenizer", &t.tokenizer)]))
            .chain(
                m.conse
                    .iter()
                    .flat_map(|c| [("conse.labels", &c.labels), ("conse.label_embeddings", &c.label_embeddings)]),
            );
        for (field, f) in files {
            if !m.dir.join(f).is_file() {
                return Err(InputError::new(path, field, "an existing file next to the manifest")
                    .found(m.dir.join(f).display()));
            }
        }
        if let Some(c) = &m.conse {
            if c.top == 0 {
                return Err(InputError::new(path, "conse.top", "a positive number of classes").found(0));
            }
        }
        Ok(m)
    }
}
