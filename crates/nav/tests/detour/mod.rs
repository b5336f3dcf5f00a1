//! The real Recast/Detour habitat-sim builds (C++, through `recastnavigation-sys` 1.0.3: Recast
//! 1.6.0), driven as habitat-sim's `PathFinder` drives it: `PathFinder::build`'s pipeline and
//! `dtNavMeshCreateParams`, a 2,048-node query, the WALK include filter, the island system,
//! `removeZeroAreaPolys`, `projectToPoly` (half-extents 2, 4, 2), `findPathInternal` and
//! `tryStep` written out over the Detour calls. The test oracle of the `habitat` fidelity.
#![allow(dead_code)]

pub mod compare;

use glam::Vec3;
use modnav_nav::NavSettings;
use recastnavigation_sys::*;
use std::collections::HashMap;

const WALK: u16 = 0x01;
const DISABLED: u16 = 0x04;

/// A Detour navmesh and query built with habitat-sim's settings.
pub struct Detour {
    mesh: *mut dtNavMesh,
    query: *mut dtNavMeshQuery,
    filter: dtQueryFilter,
    /// Island of each polygon index.
    island: Vec<u32>,
    /// The polygon mesh Recast built (cell units), for comparison.
    pub poly_verts: Vec<[u16; 3]>,
    /// Per polygon: vertex indices and neighbour indices (`None` = wall), as Recast wrote them.
    pub polys: Vec<(Vec<u16>, Vec<Option<u16>>)>,
    /// Recast's `bmin`, `cs`, `ch` of the polygon mesh.
    pub origin: (Vec3, f32, f32),
    /// Seconds Recast + Detour took to build.
    pub build_s: f64,
}

fn ok(s: dtStatus) -> bool {
    s & DT_SUCCESS != 0 && s & DT_FAILURE == 0
}

fn exactly_success(s: dtStatus) -> bool {
    s == DT_SUCCESS
}

