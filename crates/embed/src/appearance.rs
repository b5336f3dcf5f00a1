//! The built-in appearance encoder: no files, no runtime. Each image is resized to 64×64 and
//! described on a two-level spatial pyramid (the whole image and its 2×2 quadrants) by an HSV
//! colour histogram (8 hues × 3 saturations × 3 values, 72 bins) and a gradient-orientation
//! histogram (8 unsigned orientations weighted by magnitude); histograms are normalised per cell,
//! square-rooted (Hellinger) and the 400-d concatenation is L2-normalised. It has no text tower.

use crate::{EmbedError, Embedding, Encoder, Result};
use modnav_core::vector::normalize as l2_normalize;
use modnav_core::Rgb8;

const SIDE: u32 = 64;
const COLOR_BINS: usize = 72;
const GRAD_BINS: usize = 8;
const CELL: usize = COLOR_BINS + GRAD_BINS;
/// Where [`CALIBRATION`] lives, relative to the repository root (`modnav calibrate --write` rewrites it).
pub const CALIBRATION_FILE: &str = "assets/calibration/appearance.toml";
/// IMPRINT's navigate thresholds for this encoder and where they came from: the data file
/// `assets/calibration/appearance.toml`, written by `modnav calibrate --write` (this encoder has no
/// model.toml), compiled in.
pub const CALIBRATION: &str = include_str!("../../../assets/calibration/appearance.toml");

/// The calibration file's thresholds and source.
pub fn calibration() -> (Option<crate::manifest::Thresholds>, Option<String>) {
    #[derive(serde::Deserialize)]
    struct C {
        navigate_threshold: Option<crate::manifest::Thresholds>,
        navigate_threshold_source: Option<String>,
    }
    match toml::from_str::<C>(CALIBRATION) {
        Ok(c) => (c.navigate_threshold, c.navigate_threshold_source),
        Err(_) => (None, None),
    }
}
/// Embedding dimension: 5 pyramid cells × 80 bins.
pub const DIM: usize = 5 * CELL;

/// Colour and gradient histograms over a spatial pyramid.
#[derive(Debug, Clone, Copy, Default)]
pub struct AppearanceEncoder;

fn hsv(p: [u8; 3]) -> (f32, f32, f32) {
    let (r, g, b) = (p[0] as f32 / 255.0, p[1] as f32 / 255.0, p[2] as f32 / 255.0);
    let max = r.max(g).max(b);
    let min = r.min(g).min(b);
    let d = max - min;
    let h = if d <= 0.0 {
        0.0
    } else if max == r {
        ((g - b) / d).rem_euclid(6.0)
    } else if max == g {
        (b - r) / d + 2.0
    } else {
        (r - g) / d + 4.0
    } / 6.0;
    (h, if max > 0.0 { d / max } else { 0.0 }, max)
}

impl AppearanceEncoder {
    /// The embedding of one image.
    pub fn embed(&self, img: &Rgb8) -> Embedding {
        let mut src = image::RgbImage::new(img.width.max(1), img.height.max(1));
        for (i, p) in src.pixels_mut().enumerate() {
            *p = image::Rgb(img.data.get(i).copied().unwrap_or([0, 0, 0]));
        }
        let sm = image::imageops::resize(&src, SIDE, SIDE, image::imageops::FilterType::Triangle);
        let px = |x: u32, y: u32| sm.get_pixel(x.min(SIDE - 1), y.min(SIDE - 1)).0;
        let lum = |x: u32, y: u32| {
            let p = px(x, y);
            0.299 * p[0] as f32 + 0.587 * p[1] as f32 + 0.114 * p[2] as f32
        };
        let mut out = vec![0f32; DIM];
        let half = SIDE / 2;
        for y in 0..SIDE {
            for x in 0..SIDE {
                let (h, s, v) = hsv(px(x, y));
                let cbin =
                    ((h * 8.0) as usize).min(7) * 9 + ((s * 3.0) as usize).min(2) * 3 + ((v * 3.0) as usize).min(2);
                let gx = lum(x + 1, y) - lum(x.saturating_sub(1), y);
                let gy = lum(x, y + 1) - lum(x, y.saturating_sub(1));
                let mag = gx.hypot(gy);
                let ang = gy.atan2(gx).rem_euclid(std::f32::consts::PI);
                let gbin = ((ang / std::f32::consts::PI * GRAD_BINS as f32) as usize).min(GRAD_BINS - 1);
                let quadrant = 1 + (y / half) as usize * 2 + (x / half) as usize;
                for cell in [0, quadrant] {
                    out[cell * CELL + cbin] += 1.0;
                    out[cell * CELL + COLOR_BINS + gbin] += mag;
                }
            }
        }
        for cell in 0..5 {
            let c = &mut out[cell * CELL..(cell + 1) * CELL];
            let (col, grad) = c.split_at_mut(COLOR_BINS);
            for part in [col, grad] {
                let s: f32 = part.iter().sum();
                if s > 0.0 {
                    part.iter_mut().for_each(|v| *v = (*v / s).sqrt());
                }
            }
        }
        l2_normalize(&mut out);
        out
    }
}

