//! The polygon navmesh habitat-sim queries, in Detour's terms: convex polygons (counter-clockwise
//! seen from above) with one neighbour or wall per edge, detail triangles for heights, islands,
//! and the point queries of `dtNavMesh` / `dtNavMeshQuery`: point in polygon, polygon height,
//! closest point on a polygon, nearest polygon.

use crate::settings::NavSettings;
use glam::Vec3;

/// No neighbour across an edge (a wall).
pub const WALL: u32 = u32::MAX;

/// One convex polygon.
#[derive(Debug, Clone, PartialEq)]
pub struct Poly {
    /// Vertex indices into [`PolyMesh::verts`], counter-clockwise seen from above (+Y).
    pub verts: Vec<u32>,
    /// Per edge `verts[j] → verts[j+1]`: the neighbour polygon, or [`WALL`].
    pub neis: Vec<u32>,
    /// Detail vertices (world): the polygon's own vertices first, then the detail mesh's extra ones.
    pub detail_verts: Vec<Vec3>,
    /// Detail triangles as indices into `detail_verts`, for heights; `flags` bit pairs mark edges on
    /// the polygon boundary (Detour's `DT_DETAIL_EDGE_BOUNDARY`), edge `k` (vertex k → k+1) in bits
    /// `2k..2k+2`.
    pub detail: Vec<([u8; 3], u8)>,
    /// Island (connected component), as habitat-sim numbers them.
    pub island: u32,
    /// Whether queries may use it (habitat-sim disables polygons of zero area).
    pub enabled: bool,
    /// Bounding box (world).
    pub min: Vec3,
    /// Bounding box (world).
    pub max: Vec3,
}

impl Poly {
    /// An enabled polygon of `verts` with its neighbours and detail mesh; [`PolyMesh::new`] sets
    /// its bounds and island.
    pub fn new(verts: Vec<u32>, neis: Vec<u32>, detail_verts: Vec<Vec3>, detail: Vec<([u8; 3], u8)>) -> Self {
        Self { verts, neis, detail_verts, detail, island: 0, enabled: true, min: Vec3::ZERO, max: Vec3::ZERO }
    }

    /// Detail triangle `i` (world).
    pub fn tri(&self, i: usize) -> [Vec3; 3] {
        self.detail[i].0.map(|k| self.detail_verts[k as usize])
    }
}

/// A polygon navmesh with habitat-sim's query semantics.
#[derive(Debug, Clone)]
pub struct PolyMesh {
    /// The settings it was built with.
    pub settings: NavSettings,
    /// Polygon vertices (world).
    pub verts: Vec<Vec3>,
    /// Polygons.
    pub polys: Vec<Poly>,
    /// Area of each island (3-D, over the detail triangles of its enabled polygons), m².
    pub island_areas: Vec<f32>,
    /// Bounds of the input triangles.
    pub bounds: (Vec3, Vec3),
    /// Uniform xz grid over the bounds listing the polygons overlapping each cell.
    grid: PolyGrid,
}

#[derive(Debug, Clone, Default)]
struct PolyGrid {
    origin: (f32, f32),
    cell: f32,
    nx: usize,
    nz: usize,
    /// `start[c]..start[c+1]` index `items`.
    start: Vec<u32>,
    items: Vec<u32>,
}

impl PolyGrid {
    fn new(polys: &[Poly], lo: Vec3, hi: Vec3) -> Self {
        let cell = 1.0f32;
        let nx = (((hi.x - lo.x) / cell).ceil() as usize).max(1);
        let nz = (((hi.z - lo.z) / cell).ceil() as usize).max(1);
        let mut g = PolyGrid { origin: (lo.x, lo.z), cell, nx, nz, start: vec![0; nx * nz + 1], items: Vec::new() };
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); nx * nz];
        for (i, p) in polys.iter().enumerate() {
            let (x0, z0, x1, z1) = g.range(p.min.x, p.min.z, p.max.x, p.max.z);
            for z in z0..=z1 {
                for x in x0..=x1 {
                    lists[z * nx + x].push(i as u32);
                }
            }
        }
        for (c, l) in lists.iter().enumerate() {
            g.start[c + 1] = g.start[c] + l.len() as u32;
        }
        g.items = lists.into_iter().flatten().collect();
        g
    }

    /// Clamped cell ranges covering `[x0, x1] × [z0, z1]`.
    fn range(&self, x0: f32, z0: f32, x1: f32, z1: f32) -> (usize, usize, usize, usize) {
        let cx = |x: f32| (((x - self.origin.0) / self.cell).floor().max(0.0) as usize).min(self.nx - 1);
        let cz = |z: f32| (((z - self.origin.1) / self.cell).floor().max(0.0) as usize).min(self.nz - 1);
        (cx(x0), cz(z0), cx(x1), cz(z1))
    }
}

