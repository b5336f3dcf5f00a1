//! Queries with habitat-sim's semantics: snapping, navigability, islands, seeded random points,
//! any-angle geodesics and paths, and the agent's `try_step`.
//!
//! **Geodesics** are any-angle shortest paths over the navigable cells: a visibility graph whose
//! vertices are the convex corner cells of the navigable region (a cell whose diagonal neighbour is
//! missing while both orthogonal neighbours exist), with straight-line edges that pass a
//! line-of-sight walk over the layered cells (following links, so ramps and stacked floors work),
//! searched with A*. Lengths are 3-D (the walk integrates floor heights). Unreachable is infinity.

use crate::navmesh::{NavMesh, DIRS, NONE};
use glam::Vec3;
use modnav_core::Rng;
use std::collections::BinaryHeap;

/// A path: its 3-D length and its polyline.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// Length in metres (infinite when unreachable).
    pub length: f32,
    /// World points from start to end (empty when unreachable).
    pub points: Vec<Vec3>,
}

#[derive(PartialEq)]
struct Item(f32, u32);
impl Eq for Item {}
impl PartialOrd for Item {
    fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Item {
    fn cmp(&self, o: &Self) -> std::cmp::Ordering {
        o.0.total_cmp(&self.0).then(o.1.cmp(&self.1))
    }
}

/// Whether a shortest path can leave (or reach) a corner whose missing diagonal is `diag` along
/// `dir`: the line must be tangent to the blocked cell, i.e. not point into its quadrant nor
/// straight away from it.
pub fn taut(diag: (i8, i8), dir: Vec3) -> bool {
    let (a, b) = (dir.x * diag.0 as f32, dir.z * diag.1 as f32);
    !((a > 1e-6 && b > 1e-6) || (a < -1e-6 && b < -1e-6))
}

/// The visibility graph over corner cells, built once per navmesh.
#[derive(Debug, Clone, Default)]
pub struct CornerGraph {
    /// Corner node ids.
    pub corners: Vec<u32>,
    /// Corner vertices: each corner cell's outer corner towards its missing diagonal neighbour
    /// (1 mm inside the cell), i.e. a vertex of the navigable region's boundary.
    pub points: Vec<Vec3>,
    /// The missing diagonal (dx, dz) of each corner.
    pub diag: Vec<(i8, i8)>,
    /// Adjacency: (corner index, 3-D length).
    pub edges: Vec<Vec<(u32, f32)>>,
}

impl NavMesh {
    /// Nearest navigable point to `p` (searching ±2 m in XZ and ±4 m in Y, as Detour's
    /// `findNearestPoly` in habitat-sim) and its node; `None` when nothing is in range or `p` is not finite.
    pub fn snap(&self, p: Vec3) -> Option<(Vec3, u32)> {
        if !p.is_finite() {
            return None;
        }
        let cs = self.settings.cell_size;
        let r = (2.0 / cs).ceil() as i64;
        let (fx, fz) = (((p.x - self.origin.0) / cs).floor() as i64, ((p.z - self.origin.1) / cs).floor() as i64);
        let mut best: Option<(f32, Vec3, u32)> = None;
        // Search rings outwards; stop once the ring is farther than the best distance.
        for ring in 0..=r {
            if let Some((d, _, _)) = best {
                if (ring as f32 - 1.0) * cs > d {
                    break;
                }
            }
            for dz in -ring..=ring {
                for dx in -ring..=ring {
                    if dx.abs() != ring && dz.abs() != ring {
                        continue;
                    }
                    let (cx, cz) = (fx + dx, fz + dz);
                    if cx < 0 || cz < 0 || cx >= self.nx as i64 || cz >= self.nz as i64 {
                        continue;
                    }
                    let c = cz as usize * self.nx + cx as usize;
                    for i in self.col_start[c]..self.col_start[c + 1] {
                        let n = self.nodes[i as usize];
                        if (n.y - p.y).abs() > 4.0 {
                            continue;
                        }
                        let (x0, z0) = (self.origin.0 + n.x as f32 * cs, self.origin.1 + n.z as f32 * cs);
                        // Strictly inside the cell (by 1 mm, as the corner vertices), so that a point
                        // on a cell edge (where `try_step` stops) is never traced through the blocked
                        // neighbour.
                        let e = 1e-3f32.min(0.25 * cs);
                        let q = Vec3::new(p.x.clamp(x0 + e, x0 + cs - e), n.y, p.z.clamp(z0 + e, z0 + cs - e));
                        let d = (q - p).length();
                        if best.is_none_or(|b| d < b.0) {
                            best = Some((d, q, i));
                        }
                    }
                }
            }
        }
        best.map(|(_, q, i)| (q, i))
    }

