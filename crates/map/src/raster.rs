//! Raster primitives on [`BitGrid`]s: square dilation, erosion and closing, stamping, 8-connected
//! components, sector rasterisation and ray marching.

use crate::grid::{BitGrid, Cell, GridSpec};

/// Square dilation with a `k×k` kernel (`k` odd; even values are rounded up), separable.
pub fn dilate(src: &BitGrid, k: usize) -> BitGrid {
    let r = (k | 1) / 2;
    let (w, h) = (src.spec.width as usize, src.spec.height as usize);
    let mut tmp = vec![false; w * h];
    for y in 0..h {
        let row = &src.data[y * w..(y + 1) * w];
        // Running count over a sliding window.
        let mut count: usize = row[..r.min(w)].iter().map(|b| *b as usize).sum();
        for x in 0..w {
            if x + r < w {
                count += row[x + r] as usize;
            }
            if x > r {
                count -= row[x - r - 1] as usize;
            }
            tmp[y * w + x] = count > 0;
        }
    }
    let mut out = vec![false; w * h];
    for x in 0..w {
        let mut count = 0usize;
        for y in 0..(r.min(h)) {
            count += tmp[y * w + x] as usize;
        }
        for y in 0..h {
            if y + r < h {
                count += tmp[(y + r) * w + x] as usize;
            }
            if y > r {
                count -= tmp[(y - r - 1) * w + x] as usize;
            }
            out[y * w + x] = count > 0;
        }
    }
    BitGrid { spec: src.spec, data: out }
}

/// Square erosion with a `k×k` kernel (outside the grid counts as set, so borders do not erode).
pub fn erode(src: &BitGrid, k: usize) -> BitGrid {
    let inv = BitGrid { spec: src.spec, data: src.data.iter().map(|b| !b).collect() };
    let d = dilate(&inv, k);
    BitGrid { spec: src.spec, data: d.data.into_iter().map(|b| !b).collect() }
}

/// Morphological closing (dilation then erosion) with a `k×k` kernel.
pub fn close(src: &BitGrid, k: usize) -> BitGrid {
    erode(&dilate(src, k), k)
}

/// Sets the `k×k` block centred on `c` (clipped to the grid) to `value`; returns how many cells changed.
pub fn stamp(dst: &mut BitGrid, c: Cell, k: usize, value: bool) -> usize {
    let r = ((k | 1) / 2) as i32;
    let mut changed = 0;
    for dy in -r..=r {
        for dx in -r..=r {
            let n = Cell { ix: c.ix + dx, iy: c.iy + dy };
            if dst.get(n) == Some(!value) {
                dst.set(n, value);
                changed += 1;
            }
        }
    }
    changed
}

/// 8-connected components of the set cells: (label per cell, 0 = unset; number of components).
pub fn components(src: &BitGrid) -> (Vec<u32>, u32) {
    let spec = src.spec;
    let mut label = vec![0u32; spec.len()];
    let mut next = 0u32;
    let mut stack = Vec::new();
    for start in 0..spec.len() {
        if !src.data[start] || label[start] != 0 {
            continue;
        }
        next += 1;
        label[start] = next;
        stack.push(start);
        while let Some(i) = stack.pop() {
            let c = spec.cell_at(i);
            for (dx, dy) in NEIGHBOURS_8 {
                let n = Cell { ix: c.ix + dx, iy: c.iy + dy };
                if spec.contains(n) {
                    let j = spec.index(n);
                    if src.data[j] && label[j] == 0 {
                        label[j] = next;
                        stack.push(j);
                    }
                }
            }
        }
    }
    (label, next)
}

/// The 8 neighbour offsets.
pub const NEIGHBOURS_8: [(i32, i32); 8] = [(-1, -1), (0, -1), (1, -1), (-1, 0), (1, 0), (-1, 1), (0, 1), (1, 1)];

