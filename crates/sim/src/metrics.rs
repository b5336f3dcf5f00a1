//! habitat-lab's navigation measures (`habitat/tasks/nav/nav.py`) and the thesis' static metrics.
//!
//! Per step, in habitat-lab's order: **DistanceToGoal** `d_t` is the geodesic from the agent to the
//! nearest target (every view point of every goal in `VIEW_POINTS` mode, the goal positions in
//! `POINT` mode), recomputed only when the position moved (`np.allclose`, atol 1e-4, rtol 1e-5);
//! **Success** is 1 iff stop was called and `d_T < success_distance` (strict); **SPL** is
//! `s · d0 / max(d0, L)` with `d0 = d_0` recomputed at reset and `L` the sum of 3-D displacements;
//! **SoftSPL** replaces `s` by `max(0, 1 − d_t / d0)`.
//!
//! Two guards habitat-lab does not have (it would divide by zero or give NaN): when `d0` is not
//! finite (the goal is unreachable from the start) SPL and SoftSPL are 0; when `d0 = 0` the ratio
//! `d0 / max(d0, L)` is taken as 1 if `L = 0` too, and SoftSPL's progress term as 0.

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// What DistanceToGoal measures to (habitat-lab's `distance_to`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum DistanceTo {
    /// Nearest view point of any goal instance (ObjectNav).
    #[default]
    ViewPoints,
    /// Nearest goal position.
    Point,
}

/// Measure settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetricConfig {
    /// Success threshold, metres (habitat-lab ObjectNav: 0.1; the thesis: 1.0).
    pub success_distance: f32,
    /// What DistanceToGoal measures to.
    pub distance_to: DistanceTo,
}

impl Default for MetricConfig {
    fn default() -> Self {
        Self { success_distance: 0.1, distance_to: DistanceTo::ViewPoints }
    }
}

/// habitat-lab's `np.allclose(a, b, atol=1e-4)` (rtol 1e-5) on positions.
fn allclose(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().cmple(Vec3::splat(1e-4) + 1e-5 * b.abs()).all()
}

/// SPL for one episode: `success · d0 / max(d0, L)` (with the guards in the module docs).
pub fn spl(success: bool, d0: f32, path_length: f32) -> f32 {
    // f32 operands divided in f64 and rounded back give the f32 quotient exactly.
    spl_f64(success, d0 as f64, path_length as f64) as f32
}

/// [`spl`] in f64, for results read back from files (the same rule and guards).
pub fn spl_f64(success: bool, d0: f64, path_length: f64) -> f64 {
    if !success || !d0.is_finite() {
        return 0.0;
    }
    ratio(d0, path_length)
}

/// SoftSPL: `max(0, 1 − d_T / d0) · d0 / max(d0, L)` (with the guards in the module docs).
pub fn soft_spl(d_t: f32, d0: f32, path_length: f32) -> f32 {
    if !d0.is_finite() || d0 <= 0.0 {
        return 0.0;
    }
    (1.0 - d_t / d0).max(0.0) * ratio(d0 as f64, path_length as f64) as f32
}

/// `d0 / max(d0, L)`, 1 when both are 0 (one division: the f32 callers get the f32 quotient).
fn ratio(d0: f64, l: f64) -> f64 {
    let m = d0.max(l);
    if m > 0.0 {
        d0 / m
    } else {
        1.0
    }
}

/// The measures of one episode in progress.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Measures {
    /// Settings.
    #[serde(skip)]
    pub config: MetricConfig,
    /// DistanceToGoal at reset.
    pub d0: f32,
    /// Current DistanceToGoal.
    pub distance_to_goal: f32,
    /// Σ of 3-D displacements so far.
    pub path_length: f32,
    /// Whether stop was called.
    pub stop_called: bool,
    /// Success.
    pub success: bool,
    /// SPL.
    pub spl: f32,
    /// SoftSPL.
    pub soft_spl: f32,
    /// Steps taken (every action counts).
    pub steps: u32,
    /// Steps whose move collided.
    pub collisions: u32,
    prev: Vec3,
    dtg_at: Vec3,
}