    /// habitat-sim's `snap_point`.
    pub fn snap_point(&self, p: Vec3) -> Option<Vec3> {
        self.snap(p).map(|s| s.0)
    }

    /// habitat-sim's `is_navigable`: the snap moves `p` less than 1 cm in XZ and at most 0.5 m in Y.
    pub fn is_navigable(&self, p: Vec3) -> bool {
        self.snap(p).is_some_and(|(q, _)| (q.x - p.x).hypot(q.z - p.z) < 0.01 && (q.y - p.y).abs() <= 0.5)
    }

    /// The island of the snapped point.
    pub fn island_of(&self, p: Vec3) -> Option<usize> {
        self.snap(p).map(|(_, i)| self.island[i as usize] as usize)
    }

    /// A random navigable point (uniform over the surface), optionally on `island`; deterministic by `rng`.
    pub fn random_navigable_point(&self, rng: &mut Rng, island: Option<usize>) -> Option<Vec3> {
        let pool: Vec<u32> = match island {
            None => (0..self.nodes.len() as u32).collect(),
            Some(k) => (0..self.nodes.len() as u32).filter(|&i| self.island[i as usize] as usize == k).collect(),
        };
        if pool.is_empty() {
            return None;
        }
        let i = pool[rng.below(pool.len())];
        let n = self.nodes[i as usize];
        let cs = self.settings.cell_size;
        // Stay a hair inside the cell so that the point is inside this cell and navigable.
        let (u, v) = (rng.range(0.01, 0.99), rng.range(0.01, 0.99));
        Some(Vec3::new(self.origin.0 + (n.x as f32 + u) * cs, n.y, self.origin.1 + (n.z as f32 + v) * cs))
    }

    /// Line of sight over the layered cells from `a` (on node `na`) to `b`: the node reached at `b`'s
    /// column and the 3-D length, or `None` when the straight segment leaves the navigable surface.
    pub fn line_of_sight(&self, a: Vec3, na: u32, b: Vec3) -> Option<(u32, f32)> {
        let cs = self.settings.cell_size;
        let (ox, oz) = self.origin;
        let (ax, az) = ((a.x - ox) / cs, (a.z - oz) / cs);
        let (bx, bz) = ((b.x - ox) / cs, (b.z - oz) / cs);
        let (dx, dz) = (bx - ax, bz - az);
        let step_x = if dx > 0.0 { 1 } else { -1 };
        let step_z = if dz > 0.0 { 1 } else { -1 };
        let inv = |d: f32| if d.abs() < 1e-12 { f32::INFINITY } else { 1.0 / d.abs() };
        let (dtx, dtz) = (inv(dx), inv(dz));
        let frac = |p: f32, d: f32| if d > 0.0 { p.floor() + 1.0 - p } else { p - p.floor() };
        let (mut tmx, mut tmz) = (
            if dx == 0.0 { f32::INFINITY } else { frac(ax, dx) * dtx },
            if dz == 0.0 { f32::INFINITY } else { frac(az, dz) * dtz },
        );
        let mut node = na;
        let mut len = 0f32;
        let mut t_prev = 0f32;
        let seg = (dx * dx + dz * dz).sqrt() * cs;
        // Link directions of an x step, a z step and a diagonal step (see `DIRS`).
        let dir_x = if step_x > 0 { 0 } else { 2 };
        let dir_z = if step_z > 0 { 1 } else { 3 };
        let dir_d = match (step_x > 0, step_z > 0) {
            (true, true) => 4,
            (false, true) => 5,
            (false, false) => 6,
            (true, false) => 7,
        };
        // Walk cell crossings until the end point (crossings at t ≥ 1 lie beyond it).
        loop {
            let t = tmx.min(tmz);
            if t >= 1.0 - 1e-6 {
                break;
            }
            let dir = if (tmx - tmz).abs() < 1e-6 {
                // Through a cell corner: the diagonal link requires both orthogonal cells.
                tmx += dtx;
                tmz += dtz;
                dir_d
            } else if tmx < tmz {
                tmx += dtx;
                dir_x
            } else {
                tmz += dtz;
                dir_z
            };
            let next = self.links[node as usize][dir];
            if next == NONE {
                return None;
            }
            // The piece up to this crossing, with the height change taken at the crossing.
            let dh = self.nodes[next as usize].y - self.nodes[node as usize].y;
            let dxz = (t - t_prev) * seg;
            len += (dxz * dxz + dh * dh).sqrt();
            t_prev = t;
            node = next;
        }
        len += (1.0 - t_prev) * seg;
        Some((node, len))
    }