/// Detour's `dtPointInPolygon`: the crossing test in xz (half-open: points on some edges are out).
pub fn point_in_polygon(p: Vec3, verts: &[Vec3]) -> bool {
    let mut c = false;
    let n = verts.len();
    let mut j = n - 1;
    for i in 0..n {
        let (vi, vj) = (verts[i], verts[j]);
        if ((vi.z > p.z) != (vj.z > p.z)) && (p.x < (vj.x - vi.x) * (p.z - vi.z) / (vj.z - vi.z) + vi.x) {
            c = !c;
        }
        j = i;
    }
    c
}

/// Squared xz distance from `p` to segment `a–b`, and the parameter of the nearest point
/// (Detour's `dtDistancePtSegSqr2D`).
pub fn dist_pt_seg_sqr_2d(p: Vec3, a: Vec3, b: Vec3) -> (f32, f32) {
    let (pqx, pqz) = (b.x - a.x, b.z - a.z);
    let (mut dx, mut dz) = (p.x - a.x, p.z - a.z);
    let d = pqx * pqx + pqz * pqz;
    let mut t = pqx * dx + pqz * dz;
    if d > 0.0 {
        t /= d;
    }
    t = t.clamp(0.0, 1.0);
    dx = a.x + t * pqx - p.x;
    dz = a.z + t * pqz - p.z;
    (dx * dx + dz * dz, t)
}

/// Twice the signed xz area of `a, b, c` as Detour's `dtTriArea2D` defines it (positive when
/// `c` lies to the right of `a → b` seen from above).
pub fn tri_area_2d(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (abx, abz) = (b.x - a.x, b.z - a.z);
    let (acx, acz) = (c.x - a.x, c.z - a.z);
    acx * abz - abx * acz
}

/// Detour's `dtClosestHeightPointTriangle`: the height of triangle `a b c` at `p`'s xz, when `p`
/// lies over it (edges inclusive).
pub fn height_on_triangle(p: Vec3, a: Vec3, b: Vec3, c: Vec3) -> Option<f32> {
    let (v0, v1, v2) = (c - a, b - a, p - a);
    let mut denom = v0.x * v1.z - v0.z * v1.x;
    if denom.abs() < 1e-6 {
        return None;
    }
    let mut u = v1.z * v2.x - v1.x * v2.z;
    let mut v = v0.x * v2.z - v0.z * v2.x;
    if denom < 0.0 {
        denom = -denom;
        u = -u;
        v = -v;
    }
    (u >= 0.0 && v >= 0.0 && (u + v) <= denom).then(|| a.y + (v0.y * u + v1.y * v) / denom)
}