impl Measures {
    /// Measures at reset: `d0 = distance(start)`.
    pub fn reset(config: MetricConfig, start: Vec3, distance: impl Fn(Vec3) -> f32) -> Self {
        let d0 = distance(start);
        let mut m = Self {
            config,
            d0,
            distance_to_goal: d0,
            path_length: 0.0,
            stop_called: false,
            success: false,
            spl: 0.0,
            soft_spl: 0.0,
            steps: 0,
            collisions: 0,
            prev: start,
            dtg_at: start,
        };
        m.soft_spl = soft_spl(d0, d0, 0.0);
        m
    }

    /// Updates after a step that left the agent at `position`; `stop` when the action was stop.
    pub fn update(&mut self, position: Vec3, stop: bool, collided: bool, distance: impl Fn(Vec3) -> f32) {
        self.steps += 1;
        self.collisions += collided as u32;
        if !allclose(self.dtg_at, position) {
            self.distance_to_goal = distance(position);
            self.dtg_at = position;
        }
        self.stop_called |= stop;
        self.success = self.stop_called && self.distance_to_goal < self.config.success_distance;
        self.path_length += (position - self.prev).length();
        self.prev = position;
        self.spl = spl(self.success, self.d0, self.path_length);
        self.soft_spl = soft_spl(self.distance_to_goal, self.d0, self.path_length);
    }
}

/// The thesis' static evaluation for one value of k.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StaticMetrics {
    /// How many top predictions were considered.
    pub k: usize,
    /// Euclidean (horizontal) distance from the nearest of the top-k predictions to the nearest goal
    /// instance; infinity without predictions or goals.
    pub dtg: f32,
    /// `(threshold, success)`: success iff `dtg ≤ threshold` (the thesis code's `≤`).
    pub success: Vec<(f32, bool)>,
}

