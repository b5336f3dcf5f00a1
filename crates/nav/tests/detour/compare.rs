//! modnav's navmesh (either fidelity) measured against the Detour oracle: plan area, islands,
//! reachability and geodesics of random pairs, `try_step` end points, build time, and SR/SPL/DTG
//! recomputed with Detour geodesics. Shared by `tests/habitat_parity.rs`, the eval runner test and
//! the parity report (`benches/parity.rs`).

use super::Detour;
use glam::Vec3;
use modnav_core::Rng;
use modnav_nav::Navigator;

/// How modnav's navmesh compares with Detour's on one scene.
#[derive(Debug, Clone, Default)]
pub struct Comparison {
    /// Walkable plan area (m²): modnav, Detour.
    pub plan_area: (f32, f32),
    /// Islands of at least 1 m² (plan area): modnav, Detour.
    pub islands: (usize, usize),
    /// Random pairs tried.
    pub pairs: usize,
    /// Pairs reachable in one and not the other.
    pub reach_disagree: usize,
    /// Relative geodesic errors |modnav − Detour| / Detour of the pairs both reach (Detour > 0), sorted.
    pub geo_errors: Vec<f32>,
    /// `try_step` calls made.
    pub steps: usize,
    /// Steps Detour blocked or slid.
    pub blocked: usize,
    /// End-point distances modnav ↔ Detour (m), sorted.
    pub step_errors: Vec<f32>,
}

impl Comparison {
    /// Mean of the relative geodesic errors.
    pub fn geo_mean(&self) -> f32 {
        self.geo_errors.iter().sum::<f32>() / self.geo_errors.len().max(1) as f32
    }

    /// 95th percentile of the relative geodesic errors.
    pub fn geo_p95(&self) -> f32 {
        percentile(&self.geo_errors, 0.95)
    }

    /// Worst relative geodesic error.
    pub fn geo_worst(&self) -> f32 {
        self.geo_errors.last().copied().unwrap_or(0.0)
    }

    /// Worst `try_step` end-point distance (m).
    pub fn step_worst(&self) -> f32 {
        self.step_errors.last().copied().unwrap_or(0.0)
    }

    /// Steps ending within `tol` m of Detour's.
    pub fn steps_within(&self, tol: f32) -> usize {
        self.step_errors.iter().filter(|d| **d < tol).count()
    }
}

fn percentile(sorted: &[f32], q: f64) -> f32 {
    if sorted.is_empty() {
        return 0.0;
    }
    sorted[((sorted.len() as f64 * q) as usize).min(sorted.len() - 1)]
}

/// Islands of at least 1 m².
pub fn big_islands(areas: Vec<f32>) -> usize {
    areas.into_iter().filter(|a| *a >= 1.0).count()
}

/// `n` random pairs of points drawn with `seed` by `sampler` (the `habitat` navigator: uniform
/// over the area of the polygon mesh Detour also holds), so both fidelities meet the same points.
pub fn random_pairs(sampler: &Navigator, seed: u64, n: usize) -> Vec<(Vec3, Vec3)> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let a = sampler.random_navigable_point(&mut rng, None).expect("a navigable point");
            let b = sampler.random_navigable_point(&mut rng, None).expect("a navigable point");
            (a, b)
        })
        .collect()
}

/// Start points within 0.5 m of a wall or furniture (by `near`'s distance to the closest obstacle)
/// and 0.25 m steps in random directions from them, with sliding on every other step.
pub fn wall_steps(near: &Navigator, seed: u64, n: usize) -> Vec<(Vec3, Vec3, bool)> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(n);
    let mut tries = 0;
    while out.len() < n && tries < 200 * n.max(1) {
        tries += 1;
        let Some(a) = near.random_navigable_point(&mut rng, None) else { break };
        if near.distance_to_closest_obstacle(a, 2.0) > 0.5 {
            continue;
        }
        let yaw = rng.f32() * std::f32::consts::TAU;
        let b = a + Vec3::new(-yaw.sin(), 0.0, -yaw.cos()) * 0.25;
        out.push((a, b, out.len() % 2 == 0));
    }
    out
}

/// Compares `ours` with `theirs` on `pairs` and `steps`.
pub fn compare(ours: &Navigator, theirs: &Detour, pairs: &[(Vec3, Vec3)], steps: &[(Vec3, Vec3, bool)]) -> Comparison {
    let mut c = Comparison {
        plan_area: (ours.area(), theirs.plan_area()),
        islands: (big_islands(ours.island_plan_areas()), big_islands(theirs.island_plan_areas())),
        pairs: pairs.len(),
        steps: steps.len(),
        ..Default::default()
    };
    for &(a, b) in pairs {
        let o = ours.find_path(a, b).length;
        let t = theirs.geodesic(a, b);
        if o.is_finite() != t.is_some() {
            c.reach_disagree += 1;
        }
        if let Some((_, t)) = t.filter(|t| t.1 > 0.0 && o.is_finite()) {
            c.geo_errors.push((o - t).abs() / t);
        }
    }
    c.geo_errors.sort_by(f32::total_cmp);
    for &(a, b, sliding) in steps {
        let o = ours.try_step(a, b, sliding);
        let t = theirs.try_step(a, b, sliding);
        if (t - a).length_squared() + 1e-5 < (b - a).length_squared() {
            c.blocked += 1;
        }
        c.step_errors.push(o.distance(t));
    }
    c.step_errors.sort_by(f32::total_cmp);
    c
}

/// One episode's Success, SPL and distance to goal measured with Detour's geodesics (habitat-sim's
/// `findPathInternal` from the unsnapped start and end to the nearest view point) and habitat-lab's
/// formulas (success: STOP called within `success_distance`; SPL = S · d0 / max(d0, path length)).
pub fn episode_metrics(
    d: &Detour,
    start: Vec3,
    end: Vec3,
    view_points: &[Vec3],
    stop_called: bool,
    path_length: f64,
    success_distance: f64,
) -> (bool, f64, f64) {
    let geo = |p: Vec3| view_points.iter().filter_map(|v| d.geodesic(p, *v).map(|g| g.1)).fold(f32::INFINITY, f32::min);
    let d0 = geo(start) as f64;
    let dt = geo(end) as f64;
    let success = stop_called && dt < success_distance;
    let spl = if success { d0 / d0.max(path_length) } else { 0.0 };
    (success, spl, dt)
}
