//! The `habitat` fidelity against the real Recast/Detour (C++, `recastnavigation-sys`, driven as
//! habitat-sim's `PathFinder` drives it; `detour/`): the same polygon mesh, plan area, islands,
//! reachability and geodesics of random pairs, and `tryStep` end points next to walls and
//! furniture, on generated apartments (one and two floors, ramps included).

mod detour;

use detour::Detour;
use glam::Vec3;
use modnav_core::Rng;
use modnav_nav::{NavSettings, Navigator};

struct Case {
    name: String,
    soup: modnav_nav::TriangleSoup,
    ours: Navigator,
    theirs: Detour,
}

fn apartment(seed: u64, floors: u32) -> Case {
    let dir = tempfile::tempdir().unwrap();
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed, rooms: 4, floors, detail: 1 },
        dir.path(),
    )
    .unwrap();
    let scene = modnav_scene::load_scene(&r.scene_instance, None).unwrap();
    let s = NavSettings::objectnav();
    let soup = scene.collision_triangles(s.include_static_objects);
    let ours = Navigator::build(&soup, &s).unwrap();
    let theirs = Detour::build(&soup.positions, &soup.triangles, &s);
    Case { name: format!("apartment seed {seed}, {floors} floor(s)"), soup, ours, theirs }
}

/// The polygon meshes are the same: every polygon of Recast's (as world vertex sets) exists in
/// modnav's with the same vertices in the same order and the same walls.
fn same_polygons(c: &Case) {
    let pm = c.ours.polys().expect("habitat fidelity");
    assert_eq!(pm.polys.len(), c.theirs.polys.len(), "{}: polygon count", c.name);
    let (o, cs, ch) = c.theirs.origin;
    for (i, (tv, tn)) in c.theirs.polys.iter().enumerate() {
        let theirs: Vec<Vec3> = tv
            .iter()
            .map(|&v| {
                let q = c.theirs.poly_verts[v as usize];
                Vec3::new(o.x + q[0] as f32 * cs, o.y + q[1] as f32 * ch, o.z + q[2] as f32 * cs)
            })
            .collect();
        let ours = pm.poly_verts(i as u32);
        assert_eq!(ours, theirs, "{}: polygon {i} vertices", c.name);
        let walls_t: Vec<bool> = tn.iter().map(|n| n.is_none()).collect();
        let walls_o: Vec<bool> = pm.polys[i].neis.iter().map(|&n| n == modnav_nav::habitat::mesh::WALL).collect();
        assert_eq!(walls_o, walls_t, "{}: polygon {i} walls", c.name);
        // Detail triangles: the same heights (Detour's resolution of poly and detail vertices).
        let dt = c.theirs.detail_tris(i);
        let p = &pm.polys[i];
        assert_eq!(p.detail.len(), dt.len(), "{}: polygon {i} detail triangles", c.name);
        for (k, t) in dt.iter().enumerate() {
            let ot = p.tri(k);
            for j in 0..3 {
                assert!(ot[j].distance(t[j]) < 1e-4, "{}: polygon {i} detail tri {k}: {ot:?} vs {t:?}", c.name);
            }
        }
    }
}

fn pairs(c: &Case, seed: u64, n: usize) -> Vec<(Vec3, Vec3)> {
    let mut rng = Rng::new(seed);
    (0..n)
        .map(|_| {
            let a = c.ours.random_navigable_point(&mut rng, None).unwrap();
            let b = c.ours.random_navigable_point(&mut rng, None).unwrap();
            (a, b)
        })
        .collect()
}

#[test]
fn generated_apartments_match_recast_and_detour() {
    for (seed, floors) in [(0u64, 1u32), (1, 1), (3, 2)] {
        let c = apartment(seed, floors);
        same_polygons(&c);
        // Plan area and islands of at least 1 m².
        let (oa, ta) = (c.ours.area(), c.theirs.plan_area());
        assert!((oa - ta).abs() <= 0.02 * ta, "{}: plan area {oa} vs Detour {ta}", c.name);
        let big = |v: Vec<f32>| v.into_iter().filter(|a| *a >= 1.0).count();
        assert_eq!(big(c.ours.island_plan_areas()), big(c.theirs.island_plan_areas()), "{}: islands ≥ 1 m²", c.name);
        // Reachability and geodesics of 200 random pairs.
        let mut errs = Vec::new();
        for (a, b) in pairs(&c, seed + 11, 200) {
            let ours = c.ours.find_path(a, b);
            let theirs = c.theirs.geodesic(a, b);
            assert_eq!(ours.length.is_finite(), theirs.is_some(), "{}: reachability {a} → {b}", c.name);
            if let Some((_, t)) = theirs {
                if t > 0.0 {
                    errs.push((ours.length - t).abs() / t);
                }
            }
        }
        errs.sort_by(f32::total_cmp);
        let mean = errs.iter().sum::<f32>() / errs.len() as f32;
        let p95 = errs[(errs.len() * 95 / 100).min(errs.len() - 1)];
        eprintln!(
            "{}: {} pairs, geodesic error mean {:.4} %, p95 {:.4} %",
            c.name,
            errs.len(),
            100.0 * mean,
            100.0 * p95
        );
        assert!(mean < 0.02 && p95 < 0.05, "{}: mean {mean}, p95 {p95}", c.name);
        let _ = &c.soup;
    }
}

/// 1,000 steps of 0.25 m from random points within 0.5 m of a wall or furniture, in random
/// directions (so many are blocked), with and without sliding: the end points agree with
/// habitat-sim's `tryStep` over Detour within 1 cm.
#[test]
fn try_step_ends_where_habitat_sims_does() {
    let c = apartment(2, 1);
    let mut rng = Rng::new(5);
    let (mut n, mut blocked, mut worst) = (0, 0, 0f32);
    while n < 1000 {
        let a = c.ours.random_navigable_point(&mut rng, None).unwrap();
        if c.ours.distance_to_closest_obstacle(a, 2.0) > 0.5 {
            continue;
        }
        let yaw = rng.f32() * std::f32::consts::TAU;
        let b = a + Vec3::new(-yaw.sin(), 0.0, -yaw.cos()) * 0.25;
        let sliding = n % 2 == 0;
        let ours = c.ours.try_step(a, b, sliding);
        let theirs = c.theirs.try_step(a, b, sliding);
        let d = ours.distance(theirs);
        worst = worst.max(d);
        assert!(d < 0.01, "step {n} from {a} to {b} (sliding {sliding}): {ours} vs Detour {theirs}");
        if (theirs - a).length_squared() + 1e-5 < (b - a).length_squared() {
            blocked += 1;
        }
        n += 1;
    }
    eprintln!("1000 steps ({blocked} blocked or slid): worst difference {:.2e} m", worst);
    assert!(blocked > 100, "the steps must test walls: only {blocked} were blocked");
}