impl PolyMesh {
    /// Assembles a mesh; islands are numbered as habitat-sim's `IslandSystem` does (seeds in polygon
    /// order, flood over links), then zero-area polygons are disabled (`removeZeroAreaPolys`).
    pub fn new(settings: NavSettings, verts: Vec<Vec3>, mut polys: Vec<Poly>, bounds: (Vec3, Vec3)) -> Self {
        for p in &mut polys {
            let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
            for &v in &p.verts {
                lo = lo.min(verts[v as usize]);
                hi = hi.max(verts[v as usize]);
            }
            for v in &p.detail_verts {
                lo = lo.min(*v);
                hi = hi.max(*v);
            }
            (p.min, p.max) = (lo, hi);
            p.island = u32::MAX;
        }
        let mut islands = 0u32;
        for seed in 0..polys.len() {
            if polys[seed].island != u32::MAX {
                continue;
            }
            let mut stack = vec![seed as u32];
            polys[seed].island = islands;
            while let Some(p) = stack.pop() {
                for k in 0..polys[p as usize].neis.len() {
                    let n = polys[p as usize].neis[k];
                    if n != WALL && polys[n as usize].island == u32::MAX {
                        polys[n as usize].island = islands;
                        stack.push(n);
                    }
                }
            }
            islands += 1;
        }
        let mut island_areas = vec![0f32; islands as usize];
        for p in &mut polys {
            let area: f32 = (0..p.detail.len())
                .map(|i| {
                    let t = p.tri(i);
                    0.5 * (t[1] - t[0]).cross(t[2] - t[1]).length()
                })
                .sum();
            p.enabled = area >= 1e-5;
            if p.enabled {
                island_areas[p.island as usize] += area;
            }
        }
        let grid = PolyGrid::new(&polys, bounds.0, bounds.1);
        Self { settings, verts, polys, island_areas, bounds, grid }
    }

    /// The world positions of polygon `p`'s vertices.
    pub fn poly_verts(&self, p: u32) -> Vec<Vec3> {
        self.polys[p as usize].verts.iter().map(|&v| self.verts[v as usize]).collect()
    }

    /// Detour's `getPolyHeight`: the detail-mesh height at `pos`'s xz when `pos` lies over polygon
    /// `p` (else `None`); over the polygon but on no detail triangle, the nearest boundary detail
    /// edge's height.
    pub fn poly_height(&self, p: u32, pos: Vec3) -> Option<f32> {
        if !point_in_polygon(pos, &self.poly_verts(p)) {
            return None;
        }
        let poly = &self.polys[p as usize];
        for i in 0..poly.detail.len() {
            let t = poly.tri(i);
            if let Some(h) = height_on_triangle(pos, t[0], t[1], t[2]) {
                return Some(h);
            }
        }
        Some(self.closest_on_detail_edges(p, pos, true).y)
    }

    /// Detour's `closestPointOnDetailEdges`: the point of the (boundary, when `only_boundary`)
    /// detail edges nearest to `pos` in xz, interpolated in 3-D.
    fn closest_on_detail_edges(&self, p: u32, pos: Vec3, only_boundary: bool) -> Vec3 {
        let poly = &self.polys[p as usize];
        let (mut dmin, mut best) = (f32::MAX, pos);
        for (i, (idx, flags)) in poly.detail.iter().enumerate() {
            if only_boundary && flags & 0b01_01_01 == 0 {
                continue;
            }
            let t = poly.tri(i);
            let mut j = 2;
            for k in 0..3 {
                let boundary = (flags >> (2 * j)) & 1 != 0;
                // Only boundary edges when asked; an inner edge is seen twice, once is enough.
                let skip = !boundary && (only_boundary || idx[j] < idx[k]);
                if !skip {
                    let (d, s) = dist_pt_seg_sqr_2d(pos, t[j], t[k]);
                    if d < dmin {
                        dmin = d;
                        best = t[j].lerp(t[k], s);
                    }
                }
                j = k;
            }
        }
        best
    }

    /// Detour's `closestPointOnPoly`: `pos` with the polygon's height when it lies over polygon
    /// `p` (`true`), else the nearest point of its detail edges (`false`).
    pub fn closest_point_on_poly(&self, p: u32, pos: Vec3) -> (Vec3, bool) {
        match self.poly_height(p, pos) {
            Some(h) => (Vec3::new(pos.x, h, pos.z), true),
            None => (self.closest_on_detail_edges(p, pos, false), false),
        }
    }

    /// Detour's `closestPointOnPolyBoundary`: `pos` itself when it lies over polygon `p` in xz,
    /// else the nearest point of the polygon's edges (polygon vertices, 3-D interpolation).
    pub fn closest_point_on_poly_boundary(&self, p: u32, pos: Vec3) -> Vec3 {
        let v = self.poly_verts(p);
        if point_in_polygon(pos, &v) {
            return pos;
        }
        let n = v.len();
        let (mut dmin, mut best) = (f32::MAX, pos);
        for i in 0..n {
            let (d, t) = dist_pt_seg_sqr_2d(pos, v[i], v[(i + 1) % n]);
            if d < dmin {
                dmin = d;
                best = v[i].lerp(v[(i + 1) % n], t);
            }
        }
        best
    }

