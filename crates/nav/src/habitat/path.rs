//! Geodesics as habitat-sim computes them: Detour's A* over polygons (`findPath`: node positions at
//! portal-edge midpoints, 3-D costs, heuristic × 0.999, a 2,048-node pool, at most 256 polygons),
//! then its funnel (`findStraightPath`) from the **unsnapped** requested points, and the length of
//! that polyline in 3-D (habitat-sim's `findPathInternal`). Any Detour status but plain success
//! (partial path, pool exhausted, buffer too small) makes the distance infinite, as in habitat-sim.

use super::mesh::{dist_pt_seg_sqr_2d, tri_area_2d, PolyMesh, WALL};
use glam::Vec3;
use std::collections::HashMap;

/// Detour's A* heuristic scale.
const H_SCALE: f32 = 0.999;
/// habitat-sim's node pool (`dtNavMeshQuery::init(navMesh, 2048)`).
pub const MAX_NODES: usize = 2048;
/// habitat-sim's corridor and straight-path limits.
pub const MAX_PATH: usize = 256;

#[derive(Debug, Clone, Copy)]
struct Node {
    poly: u32,
    pos: Vec3,
    cost: f32,
    total: f32,
    parent: u32,
    open: bool,
    closed: bool,
}

/// Detour's node queue: a binary heap of node indices keyed on `total`, with its sift rules (so
/// that ties resolve as in Detour).
#[derive(Default)]
struct Queue(Vec<u32>);

impl Queue {
    fn bubble_up(&mut self, nodes: &[Node], mut i: usize, n: u32) {
        while i > 0 {
            let parent = (i - 1) / 2;
            if nodes[self.0[parent] as usize].total <= nodes[n as usize].total {
                break;
            }
            self.0[i] = self.0[parent];
            i = parent;
        }
        self.0[i] = n;
    }

    fn push(&mut self, nodes: &[Node], n: u32) {
        self.0.push(n);
        let i = self.0.len() - 1;
        self.bubble_up(nodes, i, n);
    }

    fn pop(&mut self, nodes: &[Node]) -> Option<u32> {
        if self.0.is_empty() {
            return None;
        }
        let top = self.0[0];
        let last = self.0.pop().expect("not empty");
        if !self.0.is_empty() {
            // trickleDown(0, last)
            let (mut i, size) = (0usize, self.0.len());
            let mut child = 1;
            while child < size {
                if child + 1 < size && nodes[self.0[child] as usize].total > nodes[self.0[child + 1] as usize].total {
                    child += 1;
                }
                self.0[i] = self.0[child];
                i = child;
                child = i * 2 + 1;
            }
            self.bubble_up(nodes, i, last);
        }
        Some(top)
    }

    fn modify(&mut self, nodes: &[Node], n: u32) {
        if let Some(i) = self.0.iter().position(|&x| x == n) {
            self.bubble_up(nodes, i, n);
        }
    }
}

/// The portal between polygon `a` and its neighbour `b`: the edge of `a` they share, as
/// (left, right) = (edge start, edge end).
pub fn portal(mesh: &PolyMesh, a: u32, b: u32) -> Option<(Vec3, Vec3)> {
    let p = &mesh.polys[a as usize];
    let n = p.verts.len();
    let j = p.neis.iter().position(|&x| x == b)?;
    Some((mesh.verts[p.verts[j] as usize], mesh.verts[p.verts[(j + 1) % n] as usize]))
}

/// Why Detour's path search did not simply succeed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathStatus {
    /// The end was reached within the limits.
    Success,
    /// The end was not reached (the best partial corridor is returned).
    Partial,
    /// The node pool ran out.
    OutOfNodes,
    /// The corridor or straight path was longer than allowed.
    BufferTooSmall,
}