impl Detour {
    /// `PathFinder::build` on `vertices`/`triangles` (bounds = box of every vertex).
    pub fn build(vertices: &[Vec3], triangles: &[[u32; 3]], s: &NavSettings) -> Self {
        let t0 = std::time::Instant::now();
        let verts: Vec<f32> = vertices.iter().flat_map(|v| v.to_array()).collect();
        let tris: Vec<i32> = triangles.iter().flatten().map(|&i| i as i32).collect();
        let (mut bmin, mut bmax) = ([f32::MAX; 3], [f32::MIN; 3]);
        for v in vertices {
            for k in 0..3 {
                bmin[k] = bmin[k].min(v[k]);
                bmax[k] = bmax[k].max(v[k]);
            }
        }
        let (cs, ch) = (s.cell_size, s.cell_height);
        let walkable_height = (s.agent_height / ch).ceil() as i32;
        let walkable_climb = (s.agent_max_climb / ch).floor() as i32;
        let walkable_radius = (s.agent_radius / cs).ceil() as i32;
        let max_edge_len = (s.edge_max_len / s.cell_size) as i32;
        let min_region_area = (s.region_min_size * s.region_min_size) as i32;
        let merge_region_area = (s.region_merge_size * s.region_merge_size) as i32;
        let nvp = s.verts_per_poly as i32;
        let detail_dist = if s.detail_sample_dist < 0.9 { 0.0 } else { cs * s.detail_sample_dist };
        let detail_err = ch * s.detail_sample_max_error;
        // rcCalcGridSize
        let width = ((bmax[0] - bmin[0]) / cs + 0.5) as i32;
        let height = ((bmax[2] - bmin[2]) / cs + 0.5) as i32;
        unsafe {
            let ctx = CreateContext(false);
            let solid = rcAllocHeightfield();
            assert!(rcCreateHeightfield(ctx, solid, width, height, bmin.as_ptr(), bmax.as_ptr(), cs, ch));
            let mut areas = vec![0u8; triangles.len()];
            rcMarkWalkableTriangles(
                ctx,
                s.agent_max_slope,
                verts.as_ptr(),
                vertices.len() as i32,
                tris.as_ptr(),
                triangles.len() as i32,
                areas.as_mut_ptr(),
            );
            assert!(rcRasterizeTriangles(
                ctx,
                verts.as_ptr(),
                vertices.len() as i32,
                tris.as_ptr(),
                areas.as_ptr(),
                triangles.len() as i32,
                solid,
                walkable_climb
            ));
            if s.filter_low_hanging_obstacles {
                rcFilterLowHangingWalkableObstacles(ctx, walkable_climb, solid);
            }
            if s.filter_ledge_spans {
                rcFilterLedgeSpans(ctx, walkable_height, walkable_climb, solid);
            }
            if s.filter_walkable_low_height_spans {
                rcFilterWalkableLowHeightSpans(ctx, walkable_height, solid);
            }
            let chf = rcAllocCompactHeightfield();
            assert!(rcBuildCompactHeightfield(ctx, walkable_height, walkable_climb, solid, chf));
            assert!(rcErodeWalkableArea(ctx, walkable_radius, chf));
            assert!(rcBuildDistanceField(ctx, chf));
            assert!(rcBuildRegions(ctx, chf, 0, min_region_area, merge_region_area));
            let cset = rcAllocContourSet();
            assert!(rcBuildContours(
                ctx,
                chf,
                s.edge_max_error,
                max_edge_len,
                cset,
                rcBuildContoursFlags_RC_CONTOUR_TESS_WALL_EDGES as i32
            ));
            let pmesh = rcAllocPolyMesh();
            assert!(rcBuildPolyMesh(ctx, cset, nvp, pmesh));
            let dmesh = rcAllocPolyMeshDetail();
            assert!(rcBuildPolyMeshDetail(ctx, pmesh, chf, detail_dist, detail_err, dmesh));
            let pm = &mut *pmesh;
            for i in 0..pm.npolys as usize {
                // RC_WALKABLE_AREA (63) → POLYAREA_GROUND (0), flags WALK.
                if *pm.areas.add(i) == 63 {
                    *pm.areas.add(i) = 0;
                }
                if *pm.areas.add(i) == 0 {
                    *pm.flags.add(i) = WALK;
                }
            }
            // The polygon mesh in cell units, for comparisons.
            let poly_verts: Vec<[u16; 3]> = (0..pm.nverts as usize)
                .map(|i| [*pm.verts.add(i * 3), *pm.verts.add(i * 3 + 1), *pm.verts.add(i * 3 + 2)])
                .collect();
            let n = pm.nvp as usize;
            let polys: Vec<(Vec<u16>, Vec<Option<u16>>)> = (0..pm.npolys as usize)
                .map(|i| {
                    let p = std::slice::from_raw_parts(pm.polys.add(i * 2 * n), 2 * n);
                    let nv = p[..n].iter().take_while(|&&v| v != 0xffff).count();
                    let neis = p[n..n + nv].iter().map(|&x| (x != 0xffff && x & 0x8000 == 0).then_some(x)).collect();
                    (p[..nv].to_vec(), neis)
                })
                .collect();
            let origin = (Vec3::from(pm.bmin), pm.cs, pm.ch);
            let dm = &*dmesh;
            let mut params: dtNavMeshCreateParams = std::mem::zeroed();
            params.verts = pm.verts;
            params.vertCount = pm.nverts;
            params.polys = pm.polys;
            params.polyAreas = pm.areas;
            params.polyFlags = pm.flags;
            params.polyCount = pm.npolys;
            params.nvp = pm.nvp;
            params.detailMeshes = dm.meshes;
            params.detailVerts = dm.verts;
            params.detailVertsCount = dm.nverts;
            params.detailTris = dm.tris;
            params.detailTriCount = dm.ntris;
            params.walkableHeight = s.agent_height;
            params.walkableRadius = s.agent_radius;
            params.walkableClimb = s.agent_max_climb;
            params.bmin = pm.bmin;
            params.bmax = pm.bmax;
            params.cs = cs;
            params.ch = ch;
            params.buildBvTree = true;
            let (mut data, mut size) = (std::ptr::null_mut(), 0i32);
            assert!(dtCreateNavMeshData(&mut params, &mut data, &mut size), "dtCreateNavMeshData");
            let mesh = dtAllocNavMesh();
            assert!(ok((*mesh).init1(data, size, dtTileFlags_DT_TILE_FREE_DATA as i32)));
            let query = dtAllocNavMeshQuery();
            assert!(ok((*query).init(mesh, 2048)));
            rcFreePolyMeshDetail(dmesh);
            rcFreePolyMesh(pmesh);
            rcFreeContourSet(cset);
            rcFreeCompactHeightfield(chf);
            rcFreeHeightField(solid);
            DeleteContext(ctx);
            let mut filter = dtQueryFilter::new();
            filter.m_includeFlags = WALK;
            filter.m_excludeFlags = 0;
            let mut d = Detour { mesh, query, filter, island: Vec::new(), poly_verts, polys, origin, build_s: 0.0 };
            d.islands_and_zero_area();
            d.build_s = t0.elapsed().as_secs_f64();
            d
        }
    }

