//! The Habitat world frame (Y up, −Z forward, +X right, metres) and the one place where
//! quaternions are converted between the two orders Habitat files use:
//!
//! * scene-instance JSON `rotation`: **`[w, x, y, z]`** (scalar first),
//! * episode `start_rotation` and view-point `agent_state.rotation`: **`[x, y, z, w]`** (scalar last).
//!
//! Every reader in modnav calls these functions; nothing else reorders quaternion components.

use crate::error::{InputError, Result};
use glam::{Quat, Vec3};

/// World up axis (+Y).
pub const UP: Vec3 = Vec3::Y;
/// World forward axis (−Z): where an agent with identity rotation looks.
pub const FORWARD: Vec3 = Vec3::NEG_Z;
/// World right axis (+X).
pub const RIGHT: Vec3 = Vec3::X;

/// Tolerance on |q| before a quaternion is rejected as not a rotation.
const NORM_TOLERANCE: f32 = 1e-2;

fn checked(q: Quat, order: &str) -> Result<Quat> {
    let c = [q.x, q.y, q.z, q.w];
    if c.iter().any(|v| !v.is_finite()) {
        return Err(InputError::new("", "", format!("a finite unit quaternion {order}")).found(format!("{c:?}")));
    }
    let n = q.length();
    if (n - 1.0).abs() > NORM_TOLERANCE {
        return Err(InputError::new("", "", format!("a unit quaternion {order} (|q| = 1)")).found(format!("|q| = {n}")));
    }
    Ok(q.normalize())
}

/// Reads a scene-instance rotation `[w, x, y, z]` (habitat-sim's JSON order).
pub fn quat_from_scene_instance(wxyz: [f32; 4]) -> Result<Quat> {
    checked(Quat::from_xyzw(wxyz[1], wxyz[2], wxyz[3], wxyz[0]), "[w,x,y,z]")
}

/// Writes a rotation in scene-instance order `[w, x, y, z]`.
pub fn quat_to_scene_instance(q: Quat) -> [f32; 4] {
    [q.w, q.x, q.y, q.z]
}

/// Reads an episode rotation `[x, y, z, w]` (habitat-lab's `quaternion_from_coeff` order).
pub fn quat_from_episode(xyzw: [f32; 4]) -> Result<Quat> {
    checked(Quat::from_xyzw(xyzw[0], xyzw[1], xyzw[2], xyzw[3]), "[x,y,z,w]")
}

/// Writes a rotation in episode order `[x, y, z, w]`.
pub fn quat_to_episode(q: Quat) -> [f32; 4] {
    [q.x, q.y, q.z, q.w]
}

/// The rotation that maps an asset's declared `up`/`front` onto world +Y / −Z (habitat-sim's
/// `up`/`front` reframe of stage and object configs). Identity for `up=[0,1,0], front=[0,0,-1]`.
pub fn reframe_rotation(up: Vec3, front: Vec3) -> Result<Quat> {
    let (u, f) = (up.normalize_or_zero(), front.normalize_or_zero());
    if u == Vec3::ZERO || f == Vec3::ZERO || u.cross(f).length() < 1e-4 {
        return Err(InputError::new("", "up/front", "two non-zero, non-parallel vectors")
            .found(format!("up {up:?}, front {front:?}")));
    }
    // Orthonormal asset basis (right, up, back) expressed in asset coordinates.
    let f = (f - u * u.dot(f)).normalize();
    let right = f.cross(u);
    // The asset frame's axes must land on world (X, Y, -Z): asset->world = W * A^T.
    let asset = glam::Mat3::from_cols(right, u, -f);
    Ok(Quat::from_mat3(&asset.transpose()).normalize())
}

/// Yaw (radians, counter-clockwise seen from above, 0 = facing −Z) of a world rotation's forward axis.
pub fn yaw_of(rotation: Quat) -> f32 {
    let f = rotation * FORWARD;
    // facing -Z is 0; turning left (towards -X) is positive.
    (-f.x).atan2(-f.z)
}

