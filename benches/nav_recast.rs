//! `cargo bench -p modnav_nav --bench nav_recast -- SCENE...` (or `MODNAV_ORACLE_SCENE=SCENE`):
//! modnav's navmesh against Recast (the `rerecast` port) + polyanya on scene files such as
//! `room_1m.obj` from `../shared/bench/make_perf_scenes.py`, with build times, and where the two
//! disagree, whether the place is physically free. Prints a report (docs/navigation.md,
//! docs/benchmarks.md); exits non-zero when one of modnav's paths is not walkable.

#[path = "../crates/nav/tests/oracle/mod.rs"]
mod oracle;

use glam::{Vec2, Vec3};
use modnav_nav::{NavMesh, NavSettings, Navigator};
use oracle::*;

fn main() {
    let mut scenes: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with('-')).collect();
    if let Ok(s) = std::env::var("MODNAV_ORACLE_SCENE") {
        scenes.push(s);
    }
    if scenes.is_empty() {
        eprintln!(
            "nav_recast: give scene files (e.g. room_1m.obj from ../shared/bench/make_perf_scenes.py) after `--`"
        );
        return;
    }
    let mut ok = true;
    for path in &scenes {
        ok &= scene_file_against_recast(path);
        disagreement_checked_physically(path);
    }
    if !ok {
        eprintln!("modnav's paths must be walkable by the agent's cylinder");
        std::process::exit(1);
    }
}

/// The comparison on one scene file, with timings: build times, islands, area, geodesic errors,
/// and whose paths the agent's cylinder can walk. Returns whether modnav's paths are all walkable.
fn scene_file_against_recast(path: &str) -> bool {
    let s = NavSettings::objectnav();
    let scene = modnav_scene::load_scene(std::path::Path::new(path), None).unwrap();
    let soup = scene.collision_triangles(true);
    let (v, t) = (soup.positions.clone(), soup.triangles.clone());
    let t0 = std::time::Instant::now();
    let (poly, detail) = recast(&v, &t, &s);
    let recast_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let ours = Navigator::new(NavMesh::build(&soup, &s).unwrap());
    let ours_s = t0.elapsed().as_secs_f64();
    let (ra, oa) = (area(&polygons_xz(&poly)), ours.mesh.area());
    let ri = islands(&poly);
    let mesh = polyanya::Mesh::try_from(polyanya::RecastFullMesh::new(poly, detail)).unwrap();
    let pairs = geodesic_paths(&ours, &mesh, 7, 200);
    let err = |(_, _, g, r, _): &(Vec3, Vec3, f32, f32, Vec<Vec2>)| (g - r).abs() / r;
    let summary = |errs: &[f32]| {
        let mut e = errs.to_vec();
        e.sort_by(f32::total_cmp);
        let n = e.len().max(1) as f32;
        format!(
            "mean {:.2} %, median {:.2} %, within 2 %: {:.0} %, worst {:.2} % over {} pairs",
            100.0 * e.iter().sum::<f32>() / n,
            100.0 * e.get(e.len() / 2).copied().unwrap_or(0.0),
            100.0 * e.iter().filter(|&&x| x < 0.02).count() as f32 / n,
            100.0 * e.last().copied().unwrap_or(0.0),
            e.len()
        )
    };
    let errs: Vec<f32> = pairs.iter().map(err).collect();
    eprintln!(
        "{path}: Recast build {recast_s:.2} s, modnav build + graph {ours_s:.2} s; islands {} vs {ri}; area {oa:.2} vs {ra:.2} m²; geodesic error {}",
        ours.mesh.num_islands(),
        summary(&errs)
    );
    // Can the agent walk Recast's path? Its cylinder, thinner by a slack (so grazing does not
    // count), is tested along the path against the scene; the floor height is the start point's.
    let tm = parry3d::shape::TriMesh::new(v, t).unwrap();
    let ours_hit = pairs.iter().filter(|(a, b, ..)| path_hits(&tm, &s, &ours.find_path(*a, *b).points, 0.0)).count();
    eprintln!("modnav paths that hit geometry (full radius): {ours_hit} of {}", pairs.len());
    for slack in [0.0, 0.02, 0.05, 0.1] {
        let walkable: Vec<bool> =
            pairs.iter().map(|(a, _, _, _, line)| !path_hits(&tm, &s, &flat(line, a.y), slack)).collect();
        let split = |w: bool| -> Vec<f32> {
            pairs.iter().zip(&walkable).filter(|(_, k)| **k == w).map(|(p, _)| err(p)).collect()
        };
        let shorter = pairs.iter().zip(&walkable).filter(|((_, _, g, r, _), w)| !**w && r < g).count();
        eprintln!(
            "slack {slack} m: pairs whose Recast path the agent can walk: geodesic error {}",
            summary(&split(true))
        );
        eprintln!(
            "slack {slack} m: pairs whose Recast path hits geometry ({shorter} shorter than modnav's): geodesic error {}",
            summary(&split(false))
        );
        if let Some((a, b, g, r, _)) =
            pairs.iter().zip(&walkable).filter(|(_, w)| **w).map(|(p, _)| p).max_by(|x, y| err(x).total_cmp(&err(y)))
        {
            eprintln!("  worst walkable pair: {a:?} → {b:?}: modnav {g:.3} m, Recast {r:.3} m");
        }
    }
    ours_hit == 0
}