/// Cells whose centres lie within `radius` of `(x, y)` and within `±fov/2` of heading `yaw`.
pub fn sector_cells(spec: &GridSpec, x: f32, y: f32, yaw: f32, fov: f32, radius: f32) -> Vec<Cell> {
    let mut out = Vec::new();
    let n = (radius / spec.cell_m).ceil() as i32 + 1;
    let Some(c0) = spec.cell_of(x, y) else { return out };
    for dy in -n..=n {
        for dx in -n..=n {
            let c = Cell { ix: c0.ix + dx, iy: c0.iy + dy };
            if !spec.contains(c) {
                continue;
            }
            let (cx, cy) = spec.center(c);
            let (vx, vy) = (cx - x, cy - y);
            let d = (vx * vx + vy * vy).sqrt();
            if d > radius {
                continue;
            }
            let a = modnav_core::pose::wrap_angle(vy.atan2(vx) - yaw);
            if d < 1e-6 || a.abs() <= fov / 2.0 {
                out.push(c);
            }
        }
    }
    out
}

/// Marches from `(x, y)` along heading `angle` in steps of half a cell up to `range`, calling
/// `visit` for each new cell; stops (after visiting it) when `visit` returns false.
pub fn march(spec: &GridSpec, x: f32, y: f32, angle: f32, range: f32, mut visit: impl FnMut(Cell) -> bool) {
    let step = spec.cell_m * 0.5;
    let (dx, dy) = (angle.cos(), angle.sin());
    let mut last = None;
    let n = (range / step).ceil() as usize;
    for i in 0..=n {
        let t = (i as f32 * step).min(range);
        let Some(c) = spec.cell_of(x + dx * t, y + dy * t) else { return };
        if last == Some(c) {
            continue;
        }
        last = Some(c);
        if !visit(c) {
            return;
        }
    }
}