/// SR@{thresholds} and DTG for each k of `ks`, from ranked `predictions` (best first) and the goal
/// instances' positions. Distances are horizontal (XZ), as on the thesis' top-down grid.
pub fn static_metrics(predictions: &[Vec3], goals: &[Vec3], ks: &[usize], thresholds: &[f32]) -> Vec<StaticMetrics> {
    let d = |p: &Vec3| goals.iter().map(|g| (p.x - g.x).hypot(p.z - g.z)).fold(f32::INFINITY, f32::min);
    ks.iter()
        .map(|&k| {
            let dtg = predictions.iter().take(k).map(d).fold(f32::INFINITY, f32::min);
            StaticMetrics { k, dtg, success: thresholds.iter().map(|&t| (t, dtg <= t)).collect() }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance to the point (10, 0, 0) in an open plane.
    fn open(p: Vec3) -> f32 {
        (p - Vec3::new(10.0, 0.0, 0.0)).length()
    }

    fn walk(m: &mut Measures, pts: &[Vec3], stop_at_end: bool, dist: impl Fn(Vec3) -> f32 + Copy) {
        for (i, p) in pts.iter().enumerate() {
            m.update(*p, stop_at_end && i + 1 == pts.len(), false, dist);
        }
    }

    #[test]
    fn straight_path_to_the_goal_has_spl_one() {
        let cfg = MetricConfig { success_distance: 0.2, ..Default::default() };
        let mut m = Measures::reset(cfg, Vec3::ZERO, open);
        let pts: Vec<Vec3> = (1..=40).map(|i| Vec3::new(i as f32 * 0.25, 0.0, 0.0)).collect();
        walk(&mut m, &pts, false, open);
        m.update(pts[39], true, false, open);
        assert_eq!(m.d0, 10.0);
        assert!(m.success);
        assert!((m.path_length - 10.0).abs() < 1e-4);
        assert!((m.spl - 1.0).abs() < 1e-5 && (m.soft_spl - 1.0).abs() < 1e-5);
        assert_eq!(m.steps, 41);
    }

    #[test]
    fn detour_gives_d0_over_path_length() {
        // A 5-12-13 detour: two 13 m legs via (5, 0, 12).
        let cfg = MetricConfig { success_distance: 0.1, ..Default::default() };
        let mut m = Measures::reset(cfg, Vec3::ZERO, open);
        walk(&mut m, &[Vec3::new(5.0, 0.0, 12.0), Vec3::new(10.0, 0.0, 0.0)], true, open);
        // Hand: L = 13 + 13 = 26, d0 = 10 → SPL = 10/26.
        assert!(m.success);
        assert!((m.spl - 10.0 / 26.0).abs() < 1e-6, "{}", m.spl);
        assert!((m.soft_spl - 10.0 / 26.0).abs() < 1e-6);
    }

    #[test]
    fn early_stop_fails_and_soft_spl_counts_progress() {
        let mut m = Measures::reset(MetricConfig::default(), Vec3::ZERO, open);
        walk(&mut m, &[Vec3::new(2.0, 0.0, 0.0), Vec3::new(4.0, 0.0, 0.0)], true, open);
        // Hand: d_T = 6, d0 = 10, L = 4 → soft = 0.4 · 10 / 10.
        assert!(!m.success && m.stop_called);
        assert_eq!(m.spl, 0.0);
        assert!((m.soft_spl - 0.4).abs() < 1e-6);
        assert_eq!(m.distance_to_goal, 6.0);
    }

    #[test]
    fn never_stopping_fails_even_on_the_goal() {
        let mut m = Measures::reset(MetricConfig::default(), Vec3::ZERO, open);
        walk(&mut m, &[Vec3::new(10.0, 0.0, 0.0)], false, open);
        assert_eq!(m.distance_to_goal, 0.0);
        assert!(!m.success && m.spl == 0.0);
        assert!((m.soft_spl - 1.0).abs() < 1e-6);
    }

    #[test]
    fn success_is_strictly_below_the_threshold() {
        let cfg = MetricConfig { success_distance: 1.0, ..Default::default() };
        let mut m = Measures::reset(cfg, Vec3::ZERO, open);
        walk(&mut m, &[Vec3::new(9.0, 0.0, 0.0)], true, open);
        assert_eq!(m.distance_to_goal, 1.0);
        assert!(!m.success, "d = threshold is not a success");
    }

    #[test]
    fn collisions_add_no_length_and_path_is_3d() {
        let mut m = Measures::reset(MetricConfig::default(), Vec3::ZERO, open);
        m.update(Vec3::ZERO, false, true, open);
        assert_eq!((m.path_length, m.collisions), (0.0, 1));
        m.update(Vec3::new(3.0, 4.0, 0.0), false, false, open);
        assert!((m.path_length - 5.0).abs() < 1e-6);
    }

    #[test]
    fn unreachable_goal_gives_zero_not_nan() {
        let inf = |_: Vec3| f32::INFINITY;
        let mut m = Measures::reset(MetricConfig::default(), Vec3::ZERO, inf);
        m.update(Vec3::X, true, false, inf);
        assert!(!m.success);
        assert_eq!((m.spl, m.soft_spl), (0.0, 0.0));
        assert!(m.distance_to_goal.is_infinite());
    }

    #[test]
    fn distance_is_kept_when_the_agent_does_not_move() {
        use std::cell::Cell;
        let calls = Cell::new(0);
        let d = |p: Vec3| {
            calls.set(calls.get() + 1);
            open(p)
        };
        let mut m = Measures::reset(MetricConfig::default(), Vec3::ZERO, d);
        m.update(Vec3::new(0.00005, 0.0, 0.0), false, false, d);
        assert_eq!(calls.get(), 1, "moved less than atol: not recomputed");
        m.update(Vec3::new(0.25, 0.0, 0.0), false, false, d);
        assert_eq!(calls.get(), 2);
    }

    #[test]
    fn static_sr_at_k() {
        let goals = [Vec3::new(0.0, 1.0, 0.0), Vec3::new(10.0, 0.0, 0.0)];
        let preds = [Vec3::new(5.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.5), Vec3::new(10.0, 0.0, 0.8)];
        let r = static_metrics(&preds, &goals, &[1, 2, 3], &[1.0, 2.0, 3.0]);
        // Hand: top-1 is 5 m from both; top-2 adds 1.5 m (horizontal); top-3 adds 0.8 m.
        assert_eq!(r[0].dtg, 5.0);
        assert_eq!(r[0].success.iter().map(|s| s.1).collect::<Vec<_>>(), [false, false, false]);
        assert_eq!(r[1].dtg, 1.5);
        assert_eq!(r[1].success.iter().map(|s| s.1).collect::<Vec<_>>(), [false, true, true]);
        assert!((r[2].dtg - 0.8).abs() < 1e-6);
        assert!(r[2].success[0].1);
        assert!(static_metrics(&[], &goals, &[1], &[1.0])[0].dtg.is_infinite());
    }
}
