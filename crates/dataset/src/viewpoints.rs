//! View points by rendered-depth line of sight (the seed thesis' Algorithm 1).
//!
//! 1. **Boundary points** around the object: when the object's own position is navigable (a rug),
//!    points every `boundary_spacing` along its footprint (the bounding box outline at floor
//!    height); otherwise (a mug on a table) `rays` rays over 360° from its centre, each searched
//!    outwards up to `search_radius` for the first navigable point (5 cm steps, then bisection to
//!    1 cm) — the transition from non-navigable to navigable — and the resulting outline resampled
//!    every `boundary_spacing`.
//! 2. **Candidates**: from each boundary point, radial points outwards every `radial_spacing` up to
//!    `radial_max`, skipping non-navigable points and points within half a spacing of an earlier
//!    candidate. The default spacing (0.15 m) gives view points about as dense as HM3D's (≈ 230 per
//!    chair); with 0.25 m the greedy oracle sometimes cannot get within ObjectNav's 0.1 m of any.
//! 3. **Line of sight**: the camera (`sensor_height` above the candidate, level, turned to face
//!    the object's centre) projects the object's 14 extent points (8 box corners, 6 face centres)
//!    with the pinhole model; the depth sensor is read at each projected pixel; an extent point is
//!    visible when the rendered z-depth is ≥ its own z-depth − `tolerance` (or nothing was hit).
//!    A candidate is accepted when any point is visible; its score (`iou`) is the visible fraction.
//!
//! Floor heights: an object's footprint is probed at the floor below its bounding box (the
//! navigable surface nearest below `aabb.min.y`, at most 2 m down), so objects on tables and
//! shelves find the floor they stand over, not the storey above.

use glam::{Quat, Vec2, Vec3};
use modnav_core::{Intrinsics, Pose};
use modnav_nav::Navigator;
use modnav_render::{GpuScene, RaycastSensor, Renderer, Sensors};
use modnav_scene::{Aabb, ObjectInstance};
use serde::{Deserialize, Serialize};

/// Settings of the view-point search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ViewPointConfig {
    /// Rays of the 360° scan.
    pub rays: usize,
    /// How far the scan looks for the navigable boundary, metres.
    pub search_radius: f32,
    /// Spacing of boundary points, metres.
    pub boundary_spacing: f32,
    /// Spacing of candidates along each radial line, metres.
    pub radial_spacing: f32,
    /// How far from the boundary candidates go, metres.
    pub radial_max: f32,
    /// Depth tolerance of the visibility test, metres.
    pub tolerance: f32,
    /// Camera height above the floor, metres.
    pub sensor_height: f32,
    /// Image width of the depth test.
    pub width: u32,
    /// Image height of the depth test.
    pub height: u32,
    /// Horizontal field of view, degrees.
    pub hfov_deg: f32,
}

impl Default for ViewPointConfig {
    fn default() -> Self {
        Self {
            rays: 72,
            search_radius: 2.0,
            boundary_spacing: 0.15,
            radial_spacing: 0.15,
            radial_max: 1.0,
            tolerance: 0.02,
            sensor_height: 0.88,
            width: 640,
            height: 480,
            hfov_deg: 79.0,
        }
    }
}

impl ViewPointConfig {
    /// The depth camera's intrinsics.
    pub fn intrinsics(&self) -> Intrinsics {
        Intrinsics::from_hfov_deg(self.width, self.height, self.hfov_deg).expect("valid view-point camera")
    }
}

/// One candidate and its verdict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Floor position.
    pub position: Vec3,
    /// Facing the object (yaw only).
    pub rotation: Quat,
    /// Fraction of extent points visible.
    pub score: f32,
    /// Whether any extent point is visible.
    pub accepted: bool,
}

/// What reads depth for the line-of-sight test.
pub enum DepthProbe<'a> {
    /// wgpu: renders the depth image, reads it at the projected pixels.
    Gpu(&'a mut Renderer, &'a GpuScene),
    /// parry3d: casts the rays of the projected pixels only (same values as a full ray-cast image).
    Raycast(&'a RaycastSensor),
}

impl DepthProbe<'_> {
    fn depths(&mut self, cam: &Pose, k: &Intrinsics, px: &[(u32, u32)]) -> Vec<f32> {
        match self {
            DepthProbe::Gpu(r, g) => {
                let s = Sensors { rgb: false, depth: true, semantic: false };
                match r.render_sensors(g, cam, k, s) {
                    Ok(f) => px.iter().map(|&(u, v)| f.depth.get(u, v).copied().unwrap_or(0.0)).collect(),
                    Err(e) => {
                        // NaN depth: no extent point counts as visible, so a failed render rejects.
                        tracing::warn!("view-point depth render failed: {e}");
                        vec![f32::NAN; px.len()]
                    }
                }
            }
            DepthProbe::Raycast(rc) => rc.pixels(cam, k, px).into_iter().map(|(d, _)| d).collect(),
        }
    }
}