/// The rotation about +Y with the given yaw (counter-clockwise seen from above).
pub fn rotation_from_yaw(yaw: f32) -> Quat {
    Quat::from_rotation_y(yaw)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f32::consts::FRAC_1_SQRT_2;

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).length() < 1e-5
    }

    #[test]
    fn scene_instance_order_is_scalar_first() {
        // habitat-formats.md §1.3: [0.7071, 0, -0.7071, 0] is -90° about +Y.
        let q = quat_from_scene_instance([FRAC_1_SQRT_2, 0.0, -FRAC_1_SQRT_2, 0.0]).unwrap();
        // -90° about Y maps +X to +Z (right-hand rule: rotating x by -90 about y gives +z).
        assert!(close(q * Vec3::X, Vec3::Z));
        // [0.7071, 0.7071, 0, 0] is +90° about +X: +Y goes to +Z.
        let q = quat_from_scene_instance([FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0, 0.0]).unwrap();
        assert!(close(q * Vec3::Y, Vec3::Z));
    }

    #[test]
    fn episode_order_is_scalar_last() {
        // [0, 0.7071, 0, 0.7071] in [x,y,z,w] is +90° about +Y: forward (-Z) turns to -X (left).
        let q = quat_from_episode([0.0, FRAC_1_SQRT_2, 0.0, FRAC_1_SQRT_2]).unwrap();
        assert!(close(q * FORWARD, Vec3::NEG_X));
        assert!((yaw_of(q) - std::f32::consts::FRAC_PI_2).abs() < 1e-5);
    }

    #[test]
    fn the_two_orders_round_trip() {
        let q = Quat::from_euler(glam::EulerRot::YXZ, 0.3, -0.2, 0.1);
        let back = quat_from_episode(quat_to_episode(q)).unwrap();
        assert!(back.abs_diff_eq(q, 1e-6));
        let back = quat_from_scene_instance(quat_to_scene_instance(q)).unwrap();
        assert!(back.abs_diff_eq(q, 1e-6));
        // The same four numbers mean different rotations in the two orders.
        let raw = [0.5f32, 0.5, 0.5, 0.5];
        let a = quat_from_episode(raw).unwrap();
        let b = quat_from_scene_instance([0.0, 0.0, 0.0, 1.0]).unwrap();
        assert!(!a.abs_diff_eq(b, 1e-3));
    }

    #[test]
    fn non_unit_and_nan_are_rejected() {
        assert!(quat_from_episode([0.0, 0.0, 0.0, 0.0]).is_err());
        assert!(quat_from_episode([0.0, 2.0, 0.0, 0.0]).is_err());
        assert!(quat_from_scene_instance([f32::NAN, 0.0, 0.0, 1.0]).is_err());
    }

    #[test]
    fn reframe_identity_and_z_up() {
        let q = reframe_rotation(Vec3::Y, Vec3::NEG_Z).unwrap();
        assert!(q.abs_diff_eq(Quat::IDENTITY, 1e-6));
        // A Z-up asset whose front is +Y (habitat-sim's simple_room): asset +Z -> world +Y,
        // asset +Y -> world -Z.
        let q = reframe_rotation(Vec3::Z, Vec3::Y).unwrap();
        assert!(close(q * Vec3::Z, Vec3::Y));
        assert!(close(q * Vec3::Y, Vec3::NEG_Z));
        assert!(close(q * Vec3::X, Vec3::X));
        // Upside-down asset (dataset_0's new_test_stage, up [0,-1,0]): -Y -> +Y.
        let q = reframe_rotation(Vec3::NEG_Y, Vec3::NEG_Z).unwrap();
        assert!(close(q * Vec3::NEG_Y, Vec3::Y));
        assert!(close(q * Vec3::NEG_Z, Vec3::NEG_Z));
        assert!(reframe_rotation(Vec3::Y, Vec3::Y).is_err());
    }
}
