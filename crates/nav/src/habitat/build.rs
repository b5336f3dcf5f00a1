//! Building the `habitat` navmesh exactly as habitat-sim's `PathFinder::build` does: Recast's voxel
//! pipeline (through `rerecast`, a Rust port of Recast 1.6, the version habitat-sim builds) with
//! habitat-sim's derivation of the Recast config from NavMeshSettings, and Detour's conversion of
//! the result (polygon vertices at the top of their voxels, detail vertices as Detour keeps them).
//!
//! The config (`PathFinder.cpp`): bounds = the box of every input vertex; grid = box / cs rounded to
//! the nearest cell; `walkableHeight = ceil(agentHeight / ch)`, `walkableClimb = floor(maxClimb /
//! ch)`, `walkableRadius = ceil(radius / cs)` (whole cells); `maxEdgeLen = edgeMaxLen / cs`;
//! `maxSimplificationError = edgeMaxError` (cells); `minRegionArea = regionMinSize²`,
//! `mergeRegionArea = regionMergeSize²` (cells); detail sample distance `cs · detailSampleDist`
//! (0 below 0.9), max error `ch · detailSampleMaxError`; the three span filters as the settings
//! say; erosion by the radius; watershed regions; a single tile.

use super::mesh::{Poly, PolyMesh, WALL};
use super::voxel;
use crate::{NavError, NavSettings};
use glam::Vec3;
use rerecast::{Config, DetailNavmesh, HeightfieldBuilder, PolygonNavmesh};

/// The Recast config habitat-sim derives from `s` for input bounds `aabb`.
pub fn recast_config(s: &NavSettings, aabb: rerecast::Aabb3d) -> Config {
    let (cs, ch) = (s.cell_size, s.cell_height);
    Config {
        width: ((aabb.max.x - aabb.min.x) / cs + 0.5) as u16,
        height: ((aabb.max.z - aabb.min.z) / cs + 0.5) as u16,
        tile_size: 0,
        border_size: 0,
        cell_size: cs,
        cell_height: ch,
        aabb,
        walkable_slope_angle: s.agent_max_slope.to_radians(),
        walkable_height: (s.agent_height / ch).ceil() as u16,
        walkable_climb: (s.agent_max_climb / ch).floor() as u16,
        walkable_radius: (s.agent_radius / cs).ceil() as u16,
        max_edge_len: (s.edge_max_len / cs) as u16,
        max_simplification_error: s.edge_max_error,
        min_region_area: (s.region_min_size * s.region_min_size) as u16,
        merge_region_area: (s.region_merge_size * s.region_merge_size) as u16,
        max_vertices_per_polygon: s.verts_per_poly as u16,
        detail_sample_dist: if s.detail_sample_dist < 0.9 { 0.0 } else { cs * s.detail_sample_dist },
        detail_sample_max_error: ch * s.detail_sample_max_error,
        contour_flags: Default::default(),
        area_volumes: Vec::new(),
    }
}

fn err(stage: &str, e: impl std::fmt::Debug) -> NavError {
    NavError::NoSurface(format!("Recast {stage}: {e:?}"))
}

/// Recast's polygon and detail meshes of `vertices`/`triangles` with habitat-sim's settings.
pub fn recast(
    vertices: &[Vec3],
    triangles: &[[u32; 3]],
    s: &NavSettings,
) -> Result<(PolygonNavmesh, DetailNavmesh), NavError> {
    let areas = voxel::mark_walkable(vertices, triangles, s.agent_max_slope);
    let aabb = voxel::bounds(vertices).ok_or_else(|| NavError::NoSurface("no vertices".into()))?;
    let cfg = recast_config(s, aabb);
    let mut hf = HeightfieldBuilder { aabb, cell_size: cfg.cell_size, cell_height: cfg.cell_height }
        .build()
        .map_err(|e| err("heightfield", e))?;
    let (climb, height) = (cfg.walkable_climb as i32, cfg.walkable_height as i32);
    voxel::rasterize(&mut hf, vertices, triangles, &areas, climb);
    if s.filter_low_hanging_obstacles {
        voxel::filter_low_hanging(&mut hf, climb);
    }
    if s.filter_ledge_spans {
        voxel::filter_ledges(&mut hf, height, climb);
    }
    if s.filter_walkable_low_height_spans {
        voxel::filter_low_height(&mut hf, height);
    }
    let mut chf = hf.into_compact(cfg.walkable_height, cfg.walkable_climb).map_err(|e| err("compaction", e))?;
    chf.erode_walkable_area(cfg.walkable_radius);
    chf.build_distance_field();
    chf.build_regions(cfg.border_size, cfg.min_region_area, cfg.merge_region_area).map_err(|e| err("regions", e))?;
    let contours = chf.build_contours(cfg.max_simplification_error, cfg.max_edge_len, cfg.contour_flags);
    let poly = contours.into_polygon_mesh(cfg.max_vertices_per_polygon).map_err(|e| err("polygon mesh", e))?;
    let detail = DetailNavmesh::new(&poly, &chf, cfg.detail_sample_dist, cfg.detail_sample_max_error)
        .map_err(|e| err("detail mesh", e))?;
    Ok((poly, detail))
}

