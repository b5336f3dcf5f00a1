//! An independent oracle: Recast (the `rerecast` port of the builder habitat-sim uses) with the
//! same settings on the same generated scenes, and `polyanya` for exact any-angle paths over its
//! polygons. Island counts must be equal, navigable area within 5 %, geodesics within 2 %.

use glam::{UVec3, Vec2, Vec3, Vec3A};
use modnav_core::Rng;
use modnav_nav::{navmesh::scene_triangles, NavMesh, NavSettings, Navigator};
use rerecast::{AreaType, Config, DetailNavmesh, HeightfieldBuilder, PolygonNavmesh, TriMesh};

/// Recast's pipeline with habitat-sim's settings derivation (`PathFinder.cpp::build`): single tile,
/// watershed regions.
fn recast(vertices: &[Vec3], triangles: &[[u32; 3]], s: &NavSettings) -> (PolygonNavmesh, DetailNavmesh) {
    let mut tm = TriMesh {
        vertices: vertices.iter().map(|v| Vec3A::from(*v)).collect(),
        indices: triangles.iter().map(|t| UVec3::from_array(*t)).collect(),
        area_types: vec![AreaType::NOT_WALKABLE; triangles.len()],
    };
    tm.mark_walkable_triangles(s.agent_max_slope.to_radians());
    let aabb = tm.compute_aabb().unwrap();
    let (cs, ch) = (s.cell_size, s.cell_height);
    let cfg = Config {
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
    };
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

fn polygons_xz(p: &PolygonNavmesh) -> Vec<Vec<Vec2>> {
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

fn area(polys: &[Vec<Vec2>]) -> f32 {
    polys.iter().map(|q| (0..q.len()).map(|i| q[i].perp_dot(q[(i + 1) % q.len()])).sum::<f32>().abs() * 0.5).sum()
}

fn islands(p: &PolygonNavmesh) -> usize {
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
fn geodesic_pairs(ours: &Navigator, mesh: &polyanya::Mesh, seed: u64, n: usize) -> Vec<(Vec3, Vec3, f32, f32)> {
    geodesic_paths(ours, mesh, seed, n).into_iter().map(|(a, b, g, r, _)| (a, b, g, r)).collect()
}

/// As [`geodesic_pairs`], with Recast+polyanya's path (XZ polyline) as well.
fn geodesic_paths(
    ours: &Navigator,
    mesh: &polyanya::Mesh,
    seed: u64,
    n: usize,
) -> Vec<(Vec3, Vec3, f32, f32, Vec<Vec2>)> {
    let mut rng = Rng::new(seed);
    let mut out = Vec::with_capacity(n);
    while out.len() < n {
        let a = ours.mesh.random_navigable_point(&mut rng, Some(0)).unwrap();
        let b = ours.mesh.random_navigable_point(&mut rng, Some(0)).unwrap();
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
fn flat(line: &[Vec2], y: f32) -> Vec<Vec3> {
    line.iter().map(|p| Vec3::new(p.x, y, p.y)).collect()
}

/// Does an agent-sized cylinder (radius shrunk by `slack`, lifted by the max climb so the floor
/// and steps do not count) standing at `p` (XZ, floor at `y`) touch the scene?
fn cylinder_hits(tm: &parry3d::shape::TriMesh, s: &NavSettings, p: Vec2, y: f32, slack: f32) -> bool {
    let half = (s.agent_height - s.agent_max_climb) / 2.0;
    let cyl = parry3d::shape::Cylinder::new(half, s.agent_radius - slack);
    let pose = parry3d::math::Pose::from_translation(glam::Vec3::new(p.x, y + s.agent_max_climb + half, p.y));
    parry3d::query::intersection_test(&parry3d::math::Pose::IDENTITY, tm, &pose, &cyl)
        .expect("parry3d tests a cylinder against a triangle mesh")
        .intersecting
}

/// Does the agent's cylinder touch the scene anywhere along the polyline (sampled every 2 cm, the
/// floor at each sample's height)?
fn path_hits(tm: &parry3d::shape::TriMesh, s: &NavSettings, line: &[Vec3], slack: f32) -> bool {
    line.windows(2).any(|w| {
        let steps = ((w[1] - w[0]).length() / 0.02).ceil().max(1.0) as usize;
        (0..=steps).any(|i| {
            let p = w[0].lerp(w[1], i as f32 / steps as f32);
            cylinder_hits(tm, s, Vec2::new(p.x, p.z), p.y, slack)
        })
    })
}

#[test]
fn generated_apartments_agree_with_recast() {
    let s = NavSettings::objectnav();
    for seed in [0u64, 1, 2] {
        let dir = tempfile::tempdir().unwrap();
        let r = modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed, rooms: 4, floors: 1, detail: 1 },
            dir.path(),
        )
        .unwrap();
        let scene = modnav_scene::load_scene(&r.scene_instance, None).unwrap();
        let (v, t) = scene_triangles(&scene, true);
        let (poly, detail) = recast(&v, &t, &s);
        let ours = Navigator::new(NavMesh::build(&scene, &s).unwrap());
        let polys = polygons_xz(&poly);
        let (ra, oa) = (area(&polys), ours.mesh.area());
        assert_eq!(
            ours.mesh.num_islands(),
            islands(&poly),
            "seed {seed}: island count (Recast {} polygons)",
            poly.polygon_count()
        );
        assert!((oa - ra).abs() / ra < 0.05, "seed {seed}: area {oa} m² vs Recast {ra} m²");
        let mesh = polyanya::Mesh::try_from(polyanya::RecastFullMesh::new(poly, detail)).unwrap();
        let mut worst = 0f32;
        let tm = parry3d::shape::TriMesh::new(v, t).unwrap();
        for (a, b, g, r) in geodesic_pairs(&ours, &mesh, seed, 40) {
            let err = (g - r).abs() / r;
            worst = worst.max(err);
            assert!(err < 0.02, "seed {seed}: geodesic {g} vs Recast+polyanya {r} from {a:?} to {b:?}");
            // Physically: the agent's cylinder never touches the scene along modnav's path.
            assert!(!path_hits(&tm, &s, &ours.find_path(a, b).points, 0.0), "seed {seed}: path {a:?} → {b:?} hits");
        }
        eprintln!(
            "seed {seed}: islands {}, area {oa:.2} vs {ra:.2} m², worst geodesic error {:.2} %",
            ours.mesh.num_islands(),
            worst * 100.0
        );
    }
}

/// `MODNAV_ORACLE_SCENE=/path/room_1m.obj cargo test --release -p modnav_nav --test recast_oracle -- --ignored --nocapture`:
/// the same comparison on any scene file, with timings (recorded in docs/benchmarks.md).
#[test]
#[ignore]
fn scene_file_agrees_with_recast() {
    let Ok(path) = std::env::var("MODNAV_ORACLE_SCENE") else { return };
    let s = NavSettings::objectnav();
    let scene = modnav_scene::load_scene(std::path::Path::new(&path), None).unwrap();
    let (v, t) = scene_triangles(&scene, true);
    let t0 = std::time::Instant::now();
    let (poly, detail) = recast(&v, &t, &s);
    let recast_s = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let ours = Navigator::new(NavMesh::build(&scene, &s).unwrap());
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
    assert_eq!(ours_hit, 0, "modnav's paths must be walkable by the agent's cylinder");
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
}

/// Where modnav and Recast disagree on `MODNAV_ORACLE_SCENE`, is the place physically free? An
/// agent-sized cylinder (lifted by the max climb) is tested against the scene with parry3d at
/// sampled cells that only Recast calls navigable; `/tmp/modnav-recast-diff.png` shows the cells
/// (grey both, red modnav only, blue Recast only). Figures are in docs/navigation.md.
#[test]
#[ignore]
fn disagreement_with_recast_is_checked_physically() {
    let Ok(path) = std::env::var("MODNAV_ORACLE_SCENE") else { return };
    let s = NavSettings::objectnav();
    let scene = modnav_scene::load_scene(std::path::Path::new(&path), None).unwrap();
    let (v, t) = scene_triangles(&scene, true);
    let (poly, detail) = recast(&v, &t, &s);
    let ours = NavMesh::build(&scene, &s).unwrap();
    let mesh = polyanya::Mesh::try_from(polyanya::RecastFullMesh::new(poly, detail)).unwrap();
    let mut img = image::RgbImage::from_pixel(ours.nx as u32, ours.nz as u32, image::Rgb([255, 255, 255]));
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
            img.put_pixel(x, z, image::Rgb(c));
        }
    }
    img.save(std::env::temp_dir().join("modnav-recast-diff.png")).unwrap();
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
