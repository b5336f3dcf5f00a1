//! The on-disk retrieval cache: `queries/<key>.json` manifests (query, source, time, the images'
//! URLs and hashes) and `images/<sha256>.<ext>` (content-addressed). Every file is written to a
//! temporary sibling and renamed, so the cache never holds a partial file under its final name.

use crate::{decode, Fetched, Result, Retrieved};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// One cached image.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    /// Where it came from.
    pub url: String,
    /// SHA-256 of the bytes.
    pub sha256: String,
    /// File name under `images/`.
    pub file: String,
}

/// A query's manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The query.
    pub query: String,
    /// The source's name.
    pub source: String,
    /// Unix time of the fetch, seconds.
    pub fetched_at: u64,
    /// How many images were asked for (a later request for as many or fewer is served from here,
    /// even when some candidates failed).
    #[serde(default)]
    pub requested: usize,
    /// The images in result order.
    pub images: Vec<Entry>,
}

/// The cache folder.
#[derive(Debug, Clone)]
pub struct Cache {
    /// Its root.
    pub root: PathBuf,
}

fn fnv(s: &str) -> u64 {
    modnav_core::fnv1a(s.as_bytes())
}

impl Cache {
    /// A cache at `root` (created on first write).
    pub fn new(root: impl Into<PathBuf>) -> Self {
        Self { root: root.into() }
    }

    /// The default folder: [`modnav_core::fs::cache_dir`]`("retrieval")`.
    pub fn default_root() -> PathBuf {
        modnav_core::fs::cache_dir("retrieval")
    }

    fn manifest_path(&self, source: &str, query: &str) -> PathBuf {
        let slug: String = query
            .chars()
            .map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '_' })
            .take(40)
            .collect();
        self.root.join("queries").join(format!("{slug}-{:016x}.json", fnv(&format!("{source}\u{0}{query}"))))
    }

    /// Stores an image's bytes; returns its entry.
    pub fn put_image(&self, url: &str, bytes: &[u8]) -> Result<Entry> {
        let sha = crate::sha256_hex(bytes);
        let ext = if bytes.starts_with(&[0x89, b'P']) { "png" } else { "jpg" };
        let file = format!("{sha}.{ext}");
        let path = self.root.join("images").join(&file);
        if !path.is_file() {
            modnav_core::write_atomic(&path, bytes)?;
        }
        Ok(Entry { url: url.into(), sha256: sha, file })
    }

    /// Stores a query's manifest (after its images).
    pub fn put_manifest(&self, m: &Manifest) -> Result<()> {
        let mut bytes = serde_json::to_vec_pretty(m).expect("manifest serialises");
        bytes.push(b'\n');
        Ok(modnav_core::write_atomic(&self.manifest_path(&m.source, &m.query), &bytes)?)
    }

    /// The cached manifest of `query` from `source`, if any.
    pub fn manifest(&self, source: &str, query: &str) -> Option<Manifest> {
        let bytes = std::fs::read(self.manifest_path(source, query)).ok()?;
        serde_json::from_slice(&bytes).ok()
    }

    /// The cached images of `query` (up to `n`), decoded; `None` when not cached or incomplete.
    pub fn get(&self, source: &str, query: &str, n: usize) -> Option<Fetched> {
        let m = self.manifest(source, query)?;
        let mut out = Fetched { from_cache: true, ..Default::default() };
        for e in m.images.iter().take(n) {
            let bytes = std::fs::read(self.root.join("images").join(&e.file)).ok()?;
            if crate::sha256_hex(&bytes) != e.sha256 {
                return None;
            }
            let image = decode(&bytes).ok()?;
            out.images.push(Retrieved { image, provenance: e.url.clone(), sha256: e.sha256.clone() });
        }
        Some(out)
    }
}
