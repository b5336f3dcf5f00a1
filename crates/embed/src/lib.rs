//! Image and text encoders behind one trait.
//!
//! * [`Encoder`] — `embed_images` (batched), `embed_text`, `dim`, `supports_text`; embeddings are
//!   L2-normalised unless the model's manifest says otherwise.
//! * [`appearance::AppearanceEncoder`] — built in, needs no files: colour and gradient histograms
//!   over a spatial pyramid. No text tower.
//! * [`onnx::OnnxEncoder`] — ONNX Runtime (`ort`, loaded from `ORT_DYLIB_PATH` or the set-up
//!   step's `.tools/onnxruntime/`, see [`onnx::runtime_library`]) running CLIP-style
//!   exports described by a [`manifest::Manifest`] (`model.toml`), and ConSE surrogates (a
//!   classifier's top-class probabilities × the text embeddings of the class names, `[conse]`).
//! * [`cache::CachedEncoder`] — a content-hash cache of image embeddings in front of any encoder.
//! * [`bench`] — embeddings per second (`modnav bench embed`).
//! * [`inspect`] — texts and images side by side in one encoder's space (`modnav embed`).
//! * [`tiny`] — tiny ONNX models written byte by byte (no protobuf library), with the same
//!   input/output contract as CLIP exports, for tests.

pub mod appearance;
pub mod bench;
pub mod cache;
pub mod inspect;
pub mod manifest;
pub mod onnx;
pub mod preprocess;
pub mod tiny;

pub use appearance::AppearanceEncoder;
pub use cache::CachedEncoder;
pub use manifest::Manifest;
pub use onnx::OnnxEncoder;

use modnav_core::Rgb8;

/// An embedding vector.
pub type Embedding = Vec<f32>;

/// Per image, its most probable classes as (name, probability), largest first (ConSE encoders).
pub type ImageClasses = Vec<Vec<(String, f32)>>;

/// Why an encoder could not embed.
#[derive(Debug, thiserror::Error)]
pub enum EmbedError {
    /// The encoder has no text tower.
    #[error("the `{encoder}` encoder has no text tower: use image queries, or an ONNX model whose model.toml has a [text] section")]
    NoText {
        /// Encoder name.
        encoder: String,
    },
    /// Bad input (manifest, files), naming file and field.
    #[error(transparent)]
    Input(#[from] modnav_core::InputError),
    /// ONNX Runtime could not be loaded.
    #[error("ONNX Runtime: {0}")]
    Runtime(String),
    /// The model failed or returned something unexpected.
    #[error("{model}: {message}")]
    Model {
        /// Model name or file.
        model: String,
        /// What went wrong.
        message: String,
    },
}

/// Result alias.
pub type Result<T, E = EmbedError> = std::result::Result<T, E>;

/// An image (and optionally text) encoder.
pub trait Encoder: Send + Sync {
    /// A name for reports.
    fn name(&self) -> &str;
    /// Embedding dimension.
    fn dim(&self) -> usize;
    /// Whether [`Encoder::embed_text`] works.
    fn supports_text(&self) -> bool;
    /// Embeds a batch of images.
    fn embed_images(&self, images: &[Rgb8]) -> Result<Vec<Embedding>>;
    /// Embeds a batch of texts; [`EmbedError::NoText`] without a text tower.
    fn embed_text(&self, texts: &[&str]) -> Result<Vec<Embedding>>;
    /// The query–cell similarity at which IMPRINT switches to navigating, calibrated for this
    /// encoder's embedding space and query `mode` (`"image"`, `"text"` or `"both"`: text–image
    /// and image–image similarities have different scales) — IMPRINT's 0.40 is for BLIP-2's;
    /// `None` when not calibrated (`modnav calibrate` measures it).
    fn navigate_threshold(&self, _mode: &str) -> Option<f32> {
        None
    }
    /// Where [`Encoder::navigate_threshold`]'s values came from (data and rule), if recorded.
    fn navigate_threshold_source(&self) -> Option<String> {
        None
    }
    /// For encoders whose image embedding goes through class names (ConSE), each image's `top`
    /// most probable classes with their probabilities; `None` for others.
    fn image_classes(&self, _images: &[Rgb8], _top: usize) -> Result<Option<ImageClasses>> {
        Ok(None)
    }
}
