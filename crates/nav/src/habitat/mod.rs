//! The `habitat` fidelity: the navmesh and queries of habitat-sim.
//!
//! * [`build`] — Recast's pipeline with habitat-sim's configuration (`PathFinder::build`).
//! * [`mesh`] — the polygon mesh as Detour holds it ([`PolyMesh`]), islands, point queries.
//! * [`path`] — geodesics: A* corridor and funnel (`findPath`, `findStraightPath`, `findPathInternal`).
//! * [`step`] — `moveAlongSurface`, habitat-sim's `tryStep`, `findDistanceToWall`.
//! * [`voxel`] — Recast 1.6's rasterisation and span filters (the Rust port follows a later Recast).
//!
//! The semantics followed, with habitat-sim's and Detour's source locations, are in
//! docs/navigation.md; the real Recast/Detour (`recastnavigation-sys`) checks them in the tests.

pub mod build;
pub mod mesh;
pub mod path;
pub mod step;
pub mod voxel;

pub use build::build;
pub use mesh::{Poly, PolyMesh};

use crate::query::Path;
use glam::Vec3;
use modnav_core::Rng;

/// The Detour path to the nearest of `goals` from `a` (habitat-sim's multi-goal search: the
/// shortest of the single-goal straight paths; goals are tried nearest first and skipped once
/// their straight-line distance, a lower bound of any path, cannot beat the best).
pub fn shortest_path_to_any(mesh: &PolyMesh, a: Vec3, goals: &[Vec3]) -> (Path, Option<usize>) {
    let none = (Path { points: Vec::new(), length: f32::INFINITY }, None);
    let Some((sref, spos)) = mesh.project(a) else { return none };
    let mut order: Vec<(f32, usize)> = goals.iter().enumerate().map(|(i, g)| ((*g - a).length(), i)).collect();
    order.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let mut best = none;
    for (bound, i) in order {
        if bound > best.0.length {
            break;
        }
        let Some((eref, epos)) = mesh.project(goals[i]) else { continue };
        if let Some((points, length)) = path::geodesic_snapped(mesh, (a, sref, spos), (goals[i], eref, epos)) {
            if length < best.0.length {
                best = (Path { points, length }, Some(i));
            }
        }
    }
    best
}

/// A seeded random point, uniform over the plan area of the enabled polygons (of `island` when
/// given), as Detour's `findRandomPoint` samples (polygon by area, then a point in it), at the
/// polygon's detail height.
pub fn random_point(mesh: &PolyMesh, rng: &mut Rng, island: Option<usize>) -> Option<Vec3> {
    let eligible: Vec<(u32, f32)> = (0..mesh.polys.len() as u32)
        .filter(|&p| {
            let q = &mesh.polys[p as usize];
            q.enabled && island.is_none_or(|i| q.island as usize == i)
        })
        .map(|p| (p, mesh.poly_plan_area(p)))
        .filter(|(_, a)| *a > 0.0)
        .collect();
    let total: f32 = eligible.iter().map(|e| e.1).sum();
    if total <= 0.0 {
        return None;
    }
    let mut u = rng.f32() * total;
    let mut chosen = eligible[eligible.len() - 1].0;
    for (p, a) in &eligible {
        if u < *a {
            chosen = *p;
            break;
        }
        u -= a;
    }
    let v = mesh.poly_verts(chosen);
    // A triangle of the fan by area, then a uniform point in it.
    let areas: Vec<f32> = (1..v.len() - 1).map(|i| mesh::tri_area_2d(v[0], v[i], v[i + 1]).abs()).collect();
    let sum: f32 = areas.iter().sum();
    let mut w = rng.f32() * sum;
    let mut k = areas.len() - 1;
    for (i, a) in areas.iter().enumerate() {
        if w < *a {
            k = i;
            break;
        }
        w -= a;
    }
    let (s, t) = (rng.f32(), rng.f32());
    let (a, b, c) = (v[0], v[k + 1], v[k + 2]);
    let sq = s.sqrt();
    let p = a * (1.0 - sq) + b * (sq * (1.0 - t)) + c * (sq * t);
    let (q, _) = mesh.closest_point_on_poly(chosen, p);
    Some(q)
}

/// Points of a `step` lattice (aligned with the input bounds) over every enabled polygon, at its
/// detail height, with their islands.
pub fn lattice_points(mesh: &PolyMesh, step: f32) -> Vec<(usize, Vec3)> {
    let o = mesh.bounds.0;
    let mut out = Vec::new();
    for (i, p) in mesh.polys.iter().enumerate() {
        if !p.enabled {
            continue;
        }
        let v = mesh.poly_verts(i as u32);
        let (x0, x1) = (((p.min.x - o.x) / step).floor() as i64, ((p.max.x - o.x) / step).ceil() as i64);
        let (z0, z1) = (((p.min.z - o.z) / step).floor() as i64, ((p.max.z - o.z) / step).ceil() as i64);
        for zi in z0..=z1 {
            for xi in x0..=x1 {
                let q = Vec3::new(o.x + (xi as f32 + 0.5) * step, p.max.y, o.z + (zi as f32 + 0.5) * step);
                if mesh::point_in_polygon(q, &v) {
                    if let Some(h) = mesh.poly_height(i as u32, q) {
                        out.push((p.island as usize, Vec3::new(q.x, h, q.z)));
                    }
                }
            }
        }
    }
    out
}