/// The `habitat` navmesh of a triangle soup.
pub fn build(vertices: &[Vec3], triangles: &[[u32; 3]], s: &NavSettings) -> Result<PolyMesh, NavError> {
    s.validate().map_err(|e| NavError::Settings(e.to_string()))?;
    if triangles.is_empty() {
        return Err(NavError::NoSurface("no usable triangles".into()));
    }
    if triangles.iter().flatten().any(|&i| i as usize >= vertices.len()) || vertices.iter().any(|v| !v.is_finite()) {
        return Err(NavError::NoSurface("triangle indices out of range or non-finite vertices".into()));
    }
    let (pm, dm) = recast(vertices, triangles, s)?;
    let bounds = vertices
        .iter()
        .fold((Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY)), |(a, b), v| (a.min(*v), b.max(*v)));
    let mesh = from_recast(&pm, &dm, s, bounds);
    if mesh.polys.is_empty() {
        return Err(NavError::NoSurface(format!(
            "no navigable polygon with agent height {} m, radius {} m, max climb {} m, max slope {}°",
            s.agent_height, s.agent_radius, s.agent_max_climb, s.agent_max_slope
        )));
    }
    Ok(mesh)
}

/// Detour's view of Recast's meshes (`dtCreateNavMeshData`): polygon vertices at
/// `bmin + (x·cs, y·ch, z·cs)`; per polygon its own vertices then the detail mesh's extra ones.
pub fn from_recast(pm: &PolygonNavmesh, dm: &DetailNavmesh, s: &NavSettings, bounds: (Vec3, Vec3)) -> PolyMesh {
    let (o, cs, ch) = (pm.aabb.min, pm.cell_size, pm.cell_height);
    let verts: Vec<Vec3> = pm
        .vertices
        .iter()
        .map(|v| Vec3::new(o.x + v.x as f32 * cs, o.y + v.y as f32 * ch, o.z + v.z as f32 * cs))
        .collect();
    let nvp = pm.max_vertices_per_polygon as usize;
    let mut polys = Vec::with_capacity(pm.polygon_count());
    for i in 0..pm.polygon_count() {
        let idx = &pm.polygons[i * nvp..(i + 1) * nvp];
        let nv = idx.iter().take_while(|&&v| v != PolygonNavmesh::NO_INDEX).count();
        let pverts: Vec<u32> = idx[..nv].iter().map(|&v| v as u32).collect();
        let neis: Vec<u32> = pm.polygon_neighbors[i * nvp..i * nvp + nv]
            .iter()
            .map(|&n| if n == PolygonNavmesh::NO_CONNECTION || n & 0x8000 != 0 { WALL } else { n as u32 })
            .collect();
        let mut detail_verts: Vec<Vec3> = pverts.iter().map(|&v| verts[v as usize]).collect();
        let mut detail = Vec::new();
        if let Some(sm) = dm.meshes.get(i) {
            let dv = &dm.vertices[sm.base_vertex_index as usize..][..sm.vertex_count as usize];
            detail_verts.extend(dv.iter().skip(nv).copied());
            for t in 0..sm.triangle_count as usize {
                let k = sm.base_triangle_index as usize + t;
                detail.push((dm.triangles[k], dm.triangle_flags[k]));
            }
        }
        if detail.is_empty() {
            // No detail mesh: a fan over the polygon's vertices (Detour does the same).
            for k in 1..nv.saturating_sub(1) {
                detail.push(([0, k as u8, k as u8 + 1], 0));
            }
        }
        polys.push(Poly::new(pverts, neis, detail_verts, detail));
    }
    PolyMesh::new(*s, verts, polys, bounds)
}
