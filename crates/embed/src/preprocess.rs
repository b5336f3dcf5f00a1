//! Image preprocessing of CLIP-style towers: resize, crop, scale, normalise, NCHW.

use modnav_core::Rgb8;

/// How an image becomes the model's square input.
#[derive(Debug, Clone, PartialEq)]
pub struct Preprocess {
    /// Side of the square input, pixels.
    pub size: u32,
    /// Short side after resizing (≥ `size`), before a centre crop; `None` squashes to `size × size`.
    pub resize_short: Option<u32>,
    /// Per-channel mean, on `[0, 1]` values.
    pub mean: [f32; 3],
    /// Per-channel standard deviation, on `[0, 1]` values.
    pub std: [f32; 3],
}

fn to_image(img: &Rgb8) -> image::RgbImage {
    let mut out = image::RgbImage::new(img.width, img.height);
    for (i, p) in out.pixels_mut().enumerate() {
        *p = image::Rgb(img.data[i]);
    }
    out
}

impl Preprocess {
    /// The square RGB image the model sees (resized with Catmull-Rom, i.e. bicubic).
    pub fn square(&self, img: &Rgb8) -> image::RgbImage {
        use image::imageops::{crop_imm, resize, FilterType};
        let src = to_image(img);
        match self.resize_short {
            None => resize(&src, self.size, self.size, FilterType::CatmullRom),
            Some(short) => {
                let (w, h) = (img.width.max(1) as f32, img.height.max(1) as f32);
                let s = short as f32 / w.min(h);
                let (nw, nh) = (((w * s).round() as u32).max(self.size), ((h * s).round() as u32).max(self.size));
                let r = resize(&src, nw, nh, FilterType::CatmullRom);
                let (l, t) = ((nw - self.size) / 2, (nh - self.size) / 2);
                crop_imm(&r, l, t, self.size, self.size).to_image()
            }
        }
    }

    /// Appends the normalised NCHW tensor of `img` to `out` (`3 × size × size` floats).
    pub fn push_nchw(&self, img: &Rgb8, out: &mut Vec<f32>) {
        let sq = self.square(img);
        let n = (self.size * self.size) as usize;
        let base = out.len();
        out.resize(base + 3 * n, 0.0);
        for (i, p) in sq.pixels().enumerate() {
            for c in 0..3 {
                out[base + c * n + i] = (p.0[c] as f32 / 255.0 - self.mean[c]) / self.std[c];
            }
        }
    }
}
