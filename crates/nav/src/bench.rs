//! `modnav bench nav`: navmesh build time and memory, visibility-graph time, and geodesic queries
//! per second (point to point on one and on all threads, and to many goals) on a triangle soup.

use crate::{NavError, NavMesh, NavSettings, Navigator, TriangleSoup};
use modnav_core::Rng;
use rayon::prelude::*;
use std::time::Instant;

/// One scene's figures.
#[derive(Debug, Clone)]
pub struct NavBench {
    /// Triangles measured.
    pub triangles: usize,
    /// Navmesh build, seconds.
    pub build_s: f64,
    /// Corner visibility graph, seconds (physical only).
    pub graph_s: f64,
    /// Navigable cells (physical) or polygons (habitat).
    pub cells: usize,
    /// Graph corners.
    pub corners: usize,
    /// Islands.
    pub islands: usize,
    /// Navmesh memory, bytes.
    pub bytes: usize,
    /// Point-to-point queries/s on one thread.
    pub p2p_1: f64,
    /// Point-to-point queries/s on all rayon threads.
    pub p2p_all: f64,
    /// Queries/s from a point to `goals` goal points.
    pub multi: f64,
    /// Goal points per multi-goal query.
    pub goals: usize,
}

/// Measures `soup` with `settings`: `queries` random pairs on island 0, and `queries / 20` (at
/// least 10) queries to `goals` random goal points.
pub fn measure(
    soup: &TriangleSoup,
    settings: &NavSettings,
    queries: usize,
    goals: usize,
) -> Result<NavBench, NavError> {
    let t = Instant::now();
    let (nav, graph_s) = match settings.fidelity {
        crate::Fidelity::Physical => {
            let mesh = NavMesh::build(soup, settings)?;
            let t = Instant::now();
            let nav = Navigator::new(mesh);
            (nav, t.elapsed().as_secs_f64())
        }
        crate::Fidelity::Habitat => (Navigator::build(soup, settings)?, 0.0),
    };
    let build_s = t.elapsed().as_secs_f64() - graph_s;
    let mut rng = Rng::new(1);
    let point = |rng: &mut Rng| {
        nav.random_navigable_point(rng, Some(0)).ok_or_else(|| NavError::NoSurface("no point on island 0".into()))
    };
    let pts = (0..queries.max(1) * 2).map(|_| point(&mut rng)).collect::<Result<Vec<_>, _>>()?;
    let t = Instant::now();
    let mut finite = 0;
    for q in pts.chunks(2) {
        finite += nav.geodesic_distance(q[0], q[1]).is_finite() as usize;
    }
    let p2p_1 = queries as f64 / t.elapsed().as_secs_f64();
    let t = Instant::now();
    let par: usize = pts.par_chunks(2).map(|q| nav.geodesic_distance(q[0], q[1]).is_finite() as usize).sum();
    let p2p_all = queries as f64 / t.elapsed().as_secs_f64();
    assert_eq!(par, finite, "parallel and serial queries agree");
    let goal_pts = (0..goals).map(|_| point(&mut rng)).collect::<Result<Vec<_>, _>>()?;
    let n_multi = (queries / 20).max(10);
    let t = Instant::now();
    for q in pts.iter().take(n_multi) {
        let _ = nav.geodesic_distance_to_any(*q, &goal_pts);
    }
    let multi = n_multi as f64 / t.elapsed().as_secs_f64();
    Ok(NavBench {
        triangles: soup.triangles.len(),
        build_s,
        graph_s,
        cells: nav.cells().map_or_else(|| nav.polys().map_or(0, |p| p.polys.len()), |c| c.nodes.len()),
        corners: nav.corner_graph().map_or(0, |g| g.corners.len()),
        islands: nav.num_islands(),
        bytes: nav.heap_bytes(),
        p2p_1,
        p2p_all,
        multi,
        goals,
    })
}

impl NavBench {
    /// The header of [`NavBench::row`]'s table.
    pub fn header(goals: usize) -> String {
        format!(
            "| scene | navmesh input triangles | load | navmesh build | visibility graph | cells (physical) or polygons (habitat) / corners / islands | navmesh memory | p2p queries/s (1 thread) | p2p queries/s (all threads) | to-{goals}-goals queries/s |\n|---|---|---|---|---|---|---|---|---|---|\n"
        )
    }

    /// One Markdown row for scene `name`, loaded in `load_s` seconds.
    pub fn row(&self, name: &str, load_s: f64) -> String {
        format!(
            "| {name} | {} | {load_s:.2} s | {:.2} s | {:.2} s | {} / {} / {} | {:.1} MiB | {:.0} | {:.0} | {:.0} |\n",
            self.triangles,
            self.build_s,
            self.graph_s,
            self.cells,
            self.corners,
            self.islands,
            self.bytes as f64 / 1048576.0,
            self.p2p_1,
            self.p2p_all,
            self.multi
        )
    }
}