/// The 14 extent points of a box: 8 corners and 6 face centres.
pub fn extent_points(b: &Aabb) -> Vec<Vec3> {
    let (lo, hi, c) = (b.min, b.max, b.center());
    let mut out = Vec::with_capacity(14);
    for i in 0..8 {
        out.push(Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        ));
    }
    out.extend([
        Vec3::new(lo.x, c.y, c.z),
        Vec3::new(hi.x, c.y, c.z),
        Vec3::new(c.x, lo.y, c.z),
        Vec3::new(c.x, hi.y, c.z),
        Vec3::new(c.x, c.y, lo.z),
        Vec3::new(c.x, c.y, hi.z),
    ]);
    out
}

/// The yaw-only rotation whose forward (−Z) points from `from` to `to` horizontally.
pub fn facing(from: Vec3, to: Vec3) -> Quat {
    let d = to - from;
    modnav_core::frame::rotation_from_yaw((-d.x).atan2(-d.z))
}

/// Islands smaller than this (m²) — table tops, shelf boards — are not floor an agent can reach.
pub const MIN_FLOOR_ISLAND_AREA: f32 = 2.0;

/// The navigable floor point at `(x, z)` under height `y_ref` (within 1 cm horizontally; the floor
/// at most 0.5 m above and 2 m below `y_ref`; on an island of at least [`MIN_FLOOR_ISLAND_AREA`]).
pub fn floor_at(nav: &Navigator, x: f32, z: f32, y_ref: f32) -> Option<Vec3> {
    let (q, island) = nav.snap(Vec3::new(x, y_ref, z))?;
    let ok = (q.x - x).hypot(q.z - z) < 0.01
        && (-0.5..=2.0).contains(&(y_ref - q.y))
        && nav.island_area(island) >= MIN_FLOOR_ISLAND_AREA;
    ok.then_some(q)
}

fn resample_closed(points: &[Vec3], spacing: f32) -> Vec<Vec3> {
    if points.len() < 2 || spacing <= 0.0 {
        return points.to_vec();
    }
    let n = points.len();
    let perimeter: f32 = (0..n).map(|i| (points[(i + 1) % n] - points[i]).length()).sum();
    let mut out = Vec::new();
    let (mut seg, mut seg_start) = (0usize, 0.0f32);
    let mut s = 0.0f32;
    while s < perimeter - 0.5 * spacing || out.is_empty() {
        // Advance to the segment holding arc length s.
        loop {
            let len = (points[(seg + 1) % n] - points[seg]).length();
            if s <= seg_start + len || seg + 1 == n {
                let t = if len > 0.0 { ((s - seg_start) / len).clamp(0.0, 1.0) } else { 0.0 };
                out.push(points[seg].lerp(points[(seg + 1) % n], t));
                break;
            }
            seg_start += len;
            seg += 1;
        }
        s += spacing;
    }
    out
}

