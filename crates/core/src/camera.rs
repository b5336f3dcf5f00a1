//! Pinhole camera intrinsics from a horizontal field of view and a resolution (square pixels).
//!
//! Camera frame (Habitat's): +X right, +Y up, the camera looks down −Z. Pixel `(u, v)` has its
//! origin at the image's top-left corner; the centre of pixel `(i, j)` is `(i + 0.5, j + 0.5)`.
//! A camera-frame point `(x, y, z)` with `z < 0` projects to
//! `u = W/2 + f·x/(−z)`, `v = H/2 − f·y/(−z)` with `f = (W/2) / tan(hfov/2)`.

use crate::error::{InputError, Result};
use glam::{Vec2, Vec3};
use serde::{Deserialize, Serialize};

/// Pinhole intrinsics of a sensor: resolution, horizontal field of view and clip planes.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
    /// Horizontal field of view in radians.
    pub hfov: f32,
    /// Near clip plane in metres.
    pub near: f32,
    /// Far clip plane in metres.
    pub far: f32,
}

impl Intrinsics {
    /// Intrinsics from a resolution and a horizontal field of view in degrees (near 0.01 m, far 1000 m).
    pub fn from_hfov_deg(width: u32, height: u32, hfov_deg: f32) -> Result<Self> {
        Self::new(width, height, hfov_deg.to_radians(), 0.01, 1000.0)
    }

    /// Intrinsics with explicit clip planes; validates every value.
    pub fn new(width: u32, height: u32, hfov: f32, near: f32, far: f32) -> Result<Self> {
        if width == 0 || height == 0 {
            return Err(InputError::new("", "resolution", "width and height > 0").found(format!("{width}x{height}")));
        }
        if !(hfov.is_finite() && hfov > 0.0 && hfov < std::f32::consts::PI) {
            return Err(InputError::new("", "hfov", "an angle in (0°, 180°)").found(hfov.to_degrees()));
        }
        if !(near.is_finite() && far.is_finite() && near > 0.0 && far > near) {
            return Err(InputError::new("", "near/far", "0 < near < far").found(format!("{near}/{far}")));
        }
        Ok(Self { width, height, hfov, near, far })
    }

    /// Vertical field of view: `2·atan(tan(hfov/2)·H/W)`.
    pub fn vfov(&self) -> f32 {
        2.0 * ((self.hfov * 0.5).tan() * self.height as f32 / self.width as f32).atan()
    }

    /// Focal length in pixels (same on both axes).
    pub fn focal(&self) -> f32 {
        self.width as f32 * 0.5 / (self.hfov * 0.5).tan()
    }

    /// Principal point in pixels (the image centre).
    pub fn principal(&self) -> Vec2 {
        Vec2::new(self.width as f32 * 0.5, self.height as f32 * 0.5)
    }

    /// Projects a camera-frame point to continuous pixel coordinates; `None` behind the camera.
    pub fn project(&self, p: Vec3) -> Option<Vec2> {
        if p.z >= 0.0 {
            return None;
        }
        let f = self.focal();
        let c = self.principal();
        Some(Vec2::new(c.x + f * p.x / -p.z, c.y - f * p.y / -p.z))
    }

    /// The camera-frame point at z-depth `depth` (metres along the optical axis) behind pixel coordinates `uv`.
    pub fn unproject(&self, uv: Vec2, depth: f32) -> Vec3 {
        let f = self.focal();
        let c = self.principal();
        Vec3::new((uv.x - c.x) * depth / f, -(uv.y - c.y) * depth / f, -depth)
    }

    /// The unit ray direction (camera frame) through the centre of pixel `(i, j)`.
    pub fn pixel_ray(&self, i: u32, j: u32) -> Vec3 {
        self.unproject(Vec2::new(i as f32 + 0.5, j as f32 + 0.5), 1.0).normalize()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vfov_of_habitat_objectnav_sensor() {
        // 640x480 at 79° gives 63.45° (issue text; 2*atan(tan(39.5°)*0.75)).
        let k = Intrinsics::from_hfov_deg(640, 480, 79.0).unwrap();
        assert!((k.vfov().to_degrees() - 63.45).abs() < 0.01, "{}", k.vfov().to_degrees());
        let square = Intrinsics::from_hfov_deg(256, 256, 90.0).unwrap();
        assert!((square.vfov().to_degrees() - 90.0).abs() < 1e-4);
        assert!((square.focal() - 128.0).abs() < 1e-3);
    }

    #[test]
    fn projection_round_trips_and_matches_pinhole() {
        let k = Intrinsics::from_hfov_deg(256, 256, 90.0).unwrap();
        // A point 45° to the right on the horizon lands on the right edge.
        let uv = k.project(Vec3::new(1.0, 0.0, -1.0)).unwrap();
        assert!((uv.x - 256.0).abs() < 1e-3 && (uv.y - 128.0).abs() < 1e-3);
        // Up in the camera is up in the image (smaller v).
        assert!(k.project(Vec3::new(0.0, 0.5, -1.0)).unwrap().y < 128.0);
        assert!(k.project(Vec3::new(0.0, 0.0, 1.0)).is_none());
        let p = k.unproject(Vec2::new(10.0, 200.0), 3.0);
        let back = k.project(p).unwrap();
        assert!((back - Vec2::new(10.0, 200.0)).length() < 1e-3);
        assert!((p.z + 3.0).abs() < 1e-6);
    }

    #[test]
    fn bad_values_are_rejected() {
        assert!(Intrinsics::from_hfov_deg(0, 10, 90.0).is_err());
        assert!(Intrinsics::from_hfov_deg(10, 10, 180.0).is_err());
        assert!(Intrinsics::new(10, 10, 1.0, 1.0, 0.5).is_err());
        assert!(Intrinsics::from_hfov_deg(10, 10, f32::NAN).is_err());
    }
}
