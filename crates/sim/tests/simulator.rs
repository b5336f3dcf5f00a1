//! The simulator on generated apartments: Habitat's movement and collision rule, GPS+compass by
//! hand, and the oracle greedy follower reaching seeded PointGoal targets.

use glam::{Quat, Vec3};
use modnav_core::Rng;
use modnav_nav::{NavMesh, NavSettings, Navigator};
use modnav_scene::synth::{generate, GenOptions};
use modnav_sim::{Action, AgentConfig, GreedyFollower, NavSpace, SensorBackend, Simulator};
use std::sync::Arc;

fn sim(seed: u64, floors: u32) -> Simulator {
    let dir = tempfile::tempdir().unwrap();
    let r = generate(&GenOptions { seed, rooms: 4, floors, detail: 1 }, dir.path()).unwrap();
    let scene = modnav_scene::load_scene(&r.scene_instance, None).unwrap();
    let nav = Navigator::new(NavMesh::build(&scene.collision_triangles(true), &NavSettings::objectnav()).unwrap());
    Simulator::new(Arc::new(scene), Arc::new(nav), AgentConfig::default(), SensorBackend::None).unwrap()
}

/// A start with at least 1 m of clearance ahead (−Z), found by probing seeded points.
fn open_start(s: &Simulator, rng: &mut Rng) -> Vec3 {
    loop {
        let p = s.nav.random_navigable_point(rng, Some(0)).unwrap();
        if s.nav.try_step(p, p + Vec3::new(0.0, 0.0, -1.0), false).distance(p) > 0.999 {
            return p;
        }
    }
}

#[test]
fn moves_turns_and_looks_as_habitat() {
    let mut s = sim(1, 1);
    let mut rng = Rng::new(5);
    let p = open_start(&s, &mut rng);
    s.reset(p, Quat::IDENTITY).unwrap();
    let o = s.step(Action::MoveForward).unwrap();
    assert!(!o.collided);
    assert!((o.state.position - (p + Vec3::new(0.0, 0.0, -0.25))).length() < 1e-4);
    // GPS is [forward, right] of the start frame; compass 0.
    assert!((o.gps[0] - 0.25).abs() < 1e-4 && o.gps[1].abs() < 1e-4 && o.compass.abs() < 1e-5);
    // Turn left 30° three times = 90° CCW: forward is now −X; compass +π/2.
    for _ in 0..3 {
        s.step(Action::TurnLeft).unwrap();
    }
    let o = s.step(Action::MoveForward).unwrap();
    assert!((o.compass - std::f32::consts::FRAC_PI_2).abs() < 1e-4, "{}", o.compass);
    if !o.collided {
        // Moved 0.25 to the start's left: GPS right = −0.25.
        assert!((o.gps[0] - 0.25).abs() < 1e-3 && (o.gps[1] + 0.25).abs() < 1e-3, "{:?}", o.gps);
    }
    // Look up tilts the camera, not the body.
    let o = s.step(Action::LookUp).unwrap();
    assert!((o.camera.forward().y - 0.5).abs() < 1e-4);
    assert!(
        (o.state.rotation.dot(s.start().rotation * Quat::from_rotation_y(std::f32::consts::FRAC_PI_2))).abs() > 0.9999
    );
}

#[test]
fn walking_into_a_wall_collides_and_stops_at_the_boundary() {
    let mut s = sim(2, 1);
    let mut rng = Rng::new(9);
    let p = open_start(&s, &mut rng);
    s.reset(p, Quat::IDENTITY).unwrap();
    let mut collided_at = None;
    for i in 0..200 {
        let before = s.state().position;
        let o = s.step(Action::MoveForward).unwrap();
        if o.collided {
            // Stopped short of the full 0.25 m, still on the navmesh, and no sliding sideways.
            let moved = o.state.position - before;
            assert!(moved.length() < 0.25 - 1e-3);
            assert!(moved.x.abs() < 1e-4, "no sliding: {moved:?}");
            assert!(s.nav.is_navigable(o.state.position));
            collided_at = Some(i);
            break;
        }
    }
    assert!(collided_at.is_some(), "never reached a wall");
}