    /// Whether the line-of-sight walk that ended on node `end` reached the snapped target `(p, n)`.
    fn reached(&self, end: u32, p: Vec3, n: u32) -> bool {
        if end == n {
            return true;
        }
        // A target on a cell edge may belong to either cell.
        let cs = self.settings.cell_size;
        let e = self.nodes[end as usize];
        let (x0, z0) = (self.origin.0 + e.x as f32 * cs, self.origin.1 + e.z as f32 * cs);
        let tol = 1e-3;
        p.x >= x0 - tol
            && p.x <= x0 + cs + tol
            && p.z >= z0 - tol
            && p.z <= z0 + cs + tol
            && (e.y - self.nodes[n as usize].y).abs() <= self.settings.agent_max_climb
    }

    /// The corner cells and the visibility graph between them.
    pub fn corner_graph(&self) -> CornerGraph {
        let mut corners = Vec::new();
        let mut pts = Vec::new();
        let mut diag = Vec::new();
        let cs = self.settings.cell_size;
        let inset = cs * 0.5 - 1e-3;
        for (i, l) in self.links.iter().enumerate() {
            for (d, &(dx, dz)) in DIRS.iter().enumerate().skip(4) {
                if l[d] == NONE && l[if dx > 0 { 0 } else { 2 }] != NONE && l[if dz > 0 { 1 } else { 3 }] != NONE {
                    corners.push(i as u32);
                    diag.push((dx as i8, dz as i8));
                    pts.push(self.node_point(i as u32) + Vec3::new(dx as f32 * inset, 0.0, dz as f32 * inset));
                }
            }
        }
        use rayon::prelude::*;
        let edges: Vec<Vec<(u32, f32)>> = (0..corners.len())
            .into_par_iter()
            .map(|i| {
                let mut out = Vec::new();
                for j in 0..corners.len() {
                    if i == j || self.island[corners[i] as usize] != self.island[corners[j] as usize] {
                        continue;
                    }
                    // Only taut edges can lie on a shortest path: the line must be tangent to the
                    // obstacle at both ends.
                    if !taut(diag[i], pts[j] - pts[i]) || !taut(diag[j], pts[i] - pts[j]) {
                        continue;
                    }
                    if let Some((end, len)) = self.line_of_sight(pts[i], corners[i], pts[j]) {
                        if self.reached(end, pts[j], corners[j]) {
                            out.push((j as u32, len));
                        }
                    }
                }
                out
            })
            .collect();
        CornerGraph { corners, points: pts, diag, edges }
    }

