//! `modnav bench embed`'s retrieval line: reading a query's images back from the cache (read,
//! SHA-256 check, decode), as an offline evaluation does.

use crate::cache::{Cache, Manifest};
use crate::web::{WebConfig, WebSource};
use crate::{ImageSource, Result};
use modnav_core::Rgb8;
use std::time::Instant;

/// Milliseconds to fetch `images.len()` images of one query from a cache under `dir` (filled
/// first with the images as JPEG), the mean over `runs` offline fetches.
pub fn cached_fetch_ms(dir: &std::path::Path, images: &[Rgb8], runs: usize) -> Result<f64> {
    let cache = Cache::new(dir);
    let mut entries = Vec::new();
    for (i, f) in images.iter().enumerate() {
        let im = image::RgbImage::from_fn(f.width, f.height, |x, y| image::Rgb(f.data[(y * f.width + x) as usize]));
        let mut bytes = std::io::Cursor::new(Vec::new());
        image::DynamicImage::ImageRgb8(im)
            .write_to(&mut bytes, image::ImageFormat::Jpeg)
            .expect("JPEG encoding of an in-memory image");
        let mut b = bytes.into_inner();
        b.push(i as u8); // distinct content
        entries.push(cache.put_image(&format!("http://127.0.0.1/{i}.jpg"), &b)?);
    }
    cache.put_manifest(&Manifest {
        query: "bench".into(),
        source: "generic".into(),
        fetched_at: 0,
        requested: images.len(),
        images: entries,
    })?;
    let mut cfg = WebConfig::generic("http://127.0.0.1:9/?q={query}");
    cfg.offline = true;
    let web = WebSource::new(cfg, cache)?;
    let t0 = Instant::now();
    for _ in 0..runs.max(1) {
        let got = web.fetch("bench", images.len())?;
        assert_eq!(got.images.len(), images.len(), "every cached image is served");
    }
    Ok(t0.elapsed().as_secs_f64() * 1e3 / runs.max(1) as f64)
}