#[test]
fn oracle_follower_reaches_pointgoal_targets() {
    for (seed, floors) in [(3u64, 1u32), (4, 2)] {
        let mut s = sim(seed, floors);
        let mut rng = Rng::stream(seed, "pointgoal");
        let (mut reached, mut total) = (0, 0);
        while total < 40 {
            let a = s.nav.random_navigable_point(&mut rng, Some(0)).unwrap();
            let b = s.nav.random_navigable_point(&mut rng, Some(0)).unwrap();
            let g = s.nav.geodesic_distance(a, b);
            if !(1.0..30.0).contains(&g) {
                continue;
            }
            total += 1;
            let yaw = rng.range(-std::f32::consts::PI, std::f32::consts::PI);
            s.reset(a, Quat::from_rotation_y(yaw)).unwrap();
            let mut f = GreedyFollower::new(0.2, 0.25, 30.0);
            f.escape_on_error = true;
            let goals = [b];
            let mut why = "500 steps";
            for _ in 0..500 {
                let st = s.state();
                let space = NavSpace { nav: &s.nav, goals: &goals, sliding: false };
                match f.next_action(&space, st.position, st.rotation) {
                    Some(Action::Stop) => {
                        why = "stop";
                        break;
                    }
                    None => {
                        why = "error";
                        break;
                    }
                    Some(act) => {
                        s.act(act);
                    }
                }
            }
            // PointNav success: geodesic to the target below 0.2 m (habitat's PointNav threshold).
            if s.nav.geodesic_distance(s.state().position, b) < 0.2 {
                reached += 1;
            } else {
                eprintln!(
                    "seed {seed}: {a:?} -> {b:?} (geodesic {g}): {why}, left {}",
                    s.nav.geodesic_distance(s.state().position, b)
                );
            }
        }
        assert!(reached as f32 >= 0.99 * total as f32, "seed {seed}: {reached}/{total}");
    }
}

#[test]
fn cpu_rasteriser_observations_match_the_ray_caster() {
    let dir = tempfile::tempdir().unwrap();
    let r = generate(&GenOptions { seed: 3, rooms: 4, floors: 1, detail: 1 }, dir.path()).unwrap();
    let scene = Arc::new(modnav_scene::load_scene(&r.scene_instance, None).unwrap());
    let nav =
        Arc::new(Navigator::new(NavMesh::build(&scene.collision_triangles(true), &NavSettings::objectnav()).unwrap()));
    let cpu = SensorBackend::Cpu(Arc::new(modnav_render::CpuRasterizer::new(&scene)));
    let rays = SensorBackend::Raycast(Arc::new(modnav_render::RaycastSensor::new(&scene).unwrap()));
    let mut a = Simulator::new(scene.clone(), nav.clone(), AgentConfig::default(), cpu).unwrap();
    let mut b = Simulator::new(scene, nav, AgentConfig::default(), rays).unwrap();
    let p = open_start(&a, &mut Rng::new(9));
    let (oa, ob) = (a.reset(p, Quat::IDENTITY).unwrap(), b.reset(p, Quat::IDENTITY).unwrap());
    assert!(oa.rgb.is_none(), "the CPU rasteriser has no RGB");
    let (da, db) = (oa.depth.unwrap(), ob.depth.unwrap());
    let (sa, sb) = (oa.semantic.unwrap(), ob.semantic.unwrap());
    assert_eq!((da.width, da.height), (db.width, db.height));
    // Same surfaces: nearly every pixel within 2 cm and with the same id (edges may differ).
    let n = da.data.len();
    let close = da.data.iter().zip(&db.data).filter(|(x, y)| (*x - *y).abs() < 0.02).count();
    let same = sa.data.iter().zip(&sb.data).filter(|(x, y)| x == y).count();
    assert!(close * 100 >= n * 98 && same * 100 >= n * 98, "depth {close}/{n}, ids {same}/{n}");
    assert!(da.data.iter().filter(|z| **z > 0.0).count() * 2 > n);
}
