//! Voxelisation of scene triangles into a column heightfield (Recast's `rcRasterizeTriangles`
//! idea, with float heights): every triangle is clipped to each XZ cell it covers and adds a solid
//! span `[ymin, ymax]` to that column; overlapping spans merge. The triangles of each tile of columns
//! are found with a parry3d BVH query on the scene's `TriMesh`, and tiles run in parallel.

use glam::Vec3;
use parry3d::bounding_volume::Aabb;
use parry3d::shape::TriMesh;
use rayon::prelude::*;

/// A solid span in one column.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Span {
    /// Bottom height.
    pub ymin: f32,
    /// Top height.
    pub ymax: f32,
    /// Whether the surface at the top is walkable (slope).
    pub walkable: bool,
}

/// The columns of a heightfield.
#[derive(Debug, Clone)]
pub struct Heightfield {
    /// World XZ of the corner of column (0, 0).
    pub origin: (f32, f32),
    /// Cell size.
    pub cs: f32,
    /// Columns along x.
    pub nx: usize,
    /// Columns along z.
    pub nz: usize,
    /// Lowest geometry height.
    pub ymin: f32,
    /// Merged spans per column (`z * nx + x`), sorted bottom-up.
    pub columns: Vec<Vec<Span>>,
}

const TILE: usize = 32;

/// Tolerance (metres) of the cell bounds when triangles are clipped to them. A wall face lying
/// exactly on a cell edge (an axis-aligned face at a multiple of the cell size) would otherwise be
/// lost to rounding in both cells; it goes to the cell behind it (opposite its normal, where the
/// solid is) and not to the open cell in front of it.
const EDGE: f32 = 1e-4;

/// How far to widen (positive) or narrow (negative) a cell's `(x_lo, x_hi, z_lo, z_hi)` bounds for a
/// triangle with unit normal `n`. Along an axis the face is perpendicular to: widened on the side
/// where the triangle's solid lies, narrowed on the side it faces. Along the other axes: narrowed
/// both ways, so that a face ending exactly on a cell edge leaves no zero-width sliver (which would
/// block the open cell beyond its end).
fn edge_tolerances(n: Vec3) -> (f32, f32, f32, f32) {
    let side = |c: f32| {
        if c < -0.5 {
            (EDGE, -EDGE)
        } else if c > 0.5 {
            (-EDGE, EDGE)
        } else {
            (-EDGE, -EDGE)
        }
    };
    let (x, z) = (side(n.x), side(n.z));
    (x.0, x.1, z.0, z.1)
}

fn clip(poly: &mut Vec<Vec3>, scratch: &mut Vec<Vec3>, axis: usize, bound: f32, keep_below: bool) {
    scratch.clear();
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        let (da, db) = if keep_below { (bound - a[axis], bound - b[axis]) } else { (a[axis] - bound, b[axis] - bound) };
        if da >= 0.0 {
            scratch.push(a);
        }
        if (da >= 0.0) != (db >= 0.0) {
            let t = da / (da - db);
            scratch.push(a + (b - a) * t);
        }
    }
    std::mem::swap(poly, scratch);
}

