//! Poses in the Habitat world frame and in the episodic map frame used by mappers.
//!
//! The **episodic map frame** (VLFM/SemExp convention) has its origin at the episode's start pose:
//! `x` forward, `y` left, `z` up, yaw counter-clockwise from `x`. A world pose converts into it
//! with [`MapPose::from_world`].

use crate::frame::{self, FORWARD};
use glam::{Mat4, Quat, Vec3};
use serde::{Deserialize, Serialize};

/// A rigid pose in the world frame (Y up, −Z forward, metres).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position in metres.
    pub position: Vec3,
    /// Orientation (local → world).
    pub rotation: Quat,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The pose at the origin looking down −Z.
    pub const IDENTITY: Pose = Pose { position: Vec3::ZERO, rotation: Quat::IDENTITY };

    /// A pose from a position and a rotation.
    pub fn new(position: Vec3, rotation: Quat) -> Self {
        Self { position, rotation }
    }

    /// A pose standing at `position` with heading `yaw` (counter-clockwise from −Z, seen from above).
    pub fn from_yaw(position: Vec3, yaw: f32) -> Self {
        Self { position, rotation: frame::rotation_from_yaw(yaw) }
    }

    /// The local → world matrix.
    pub fn matrix(&self) -> Mat4 {
        Mat4::from_rotation_translation(self.rotation, self.position)
    }

    /// Maps a point from this pose's local frame to the world.
    pub fn transform_point(&self, p: Vec3) -> Vec3 {
        self.position + self.rotation * p
    }

    /// Maps a world point into this pose's local frame.
    pub fn inverse_transform_point(&self, p: Vec3) -> Vec3 {
        self.rotation.inverse() * (p - self.position)
    }

    /// The composition `self · other` (apply `other`, then `self`).
    pub fn compose(&self, other: &Pose) -> Pose {
        Pose { position: self.transform_point(other.position), rotation: (self.rotation * other.rotation).normalize() }
    }

    /// The world direction this pose looks along (its local −Z).
    pub fn forward(&self) -> Vec3 {
        self.rotation * FORWARD
    }

    /// Heading about +Y, counter-clockwise from −Z.
    pub fn yaw(&self) -> f32 {
        frame::yaw_of(self.rotation)
    }
}

/// A pose in the episodic map frame: `x` forward, `y` left, `z` up (metres), yaw CCW (radians).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MapPose {
    /// Forward of the episode start, metres.
    pub x: f32,
    /// Left of the episode start, metres.
    pub y: f32,
    /// Up from the episode start, metres.
    pub z: f32,
    /// Heading, counter-clockwise from the start heading, radians in (−π, π].
    pub yaw: f32,
}

/// Wraps an angle into (−π, π].
pub fn wrap_angle(a: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let r = (a + PI).rem_euclid(TAU) - PI;
    if r <= -PI {
        r + TAU
    } else {
        r
    }
}

impl MapPose {
    /// Converts a world pose into the map frame anchored at `origin` (the episode's start pose).
    pub fn from_world(pose: &Pose, origin: &Pose) -> Self {
        // Only the start's heading anchors the frame (gravity stays up), as in VLFM/SemExp.
        let anchor = Pose::from_yaw(origin.position, origin.yaw());
        let d = anchor.inverse_transform_point(pose.position); // x right, y up, z back
        Self { x: -d.z, y: -d.x, z: d.y, yaw: wrap_angle(pose.yaw() - origin.yaw()) }
    }

    /// Converts a map-frame point (x forward, y left, z up) back to world coordinates.
    pub fn point_to_world(p: Vec3, origin: &Pose) -> Vec3 {
        let anchor = Pose::from_yaw(origin.position, origin.yaw());
        anchor.transform_point(Vec3::new(-p.y, p.z, -p.x))
    }

    /// Converts a world point into the map frame anchored at `origin`.
    pub fn point_from_world(p: Vec3, origin: &Pose) -> Vec3 {
        Self::points_from_world(origin)(p)
    }

    /// [`MapPose::point_from_world`] for many points: the anchor's yaw is taken once.
    pub fn points_from_world(origin: &Pose) -> impl Fn(Vec3) -> Vec3 + Copy {
        let anchor = Pose::from_yaw(origin.position, origin.yaw());
        move |p| {
            let d = anchor.inverse_transform_point(p);
            Vec3::new(-d.z, -d.x, d.y)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::{FRAC_PI_2, PI};

    #[test]
    fn map_frame_axes_from_hand_computed_poses() {
        // Start at (1, 0, 2) facing -Z. A point 3 m ahead (-Z) is map x=3; 2 m to the right (+X)
        // is map y=-2; 0.5 m up is map z=0.5.
        let start = Pose::from_yaw(Vec3::new(1.0, 0.0, 2.0), 0.0);
        let p = Pose::from_yaw(Vec3::new(3.0, 0.5, -1.0), FRAC_PI_2);
        let m = MapPose::from_world(&p, &start);
        assert!((m.x - 3.0).abs() < 1e-5 && (m.y + 2.0).abs() < 1e-5 && (m.z - 0.5).abs() < 1e-5);
        assert!((m.yaw - FRAC_PI_2).abs() < 1e-5);
        // Start turned left by 90° (facing -X): a point at -X of the start is straight ahead.
        let start = Pose::from_yaw(Vec3::ZERO, FRAC_PI_2);
        let m = MapPose::from_world(&Pose::from_yaw(Vec3::new(-2.0, 0.0, 0.0), FRAC_PI_2), &start);
        assert!((m.x - 2.0).abs() < 1e-5 && m.y.abs() < 1e-5 && m.yaw.abs() < 1e-5);
        // and +Z (behind-right in world terms for a -X facing agent) is to its left.
        let m = MapPose::from_world(&Pose::from_yaw(Vec3::new(0.0, 0.0, 1.0), 0.0), &start);
        assert!((m.y - 1.0).abs() < 1e-5 && m.x.abs() < 1e-5);
        assert!((m.yaw + FRAC_PI_2).abs() < 1e-5);
    }

    #[test]
    fn point_conversions_round_trip() {
        let origin = Pose::from_yaw(Vec3::new(0.3, 0.1, -4.0), 2.0);
        let w = Vec3::new(5.0, 1.0, 2.0);
        let back = MapPose::point_to_world(MapPose::point_from_world(w, &origin), &origin);
        assert!((back - w).length() < 1e-5);
    }

    #[test]
    fn wrap_angle_range() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-5);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-6);
    }

    #[test]
    fn compose_and_inverse() {
        let a = Pose::from_yaw(Vec3::new(1.0, 0.0, 0.0), FRAC_PI_2);
        let b = Pose::from_yaw(Vec3::new(0.0, 0.0, -1.0), 0.0);
        let c = a.compose(&b);
        // b is 1 m ahead of a; a faces -X, so c is at x = 0.
        assert!((c.position - Vec3::new(0.0, 0.0, 0.0)).length() < 1e-5);
        assert!((a.inverse_transform_point(a.transform_point(Vec3::ONE)) - Vec3::ONE).length() < 1e-5);
    }
}