    /// Shortest path from `a` to the nearest of `goals` (points snapped first), with the index of
    /// that goal; `graph` from [`NavMesh::corner_graph`]. Goals are visited in increasing Euclidean
    /// lower bound and skipped once they cannot beat the best path (as habitat-sim's
    /// `MultiGoalShortestPath`); the corner graph is searched with A* (Dijkstra for many goals),
    /// checking the start's and goals' lines of sight lazily.
    pub fn shortest_path_to_any(&self, graph: &CornerGraph, a: Vec3, goals: &[Vec3]) -> (Path, Option<usize>) {
        let unreachable = (Path { length: f32::INFINITY, points: Vec::new() }, None);
        let Some((pa, na)) = self.snap(a) else { return unreachable };
        let isl = self.island[na as usize];
        let mut targets: Vec<(f32, usize, Vec3, u32)> = goals
            .iter()
            .enumerate()
            .filter_map(|(k, g)| {
                self.snap(*g)
                    .filter(|(_, n)| self.island[*n as usize] == isl)
                    .map(|(p, n)| ((p - pa).length(), k, p, n))
            })
            .collect();
        targets.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
        if targets.is_empty() {
            return unreachable;
        }
        let mut best_len = f32::INFINITY;
        let mut best: Option<(usize, Vec<Vec3>)> = None;
        for &(e, k, pg, ng) in &targets {
            if e >= best_len {
                break;
            }
            if let Some((end, len)) = self.line_of_sight(pa, na, pg) {
                if self.reached(end, pg, ng) && len < best_len {
                    best_len = len;
                    best = Some((k, vec![pa, pg]));
                }
            }
        }
        let n = graph.corners.len();
        let single = targets.len() <= 8;
        let h = |c: usize| {
            if single {
                targets.iter().map(|t| (t.2 - graph.points[c]).length()).fold(f32::INFINITY, f32::min)
            } else {
                0.0
            }
        };
        let mut dist = vec![f32::INFINITY; n];
        let mut parent = vec![NONE; n];
        let mut settled = vec![false; n];
        let mut start_checked = vec![false; n];
        // Heap items: (key, corner·2 + lazy). A lazy item stands for the unverified start edge,
        // keyed by its Euclidean lower bound.
        let lazy_items: Vec<Item> = (0..n)
            .filter(|&c| {
                // A start (almost) on a corner may leave through it in any direction.
                let v = pa - graph.points[c];
                self.island[graph.corners[c] as usize] == isl && (taut(graph.diag[c], v) || v.length() < 0.01)
            })
            .map(|c| Item((graph.points[c] - pa).length() + h(c), (c as u32) * 2 + 1))
            .filter(|it| it.0 < best_len)
            .collect();
        let mut heap = BinaryHeap::from(lazy_items);
        while let Some(Item(f, code)) = heap.pop() {
            if f >= best_len {
                break;
            }
            let (c, lazy) = ((code / 2) as usize, code % 2 == 1);
            if settled[c] {
                continue;
            }
            if lazy {
                if start_checked[c] {
                    continue;
                }
                start_checked[c] = true;
                let p = graph.points[c];
                if let Some((end, len)) = self.line_of_sight(pa, na, p) {
                    if self.reached(end, p, graph.corners[c]) && len < dist[c] {
                        dist[c] = len;
                        parent[c] = NONE;
                        heap.push(Item(len + h(c), (c as u32) * 2));
                    }
                }
                continue;
            }
            if f - h(c) > dist[c] + 1e-5 {
                continue;
            }
            settled[c] = true;
            let dc = dist[c];
            let pc = graph.points[c];
            for &(e, k, pg, ng) in &targets {
                if dc + (pg - pc).length() >= best_len {
                    if e > best_len {
                        break;
                    }
                    continue;
                }
                if !taut(graph.diag[c], pg - pc) {
                    continue;
                }
                if let Some((end, len)) = self.line_of_sight(pc, graph.corners[c], pg) {
                    if self.reached(end, pg, ng) && dc + len < best_len {
                        best_len = dc + len;
                        let mut pts = vec![pg];
                        let mut cur = c as u32;
                        while cur != NONE {
                            pts.push(graph.points[cur as usize]);
                            cur = parent[cur as usize];
                        }
                        pts.push(pa);
                        pts.reverse();
                        best = Some((k, pts));
                    }
                }
            }
            for &(v, w) in &graph.edges[c] {
                let v = v as usize;
                let nd = dc + w;
                if !settled[v] && nd < dist[v] && nd + h(v) < best_len {
                    dist[v] = nd;
                    parent[v] = c as u32;
                    heap.push(Item(nd + h(v), (v as u32) * 2));
                }
            }
        }
        match best {
            Some((k, points)) => (Path { length: best_len, points }, Some(k)),
            None => unreachable,
        }
    }

