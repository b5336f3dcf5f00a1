//! Planning on the agent's own map: the free window around what it has seen, where a chosen
//! place can be reached from ([`Window::project`]), and the follower's [`GridSpace`].

use glam::{Affine2, Vec2, Vec3};
use modnav_core::{MapPose, Pose};
use modnav_map::grid::{Cell, GridSpec};
use modnav_map::interface::FrontierSource;
use modnav_map::obstacle::ObstacleMap;
use modnav_sim::GridSpace;
use std::collections::VecDeque;

/// A window of the obstacle map's navigable layer: every cell the map changed, the agent and a
/// goal, plus a 1 m margin (outside it every cell is free and unexplored).
pub(crate) struct Window {
    spec: GridSpec,
    x0: i32,
    y0: i32,
    w: usize,
    h: usize,
    free: Vec<bool>,
    agent: usize,
}

/// Whether an obstacle cell lies on the straight line of cells from `a` to `b` (exclusive of `a`).
fn blocked_between(obstacles: &modnav_map::grid::BitGrid, a: Cell, b: Cell) -> bool {
    let n = (b.ix - a.ix).abs().max((b.iy - a.iy).abs());
    (1..=n).any(|k| {
        let t = k as f32 / n as f32;
        let c = Cell {
            ix: a.ix + ((b.ix - a.ix) as f32 * t).round() as i32,
            iy: a.iy + ((b.iy - a.iy) as f32 * t).round() as i32,
        };
        obstacles.get(c) == Some(true)
    })
}

impl Window {
    /// The window around `agent` and `goal` (map frame), with the cells within one cell of each
    /// of `bumps` (where a step collided: points the agent could not step to) blocked; `None` when
    /// the agent or the goal is off the grid.
    pub(crate) fn new(om: &ObstacleMap, agent: (f32, f32), goal: (f32, f32), bumps: &[(f32, f32)]) -> Option<Self> {
        let nav = om.navigable();
        let spec = nav.spec;
        let (ca, cg) = (spec.cell_of(agent.0, agent.1)?, spec.cell_of(goal.0, goal.1)?);
        let (mut lo, mut hi) = ((ca.ix.min(cg.ix), ca.iy.min(cg.iy)), (ca.ix.max(cg.ix), ca.iy.max(cg.iy)));
        if let Some((a, b)) = om.extent() {
            lo = (lo.0.min(a.ix), lo.1.min(a.iy));
            hi = (hi.0.max(b.ix), hi.1.max(b.iy));
        }
        let m = (1.0 / spec.cell_m).ceil() as i32;
        let (x0, y0) = ((lo.0 - m).max(0), (lo.1 - m).max(0));
        let (x1, y1) = ((hi.0 + m).min(spec.width as i32 - 1), (hi.1 + m).min(spec.height as i32 - 1));
        let (w, h) = ((x1 - x0 + 1) as usize, (y1 - y0 + 1) as usize);
        let mut free = vec![false; w * h];
        for r in 0..h {
            for c in 0..w {
                free[r * w + c] = nav.get(Cell { ix: x0 + c as i32, iy: y0 + r as i32 }).unwrap_or(false);
            }
        }
        // The agent's own cell is always free (it stands there), and so is every cell around it
        // within the map's dilation radius that holds no obstacle itself: an agent inside the
        // dilated band along a wall (where the navmesh let it stand) can plan its way out.
        let agent = (ca.iy - y0) as usize * w + (ca.ix - x0) as usize;
        free[agent] = true;
        let r = (om.config().kernel() / 2) as i32;
        let obstacles = om.obstacles();
        for dy in -r..=r {
            for dx in -r..=r {
                let (c, q) = (ca.ix + dx - x0, ca.iy + dy - y0);
                if dx * dx + dy * dy > r * r || c < 0 || q < 0 || c >= w as i32 || q >= h as i32 {
                    continue;
                }
                let cell = Cell { ix: ca.ix + dx, iy: ca.iy + dy };
                if obstacles.get(cell) == Some(false) && !blocked_between(obstacles, ca, cell) {
                    free[q as usize * w + c as usize] = true;
                }
            }
        }
        for b in bumps {
            let Some(cb) = spec.cell_of(b.0, b.1) else { continue };
            for dy in -1..=1 {
                for dx in -1..=1 {
                    let (c, q) = (cb.ix + dx - x0, cb.iy + dy - y0);
                    if c >= 0 && q >= 0 && (c as usize) < w && (q as usize) < h {
                        free[q as usize * w + c as usize] = false;
                    }
                }
            }
        }
        free[agent] = true;
        Some(Self { spec, x0, y0, w, h, free, agent })
    }

    fn centre(&self, i: usize) -> (f32, f32) {
        self.spec.center(Cell { ix: self.x0 + (i % self.w) as i32, iy: self.y0 + (i / self.w) as i32 })
    }

