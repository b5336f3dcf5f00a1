//! A rendered frame as files a researcher opens: `rgb.png`, `depth.npy` (float32 metres, H×W),
//! `depth.png` (heat colours, black where nothing was hit), `semantic.npy` (uint32 ids, H×W) and
//! `semantic.png` (one colour per id, black for the stage / nothing).

use crate::gpu::Frame;
use modnav_core::{draw, npy, FileError, Rgb8};
use std::path::Path;

/// The files [`write_frame`] writes.
pub const FILES: [&str; 5] = ["rgb.png", "depth.npy", "depth.png", "semantic.npy", "semantic.png"];

/// The depth image in heat colours, scaled to its farthest value; black where nothing was hit.
pub fn depth_picture(frame: &Frame) -> Rgb8 {
    let far = frame.depth.data.iter().copied().fold(0f32, f32::max).max(1e-3);
    let data = frame.depth.data.iter().map(|d| if *d <= 0.0 { [0, 0, 0] } else { draw::heat(d / far) }).collect();
    Rgb8 { width: frame.depth.width, height: frame.depth.height, data }
}

/// The semantic image, one colour per instance id.
pub fn semantic_picture(frame: &Frame) -> Rgb8 {
    let data = frame.semantic.data.iter().map(|id| draw::id_colour(*id)).collect();
    Rgb8 { width: frame.semantic.width, height: frame.semantic.height, data }
}

/// Writes [`FILES`] for `frame` into `dir` (created), each file atomically.
pub fn write_frame(frame: &Frame, dir: &Path) -> Result<(), FileError> {
    let (w, h) = (frame.depth.width as usize, frame.depth.height as usize);
    let (sw, sh) = (frame.semantic.width as usize, frame.semantic.height as usize);
    modnav_core::write_atomic(&dir.join("rgb.png"), &modnav_core::encode_png(&frame.rgb))?;
    modnav_core::write_atomic(&dir.join("depth.npy"), &npy::f32s(&[h, w], &frame.depth.data))?;
    modnav_core::write_atomic(&dir.join("depth.png"), &modnav_core::encode_png(&depth_picture(frame)))?;
    modnav_core::write_atomic(&dir.join("semantic.npy"), &npy::u32s(&[sh, sw], &frame.semantic.data))?;
    modnav_core::write_atomic(&dir.join("semantic.png"), &modnav_core::encode_png(&semantic_picture(frame)))
}