impl Encoder for AppearanceEncoder {
    fn name(&self) -> &str {
        "appearance"
    }
    fn dim(&self) -> usize {
        DIM
    }
    /// From `assets/calibration/appearance.toml` ([`CALIBRATION`]).
    fn navigate_threshold(&self, mode: &str) -> Option<f32> {
        calibration().0.and_then(|t| t.for_mode(mode))
    }
    fn navigate_threshold_source(&self) -> Option<String> {
        calibration().1
    }
    fn supports_text(&self) -> bool {
        false
    }
    fn embed_images(&self, images: &[Rgb8]) -> Result<Vec<Embedding>> {
        Ok(images.iter().map(|i| self.embed(i)).collect())
    }
    fn embed_text(&self, _texts: &[&str]) -> Result<Vec<Embedding>> {
        Err(EmbedError::NoText { encoder: "appearance".into() })
    }
}

#[cfg(test)]
mod tests {

    #[test]
    fn the_compiled_in_calibration_gives_an_image_threshold_with_its_source() {
        let enc = AppearanceEncoder;
        let t = enc.navigate_threshold("image").expect("assets/calibration/appearance.toml has image");
        assert!((0.0..1.0).contains(&t));
        assert_eq!(enc.navigate_threshold("text"), None, "no text tower, no text threshold");
        assert!(enc.navigate_threshold_source().is_some_and(|s| s.contains("calibrate")));
        // The per-mode table and the one-number form both read.
        let per: crate::manifest::Thresholds =
            toml::from_str::<toml::Table>("t = { image = 0.5, text = 0.2 }").unwrap()["t"].clone().try_into().unwrap();
        assert_eq!((per.for_mode("text"), per.for_mode("both")), (Some(0.2), None));
        let one: crate::manifest::Thresholds =
            toml::from_str::<toml::Table>("t = 0.55").unwrap()["t"].clone().try_into().unwrap();
        assert_eq!((one.for_mode("image"), one.for_mode("text")), (Some(0.55), None));
    }

    use super::*;
    use modnav_core::cosine;

    fn solid(w: u32, h: u32, c: [u8; 3]) -> Rgb8 {
        Rgb8 { width: w, height: h, data: vec![c; (w * h) as usize] }
    }

    #[test]
    fn unit_length_and_size_invariant() {
        let e = AppearanceEncoder;
        let a = e.embed(&solid(100, 80, [200, 30, 30]));
        assert_eq!(a.len(), DIM);
        assert!((a.iter().map(|x| x * x).sum::<f32>() - 1.0).abs() < 1e-5);
        let b = e.embed(&solid(37, 51, [200, 30, 30]));
        assert!(cosine(&a, &b) > 0.999);
    }

    #[test]
    fn colour_and_layout_matter() {
        let e = AppearanceEncoder;
        let red = e.embed(&solid(64, 64, [200, 30, 30]));
        let red2 = e.embed(&solid(64, 64, [190, 40, 35]));
        let blue = e.embed(&solid(64, 64, [30, 40, 200]));
        assert!(cosine(&red, &red2) > cosine(&red, &blue) + 0.5, "{} vs {}", cosine(&red, &red2), cosine(&red, &blue));
        // Red left / blue right differs from blue left / red right only through the pyramid.
        let split = |l: [u8; 3], r: [u8; 3]| {
            let mut im = solid(64, 64, l);
            for y in 0..64 {
                for x in 32..64 {
                    im.data[y * 64 + x] = r;
                }
            }
            e.embed(&im)
        };
        let (lr, rl) = (split([200, 30, 30], [30, 40, 200]), split([30, 40, 200], [200, 30, 30]));
        assert!(cosine(&lr, &rl) < 0.9, "{}", cosine(&lr, &rl));
    }

    #[test]
    fn text_is_refused_with_a_clear_message() {
        let e = AppearanceEncoder;
        let msg = e.embed_text(&["a mug"]).unwrap_err().to_string();
        assert!(msg.contains("no text tower") && msg.contains("image queries"), "{msg}");
    }
}