impl Heightfield {
    /// Rasterises `mesh` (with triangle `walkable` flags) into columns of `cs` metres.
    pub fn build(mesh: &TriMesh, walkable: &[bool], cs: f32, climb: f32) -> Self {
        let aabb = mesh.local_aabb();
        let origin = (aabb.mins.x - cs, aabb.mins.z - cs);
        let nx = (((aabb.maxs.x - origin.0) / cs).ceil() as usize + 1).max(1);
        let nz = (((aabb.maxs.z - origin.1) / cs).ceil() as usize + 1).max(1);
        let (tx, tz) = (nx.div_ceil(TILE), nz.div_ceil(TILE));
        let verts = mesh.vertices();
        let idx = mesh.indices();
        let tiles: Vec<(usize, Vec<Vec<Span>>)> = (0..tx * tz)
            .into_par_iter()
            .map(|t| {
                let (ti, tj) = (t % tx, t / tx);
                let (x0, z0) = (ti * TILE, tj * TILE);
                let (x1, z1) = ((x0 + TILE).min(nx), (z0 + TILE).min(nz));
                let (w, h) = (x1 - x0, z1 - z0);
                let mut cols: Vec<Vec<Span>> = vec![Vec::new(); w * h];
                let q = Aabb::new(
                    Vec3::new(origin.0 + x0 as f32 * cs, aabb.mins.y - 1.0, origin.1 + z0 as f32 * cs),
                    Vec3::new(origin.0 + x1 as f32 * cs, aabb.maxs.y + 1.0, origin.1 + z1 as f32 * cs),
                );
                let (mut poly, mut scratch, mut row) =
                    (Vec::with_capacity(9), Vec::with_capacity(9), Vec::with_capacity(9));
                for tri in mesh.bvh().intersect_aabb(&q) {
                    let [a, b, c] = idx[tri as usize].map(|i| verts[i as usize]);
                    let lo = a.min(b).min(c);
                    let hi = a.max(b).max(c);
                    let cx0 = (((lo.x - EDGE - origin.0) / cs).floor() as isize).max(x0 as isize) as usize;
                    let cx1 = (((hi.x + EDGE - origin.0) / cs).floor() as isize).min(x1 as isize - 1);
                    let cz0 = (((lo.z - EDGE - origin.1) / cs).floor() as isize).max(z0 as isize) as usize;
                    let cz1 = (((hi.z + EDGE - origin.1) / cs).floor() as isize).min(z1 as isize - 1);
                    if cx1 < cx0 as isize || cz1 < cz0 as isize {
                        continue;
                    }
                    let tol = edge_tolerances((b - a).cross(c - a).normalize_or_zero());
                    for cz in cz0..=cz1 as usize {
                        // Clip to the row's z slab once, then to each cell's x slab.
                        row.clear();
                        row.extend_from_slice(&[a, b, c]);
                        let zlo = origin.1 + cz as f32 * cs;
                        clip(&mut row, &mut scratch, 2, zlo - tol.2, false);
                        clip(&mut row, &mut scratch, 2, zlo + cs + tol.3, true);
                        if row.len() < 3 {
                            continue;
                        }
                        for cx in cx0..=cx1 as usize {
                            poly.clear();
                            poly.extend_from_slice(&row);
                            let xlo = origin.0 + cx as f32 * cs;
                            clip(&mut poly, &mut scratch, 0, xlo - tol.0, false);
                            clip(&mut poly, &mut scratch, 0, xlo + cs + tol.1, true);
                            if poly.len() < 3 {
                                continue;
                            }
                            let (ymin, ymax) =
                                poly.iter().fold((f32::MAX, f32::MIN), |(l, h), p| (l.min(p.y), h.max(p.y)));
                            cols[(cz - z0) * w + (cx - x0)].push(Span { ymin, ymax, walkable: walkable[tri as usize] });
                        }
                    }
                }
                for c in &mut cols {
                    merge(c, climb);
                }
                (t, cols)
            })
            .collect();
        let mut columns = vec![Vec::new(); nx * nz];
        for (t, cols) in tiles {
            let (ti, tj) = (t % tx, t / tx);
            let (x0, z0) = (ti * TILE, tj * TILE);
            let w = (x0 + TILE).min(nx) - x0;
            for (k, c) in cols.into_iter().enumerate() {
                columns[(z0 + k / w) * nx + x0 + k % w] = c;
            }
        }
        Heightfield { origin, cs, nx, nz, ymin: aabb.mins.y, columns }
    }

    /// World XZ centre of column `(x, z)`.
    pub fn center(&self, x: usize, z: usize) -> (f32, f32) {
        (self.origin.0 + (x as f32 + 0.5) * self.cs, self.origin.1 + (z as f32 + 0.5) * self.cs)
    }
}

/// Merges overlapping spans; the walkable flag follows the top surface (within `climb`, either walkable wins).
fn merge(spans: &mut Vec<Span>, climb: f32) {
    if spans.len() < 2 {
        return;
    }
    spans.sort_by(|a, b| a.ymin.total_cmp(&b.ymin));
    let mut out: Vec<Span> = Vec::with_capacity(spans.len());
    for s in spans.drain(..) {
        match out.last_mut() {
            Some(last) if s.ymin <= last.ymax + 1e-4 => {
                if (s.ymax - last.ymax).abs() <= climb {
                    last.walkable |= s.walkable;
                    if s.ymax > last.ymax {
                        last.ymax = s.ymax;
                    }
                } else if s.ymax > last.ymax {
                    last.ymax = s.ymax;
                    last.walkable = s.walkable;
                }
            }
            _ => out.push(s),
        }
    }
    *spans = out;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merging_keeps_the_top_surface_flag() {
        let mut v = vec![
            Span { ymin: 0.0, ymax: 0.0, walkable: true },
            Span { ymin: 0.0, ymax: 2.6, walkable: false },
            Span { ymin: 3.0, ymax: 3.0, walkable: true },
        ];
        merge(&mut v, 0.2);
        assert_eq!(
            v,
            vec![Span { ymin: 0.0, ymax: 2.6, walkable: false }, Span { ymin: 3.0, ymax: 3.0, walkable: true }]
        );
        let mut v =
            vec![Span { ymin: 0.71, ymax: 0.75, walkable: false }, Span { ymin: 0.75, ymax: 0.75, walkable: true }];
        merge(&mut v, 0.2);
        assert_eq!(v, vec![Span { ymin: 0.71, ymax: 0.75, walkable: true }]);
    }
}