    fn tile(&self) -> &dtMeshTile {
        unsafe { &*(*self.mesh).getTile(0) }
    }

    fn base(&self) -> dtPolyRef {
        unsafe { (*self.mesh).getPolyRefBase((*self.mesh).getTile(0)) }
    }

    fn poly_count(&self) -> usize {
        unsafe { (*self.tile().header).polyCount as usize }
    }

    fn poly(&self, i: usize) -> &dtPoly {
        unsafe { &*self.tile().polys.add(i) }
    }

    fn vert(&self, i: usize) -> Vec3 {
        unsafe {
            let v = self.tile().verts.add(i * 3);
            Vec3::new(*v, *v.add(1), *v.add(2))
        }
    }

    /// The polygon's vertices (world).
    pub fn poly_verts_world(&self, i: usize) -> Vec<Vec3> {
        let p = self.poly(i);
        (0..p.vertCount as usize).map(|k| self.vert(p.verts[k] as usize)).collect()
    }

    /// Linked neighbour polygon indices of polygon `i`.
    fn links(&self, i: usize) -> Vec<usize> {
        let t = self.tile();
        let mut out = Vec::new();
        let mut k = self.poly(i).firstLink;
        while k != DT_NULL_LINK {
            let l = unsafe { &*t.links.add(k as usize) };
            if l.ref_ != 0 {
                out.push((l.ref_ - self.base()) as usize);
            }
            k = l.next;
        }
        out
    }

    /// The detail triangles of polygon `i` (world), as Detour resolves them.
    pub fn detail_tris(&self, i: usize) -> Vec<[Vec3; 3]> {
        let t = self.tile();
        let p = self.poly(i);
        let pd = unsafe { &*t.detailMeshes.add(i) };
        (0..pd.triCount as usize)
            .map(|k| {
                let tri = unsafe { std::slice::from_raw_parts(t.detailTris.add((pd.triBase as usize + k) * 4), 4) };
                [0, 1, 2].map(|j| {
                    let v = tri[j] as usize;
                    if v < p.vertCount as usize {
                        self.vert(p.verts[v] as usize)
                    } else {
                        let d = (pd.vertBase as usize + v - p.vertCount as usize) * 3;
                        unsafe {
                            Vec3::new(*t.detailVerts.add(d), *t.detailVerts.add(d + 1), *t.detailVerts.add(d + 2))
                        }
                    }
                })
            })
            .collect()
    }

    /// habitat-sim's `IslandSystem` (seeds in polygon order, flood over links that pass the
    /// filter), then `removeZeroAreaPolys` (3-D detail area < 1e-5 → DISABLED).
    fn islands_and_zero_area(&mut self) {
        let n = self.poly_count();
        let mut island = vec![u32::MAX; n];
        let mut next = 0;
        for seed in 0..n {
            if island[seed] != u32::MAX {
                continue;
            }
            island[seed] = next;
            let mut stack = vec![seed];
            while let Some(p) = stack.pop() {
                for q in self.links(p) {
                    if island[q] == u32::MAX && self.poly(q).flags & WALK != 0 {
                        island[q] = next;
                        stack.push(q);
                    }
                }
            }
            next += 1;
        }
        self.island = island;
        for i in 0..n {
            let area: f32 = self.detail_tris(i).iter().map(|t| 0.5 * (t[1] - t[0]).cross(t[2] - t[1]).length()).sum();
            if area < 1e-5 {
                unsafe { (*self.mesh).setPolyFlags(self.base() | i as dtPolyRef, DISABLED) };
            }
        }
    }

