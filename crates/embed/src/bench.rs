//! `modnav bench embed`: embeddings per second of an encoder at batch 1 and 16 on 640×480 frames
//! with structure (gradients and blocks, as a sensor would give).

use crate::{Encoder, Result};
use modnav_core::Rgb8;
use std::time::Instant;

/// `n` synthetic 640×480 frames, each different.
pub fn frames(n: usize) -> Vec<Rgb8> {
    (0..n)
        .map(|k| {
            let (w, h) = (640u32, 480u32);
            let data = (0..w * h)
                .map(|i| {
                    let (x, y) = (i % w, i / w);
                    let block = ((x / 80 + y / 60 + k as u32) % 3) as u8;
                    [(x / 3) as u8 ^ (block * 60), (y / 2) as u8, (k as u8).wrapping_mul(37) ^ (block * 80)]
                })
                .collect();
            Rgb8 { width: w, height: h, data }
        })
        .collect()
}

/// Embeddings per second of `encoder` over `frames` in batches of `batch` (after one warm-up batch).
pub fn rate(encoder: &dyn Encoder, frames: &[Rgb8], batch: usize) -> Result<f64> {
    let batch = batch.max(1);
    let _ = encoder.embed_images(&frames[..batch.min(frames.len())])?;
    let t0 = Instant::now();
    let mut done = 0;
    for chunk in frames.chunks(batch) {
        done += encoder.embed_images(chunk)?.len();
    }
    Ok(done as f64 / t0.elapsed().as_secs_f64())
}
