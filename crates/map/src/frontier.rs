//! Frontier extraction shared by every map with navigable and explored layers.
//!
//! Raster definition (a documented deviation from VLFM's OpenCV contour walk): after filling
//! unexplored navigable pockets smaller than the area threshold into the explored set, a
//! **frontier cell** is an explored, navigable cell with an 8-neighbour that is navigable and
//! unexplored; frontier cells are grouped by 8-connectivity, groups of fewer than 3 cells are
//! dropped (VLFM keeps runs of more than 2 points), and a group's **waypoint** is its cell nearest
//! to the group's centroid (ties: lowest cell index).

use crate::grid::{BitGrid, Cell};
use crate::interface::Frontier;
use crate::raster::{components, NEIGHBOURS_8};

/// Frontiers of `navigable`/`explored`, ignoring unexplored pockets under `pocket_area_m2`.
pub fn frontiers(navigable: &BitGrid, explored: &BitGrid, pocket_area_m2: f32) -> Vec<Frontier> {
    let spec = navigable.spec;
    let mut exp: Vec<bool> = explored.data.iter().zip(&navigable.data).map(|(e, n)| *e && *n).collect();
    let unexplored = BitGrid { spec, data: navigable.data.iter().zip(&exp).map(|(n, e)| *n && !*e).collect() };
    let (labels, n) = components(&unexplored);
    let mut sizes = vec![0usize; n as usize + 1];
    for &l in &labels {
        sizes[l as usize] += 1;
    }
    let cell_area = spec.cell_m * spec.cell_m;
    let small: Vec<bool> = sizes.iter().map(|&s| (s as f32) * cell_area < pocket_area_m2).collect();
    for (i, &l) in labels.iter().enumerate() {
        if l != 0 && small[l as usize] {
            exp[i] = true;
        }
    }
    let open = |c: Cell| spec.contains(c) && navigable.data[spec.index(c)] && !exp[spec.index(c)];
    let mut is_frontier = BitGrid::new(spec);
    for (i, _) in exp.iter().enumerate().filter(|(_, e)| **e) {
        let c = spec.cell_at(i);
        if NEIGHBOURS_8.iter().any(|(dx, dy)| open(Cell { ix: c.ix + dx, iy: c.iy + dy })) {
            is_frontier.data[i] = true;
        }
    }
    let (flabels, nf) = components(&is_frontier);
    let mut groups: Vec<Vec<Cell>> = vec![Vec::new(); nf as usize + 1];
    for (i, &l) in flabels.iter().enumerate() {
        if l != 0 {
            groups[l as usize].push(spec.cell_at(i));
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
    use crate::grid::{Centring, GridSpec};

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
}