    /// habitat-sim's `distance_to_closest_obstacle`: the horizontal distance from `p` (snapped) to the
    /// nearest edge of the navigable surface, searched up to `max_search` metres (returned when no
    /// edge is closer); 0 when `p` cannot be snapped.
    pub fn distance_to_closest_obstacle(&self, p: Vec3, max_search: f32) -> f32 {
        let Some((q, start)) = self.snap(p) else { return 0.0 };
        let cs = self.settings.cell_size;
        let centre = |i: u32| {
            let n = self.nodes[i as usize];
            (self.origin.0 + (n.x as f32 + 0.5) * cs, self.origin.1 + (n.z as f32 + 0.5) * cs)
        };
        let mut best = max_search;
        let mut seen = std::collections::HashSet::from([start]);
        let mut queue = std::collections::VecDeque::from([start]);
        while let Some(i) = queue.pop_front() {
            let (cx, cz) = centre(i);
            if (cx - q.x).hypot(cz - q.z) - cs > best {
                continue;
            }
            for (d, &(dx, dz)) in DIRS.iter().enumerate().take(4) {
                let j = self.links[i as usize][d];
                if j == NONE {
                    // The cell's edge towards the missing neighbour.
                    let (ex, ez) = (cx + dx as f32 * 0.5 * cs, cz + dz as f32 * 0.5 * cs);
                    let dist = if dx != 0 {
                        (ex - q.x).abs().hypot(((q.z - cz).abs() - 0.5 * cs).max(0.0))
                    } else {
                        (ez - q.z).abs().hypot(((q.x - cx).abs() - 0.5 * cs).max(0.0))
                    };
                    best = best.min(dist);
                } else if seen.insert(j) {
                    queue.push_back(j);
                }
            }
        }
        best
    }

    /// `try_step(from, to)`: where the agent ends when moving straight from `from` towards `to`.
    /// Without sliding it stops at the boundary (habitat's ObjectNav rule); with sliding the blocked
    /// remainder is tried along x and z separately and the farther result along the move is kept.
    pub fn try_step(&self, from: Vec3, to: Vec3, sliding: bool) -> Vec3 {
        let Some((pf, nf)) = self.snap(from) else { return from };
        let reach = |pf: Vec3, nf: u32, target: Vec3| -> Vec3 {
            if let Some((end, _)) = self.line_of_sight(pf, nf, target) {
                return Vec3::new(target.x, self.nodes[end as usize].y, target.z);
            }
            // Binary search for the farthest reachable fraction of the move.
            let (mut lo, mut hi) = (0f32, 1f32);
            let mut best = pf;
            for _ in 0..20 {
                let mid = 0.5 * (lo + hi);
                let q = pf + (target - pf) * mid;
                match self.line_of_sight(pf, nf, q) {
                    Some((end, _)) => {
                        lo = mid;
                        best = Vec3::new(q.x, self.nodes[end as usize].y, q.z);
                    }
                    None => hi = mid,
                }
            }
            best
        };
        let direct = reach(pf, nf, to);
        if !sliding || (direct - to).length() < 1e-4 {
            return direct;
        }
        // Slide: from where the move stopped, try the rest of it along x and along z.
        let Some((p1, n1)) = self.snap(direct) else { return direct };
        let rest = to - p1;
        let move_dir = (to - pf).normalize_or_zero();
        let gain = |p: Vec3| (p - pf).dot(move_dir);
        [reach(p1, n1, p1 + Vec3::new(rest.x, 0.0, 0.0)), reach(p1, n1, p1 + Vec3::new(0.0, 0.0, rest.z)), direct]
            .into_iter()
            .max_by(|a, b| gain(*a).total_cmp(&gain(*b)))
            .unwrap_or(direct)
    }
}