/// Walks every cell the segment from `(x, y)` along heading `angle` for `range` metres crosses, in
/// order (Amanatides and Woo's traversal), calling `visit` for each; stops (after visiting it) when
/// `visit` returns false, or at the grid's edge. Consecutive cells share an edge (a ray through a
/// corner steps along x first), so a ray never passes between two diagonally adjacent cells — a
/// wall mapped as a staircase of cells (any wall not aligned with the grid) stops it, where
/// [`march`]'s half-cell samples can slip through the staircase's corners.
pub fn march_exact(spec: &GridSpec, x: f32, y: f32, angle: f32, range: f32, mut visit: impl FnMut(Cell) -> bool) {
    let off = match spec.centring {
        crate::grid::Centring::Corner => 0.0,
        crate::grid::Centring::Lattice => 0.5,
    };
    // Continuous grid coordinates: cell (ix, iy) covers [ix, ix + 1) × [iy, iy + 1).
    let (u, v) = (x / spec.cell_m + spec.origin_x as f32 + off, y / spec.cell_m + spec.origin_y as f32 + off);
    if !(u.is_finite() && v.is_finite()) {
        return;
    }
    let (dx, dy) = (angle.cos(), angle.sin());
    let len = range / spec.cell_m;
    let (mut ix, mut iy) = (u.floor() as i32, v.floor() as i32);
    let step = |d: f32| if d > 0.0 { 1 } else { -1 };
    let (sx, sy) = (step(dx), step(dy));
    // Distance along the ray to the first x / y cell boundary, and between boundaries.
    let first = |p: f32, i: i32, d: f32| {
        if d == 0.0 {
            f32::INFINITY
        } else if d > 0.0 {
            ((i + 1) as f32 - p) / d
        } else {
            (i as f32 - p) / d
        }
    };
    let (mut tx, mut ty) = (first(u, ix, dx), first(v, iy, dy));
    let (ddx, ddy) = (
        if dx == 0.0 { f32::INFINITY } else { 1.0 / dx.abs() },
        if dy == 0.0 { f32::INFINITY } else { 1.0 / dy.abs() },
    );
    loop {
        let c = Cell { ix, iy };
        if !spec.contains(c) || !visit(c) {
            return;
        }
        if tx <= ty {
            if tx > len {
                return;
            }
            ix += sx;
            tx += ddx;
        } else {
            if ty > len {
                return;
            }
            iy += sy;
            ty += ddy;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Centring;

    fn grid(n: u32) -> BitGrid {
        BitGrid::new(GridSpec {
            cell_m: 1.0,
            width: n,
            height: n,
            origin_x: 0,
            origin_y: 0,
            centring: Centring::Corner,
        })
    }

    #[test]
    fn dilate_one_cell_makes_a_k_block() {
        let mut g = grid(15);
        g.set(Cell { ix: 7, iy: 7 }, true);
        let d = dilate(&g, 7);
        assert_eq!(d.count(), 49);
        assert_eq!(d.get(Cell { ix: 4, iy: 10 }), Some(true));
        assert_eq!(d.get(Cell { ix: 3, iy: 7 }), Some(false));
        let mut s = grid(15);
        assert_eq!(stamp(&mut s, Cell { ix: 7, iy: 7 }, 7, true), 49);
        assert_eq!(s, d);
    }

    #[test]
    fn closing_fills_a_gap_but_keeps_the_border() {
        let mut g = grid(20);
        for x in 2..18 {
            if x != 9 {
                for y in 5..8 {
                    g.set(Cell { ix: x, iy: y }, true);
                }
            }
        }
        let c = close(&g, 3);
        assert_eq!(c.get(Cell { ix: 9, iy: 6 }), Some(true));
        assert_eq!(c.get(Cell { ix: 1, iy: 6 }), Some(false));
        assert_eq!(c.get(Cell { ix: 9, iy: 9 }), Some(false));
    }

    #[test]
    fn components_are_8_connected() {
        let mut g = grid(6);
        for c in [(0, 0), (1, 1), (4, 4), (5, 5), (0, 5)] {
            g.set(Cell { ix: c.0, iy: c.1 }, true);
        }
        let (_, n) = components(&g);
        assert_eq!(n, 3);
    }

    #[test]
    fn exact_march_walks_edge_connected_cells_and_cannot_cross_a_diagonal_wall() {
        let spec = GridSpec {
            cell_m: 0.05,
            width: 200,
            height: 200,
            origin_x: 100,
            origin_y: 100,
            centring: Centring::Corner,
        };
        // A wall of cells touching only at corners: ix + iy = 230 (a staircase, as a wall at 45°
        // to the grid is mapped).
        let wall = |c: Cell| c.ix + c.iy == 230;
        let (mut exact_leaks, mut half_leaks) = (0, 0);
        for k in 0..200 {
            let a = 0.05 + 1.47 * k as f32 / 199.0; // headings between the +x and +y axes
            let mut cells = Vec::new();
            march_exact(&spec, 0.012, 0.031, a, 4.0, |c| {
                cells.push(c);
                !wall(c)
            });
            // Consecutive cells share an edge.
            assert!(cells.windows(2).all(|w| (w[0].ix - w[1].ix).abs() + (w[0].iy - w[1].iy).abs() == 1));
            // The walk starts in the start's cell and ends on the wall, never beyond it.
            assert_eq!(cells[0], spec.cell_of(0.012, 0.031).unwrap());
            assert!(wall(*cells.last().unwrap()), "heading {a}: stopped at {:?}", cells.last());
            exact_leaks += cells.iter().filter(|c| c.ix + c.iy > 230).count();
            march(&spec, 0.012, 0.031, a, 4.0, |c| {
                half_leaks += (c.ix + c.iy > 230) as usize;
                !wall(c)
            });
        }
        assert_eq!(exact_leaks, 0);
        assert!(
            half_leaks > 0,
            "the half-cell march slips through the staircase (why the obstacle map uses the exact one)"
        );
        // Without a wall the walk covers the segment: it ends in the cell of the end point.
        let mut last = None;
        march_exact(&spec, 0.0, 0.0, 0.3, 2.0, |c| {
            last = Some(c);
            true
        });
        let end = spec.cell_of(2.0 * 0.3f32.cos(), 2.0 * 0.3f32.sin()).unwrap();
        assert_eq!(last, Some(end));
    }
}
