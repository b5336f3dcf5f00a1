//! Row-major image buffers with the origin at the top-left pixel.

use serde::{Deserialize, Serialize};

/// A row-major image of `T` pixels, `width × height`, top-left origin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Image<T> {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Pixels, row by row from the top.
    pub data: Vec<T>,
}

/// An sRGB colour image, 8 bits per channel.
pub type Rgb8 = Image<[u8; 3]>;
/// A z-depth image in metres (distance along the optical axis); 0 where nothing was hit.
pub type DepthF32 = Image<f32>;
/// A semantic image of instance ids; 0 is the stage / nothing.
pub type SemanticU32 = Image<u32>;

impl<T: Clone> Image<T> {
    /// An image filled with `value`.
    pub fn filled(width: u32, height: u32, value: T) -> Self {
        Self { width, height, data: vec![value; width as usize * height as usize] }
    }
}

impl<T> Image<T> {
    /// Wraps `data`; `None` when its length is not `width × height`.
    pub fn from_vec(width: u32, height: u32, data: Vec<T>) -> Option<Self> {
        (data.len() == width as usize * height as usize).then_some(Self { width, height, data })
    }

    /// The pixel at column `x`, row `y`; `None` outside the image.
    pub fn get(&self, x: u32, y: u32) -> Option<&T> {
        (x < self.width && y < self.height).then(|| &self.data[y as usize * self.width as usize + x as usize])
    }

    /// Mutable access to the pixel at column `x`, row `y`; `None` outside the image.
    pub fn get_mut(&mut self, x: u32, y: u32) -> Option<&mut T> {
        (x < self.width && y < self.height).then(|| &mut self.data[y as usize * self.width as usize + x as usize])
    }

    /// Row `y` as a slice.
    pub fn row(&self, y: u32) -> &[T] {
        let w = self.width as usize;
        &self.data[y as usize * w..(y as usize + 1) * w]
    }
}

/// PNG bytes of an sRGB image: the one PNG writer (fixed settings, so the same pixels always give
/// the same bytes).
pub fn encode_png(img: &Rgb8) -> Vec<u8> {
    encode_png_rgb(rgb_bytes(&img.data), img.width, img.height)
}

/// PNG bytes of packed RGB8 pixels `w × h` (row-major, top-left first).
pub fn encode_png_rgb(rgb: &[u8], w: u32, h: u32) -> Vec<u8> {
    assert_eq!(rgb.len(), w as usize * h as usize * 3, "{w}×{h} RGB needs {} bytes", w as usize * h as usize * 3);
    let mut out = Vec::new();
    let enc = ::image::codecs::png::PngEncoder::new_with_quality(
        &mut out,
        ::image::codecs::png::CompressionType::Default,
        ::image::codecs::png::FilterType::Adaptive,
    );
    ::image::ImageEncoder::write_image(enc, rgb, w, h, ::image::ExtendedColorType::Rgb8)
        .expect("PNG encoding of an in-memory buffer");
    out
}

/// The pixels of an RGB image as one byte slice.
pub fn rgb_bytes(px: &[[u8; 3]]) -> &[u8] {
    px.as_flattened()
}

/// The sRGB transfer function's inverse: an encoded value in [0, 1] to linear light.
pub fn srgb_to_linear(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

/// The sRGB transfer function: linear light in [0, 1] to the encoded value.
pub fn linear_to_srgb(v: f32) -> f32 {
    if v <= 0.0031308 {
        v * 12.92
    } else {
        1.055 * v.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_transfer_round_trips_and_mid_grey() {
        // sRGB 188/255 is linear 0.5 (to 3 decimals, the textbook value 0.5029).
        assert!((srgb_to_linear(188.0 / 255.0) - 0.5029).abs() < 1e-3);
        for v in [0.0, 0.002, 0.2, 0.5, 1.0] {
            assert!((linear_to_srgb(srgb_to_linear(v)) - v).abs() < 1e-5);
        }
    }

    #[test]
    fn png_round_trips() {
        let img = Image::from_vec(2, 1, vec![[255u8, 0, 0], [0, 10, 200]]).unwrap();
        let png = encode_png(&img);
        assert_eq!(&png[1..4], b"PNG");
        let back = ::image::load_from_memory(&png).unwrap().to_rgb8();
        assert_eq!(back.into_raw(), vec![255, 0, 0, 0, 10, 200]);
    }

    #[test]
    fn indexing_is_row_major_top_left() {
        let img = Image::from_vec(3, 2, vec![0u32, 1, 2, 3, 4, 5]).unwrap();
        assert_eq!(img.get(2, 0), Some(&2));
        assert_eq!(img.get(0, 1), Some(&3));
        assert_eq!(img.get(3, 0), None);
        assert_eq!(img.row(1), &[3, 4, 5]);
        assert!(Image::from_vec(3, 2, vec![0u8; 5]).is_none());
    }
}
