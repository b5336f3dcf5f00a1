//! The `habitat` fidelity against the real Recast/Detour (C++, `recastnavigation-sys`, driven as
//! habitat-sim's `PathFinder` drives it; `detour/`): the same polygon mesh, plan area, islands,
//! reachability and geodesics of random pairs, and `tryStep` end points next to walls and
//! furniture, on generated apartments (one and two floors, ramps included) and the render
//! benchmark's rooms (~100k and ~1M triangles).

mod detour;

use detour::{compare, Detour};
use glam::Vec3;
use modnav_nav::{NavSettings, Navigator};

struct Case {
    name: String,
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
    Case { name: format!("apartment seed {seed}, {floors} floor(s)"), ours, theirs }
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

/// The acceptance of the `habitat` fidelity on one scene: plan area within 2 %, the same islands
/// of at least 1 m², the same reachability of 200 random pairs, geodesics within 2 % (mean) and
/// 5 % (p95); then, with `steps`, every `try_step` end within 1 cm of habitat-sim's.
fn acceptance(c: &Case, seed: u64, steps: usize) {
    same_polygons(c);
    let pairs = compare::random_pairs(&c.ours, seed, 200);
    let steps = compare::wall_steps(&c.ours, seed + 1, steps);
    let r = compare::compare(&c.ours, &c.theirs, &pairs, &steps);
    eprintln!(
        "{}: plan area {:.2} vs {:.2} m², islands {} vs {}, {} pairs ({} disagree), geodesic error mean {:.4} %, p95 {:.4} %, worst {:.4} %; {} steps ({} blocked or slid), worst {:.2e} m",
        c.name, r.plan_area.0, r.plan_area.1, r.islands.0, r.islands.1, r.pairs, r.reach_disagree,
        100.0 * r.geo_mean(), 100.0 * r.geo_p95(), 100.0 * r.geo_worst(), r.steps, r.blocked, r.step_worst()
    );
    assert!((r.plan_area.0 - r.plan_area.1).abs() <= 0.02 * r.plan_area.1, "{}: plan area {:?}", c.name, r.plan_area);
    assert_eq!(r.islands.0, r.islands.1, "{}: islands ≥ 1 m²", c.name);
    assert_eq!(r.reach_disagree, 0, "{}: reachability of random pairs", c.name);
    assert!(r.geo_errors.len() > 150, "{}: only {} pairs measured", c.name, r.geo_errors.len());
    assert!(r.geo_mean() < 0.02 && r.geo_p95() < 0.05, "{}: mean {}, p95 {}", c.name, r.geo_mean(), r.geo_p95());
    assert_eq!(r.steps, steps.len());
    assert_eq!(r.steps_within(0.01), r.steps, "{}: steps beyond 1 cm, worst {} m", c.name, r.step_worst());
    if r.steps >= 1000 {
        assert!(r.blocked > 100, "{}: the steps must test walls: only {} were blocked", c.name, r.blocked);
    }
}

#[test]
fn generated_apartments_match_recast_and_detour() {
    for (seed, floors) in [(0u64, 1u32), (1, 1), (3, 2)] {
        acceptance(&apartment(seed, floors), seed + 11, 200);
    }
}

/// 1,000 steps of 0.25 m from random points within 0.5 m of a wall or furniture, in random
/// directions (so many are blocked), with and without sliding: the end points agree with
/// habitat-sim's `tryStep` over Detour within 1 cm.
#[test]
fn try_step_ends_where_habitat_sims_does() {
    let c = apartment(2, 1);
    let steps = compare::wall_steps(&c.ours, 5, 1000);
    assert_eq!(steps.len(), 1000);
    let r = compare::compare(&c.ours, &c.theirs, &[], &steps);
    eprintln!("1000 steps ({} blocked or slid): worst difference {:.2e} m", r.blocked, r.step_worst());
    assert_eq!(r.steps_within(0.01), 1000, "worst {} m", r.step_worst());
    assert!(r.blocked > 100, "the steps must test walls: only {} were blocked", r.blocked);
}

/// The render benchmark's rooms (`scripts/make_perf_scenes.py`: 20 m × 20 m, 300 and 600
/// furniture and clutter objects, ~100k and ~1M triangles), with the apartments' acceptance.
#[test]
fn perf_rooms_match_recast_and_detour() {
    let Some(dir) = modnav_testkit::perf_scenes() else { return };
    for file in ["room_100k.obj", "room_1m.obj"] {
        let scene = modnav_scene::load_scene(&dir.join(file), None).unwrap();
        let s = NavSettings::objectnav();
        let soup = scene.collision_triangles(s.include_static_objects);
        let ours = Navigator::build(&soup, &s).unwrap();
        let theirs = Detour::build(&soup.positions, &soup.triangles, &s);
        acceptance(&Case { name: file.into(), ours, theirs }, 7, 200);
    }
}