/// Detour's `findPath`: the polygon corridor from `start_ref` (at `start`) to `end_ref` (at `end`).
pub fn find_path(mesh: &PolyMesh, start_ref: u32, end_ref: u32, start: Vec3, end: Vec3) -> (Vec<u32>, PathStatus) {
    if start_ref == end_ref {
        return (vec![start_ref], PathStatus::Success);
    }
    let mut nodes: Vec<Node> = Vec::new();
    let mut index: HashMap<u32, u32> = HashMap::new();
    let mut queue = Queue::default();
    nodes.push(Node {
        poly: start_ref,
        pos: start,
        cost: 0.0,
        total: (start - end).length() * H_SCALE,
        parent: u32::MAX,
        open: true,
        closed: false,
    });
    index.insert(start_ref, 0);
    queue.push(&nodes, 0);
    let (mut last_best, mut last_best_cost) = (0u32, nodes[0].total);
    let mut out_of_nodes = false;
    while let Some(b) = queue.pop(&nodes) {
        nodes[b as usize].open = false;
        nodes[b as usize].closed = true;
        let best = nodes[b as usize];
        if best.poly == end_ref {
            last_best = b;
            break;
        }
        let parent_ref = if best.parent == u32::MAX { None } else { Some(nodes[best.parent as usize].poly) };
        let poly = &mesh.polys[best.poly as usize];
        for &nb in &poly.neis {
            if nb == WALL || Some(nb) == parent_ref || !mesh.polys[nb as usize].enabled {
                continue;
            }
            let ni = match index.get(&nb) {
                Some(&i) => i,
                None => {
                    if nodes.len() >= MAX_NODES {
                        out_of_nodes = true;
                        continue;
                    }
                    let (l, r) = portal(mesh, best.poly, nb).expect("a neighbour shares an edge");
                    nodes.push(Node {
                        poly: nb,
                        pos: (l + r) * 0.5,
                        cost: 0.0,
                        total: 0.0,
                        parent: u32::MAX,
                        open: false,
                        closed: false,
                    });
                    let i = nodes.len() as u32 - 1;
                    index.insert(nb, i);
                    i
                }
            };
            let npos = nodes[ni as usize].pos;
            let (cost, heuristic) = if nb == end_ref {
                (best.cost + (best.pos - npos).length() + (npos - end).length(), 0.0)
            } else {
                (best.cost + (best.pos - npos).length(), (npos - end).length() * H_SCALE)
            };
            let total = cost + heuristic;
            let n = nodes[ni as usize];
            if (n.open || n.closed) && total >= n.total {
                continue;
            }
            let was_open = n.open;
            let node = &mut nodes[ni as usize];
            node.parent = b;
            node.closed = false;
            node.cost = cost;
            node.total = total;
            if was_open {
                queue.modify(&nodes, ni);
            } else {
                nodes[ni as usize].open = true;
                queue.push(&nodes, ni);
            }
            if heuristic < last_best_cost {
                last_best_cost = heuristic;
                last_best = ni;
            }
        }
    }
    let mut path = Vec::new();
    let mut n = last_best;
    while n != u32::MAX {
        path.push(nodes[n as usize].poly);
        n = nodes[n as usize].parent;
    }
    path.reverse();
    let mut status = if nodes[last_best as usize].poly == end_ref { PathStatus::Success } else { PathStatus::Partial };
    if path.len() > MAX_PATH {
        status = PathStatus::BufferTooSmall;
    }
    if out_of_nodes && status == PathStatus::Success {
        status = PathStatus::OutOfNodes;
    }
    (path, status)
}

/// Detour's `dtVequal`: closer than 1/16384 m.
fn vequal(a: Vec3, b: Vec3) -> bool {
    const T: f32 = 1.0 / 16384.0;
    a.distance_squared(b) < T * T
}