/// Where modnav and Recast disagree, is the place physically free? An agent-sized cylinder (lifted
/// by the max climb) is tested against the scene with parry3d at sampled cells that only Recast
/// calls navigable; `<tmp>/modnav-recast-diff.png` shows the cells (grey both, red modnav only,
/// blue Recast only). Figures are in docs/navigation.md.
fn disagreement_checked_physically(path: &str) {
    let s = NavSettings::objectnav();
    let scene = modnav_scene::load_scene(std::path::Path::new(path), None).unwrap();
    let soup = scene.collision_triangles(true);
    let (v, t) = (soup.positions.clone(), soup.triangles.clone());
    let (poly, detail) = recast(&v, &t, &s);
    let ours = NavMesh::build(&soup, &s).unwrap();
    let mesh = polyanya::Mesh::try_from(polyanya::RecastFullMesh::new(poly, detail)).unwrap();
    let mut img = modnav_core::Rgb8::filled(ours.nx as u32, ours.nz as u32, [255, 255, 255]);
    let cs = s.cell_size;
    let mut ours_set = std::collections::HashSet::new();
    for n in &ours.nodes {
        ours_set.insert((n.x, n.z));
    }
    let (mut only_ours, mut only_recast) = (0, 0);
    for z in 0..ours.nz as u32 {
        for x in 0..ours.nx as u32 {
            let p = Vec2::new(ours.origin.0 + (x as f32 + 0.5) * cs, ours.origin.1 + (z as f32 + 0.5) * cs);
            let r = mesh.point_in_mesh(p);
            let o = ours_set.contains(&(x, z));
            let c = match (o, r) {
                (true, true) => [180, 180, 180],
                (true, false) => {
                    only_ours += 1;
                    [220, 40, 40]
                }
                (false, true) => {
                    only_recast += 1;
                    [40, 40, 220]
                }
                _ => continue,
            };
            modnav_core::draw::put(&mut img, x as i64, z as i64, c);
        }
    }
    let diff = std::env::temp_dir().join("modnav-recast-diff.png");
    modnav_core::write_atomic(&diff, &modnav_core::encode_png(&img)).unwrap();
    eprintln!("wrote {}", diff.display());
    // Physical check of the disagreement: does an agent-sized cylinder standing there (lifted by
    // the max climb, so the floor and steps do not count) touch the scene geometry?
    {
        let tm = parry3d::shape::TriMesh::new(v, t).unwrap();
        let (mut recast_only, mut blocked) = (0, 0);
        for z in (0..ours.nz as u32).step_by(3) {
            for x in (0..ours.nx as u32).step_by(3) {
                let p = Vec2::new(ours.origin.0 + (x as f32 + 0.5) * cs, ours.origin.1 + (z as f32 + 0.5) * cs);
                if mesh.point_in_mesh(p) && !ours_set.contains(&(x, z)) {
                    recast_only += 1;
                    if cylinder_hits(&tm, &s, p, 0.0, 0.0) {
                        blocked += 1;
                    }
                }
            }
        }
        eprintln!(
            "recast-only floor samples: {recast_only}, of which an agent cylinder there intersects geometry: {blocked}"
        );
    }
    eprintln!("only ours {only_ours} cells, only recast {only_recast} cells");
}
