//! A tiny analytic renderer for mapper tests: a floor plane z = 0 and axis-aligned boxes in the
//! episodic map frame (x forward, y left, z up), ray-cast per pixel. Written independently of the
//! mapper code: pixel rays come straight from the pinhole model.
#![allow(dead_code)]

use modnav_core::{DepthF32, Image, Intrinsics, Rgb8};
use modnav_map::{CameraPose, SensorSpec};

/// An axis-aligned box with a class id.
#[derive(Clone, Copy, Debug)]
pub struct Box3 {
    pub min: [f32; 3],
    pub max: [f32; 3],
    pub class: u16,
}

pub fn sensor(w: u32, h: u32, hfov_deg: f32, max_depth: f32) -> SensorSpec {
    SensorSpec { intrinsics: Intrinsics::from_hfov_deg(w, h, hfov_deg).unwrap(), min_depth: 0.05, max_depth }
}

/// Ray direction in the map frame for pixel (u, v), scaled so its component along the optical axis is 1.
pub fn ray(s: &SensorSpec, pose: &CameraPose, u: u32, v: u32) -> [f32; 3] {
    let k = s.intrinsics;
    let f = (k.width as f32 / 2.0) / (k.hfov / 2.0).tan();
    let left = -((u as f32 + 0.5) - k.width as f32 / 2.0) / f;
    let up = -((v as f32 + 0.5) - k.height as f32 / 2.0) / f;
    // Optical axis, left and up axes of the camera after pitch then yaw.
    let (sp, cp) = pose.pitch.sin_cos();
    let (sy, cy) = pose.yaw.sin_cos();
    let fwd_axis = [cp * cy, cp * sy, sp];
    let left_axis = [-sy, cy, 0.0];
    let up_axis = [-sp * cy, -sp * sy, cp];
    [0, 1, 2].map(|i| fwd_axis[i] + left * left_axis[i] + up * up_axis[i])
}

fn hit_box(o: [f32; 3], d: [f32; 3], b: &Box3) -> Option<f32> {
    let (mut t0, mut t1) = (0f32, f32::INFINITY);
    for i in 0..3 {
        if d[i].abs() < 1e-12 {
            if o[i] < b.min[i] || o[i] > b.max[i] {
                return None;
            }
        } else {
            let (a, c) = ((b.min[i] - o[i]) / d[i], (b.max[i] - o[i]) / d[i]);
            t0 = t0.max(a.min(c));
            t1 = t1.min(a.max(c));
        }
    }
    (t0 <= t1 && t0 > 1e-6).then_some(t0)
}

/// Renders z-depth (metres; 0 where nothing is hit within `max_range`) and the class of the hit box.
pub fn render(
    s: &SensorSpec,
    pose: &CameraPose,
    boxes: &[Box3],
    floor: bool,
    max_range: f32,
) -> (DepthF32, Image<u16>) {
    let k = s.intrinsics;
    let mut depth = DepthF32::filled(k.width, k.height, 0.0);
    let mut class = Image::<u16>::filled(k.width, k.height, 0);
    let o = [pose.x, pose.y, pose.z];
    for v in 0..k.height {
        for u in 0..k.width {
            let d = ray(s, pose, u, v);
            let mut best = (f32::INFINITY, 0u16);
            if floor && d[2] < 0.0 {
                best = (-o[2] / d[2], 0);
            }
            for b in boxes {
                if let Some(t) = hit_box(o, d, b) {
                    if t < best.0 {
                        best = (t, b.class);
                    }
                }
            }
            if best.0 <= max_range {
                // The ray is scaled to unit length along the optical axis: t is the z-depth.
                depth.data[(v * k.width + u) as usize] = best.0;
                class.data[(v * k.width + u) as usize] = best.1;
            }
        }
    }
    (depth, class)
}

pub fn rgb(s: &SensorSpec) -> Rgb8 {
    Rgb8::filled(s.intrinsics.width, s.intrinsics.height, [128, 128, 128])
}

/// The four walls (0.1 m thick, 2.5 m tall) of a square room with interior faces at ±`half`,
/// optionally with a doorway of `door` metres centred in the +x wall.
pub fn room(half: f32, door: Option<f32>) -> Vec<Box3> {
    let (t, h) = (0.1, 2.5);
    let mut b = vec![
        Box3 { min: [-half - t, -half - t, 0.0], max: [-half, half + t, h], class: 0 },
        Box3 { min: [-half - t, half, 0.0], max: [half + t, half + t, h], class: 0 },
        Box3 { min: [-half - t, -half - t, 0.0], max: [half + t, -half, h], class: 0 },
    ];
    match door {
        None => b.push(Box3 { min: [half, -half - t, 0.0], max: [half + t, half + t, h], class: 0 }),
        Some(w) => {
            b.push(Box3 { min: [half, -half - t, 0.0], max: [half + t, -w / 2.0, h], class: 0 });
            b.push(Box3 { min: [half, w / 2.0, 0.0], max: [half + t, half + t, h], class: 0 });
        }
    }
    b
}