/// Detour's `findStraightPath` (no options): the funnel through the corridor from `start` to `end`,
/// each clamped onto its end polygon's boundary only when outside it (so it keeps its own height).
pub fn straight_path(mesh: &PolyMesh, start: Vec3, end: Vec3, path: &[u32]) -> (Vec<Vec3>, PathStatus) {
    let mut pts: Vec<Vec3> = Vec::new();
    // `appendVertex`: returns false when the path is complete or full.
    let append = |pts: &mut Vec<Vec3>, p: Vec3| -> Option<PathStatus> {
        if pts.last().is_some_and(|l| vequal(*l, p)) {
            return None;
        }
        pts.push(p);
        (pts.len() >= MAX_PATH).then_some(PathStatus::BufferTooSmall)
    };
    let closest_start = mesh.closest_point_on_poly_boundary(path[0], start);
    let closest_end = mesh.closest_point_on_poly_boundary(*path.last().expect("a corridor"), end);
    if let Some(s) = append(&mut pts, closest_start) {
        return (pts, s);
    }
    if path.len() > 1 {
        let (mut apex, mut pleft, mut pright) = (closest_start, closest_start, closest_start);
        let (mut left_i, mut right_i) = (0usize, 0usize);
        let mut i = 0usize;
        while i < path.len() {
            let (left, right);
            if i + 1 < path.len() {
                match portal(mesh, path[i], path[i + 1]) {
                    Some((l, r)) => (left, right) = (l, r),
                    None => {
                        let ce = mesh.closest_point_on_poly_boundary(path[i], end);
                        let _ = append(&mut pts, ce);
                        return (pts, PathStatus::Partial);
                    }
                }
                // Starting really close to the first portal: advance.
                if i == 0 && dist_pt_seg_sqr_2d(apex, left, right).0 < 0.001 * 0.001 {
                    i += 1;
                    continue;
                }
            } else {
                (left, right) = (closest_end, closest_end);
            }
            // Right vertex.
            if tri_area_2d(apex, pright, right) <= 0.0 {
                if vequal(apex, pright) || tri_area_2d(apex, pleft, right) > 0.0 {
                    pright = right;
                    right_i = i;
                } else {
                    apex = pleft;
                    let apex_i = left_i;
                    if let Some(s) = append(&mut pts, apex) {
                        return (pts, s);
                    }
                    (pleft, pright) = (apex, apex);
                    (left_i, right_i) = (apex_i, apex_i);
                    i = apex_i + 1;
                    continue;
                }
            }
            // Left vertex.
            if tri_area_2d(apex, pleft, left) >= 0.0 {
                if vequal(apex, pleft) || tri_area_2d(apex, pright, left) < 0.0 {
                    pleft = left;
                    left_i = i;
                } else {
                    apex = pright;
                    let apex_i = right_i;
                    if let Some(s) = append(&mut pts, apex) {
                        return (pts, s);
                    }
                    (pleft, pright) = (apex, apex);
                    (left_i, right_i) = (apex_i, apex_i);
                    i = apex_i + 1;
                    continue;
                }
            }
            i += 1;
        }
    }
    match append(&mut pts, closest_end) {
        Some(s) => (pts, s),
        None => (pts, PathStatus::Success),
    }
}

/// Magnum's fuzzy vector equality habitat-sim uses for "start == end" (per component: equal, or
/// within 1e-5, or within 1e-5 relative).
fn fuzzy_equal(a: Vec3, b: Vec3) -> bool {
    (0..3).all(|k| {
        let (x, y) = (a[k], b[k]);
        let d = (x - y).abs();
        x == y || d < 1e-5 || (x != 0.0 && y != 0.0 && d / (x.abs() + y.abs()) < 1e-5)
    })
}

/// habitat-sim's `findPathInternal` between requested points `start` and `end` (each snapped
/// with `projectToPoly`): the straight path's points and its 3-D length, or `None` when either
/// point does not snap, the two lie on different islands, or Detour does not succeed.
pub fn geodesic(mesh: &PolyMesh, start: Vec3, end: Vec3) -> Option<(Vec<Vec3>, f32)> {
    let (sref, spos) = mesh.project(start)?;
    let (eref, epos) = mesh.project(end)?;
    geodesic_snapped(mesh, (start, sref, spos), (end, eref, epos))
}

/// [`geodesic`] with both ends already snapped: `(requested, polygon, snapped)`.
pub fn geodesic_snapped(mesh: &PolyMesh, s: (Vec3, u32, Vec3), e: (Vec3, u32, Vec3)) -> Option<(Vec<Vec3>, f32)> {
    if fuzzy_equal(s.2, e.2) {
        return Some((vec![s.2, e.2], 0.0));
    }
    if mesh.polys[s.1 as usize].island != mesh.polys[e.1 as usize].island {
        return None;
    }
    let (corridor, status) = find_path(mesh, s.1, e.1, s.2, e.2);
    if status != PathStatus::Success {
        return None;
    }
    let (pts, status) = straight_path(mesh, s.0, e.0, &corridor);
    if status != PathStatus::Success {
        return None;
    }
    let len = pts.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    Some((pts, len))
}
