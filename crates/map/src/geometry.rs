//! The shared per-frame geometry step: depth back-projected once into the episodic map frame,
//! invalid depth removed, and the per-column farthest depth; every mapper is fed from it.

use crate::error::MapError;
use glam::Vec3;
use modnav_core::{DepthF32, Intrinsics};
use serde::{Deserialize, Serialize};

/// The camera pose in the episodic map frame (x forward, y left, z up, yaw CCW; pitch > 0 looks up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraPose {
    /// Forward of the episode start, metres.
    pub x: f32,
    /// Left of the episode start, metres.
    pub y: f32,
    /// Camera height above the start's floor, metres.
    pub z: f32,
    /// Heading, radians CCW.
    pub yaw: f32,
    /// Tilt, radians (positive looks up).
    pub pitch: f32,
}

impl CameraPose {
    /// A level camera at `(x, y)`, height `z`, heading `yaw`.
    pub fn level(x: f32, y: f32, z: f32, yaw: f32) -> Self {
        Self { x, y, z, yaw, pitch: 0.0 }
    }
}

/// The depth sensor a mapper is built for.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorSpec {
    /// Intrinsics (resolution, hfov).
    pub intrinsics: Intrinsics,
    /// Depth below this is invalid (metres).
    pub min_depth: f32,
    /// Depth at or beyond this is "no return" (metres).
    pub max_depth: f32,
}

/// One back-projected pixel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FramePoint {
    /// Position in the episodic map frame.
    pub p: Vec3,
    /// Pixel column.
    pub u: u32,
    /// Pixel row.
    pub v: u32,
}

/// Everything mappers need from one depth frame.
#[derive(Debug, Clone)]
pub struct FrameGeometry {
    /// The camera pose.
    pub pose: CameraPose,
    /// The sensor.
    pub sensor: SensorSpec,
    /// Valid points (depth in [min, max)), row-major pixel order: every pixel's, or the sampled
    /// ones' of [`FrameGeometry::strided`].
    pub points: Vec<FramePoint>,
    /// Per column: the farthest valid depth in metres, `max_depth` for no-return pixels, 0 when the
    /// column holds only invalid pixels.
    pub column_max_depth: Vec<f32>,
    /// Pixels with 0, NaN or sub-minimum depth.
    pub invalid: usize,
    /// Pixels at or beyond `max_depth` (no return).
    pub no_return: usize,
}

impl SensorSpec {
    /// The widest pixel step whose back-projected points still hit every map cell of `cell_m`
    /// metres that a surface facing the camera covers within range: the largest `s ≥ 1` with
    /// `s · max_depth / f ≤ cell_m` (`f` the focal length in pixels), i.e. neighbouring sampled
    /// pixels at the farthest valid depth are at most one cell apart. 1 at 160×120 for 5 cm cells
    /// (79° hfov, 5 m range), 3 at 640×480.
    pub fn pixel_stride(&self, cell_m: f32) -> u32 {
        let s = (cell_m * self.intrinsics.focal() / self.max_depth).floor();
        if s.is_finite() && s >= 1.0 {
            (s as u32).min(self.intrinsics.width.min(self.intrinsics.height))
        } else {
            1
        }
    }
}

impl FrameGeometry {
    /// Back-projects `depth` (z-depth, metres) seen from `pose`: every pixel.
    pub fn new(depth: &DepthF32, sensor: &SensorSpec, pose: CameraPose) -> Result<Self, MapError> {
        Self::strided(depth, sensor, pose, 1)
    }

    /// Back-projects every `stride`-th pixel of every `stride`-th row (from the middle of the first
    /// block, `stride / 2`); [`SensorSpec::pixel_stride`] picks a stride that loses no map cell.
    /// `column_max_depth`, `invalid` and `no_return` still cover every pixel, so what depends only on
    /// them (the explored area, the value map's cone) is the same at every stride.
    pub fn strided(depth: &DepthF32, sensor: &SensorSpec, pose: CameraPose, stride: u32) -> Result<Self, MapError> {
        let k = sensor.intrinsics;
        if depth.width != k.width || depth.height != k.height || depth.data.len() != (k.width * k.height) as usize {
            return Err(MapError::Shape(format!(
                "depth is {}x{}, the mapper's sensor is {}x{}",
                depth.width, depth.height, k.width, k.height
            )));
        }
        if ![pose.x, pose.y, pose.z, pose.yaw, pose.pitch].iter().all(|v| v.is_finite()) {
            return Err(MapError::Shape(format!("non-finite camera pose {pose:?}")));
        }
        let s = stride.max(1);
        let f = k.focal();
        let (cx, cy) = (k.width as f32 * 0.5, k.height as f32 * 0.5);
        let (sp, cp) = pose.pitch.sin_cos();
        let (sy, cyaw) = pose.yaw.sin_cos();
        let mut points = Vec::with_capacity(depth.data.len() / (s * s) as usize + k.width as usize);
        let mut column_max_depth = vec![0f32; k.width as usize];
        let (mut invalid, mut no_return) = (0, 0);
        for v in 0..k.height {
            let row_sampled = v % s == s / 2;
            for u in 0..k.width {
                let d = depth.data[(v * k.width + u) as usize];
                if !d.is_finite() || d <= 0.0 || d < sensor.min_depth {
                    invalid += 1;
                    continue;
                }
                let col = &mut column_max_depth[u as usize];
                if d >= sensor.max_depth {
                    no_return += 1;
                    *col = sensor.max_depth;
                    continue;
                }
                *col = col.max(d);
                if !(row_sampled && u % s == s / 2) {
                    continue;
                }
                let right = (u as f32 + 0.5 - cx) * d / f;
                let up = -(v as f32 + 0.5 - cy) * d / f;
                let (fwd, left) = (d, -right);
                let (fwd, up) = (fwd * cp - up * sp, fwd * sp + up * cp);
                let p = Vec3::new(pose.x + fwd * cyaw - left * sy, pose.y + fwd * sy + left * cyaw, pose.z + up);
                points.push(FramePoint { p, u, v });
            }
        }
        Ok(Self { pose, sensor: *sensor, points, column_max_depth, invalid, no_return })
    }