    /// The cells reachable from the agent's (8-connected, no corner cutting).
    fn reachable(&self) -> Vec<bool> {
        let mut seen = vec![false; self.free.len()];
        let mut queue = VecDeque::from([self.agent]);
        seen[self.agent] = true;
        let (w, h) = (self.w as i64, self.h as i64);
        while let Some(i) = queue.pop_front() {
            let (c, r) = ((i % self.w) as i64, (i / self.w) as i64);
            for (dc, dr) in [(1, 0), (-1, 0), (0, 1), (0, -1), (1, 1), (1, -1), (-1, 1), (-1, -1)] {
                let (nc, nr) = (c + dc, r + dr);
                if nc < 0 || nr < 0 || nc >= w || nr >= h {
                    continue;
                }
                let j = (nr * w + nc) as usize;
                let diagonal_ok =
                    dc == 0 || dr == 0 || (self.free[(r * w + nc) as usize] && self.free[(nr * w + c) as usize]);
                if !seen[j] && self.free[j] && diagonal_ok {
                    seen[j] = true;
                    queue.push_back(j);
                }
            }
        }
        seen
    }

    /// The point nearest `place` (map frame) that the agent can reach on its own map, if one lies
    /// within `reach` metres of it: where to go to get as close to a chosen place as the map lets.
    pub(crate) fn project(&self, place: (f32, f32), reach: f32) -> Option<(f32, f32)> {
        let reachable = self.reachable();
        reachable
            .iter()
            .enumerate()
            .filter(|(_, r)| **r)
            .map(|(i, _)| {
                let c = self.centre(i);
                (c, (c.0 - place.0).hypot(c.1 - place.1))
            })
            .filter(|(_, d)| *d <= reach)
            .min_by(|a, b| a.1.total_cmp(&b.1).then(a.0 .0.total_cmp(&b.0 .0)).then(a.0 .1.total_cmp(&b.0 .1)))
            .map(|(c, _)| c)
    }

    /// The follower's space over this window, planning to `goal` (map frame); `start` anchors the
    /// map frame in the world.
    pub(crate) fn space(self, start: &Pose, goal: (f32, f32)) -> GridSpace {
        let spec = self.spec;
        // World (x, z) → window (column, row): affine, found from three points.
        let f = |p: Vec3| {
            let m = MapPose::point_from_world(p, start);
            Vec2::new(
                m.x / spec.cell_m + spec.origin_x as f32 - self.x0 as f32,
                m.y / spec.cell_m + spec.origin_y as f32 - self.y0 as f32,
            )
        };
        let o = f(start.position);
        let ex = f(start.position + Vec3::X) - o;
        let ez = f(start.position + Vec3::Z) - o;
        let world_to_grid = Affine2::from_mat2_translation(
            glam::Mat2::from_cols(ex, ez),
            o - ex * start.position.x - ez * start.position.z,
        );
        let gw = MapPose::point_to_world(Vec3::new(goal.0, goal.1, 0.0), start);
        GridSpace::new(self.free, self.w, self.h, spec.cell_m, world_to_grid, &[gw])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use modnav_map::geometry::SensorSpec;
    use modnav_map::grid::Centring;
    use modnav_map::obstacle::ObstacleMapConfig;

    fn map() -> ObstacleMap {
        let k = modnav_core::Intrinsics::from_hfov_deg(64, 48, 90.0).unwrap();
        let sensor = SensorSpec { intrinsics: k, min_depth: 0.1, max_depth: 5.0 };
        let mut cfg = ObstacleMapConfig::vlfm_hm3d(sensor);
        cfg.grid = GridSpec::centred(0.05, 10.0, Centring::Corner);
        ObstacleMap::new(cfg)
    }

    #[test]
    fn a_place_inside_a_closed_box_projects_to_its_outside() {
        // A 1 m × 1 m block of obstacles centred at (2, 0): its dilated footprint is not free, so
        // the nearest reachable point to its centre lies just outside, on the agent's side.
        let mut m = map();
        for i in 0..=20 {
            for j in 0..=20 {
                m.mark_obstacle(1.5 + i as f32 * 0.05, -0.5 + j as f32 * 0.05);
            }
        }
        let w = Window::new(&m, (0.0, 0.0), (2.0, 0.0), &[]).unwrap();
        let p = w.project((2.0, 0.0), 2.0).unwrap();
        // The block's edge at x = 1.5, dilated by 3 cells (0.15 m): the first free cell centre
        // is at 1.5 − 0.15 − 0.025 ≈ 1.325 (±half a cell).
        assert!((p.0 - 1.325).abs() <= 0.03 && p.1.abs() <= 0.03, "{p:?}");
        // Too far to count: nothing within 0.4 m of the centre is reachable.
        assert_eq!(w.project((2.0, 0.0), 0.4), None);
    }

    #[test]
    fn a_walled_off_place_is_not_reachable() {
        // A closed ring of obstacles around the agent (radius 1 m): outside points are unreachable,
        // inside ones are.
        let mut m = map();
        for k in 0..720 {
            let a = k as f32 * std::f32::consts::TAU / 720.0;
            m.mark_obstacle(a.cos(), a.sin());
        }
        let w = Window::new(&m, (0.0, 0.0), (3.0, 0.0), &[]).unwrap();
        let p = w.project((3.0, 0.0), 1.0);
        assert_eq!(p, None, "the nearest reachable cell is inside the ring, > 1 m from (3, 0)");
        let inside = w.project((0.5, 0.0), 0.5).unwrap();
        assert!((inside.0 - 0.5).abs() < 0.2, "{inside:?}");
    }
}
