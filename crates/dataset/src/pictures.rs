//! Pictures of view points (`modnav dataset viewpoints --png/--sheet`): a top-down picture of an
//! object's footprint with its accepted (green) and rejected (red) candidates on the navmesh, and a
//! contact sheet of RGB frames seen from accepted view points.

use crate::viewpoints::{Candidate, ViewPointConfig};
use modnav_core::{draw, Intrinsics, Pose, Rgb8};
use modnav_nav::Navigator;
use modnav_render::{GpuScene, RenderError, Renderer};
use modnav_scene::{ObjectInstance, Scene};

/// Pixels per metre of [`candidates_picture`].
pub const PX_PER_M: f32 = 60.0;

/// The navmesh top-down ([`modnav_nav::picture::top_down`] over the scene's triangles) with the
/// object's bounding-box outline in black and every candidate as a disc: green accepted, red rejected.
pub fn candidates_picture(nm: &Navigator, scene: &Scene, object: &ObjectInstance, cands: &[Candidate]) -> Rgb8 {
    let mut img = modnav_nav::picture::top_down(nm, Some(&scene.triangles()), PX_PER_M);
    let px = |x: f32, z: f32| modnav_nav::picture::pixel_of(nm, PX_PER_M, x, z);
    let (lo, hi) = (object.aabb.min, object.aabb.max);
    let mut dot = |x: f32, z: f32, col: [u8; 3], r: i64| {
        let (u, v) = px(x, z);
        draw::disc(&mut img, u, v, r, col);
    };
    let mut x = lo.x;
    while x <= hi.x {
        dot(x, lo.z, [0, 0, 0], 1);
        dot(x, hi.z, [0, 0, 0], 1);
        x += 0.02;
    }
    let mut z = lo.z;
    while z <= hi.z {
        dot(lo.x, z, [0, 0, 0], 1);
        dot(hi.x, z, [0, 0, 0], 1);
        z += 0.02;
    }
    for c in cands {
        dot(c.position.x, c.position.z, if c.accepted { [20, 170, 40] } else { [220, 30, 30] }, 3);
    }
    img
}

/// RGB frames (320×240 at the view-point sensor's field of view) from up to 12 of `accepted`,
/// evenly spread, in rows of 4; `None` when there is no accepted view point.
pub fn contact_sheet(
    renderer: &mut Renderer,
    gpu: &GpuScene,
    accepted: &[&Candidate],
    cfg: &ViewPointConfig,
) -> Result<Option<Rgb8>, RenderError> {
    let k = Intrinsics::from_hfov_deg(320, 240, cfg.hfov_deg)
        .map_err(|e| RenderError::Device(format!("contact sheet intrinsics: {e}")))?;
    let n = accepted.len().min(12);
    if n == 0 {
        return Ok(None);
    }
    let cols = n.min(4) as u32;
    let rows = (n as u32).div_ceil(cols);
    let mut img = Rgb8::filled(cols * k.width, rows * k.height, [0, 0, 0]);
    for (i, c) in accepted.iter().step_by((accepted.len() / n).max(1)).take(n).enumerate() {
        let cam = Pose::new(c.position + glam::Vec3::Y * cfg.sensor_height, c.rotation);
        let f = renderer.render(gpu, &cam, &k)?;
        let (ox, oy) = ((i as u32 % cols) * k.width, (i as u32 / cols) * k.height);
        for y in 0..k.height {
            for x in 0..k.width {
                if let (Some(p), Some(q)) = (f.rgb.get(x, y), img.get_mut(ox + x, oy + y)) {
                    *q = *p;
                }
            }
        }
    }
    Ok(Some(img))
}
