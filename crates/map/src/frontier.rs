//! Frontier extraction shared by every map with navigable and explored layers.
//!
//! Raster definition (a documented deviation from VLFM's OpenCV contour walk): after filling
//! unexplored navigable pockets smaller than the area threshold into the explored set, a
//! **frontier cell** is an explored, navigable cell with an 8-neighbour that is navigable and
//! unexplored; frontier cells are grouped by 8-connectivity, groups of fewer than 3 cells are
//! dropped (VLFM keeps runs of more than 2 points), and a group's **waypoint** is its cell nearest
//! to the group's centroid (ties: lowest cell index).

use crate::grid::{BitGrid, Cell, GridSpec};
use crate::interface::Frontier;
use crate::raster::{components, NEIGHBOURS_8};

/// Frontiers of `navigable`/`explored`, ignoring unexplored pockets under `pocket_area_m2`.
pub fn frontiers(navigable: &BitGrid, explored: &BitGrid, pocket_area_m2: f32) -> Vec<Frontier> {
    let spec = navigable.spec;
    let all = (Cell { ix: 0, iy: 0 }, Cell { ix: spec.width as i32 - 1, iy: spec.height as i32 - 1 });
    frontiers_in(navigable, explored, pocket_area_m2, all)
}

/// [`frontiers`] computed on the window `lo..=hi` (inclusive, clamped to the grid) only.
///
/// Equal to [`frontiers`] when every cell outside the window is navigable and unexplored (what a
/// map that has only touched the window holds): an unexplored region reaching the window's
/// interior border then continues outside, so it is never a pocket.
pub fn frontiers_in(
    navigable: &BitGrid,
    explored: &BitGrid,
    pocket_area_m2: f32,
    window: (Cell, Cell),
) -> Vec<Frontier> {
    let spec = navigable.spec;
    let (x0, y0) = (window.0.ix.max(0), window.0.iy.max(0));
    let (x1, y1) = (window.1.ix.min(spec.width as i32 - 1), window.1.iy.min(spec.height as i32 - 1));
    if x1 < x0 || y1 < y0 {
        return Vec::new();
    }
    let (w, h) = ((x1 - x0 + 1) as u32, (y1 - y0 + 1) as u32);
    let sub = GridSpec { width: w, height: h, origin_x: spec.origin_x - x0, origin_y: spec.origin_y - y0, ..spec };
    let full = |i: usize| {
        let c = sub.cell_at(i);
        spec.index(Cell { ix: c.ix + x0, iy: c.iy + y0 })
    };
    let nav: Vec<bool> = (0..sub.len()).map(|i| navigable.data[full(i)]).collect();
    let mut exp: Vec<bool> = (0..sub.len()).map(|i| explored.data[full(i)] && nav[i]).collect();
    let unexplored = BitGrid { spec: sub, data: nav.iter().zip(&exp).map(|(n, e)| *n && !*e).collect() };
    let (labels, n) = components(&unexplored);
    let mut sizes = vec![0usize; n as usize + 1];
    let mut open_outside = vec![false; n as usize + 1];
    let interior_border = |c: Cell| {
        (c.ix == 0 && x0 > 0)
            || (c.iy == 0 && y0 > 0)
            || (c.ix == w as i32 - 1 && x1 < spec.width as i32 - 1)
            || (c.iy == h as i32 - 1 && y1 < spec.height as i32 - 1)
    };
    for (i, &l) in labels.iter().enumerate() {
        sizes[l as usize] += 1;
        if l != 0 && interior_border(sub.cell_at(i)) {
            open_outside[l as usize] = true;
        }
    }
    let cell_area = spec.cell_m * spec.cell_m;
    let small: Vec<bool> =
        sizes.iter().zip(&open_outside).map(|(&s, &o)| !o && (s as f32) * cell_area < pocket_area_m2).collect();
    for (i, &l) in labels.iter().enumerate() {
        if l != 0 && small[l as usize] {
            exp[i] = true;
        }
    }
    let open = |c: Cell| sub.contains(c) && nav[sub.index(c)] && !exp[sub.index(c)];
    let mut is_frontier = BitGrid::new(sub);
    for (i, _) in exp.iter().enumerate().filter(|(_, e)| **e) {
        let c = sub.cell_at(i);
        if NEIGHBOURS_8.iter().any(|(dx, dy)| open(Cell { ix: c.ix + dx, iy: c.iy + dy })) {
            is_frontier.data[i] = true;
        }
    }
    let (flabels, nf) = components(&is_frontier);
    let mut groups: Vec<Vec<Cell>> = vec![Vec::new(); nf as usize + 1];
    for (i, &l) in flabels.iter().enumerate() {
        if l != 0 {
            let c = sub.cell_at(i);
            groups[l as usize].push(Cell { ix: c.ix + x0, iy: c.iy + y0 });
        }
    }
    groups
        .into_iter()
        .filter(|g| g.len() >= 3)
        .map(|cells| {
            let (sx, sy) = cells.iter().fold((0f64, 0f64), |(a, b), c| (a + c.ix as f64, b + c.iy as f64));
            let (mx, my) = (sx / cells.len() as f64, sy / cells.len() as f64);
            let waypoint = *cells
                .iter()
                .min_by(|a, b| {
                    let da = (a.ix as f64 - mx).powi(2) + (a.iy as f64 - my).powi(2);
                    let db = (b.ix as f64 - mx).powi(2) + (b.iy as f64 - my).powi(2);
                    da.total_cmp(&db).then((a.iy, a.ix).cmp(&(b.iy, b.ix)))
                })
                .expect("non-empty group");
            Frontier { xy: spec.center(waypoint), waypoint, cells }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::Centring;

    fn spec() -> GridSpec {
        GridSpec { cell_m: 0.1, width: 60, height: 60, origin_x: 0, origin_y: 0, centring: Centring::Corner }
    }

    #[test]
    fn pocket_threshold() {
        // Everything navigable and explored except a 10×10-cell (1 m²) unexplored pocket.
        let nav = BitGrid { spec: spec(), data: vec![true; 3600] };
        let mut exp = BitGrid { spec: spec(), data: vec![true; 3600] };
        for x in 20..30 {
            for y in 20..30 {
                exp.set(Cell { ix: x, iy: y }, false);
            }
        }
        assert!(frontiers(&nav, &exp, 1.5).is_empty());
        let f = frontiers(&nav, &exp, 0.5);
        assert_eq!(f.len(), 1);
        // The ring around the pocket: 12×12 − 10×10 = 44 cells.
        assert_eq!(f[0].cells.len(), 44);
    }

    #[test]
    fn window_equals_full_grid_when_the_outside_is_untouched() {
        // An explored room (cells 15..40) with walls, a door gap, an obstacle and a small
        // unexplored pocket; the outside is untouched (navigable, unexplored).
        let mut nav = BitGrid { spec: spec(), data: vec![true; 3600] };
        let mut exp = BitGrid::new(spec());
        for x in 15..40 {
            for y in 15..40 {
                exp.set(Cell { ix: x, iy: y }, true);
            }
        }
        for i in 14..41 {
            if !(25..28).contains(&i) {
                nav.set(Cell { ix: i, iy: 14 }, false);
            }
            nav.set(Cell { ix: i, iy: 40 }, false);
            nav.set(Cell { ix: 14, iy: i }, false);
        }
        for (x, y) in [(30, 30), (31, 30), (30, 31)] {
            nav.set(Cell { ix: x, iy: y }, false);
        }
        for x in 20..23 {
            for y in 20..23 {
                exp.set(Cell { ix: x, iy: y }, false);
            }
        }
        let full = frontiers(&nav, &exp, 0.5);
        assert!(!full.is_empty());
        let win = frontiers_in(&nav, &exp, 0.5, (Cell { ix: 12, iy: 12 }, Cell { ix: 42, iy: 42 }));
        assert_eq!(win, full);
    }
}
