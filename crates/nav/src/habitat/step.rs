//! Steps as habitat-sim takes them: Detour's `moveAlongSurface` (sliding) and habitat-sim's
//! `PathFinder::tryStep` on top of it (the island check, the no-sliding stop at the wall crossing
//! nearest the target, the height from the detail mesh, the 0.1 mm nudge off infinitely thin
//! walls), and Detour's `findDistanceToWall`.

use super::mesh::{dist_pt_seg_sqr_2d, point_in_polygon, PolyMesh, WALL};
use glam::Vec3;

/// Detour's search stack and node pool sizes for `moveAlongSurface`.
const MAX_STACK: usize = 48;
const TINY_POOL: usize = 64;

/// Detour's `moveAlongSurface` from `start` (on polygon `start_ref`) towards `end`: the point
/// reachable over the surface nearest to `end` within the circle through both (Y not projected),
/// and the chain of polygons from `start_ref` to the one holding it.
pub fn move_along_surface(mesh: &PolyMesh, start_ref: u32, start: Vec3, end: Vec3) -> (Vec3, Vec<u32>) {
    // Detour's tiny node pool: (poly, parent node, closed), allocated on first encounter (also for
    // neighbours then skipped), at most 64; `stack` holds node indices in FIFO order.
    let mut nodes: Vec<(u32, u32, bool)> = Vec::new();
    let mut index: std::collections::HashMap<u32, u32> = std::collections::HashMap::new();
    let mut get_node = |nodes: &mut Vec<(u32, u32, bool)>, poly: u32| -> Option<u32> {
        if let Some(&i) = index.get(&poly) {
            return Some(i);
        }
        if nodes.len() >= TINY_POOL {
            return None;
        }
        nodes.push((poly, u32::MAX, false));
        index.insert(poly, nodes.len() as u32 - 1);
        Some(nodes.len() as u32 - 1)
    };
    let s0 = get_node(&mut nodes, start_ref).expect("an empty pool has room");
    nodes[s0 as usize].2 = true;
    let mut stack: std::collections::VecDeque<u32> = std::collections::VecDeque::from([s0]);
    let (mut best_pos, mut best_dist, mut best_node) = (start, f32::MAX, None);
    let search_pos = start.lerp(end, 0.5);
    let r = start.distance(end) / 2.0 + 0.001;
    let search_rad_sqr = r * r;
    while let Some(cur) = stack.pop_front() {
        let cur_ref = nodes[cur as usize].0;
        let verts = mesh.poly_verts(cur_ref);
        if point_in_polygon(end, &verts) {
            best_node = Some(cur);
            best_pos = end;
            break;
        }
        let poly = &mesh.polys[cur_ref as usize];
        let n = verts.len();
        let mut j = n - 1;
        for i in 0..n {
            let nb = poly.neis[j];
            let passable = nb != WALL && mesh.polys[nb as usize].enabled;
            let (vj, vi) = (verts[j], verts[i]);
            if !passable {
                // Wall edge: the nearest point to the target on it.
                let (d, t) = dist_pt_seg_sqr_2d(end, vj, vi);
                if d < best_dist {
                    best_pos = vj.lerp(vi, t);
                    best_dist = d;
                    best_node = Some(cur);
                }
            } else if let Some(ni) = get_node(&mut nodes, nb) {
                // Skip closed nodes and links too far from the search constraint.
                if !nodes[ni as usize].2
                    && dist_pt_seg_sqr_2d(search_pos, vj, vi).0 <= search_rad_sqr
                    && stack.len() < MAX_STACK
                {
                    nodes[ni as usize].1 = cur;
                    nodes[ni as usize].2 = true;
                    stack.push_back(ni);
                }
            }
            j = i;
        }
    }
    let mut visited = Vec::new();
    if let Some(mut n) = best_node {
        while n != u32::MAX {
            visited.push(nodes[n as usize].0);
            n = nodes[n as usize].1;
        }
        visited.reverse();
    }
    (best_pos, visited)
}

