//! Synthetic frames for benchmarks: a level camera 0.88 m above an infinite floor, facing a wall
//! `wall_m` ahead (depth from the plane equations), with a per-pixel class mask and an embedding.

use crate::geometry::{CameraPose, SensorSpec};
use modnav_core::{DepthF32, Image, Intrinsics, Rgb8};

/// One benchmark frame.
pub struct BenchFrame {
    /// The sensor it was made for.
    pub sensor: SensorSpec,
    /// RGB (flat grey).
    pub rgb: Rgb8,
    /// z-depth in metres.
    pub depth: DepthF32,
    /// Class mask (class 1 in the lower-left quarter).
    pub classes: Image<u16>,
}

/// A frame of `w×h` at `hfov_deg` with a wall `wall_m` ahead of a camera at height 0.88 m.
pub fn frame(w: u32, h: u32, hfov_deg: f32, wall_m: f32, max_depth: f32) -> BenchFrame {
    let k = Intrinsics::from_hfov_deg(w, h, hfov_deg).expect("valid benchmark intrinsics");
    let f = k.focal();
    let mut depth = DepthF32::filled(w, h, wall_m);
    for v in 0..h {
        let down = (v as f32 + 0.5 - h as f32 / 2.0) / f;
        if down > 0.0 {
            // Floor at 0.88 m below the camera: z-depth 0.88/down, unless the wall is nearer.
            let d = 0.88 / down;
            for u in 0..w {
                depth.data[(v * w + u) as usize] = d.min(wall_m);
            }
        }
    }
    let mut classes = Image::<u16>::filled(w, h, 0);
    for v in h / 2..h {
        for u in 0..w / 2 {
            classes.data[(v * w + u) as usize] = 1;
        }
    }
    BenchFrame {
        sensor: SensorSpec { intrinsics: k, min_depth: 0.1, max_depth },
        rgb: Rgb8::filled(w, h, [128, 128, 128]),
        depth,
        classes,
    }
}

/// The `i`-th pose of a benchmark sweep: turning in place 30° per frame while drifting forward.
pub fn pose(i: usize) -> CameraPose {
    let yaw = (i % 12) as f32 * std::f32::consts::PI / 6.0;
    CameraPose::level(0.05 * i as f32, 0.0, 0.88, yaw)
}
