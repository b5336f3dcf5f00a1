//! Images for a text query, the way IMPRINT enriches a query: from a web image-search API (through
//! an on-disk, content-addressed cache), from a folder, or rendered from the object's own model.
//!
//! * [`ImageSource`] — `fetch(query, n)` → up to `n` images with provenance, plus per-image errors.
//! * [`web::WebSource`] — any JSON image-search API (URL template, key and engine id from the
//!   environment, JSON pointers to the result URLs; presets for Google Custom Search and a generic
//!   endpoint), downloads with timeouts, retries with backoff, size cap, content-type and magic-byte
//!   checks, http/https only, bounded concurrency.
//! * [`cache::Cache`] — query manifests and images by SHA-256, written atomically; offline mode.
//! * [`folder::FolderSource`] — `DIR/<query>/*.{jpg,png}`.
//! * [`catalog::CatalogSource`] — renders the target object alone from random views.
//! * [`bench`] — reading a query's images back from the cache (`modnav bench embed`).

pub mod bench;
pub mod cache;
pub mod catalog;
pub mod folder;
pub mod web;

use modnav_core::Rgb8;
use serde::Serialize;

/// One retrieved image.
#[derive(Debug, Clone)]
pub struct Retrieved {
    /// The pixels.
    pub image: Rgb8,
    /// Where it came from: a URL, a path, or `catalog:<scene>#<object>/<view>`.
    pub provenance: String,
    /// SHA-256 of the encoded bytes (hex), or of the pixels for rendered images.
    pub sha256: String,
}

/// A problem with one candidate image; the others are kept.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ImageError {
    /// The URL or path.
    pub source: String,
    /// What went wrong.
    pub reason: String,
}

/// What a fetch returned.
#[derive(Debug, Clone, Default)]
pub struct Fetched {
    /// The images, in result order.
    pub images: Vec<Retrieved>,
    /// Candidates that failed, with reasons.
    pub errors: Vec<ImageError>,
    /// Whether everything came from the cache.
    pub from_cache: bool,
}

/// Why a fetch failed as a whole.
#[derive(Debug, thiserror::Error)]
pub enum RetrieveError {
    /// Bad configuration or input, naming where.
    #[error(transparent)]
    Input(#[from] modnav_core::InputError),
    /// The search request failed.
    #[error("search `{query}`: {reason}")]
    Search {
        /// The query.
        query: String,
        /// What went wrong.
        reason: String,
    },
    /// Offline and not cached.
    #[error("`{query}` is not in the retrieval cache {cache} and --offline forbids the network")]
    NotCached {
        /// The query.
        query: String,
        /// The cache folder.
        cache: String,
    },
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl From<modnav_core::FileError> for RetrieveError {
    fn from(e: modnav_core::FileError) -> Self {
        RetrieveError::Io { path: e.path, source: e.source }
    }
}

/// Result alias.
pub type Result<T, E = RetrieveError> = std::result::Result<T, E>;

/// A source of images for a query.
pub trait ImageSource: Send + Sync {
    /// A name for reports.
    fn name(&self) -> &str;
    /// Up to `n` images for `query`.
    fn fetch(&self, query: &str, n: usize) -> Result<Fetched>;
}

/// SHA-256 in hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    use sha2::Digest;
    let d = sha2::Sha256::digest(bytes);
    d.iter().map(|b| format!("{b:02x}")).collect()
}

/// Decodes PNG or JPEG bytes (checked by magic bytes first).
pub fn decode(bytes: &[u8]) -> std::result::Result<Rgb8, String> {
    let kind = if bytes.starts_with(&[0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a]) {
        image::ImageFormat::Png
    } else if bytes.starts_with(&[0xff, 0xd8, 0xff]) {
        image::ImageFormat::Jpeg
    } else {
        return Err(format!("not a PNG or JPEG (first bytes {:02x?})", &bytes[..bytes.len().min(8)]));
    };
    let im = image::load_from_memory_with_format(bytes, kind).map_err(|e| format!("undecodable {kind:?}: {e}"))?;
    let im = im.to_rgb8();
    Ok(Rgb8 { width: im.width(), height: im.height(), data: im.pixels().map(|p| p.0).collect() })
}