/// Detour's `dtIntersectSegSeg2D`: parameters `(s, t)` of the crossing of `a0–a1` and `b0–b1` in xz.
fn intersect_seg_seg_2d(a0: Vec3, a1: Vec3, b0: Vec3, b1: Vec3) -> Option<(f32, f32)> {
    let perp = |a: (f32, f32), b: (f32, f32)| a.0 * b.1 - a.1 * b.0;
    let u = (a1.x - a0.x, a1.z - a0.z);
    let v = (b1.x - b0.x, b1.z - b0.z);
    let w = (a0.x - b0.x, a0.z - b0.z);
    let d = perp(u, v);
    if d.abs() < 1e-6 {
        return None;
    }
    Some((perp(v, w) / d, perp(u, w) / d))
}

/// habitat-sim's `tryStep(start, end, allow_sliding)`.
pub fn try_step(mesh: &PolyMesh, start: Vec3, end: Vec3, sliding: bool) -> Vec3 {
    let (Some((start_ref, path_start)), Some((end_ref, _))) = (mesh.project(start), mesh.project(end)) else {
        return start;
    };
    let island = mesh.polys[start_ref as usize].island;
    if mesh.polys[end_ref as usize].island != island {
        return start;
    }
    let (mut end_point, polys) = move_along_surface(mesh, start_ref, path_start, end);
    let Some(&last) = polys.last() else { return start };
    if !sliding {
        // Where the movement (snapped start → end) first meets a wall edge of a visited polygon:
        // the crossing nearest the target.
        let mut best: Option<(f32, Vec3)> = None;
        for &p in &polys {
            let poly = &mesh.polys[p as usize];
            let nv = poly.verts.len();
            for j in 0..nv {
                if poly.neis[j] != WALL {
                    continue;
                }
                let vj = mesh.verts[poly.verts[j] as usize];
                let vi = mesh.verts[poly.verts[(j + 1) % nv] as usize];
                if let Some((s, t)) = intersect_seg_seg_2d(vj, vi, path_start, end) {
                    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s) {
                        let hit = vj.lerp(vi, s);
                        let d = (hit.x - end.x).powi(2) + (hit.z - end.z).powi(2);
                        if best.is_none_or(|(bd, _)| d < bd) {
                            best = Some((d, hit));
                        }
                    }
                }
            }
        }
        if let Some((_, hit)) = best {
            end_point = hit;
        }
    }
    if let Some(h) = mesh.poly_height(last, end_point) {
        end_point.y = h;
    }
    // Infinitely thin walls: nudge 0.1 mm towards the centre of the polygon the move ended in.
    if mesh.project(end_point).is_none_or(|(r, _)| mesh.polys[r as usize].island != island) {
        let v = mesh.poly_verts(last);
        let centre = v.iter().copied().sum::<Vec3>() / v.len() as f32;
        end_point += 1e-4 * (centre - end_point).normalize_or_zero();
    }
    end_point
}

/// Detour's `findDistanceToWall` from `pos` on polygon `start_ref` within `max_radius`: the xz
/// distance to the nearest wall edge reachable over the surface, `max_radius` when none is.
pub fn distance_to_wall(mesh: &PolyMesh, start_ref: u32, pos: Vec3, max_radius: f32) -> f32 {
    let mut radius_sqr = max_radius * max_radius;
    let mut seen = std::collections::HashSet::from([start_ref]);
    let mut queue = std::collections::VecDeque::from([start_ref]);
    while let Some(p) = queue.pop_front() {
        let verts = mesh.poly_verts(p);
        let poly = &mesh.polys[p as usize];
        let n = verts.len();
        let mut j = n - 1;
        for i in 0..n {
            let nb = poly.neis[j];
            let (d, _) = dist_pt_seg_sqr_2d(pos, verts[j], verts[i]);
            if nb == WALL || !mesh.polys[nb as usize].enabled {
                if d <= radius_sqr {
                    radius_sqr = d;
                }
            } else if d <= radius_sqr && seen.insert(nb) {
                queue.push_back(nb);
            }
            j = i;
        }
    }
    radius_sqr.sqrt()
}