    /// Enabled polygons whose bounds overlap the box `center ± half`.
    pub fn polys_in_box(&self, center: Vec3, half: Vec3) -> Vec<u32> {
        let (lo, hi) = (center - half, center + half);
        if hi.x < self.grid.origin.0 || hi.z < self.grid.origin.1 {
            return Vec::new();
        }
        let (x0, z0, x1, z1) = self.grid.range(lo.x, lo.z, hi.x, hi.z);
        let mut out = Vec::new();
        for z in z0..=z1 {
            for x in x0..=x1 {
                let c = z * self.grid.nx + x;
                for &p in &self.grid.items[self.grid.start[c] as usize..self.grid.start[c + 1] as usize] {
                    let q = &self.polys[p as usize];
                    if q.enabled && q.min.cmple(hi).all() && q.max.cmpge(lo).all() {
                        out.push(p);
                    }
                }
            }
        }
        out.sort_unstable();
        out.dedup();
        out
    }

    /// Detour's `findNearestPoly` with half-extents `half`: a polygon directly below or above
    /// `center` within the agent's climb scores 0 (`max(0, |dy| − climb)²`), others the squared
    /// 3-D distance to their nearest point; the strictly smallest score wins (polygon order breaks
    /// ties). Returns the polygon and the nearest point on it.
    pub fn find_nearest_poly(&self, center: Vec3, half: Vec3) -> Option<(u32, Vec3)> {
        let climb = self.settings.agent_max_climb;
        let mut best: Option<(u32, Vec3)> = None;
        let mut dmin = f32::MAX;
        for p in self.polys_in_box(center, half) {
            let (closest, over) = self.closest_point_on_poly(p, center);
            let diff = center - closest;
            let d = if over {
                let h = (diff.y.abs() - climb).max(0.0);
                h * h
            } else {
                diff.length_squared()
            };
            if d < dmin {
                dmin = d;
                best = Some((p, closest));
            }
        }
        best
    }

    /// habitat-sim's `projectToPoly`: [`PolyMesh::find_nearest_poly`] with half-extents (2, 4, 2).
    pub fn project(&self, p: Vec3) -> Option<(u32, Vec3)> {
        if !p.is_finite() {
            return None;
        }
        self.find_nearest_poly(p, Vec3::new(2.0, 4.0, 2.0))
    }

    /// The xz (plan) area of polygon `p`, m².
    pub fn poly_plan_area(&self, p: u32) -> f32 {
        let v = self.poly_verts(p);
        (1..v.len().saturating_sub(1)).map(|i| tri_area_2d(v[0], v[i], v[i + 1]).abs() * 0.5).sum()
    }

    /// Number of islands.
    pub fn num_islands(&self) -> usize {
        self.island_areas.len()
    }

    /// Walkable plan (xz) area of the enabled polygons, m².
    pub fn plan_area(&self) -> f32 {
        (0..self.polys.len() as u32).filter(|&p| self.polys[p as usize].enabled).map(|p| self.poly_plan_area(p)).sum()
    }

    /// Plan area per island, m².
    pub fn island_plan_areas(&self) -> Vec<f32> {
        let mut a = vec![0f32; self.num_islands()];
        for (i, p) in self.polys.iter().enumerate() {
            if p.enabled {
                a[p.island as usize] += self.poly_plan_area(i as u32);
            }
        }
        a
    }

    /// 3-D area of the enabled polygons (detail triangles), m².
    pub fn area_3d(&self) -> f32 {
        self.island_areas.iter().sum()
    }

    /// Approximate heap bytes.
    pub fn heap_bytes(&self) -> usize {
        self.verts.len() * 12
            + self
                .polys
                .iter()
                .map(|p| p.verts.len() * 8 + p.detail_verts.len() * 12 + p.detail.len() * 4 + 64)
                .sum::<usize>()
            + self.grid.items.len() * 4
            + self.grid.start.len() * 4
    }
}