    fn enabled(&self, i: usize) -> bool {
        self.poly(i).flags & WALK != 0
    }

    /// Number of islands.
    pub fn num_islands(&self) -> usize {
        self.island.iter().copied().max().map_or(0, |m| m as usize + 1)
    }

    /// Plan (xz) area of each island, over the enabled polygons.
    pub fn island_plan_areas(&self) -> Vec<f32> {
        let mut a = vec![0f32; self.num_islands()];
        for i in 0..self.poly_count() {
            if self.enabled(i) {
                let v = self.poly_verts_world(i);
                let area: f32 = (1..v.len() - 1)
                    .map(|k| {
                        let (p, q, r) = (v[0], v[k], v[k + 1]);
                        ((q.x - p.x) * (r.z - p.z) - (r.x - p.x) * (q.z - p.z)).abs() * 0.5
                    })
                    .sum();
                a[self.island[i] as usize] += area;
            }
        }
        a
    }

    /// Walkable plan area.
    pub fn plan_area(&self) -> f32 {
        self.island_plan_areas().iter().sum()
    }

    /// habitat-sim's `projectToPoly`: `findNearestPoly` with half-extents (2, 4, 2).
    pub fn project(&self, p: Vec3) -> Option<(dtPolyRef, Vec3)> {
        let (mut r, mut q) = (0 as dtPolyRef, [f32::NAN; 3]);
        let st = unsafe {
            (*self.query).findNearestPoly(
                p.to_array().as_ptr(),
                [2.0f32, 4.0, 2.0].as_ptr(),
                &self.filter,
                &mut r,
                q.as_mut_ptr(),
            )
        };
        (ok(st) && r != 0).then(|| (r, Vec3::from(q)))
    }

    fn island_of_ref(&self, r: dtPolyRef) -> u32 {
        self.island[(r - self.base()) as usize]
    }

    /// The island of the polygon `p` snaps to.
    pub fn island_of(&self, p: Vec3) -> Option<u32> {
        self.project(p).map(|(r, _)| self.island_of_ref(r))
    }

    /// habitat-sim's `findPathInternal` between requested points: the straight path and its 3-D
    /// length; `None` when either does not snap, the islands differ or Detour does not succeed.
    pub fn geodesic(&self, a: Vec3, b: Vec3) -> Option<(Vec<Vec3>, f32)> {
        let (sr, sp) = self.project(a)?;
        let (er, ep) = self.project(b)?;
        let fuzzy = (0..3).all(|k| {
            let (x, y) = (sp[k], ep[k]);
            x == y || (x - y).abs() < 1e-5 || (x != 0.0 && y != 0.0 && (x - y).abs() / (x.abs() + y.abs()) < 1e-5)
        });
        if fuzzy {
            return Some((vec![sp, ep], 0.0));
        }
        if self.island_of_ref(sr) != self.island_of_ref(er) {
            return None;
        }
        let mut path = vec![0 as dtPolyRef; 256];
        let mut n = 0i32;
        let st = unsafe {
            (*self.query).findPath(
                sr,
                er,
                sp.to_array().as_ptr(),
                ep.to_array().as_ptr(),
                &self.filter,
                path.as_mut_ptr(),
                &mut n,
                256,
            )
        };
        if !exactly_success(st) {
            return None;
        }
        let mut pts = vec![0f32; 256 * 3];
        let (mut flags, mut refs) = (vec![0u8; 256], vec![0 as dtPolyRef; 256]);
        let mut np = 0i32;
        let st = unsafe {
            (*self.query).findStraightPath(
                a.to_array().as_ptr(),
                b.to_array().as_ptr(),
                path.as_ptr(),
                n,
                pts.as_mut_ptr(),
                flags.as_mut_ptr(),
                refs.as_mut_ptr(),
                &mut np,
                256,
                0,
            )
        };
        if !exactly_success(st) {
            return None;
        }
        let pts: Vec<Vec3> = (0..np as usize).map(|i| Vec3::new(pts[i * 3], pts[i * 3 + 1], pts[i * 3 + 2])).collect();
        let len = pts.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        Some((pts, len))
    }

