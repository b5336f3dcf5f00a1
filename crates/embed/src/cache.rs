//! A content-hash cache of image embeddings.

use crate::{Embedding, Encoder, Result};
use modnav_core::Rgb8;
use std::collections::HashMap;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// FNV-1a over the image size and pixels: the cache key.
pub fn content_hash(img: &Rgb8) -> u64 {
    let mut h = modnav_core::Fnv1a::default();
    h.write(&img.width.to_le_bytes());
    h.write(&img.height.to_le_bytes());
    h.write(img.data.as_flattened());
    h.finish()
}

/// Any encoder with a cache of image embeddings keyed by image content.
pub struct CachedEncoder<E: Encoder> {
    /// The wrapped encoder.
    pub inner: E,
    cache: Mutex<HashMap<u64, Embedding>>,
    hits: AtomicU64,
    misses: AtomicU64,
}

impl<E: Encoder> CachedEncoder<E> {
    /// Wraps `inner`.
    pub fn new(inner: E) -> Self {
        Self { inner, cache: Mutex::new(HashMap::new()), hits: AtomicU64::new(0), misses: AtomicU64::new(0) }
    }

    /// `(hits, misses)` so far.
    pub fn stats(&self) -> (u64, u64) {
        (self.hits.load(Ordering::Relaxed), self.misses.load(Ordering::Relaxed))
    }
}

impl<E: Encoder> Encoder for CachedEncoder<E> {
    fn name(&self) -> &str {
        self.inner.name()
    }
    fn dim(&self) -> usize {
        self.inner.dim()
    }
    fn navigate_threshold(&self, mode: &str) -> Option<f32> {
        self.inner.navigate_threshold(mode)
    }
    fn navigate_threshold_source(&self) -> Option<String> {
        self.inner.navigate_threshold_source()
    }
    fn supports_text(&self) -> bool {
        self.inner.supports_text()
    }
    fn embed_images(&self, images: &[Rgb8]) -> Result<Vec<Embedding>> {
        let keys: Vec<u64> = images.iter().map(content_hash).collect();
        let missing: Vec<usize> = {
            let c = self.cache.lock().unwrap_or_else(|p| p.into_inner());
            (0..images.len()).filter(|&i| !c.contains_key(&keys[i])).collect()
        };
        // Duplicates inside one batch are embedded once.
        let mut todo: Vec<usize> = Vec::new();
        for &i in &missing {
            if !todo.iter().any(|&j| keys[j] == keys[i]) {
                todo.push(i);
            }
        }
        self.hits.fetch_add((images.len() - todo.len()) as u64, Ordering::Relaxed);
        self.misses.fetch_add(todo.len() as u64, Ordering::Relaxed);
        if !todo.is_empty() {
            let batch: Vec<Rgb8> = todo.iter().map(|&i| images[i].clone()).collect();
            let embs = self.inner.embed_images(&batch)?;
            let mut c = self.cache.lock().unwrap_or_else(|p| p.into_inner());
            for (&i, e) in todo.iter().zip(embs) {
                c.insert(keys[i], e);
            }
        }
        let c = self.cache.lock().unwrap_or_else(|p| p.into_inner());
        Ok(keys.iter().map(|k| c[k].clone()).collect())
    }
    fn embed_text(&self, texts: &[&str]) -> Result<Vec<Embedding>> {
        self.inner.embed_text(texts)
    }
    fn image_classes(&self, images: &[Rgb8], top: usize) -> Result<Option<crate::ImageClasses>> {
        self.inner.image_classes(images, top)
    }
}