    /// Heading of image column `u` relative to the optical axis (radians, left positive), from the pinhole model.
    pub fn column_angle(&self, u: u32) -> f32 {
        let k = self.sensor.intrinsics;
        -((u as f32 + 0.5 - k.width as f32 * 0.5) / k.focal()).atan()
    }
}

/// Cone confidence at angle `phi` from the optical axis: `min + (1 − min)·cos²(π·φ/hfov)`, 0 outside ±hfov/2.
pub fn cone_confidence(phi: f32, hfov: f32, min_confidence: f32) -> f32 {
    if phi.abs() > hfov / 2.0 + 1e-6 {
        return 0.0;
    }
    let c = (std::f32::consts::PI * phi / hfov).cos();
    min_confidence + (1.0 - min_confidence) * c * c
}

/// Shoelace area of a simple polygon.
pub fn polygon_area(p: &[(f32, f32)]) -> f32 {
    let n = p.len();
    (0..n).map(|i| p[i].0 * p[(i + 1) % n].1 - p[(i + 1) % n].0 * p[i].1).sum::<f32>().abs() * 0.5
}

/// Sutherland–Hodgman clip of polygon `subject` by the convex counter-clockwise polygon `clipper`.
pub fn clip(subject: &[(f32, f32)], clipper: &[(f32, f32)]) -> Vec<(f32, f32)> {
    let mut out = subject.to_vec();
    for i in 0..clipper.len() {
        let (a, b) = (clipper[i], clipper[(i + 1) % clipper.len()]);
        let inside = |p: (f32, f32)| (b.0 - a.0) * (p.1 - a.1) - (b.1 - a.1) * (p.0 - a.0) >= 0.0;
        let cross = |p: (f32, f32), q: (f32, f32)| {
            let (dx, dy) = (q.0 - p.0, q.1 - p.1);
            let (ex, ey) = (b.0 - a.0, b.1 - a.1);
            let t = ((a.0 - p.0) * ey - (a.1 - p.1) * ex) / (dx * ey - dy * ex);
            (p.0 + t * dx, p.1 + t * dy)
        };
        let input = std::mem::take(&mut out);
        for j in 0..input.len() {
            let (p, q) = (input[j], input[(j + 1) % input.len()]);
            match (inside(p), inside(q)) {
                (true, true) => out.push(q),
                (true, false) => out.push(cross(p, q)),
                (false, true) => {
                    out.push(cross(p, q));
                    out.push(q);
                }
                (false, false) => {}
            }
        }
        if out.is_empty() {
            break;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn centre_pixel_and_yaw() {
        // 2×2 image: no pixel centre on the axis; use 3×3 so the centre pixel looks straight ahead.
        let k = Intrinsics::from_hfov_deg(3, 3, 90.0).unwrap();
        let s = SensorSpec { intrinsics: k, min_depth: 0.1, max_depth: 10.0 };
        let mut d = DepthF32::filled(3, 3, 0.0);
        d.data[4] = 2.0;
        let g = FrameGeometry::new(&d, &s, CameraPose::level(1.0, 0.0, 0.88, std::f32::consts::FRAC_PI_2)).unwrap();
        assert_eq!(g.points.len(), 1);
        assert_eq!(g.invalid, 8);
        // Yaw 90°: forward goes to +y.
        assert!((g.points[0].p - Vec3::new(1.0, 2.0, 0.88)).length() < 1e-5);
        // Edge column: lateral = d·(u+0.5−cx)/f; right edge pixel centre of 3 px at 90° hfov: 1/1.5·d.
        let mut d = DepthF32::filled(3, 3, 0.0);
        d.data[5] = 3.0;
        let g = FrameGeometry::new(&d, &s, CameraPose::level(0.0, 0.0, 0.88, 0.0)).unwrap();
        assert!((g.points[0].p - Vec3::new(3.0, -2.0, 0.88)).length() < 1e-5, "{:?}", g.points[0].p);
    }
}