    /// habitat-sim's `tryStep(start, end, allow_sliding)` over Detour.
    pub fn try_step(&self, start: Vec3, end: Vec3, sliding: bool) -> Vec3 {
        let (Some((sr, ps)), Some((er, _))) = (self.project(start), self.project(end)) else { return start };
        if self.island_of_ref(sr) != self.island_of_ref(er) {
            return start;
        }
        let mut end_point = [0f32; 3];
        let mut polys = vec![0 as dtPolyRef; 256];
        let mut n = 0i32;
        unsafe {
            (*self.query).moveAlongSurface(
                sr,
                ps.to_array().as_ptr(),
                end.to_array().as_ptr(),
                &self.filter,
                end_point.as_mut_ptr(),
                polys.as_mut_ptr(),
                &mut n,
                256,
            )
        };
        if n == 0 {
            return start;
        }
        let mut endp = Vec3::from(end_point);
        if !sliding {
            let mut best: Option<(f32, Vec3)> = None;
            for &r in &polys[..n as usize] {
                let i = (r - self.base()) as usize;
                let p = self.poly(i);
                let nv = p.vertCount as usize;
                for j in 0..nv {
                    if p.neis[j] != 0 {
                        continue;
                    }
                    let vj = self.vert(p.verts[j] as usize);
                    let vi = self.vert(p.verts[(j + 1) % nv] as usize);
                    // Detour's dtIntersectSegSeg2D (not exported by the bindings): the xz crossing
                    // parameters of the edge (s) and the move (t).
                    let perp = |a: (f32, f32), b: (f32, f32)| a.0 * b.1 - a.1 * b.0;
                    let u = (vi.x - vj.x, vi.z - vj.z);
                    let v = (end.x - ps.x, end.z - ps.z);
                    let w = (vj.x - ps.x, vj.z - ps.z);
                    let den = perp(u, v);
                    let (hit, s, t) =
                        if den.abs() < 1e-6 { (false, 0.0, 0.0) } else { (true, perp(v, w) / den, perp(u, w) / den) };
                    if hit && (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&s) {
                        let q = vj.lerp(vi, s);
                        let d = (q.x - end.x).powi(2) + (q.z - end.z).powi(2);
                        if best.is_none_or(|(bd, _)| d < bd) {
                            best = Some((d, q));
                        }
                    }
                }
            }
            if let Some((_, q)) = best {
                endp = q;
            }
        }
        let last = polys[n as usize - 1];
        let mut h = endp.y;
        unsafe { (*self.query).getPolyHeight(last, endp.to_array().as_ptr(), &mut h) };
        endp.y = h;
        if self.project(endp).is_none_or(|(r, _)| self.island_of_ref(r) != self.island_of_ref(sr)) {
            let v = self.poly_verts_world((last - self.base()) as usize);
            let c = v.iter().copied().sum::<Vec3>() / v.len() as f32;
            endp += 1e-4 * (c - endp).normalize_or_zero();
        }
        endp
    }
}

impl Drop for Detour {
    fn drop(&mut self) {
        unsafe {
            dtFreeNavMeshQuery(self.query);
            dtFreeNavMesh(self.mesh);
        }
    }
}

/// Index of every world vertex of a polygon mesh, for set comparisons.
pub fn vertex_key(v: Vec3) -> (i64, i64, i64) {
    ((v.x * 1e4).round() as i64, (v.y * 1e4).round() as i64, (v.z * 1e4).round() as i64)
}

/// `HashMap` of polygons keyed by their sorted vertex keys (world), value = (index, neighbours).
pub fn poly_keys(polys: impl Iterator<Item = Vec<Vec3>>) -> HashMap<Vec<(i64, i64, i64)>, usize> {
    polys
        .enumerate()
        .map(|(i, v)| {
            let mut k: Vec<_> = v.iter().map(|p| vertex_key(*p)).collect();
            k.sort();
            (k, i)
        })
        .collect()
}
