//! The Recast oracle of the `recast_oracle` test (the `physical` fidelity against Recast): Recast (the
//! `rerecast` port of the builder habitat-sim uses) with habitat-sim's settings derivation,
//! `polyanya` for exact any-angle paths over its polygons, and a physical check with the agent's
//! cylinder (parry3d).
#![allow(dead_code)]

use glam::{UVec3, Vec2, Vec3, Vec3A};
use modnav_core::Rng;
use modnav_nav::{NavSettings, Navigator};
use rerecast::{AreaType, DetailNavmesh, HeightfieldBuilder, PolygonNavmesh, TriMesh};

/// Recast's pipeline with habitat-sim's settings derivation (`PathFinder.cpp::build`): single tile,
/// watershed regions.
pub fn recast(vertices: &[Vec3], triangles: &[[u32; 3]], s: &NavSettings) -> (PolygonNavmesh, DetailNavmesh) {
    let mut tm = TriMesh {
        vertices: vertices.iter().map(|v| Vec3A::from(*v)).collect(),
        indices: triangles.iter().map(|t| UVec3::from_array(*t)).collect(),
        area_types: vec![AreaType::NOT_WALKABLE; triangles.len()],
    };
    tm.mark_walkable_triangles(s.agent_max_slope.to_radians());
    let aabb = tm.compute_aabb().unwrap();
    let cfg = modnav_nav::habitat::build::recast_config(s, aabb);
    let (cs, ch) = (cfg.cell_size, cfg.cell_height);
    let mut hf = HeightfieldBuilder { aabb, cell_size: cs, cell_height: ch }.build().unwrap();
    hf.rasterize_triangles(&tm, cfg.walkable_climb).unwrap();
    hf.filter_low_hanging_walkable_obstacles(cfg.walkable_climb);
    hf.filter_ledge_spans(cfg.walkable_height, cfg.walkable_climb);
    hf.filter_walkable_low_height_spans(cfg.walkable_height);
    let mut chf = hf.into_compact(cfg.walkable_height, cfg.walkable_climb).unwrap();
    chf.erode_walkable_area(cfg.walkable_radius);
    chf.build_distance_field();
    chf.build_regions(cfg.border_size, cfg.min_region_area, cfg.merge_region_area).unwrap();
    let contours = chf.build_contours(cfg.max_simplification_error, cfg.max_edge_len, cfg.contour_flags);
    let poly = contours.into_polygon_mesh(cfg.max_vertices_per_polygon).unwrap();
    let detail = DetailNavmesh::new(&poly, &chf, cfg.detail_sample_dist, cfg.detail_sample_max_error).unwrap();
    (poly, detail)
}

pub fn polygons_xz(p: &PolygonNavmesh) -> Vec<Vec<Vec2>> {
    p.polygons()
        .map(|poly| {
            poly.map(|i| {
                let v = p.vertices[i as usize];
                Vec2::new(p.aabb.min.x + v.x as f32 * p.cell_size, p.aabb.min.z + v.z as f32 * p.cell_size)
            })
            .collect()
        })
        .collect()
}

pub fn area(polys: &[Vec<Vec2>]) -> f32 {
    polys.iter().map(|q| (0..q.len()).map(|i| q[i].perp_dot(q[(i + 1) % q.len()])).sum::<f32>().abs() * 0.5).sum()
}

pub fn islands(p: &PolygonNavmesh) -> usize {
    let n = p.polygon_count();
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(p: &mut [usize], i: usize) -> usize {
        if p[i] != i {
            let r = find(p, p[i]);
            p[i] = r;
        }
        p[i]
    }
    for i in 0..n {
        for k in 0..p.max_vertices_per_polygon as usize {
            let j = p.polygon_neighbors[i * p.max_vertices_per_polygon as usize + k];
            if (j as usize) < n {
                let (a, b) = (find(&mut parent, i), find(&mut parent, j as usize));
                parent[a] = b;
            }
        }
    }
    (0..n).filter(|&i| find(&mut parent, i) == i).count()
}

/// `n` random pairs on modnav's island 0, at least 1 m apart and inside Recast's polygons (points
/// within a cell of Recast's boundary may fall outside them), with modnav's geodesic and the
/// Recast+polyanya path length.
pub fn geodesic_pairs(ours: &Navigator, mesh: &polyanya::Mesh, seed: u64, n: usize) -> Vec<(Vec3, Vec3, f32, f32)> {
    geodesic_paths(ours, mesh, seed, n).into_iter().map(|(a, b, g, r, _)| (a, b, g, r)).collect()
}

/// As [`geodesic_pairs`], with Recast+polyanya's path (XZ polyline) as well.
pub fn geodesic_paths(
    ours: &Navigator,
    mesh: &polyanya::Mesh,
    seed: u64,
    n: usize,
) -> Vec<(Vec3, Vec3, f32, f32, Vec<Vec2>)> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let a = ours.random_navigable_point(&mut rng, Some(0)).unwrap();
        let b = ours.random_navigable_point(&mut rng, Some(0)).unwrap();
        let (a2, b2) = (Vec2::new(a.x, a.z), Vec2::new(b.x, b.z));
        if !mesh.point_in_mesh(a2) || !mesh.point_in_mesh(b2) || (a2 - b2).length() < 1.0 {
            continue;
        }
        let Some(path) = mesh.path(a2, b2) else { continue };
        let mut line = vec![a2];
        line.extend(path.path.iter().copied());
        out.push((a, b, ours.geodesic_distance(a, b), path.length, line));
    }
    out
}

/// An XZ polyline on the floor at height `y`.
pub fn flat(line: &[Vec2], y: f32) -> Vec<Vec3> {
    line.iter().map(|p| Vec3::new(p.x, y, p.y)).collect()
}

/// Does an agent-sized cylinder (radius shrunk by `slack`, lifted by the max climb so the floor
/// and steps do not count) standing at `p` (XZ, floor at `y`) touch the scene?
pub fn cylinder_hits(tm: &parry3d::shape::TriMesh, s: &NavSettings, p: Vec2, y: f32, slack: f32) -> bool {
    let half = (s.agent_height - s.agent_max_climb) / 2.0;
    let cyl = parry3d::shape::Cylinder::new(half, s.agent_radius - slack);
    let pose = parry3d::math::Pose::from_translation(glam::Vec3::new(p.x, y + s.agent_max_climb + half, p.y));
    parry3d::query::intersection_test(&parry3d::math::Pose::IDENTITY, tm, &pose, &cyl)
        .expect("parry3d tests a cylinder against a triangle mesh")
        .intersecting
}

/// Does the agent's cylinder touch the scene anywhere along the polyline (sampled every 2 cm, the
/// floor at each sample's height)?
pub fn path_hits(tm: &parry3d::shape::TriMesh, s: &NavSettings, line: &[Vec3], slack: f32) -> bool {
    line.windows(2).any(|w| {
        let steps = ((w[1] - w[0]).length() / 0.02).ceil().max(1.0) as usize;
        (0..=steps).any(|i| {
            let p = w[0].lerp(w[1], i as f32 / steps as f32);
            cylinder_hits(tm, s, Vec2::new(p.x, p.z), p.y, slack)
        })
    })
}