/// Boundary points of `object` (step 1), and whether its own position was navigable.
pub fn boundary_points(nav: &Navigator, aabb: &Aabb, cfg: &ViewPointConfig) -> (Vec<Vec3>, bool) {
    let c = aabb.center();
    let y = aabb.min.y;
    if floor_at(nav, c.x, c.z, y + 0.05).is_some() {
        // Navigable object (a rug): its footprint outline.
        let (lo, hi) = (aabb.min, aabb.max);
        let corners =
            [Vec3::new(lo.x, y, lo.z), Vec3::new(hi.x, y, lo.z), Vec3::new(hi.x, y, hi.z), Vec3::new(lo.x, y, hi.z)];
        let pts = resample_closed(&corners, cfg.boundary_spacing)
            .into_iter()
            .filter_map(|p| floor_at(nav, p.x, p.z, y + 0.05))
            .collect();
        return (pts, true);
    }
    let mut hits = Vec::new();
    for i in 0..cfg.rays {
        let a = i as f32 / cfg.rays as f32 * std::f32::consts::TAU;
        let dir = Vec2::new(a.cos(), a.sin());
        let at = |t: f32| floor_at(nav, c.x + dir.x * t, c.z + dir.y * t, y + 0.05);
        let step = 0.05;
        let mut prev = 0.0f32;
        let mut t = step;
        let mut found = None;
        while t <= cfg.search_radius + 1e-6 {
            if at(t).is_some() {
                found = Some(t);
                break;
            }
            prev = t;
            t += step;
        }
        let Some(mut hi) = found else { continue };
        let mut lo = prev;
        while hi - lo > 0.01 {
            let mid = 0.5 * (lo + hi);
            if at(mid).is_some() {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        if let Some(p) = at(hi) {
            hits.push(p);
        }
    }
    // Equidistant points along the outline (rays are in angular order around the object).
    let pts = resample_closed(&hits, cfg.boundary_spacing)
        .into_iter()
        .filter_map(|p| floor_at(nav, p.x, p.z, y + 0.05).or_else(|| floor_at(nav, p.x, p.z, p.y + 0.05)))
        .collect();
    (pts, false)
}

/// Candidate view points (step 2): radial points outwards from each boundary point.
pub fn candidates(nav: &Navigator, aabb: &Aabb, boundary: &[Vec3], cfg: &ViewPointConfig) -> Vec<Vec3> {
    let c = aabb.center();
    let mut out: Vec<Vec3> = Vec::new();
    for b in boundary {
        let d = Vec2::new(b.x - c.x, b.z - c.z).normalize_or_zero();
        if d == Vec2::ZERO {
            continue;
        }
        let mut r = 0.0;
        while r <= cfg.radial_max + 1e-6 {
            let q = Vec3::new(b.x + d.x * r, b.y, b.z + d.y * r);
            r += cfg.radial_spacing;
            let Some(p) = floor_at(nav, q.x, q.z, b.y + 0.05) else { continue };
            if out.iter().any(|o| (*o - p).length() < 0.5 * cfg.radial_spacing) {
                continue;
            }
            out.push(p);
        }
    }
    out
}

/// The line-of-sight test (step 3) of one candidate.
pub fn line_of_sight(probe: &mut DepthProbe<'_>, pos: Vec3, aabb: &Aabb, cfg: &ViewPointConfig) -> Candidate {
    let k = cfg.intrinsics();
    let rotation = facing(pos, aabb.center());
    let cam = Pose::new(pos + Vec3::Y * cfg.sensor_height, rotation);
    let mut px = Vec::new();
    let mut zs = Vec::new();
    let pts = extent_points(aabb);
    for p in &pts {
        let local = cam.inverse_transform_point(*p);
        if let Some(uv) = k.project(local) {
            if uv.x >= 0.0 && uv.y >= 0.0 && uv.x < k.width as f32 && uv.y < k.height as f32 {
                px.push((uv.x as u32, uv.y as u32));
                zs.push(-local.z);
            }
        }
    }
    let visible = if px.is_empty() {
        0
    } else {
        let d = probe.depths(&cam, &k, &px);
        d.iter().zip(&zs).filter(|(d, z)| **d == 0.0 || **d >= **z - cfg.tolerance).count()
    };
    let score = visible as f32 / pts.len() as f32;
    Candidate { position: pos, rotation, score, accepted: visible > 0 }
}

/// All candidates of `object` with their verdicts (accepted and rejected).
pub fn view_points(
    nav: &Navigator,
    object: &ObjectInstance,
    probe: &mut DepthProbe<'_>,
    cfg: &ViewPointConfig,
) -> Vec<Candidate> {
    let (boundary, _) = boundary_points(nav, &object.aabb, cfg);
    candidates(nav, &object.aabb, &boundary, cfg)
        .into_iter()
        .map(|p| line_of_sight(probe, p, &object.aabb, cfg))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn extent_points_are_corners_and_face_centres() {
        let b = Aabb { min: Vec3::ZERO, max: Vec3::new(2.0, 1.0, 4.0) };
        let p = extent_points(&b);
        assert_eq!(p.len(), 14);
        assert!(p.contains(&Vec3::new(2.0, 1.0, 4.0)) && p.contains(&Vec3::new(1.0, 0.5, 0.0)));
    }

    #[test]
    fn facing_points_forward_at_the_target() {
        let q = facing(Vec3::ZERO, Vec3::new(3.0, 5.0, 0.0));
        let f = q * Vec3::NEG_Z;
        assert!((f - Vec3::X).length() < 1e-6, "{f:?}");
        assert!(q.x.abs() < 1e-7 && q.z.abs() < 1e-7, "yaw only");
    }

    #[test]
    fn resampling_is_equidistant() {
        let sq = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 0.0, 1.0), Vec3::Z];
        let r = resample_closed(&sq, 0.25);
        assert_eq!(r.len(), 16, "{r:?}");
        for w in r.windows(2) {
            assert!(((w[1] - w[0]).length() - 0.25).abs() < 1e-5, "{w:?}");
        }
    }
}
