//! Criterion bench: one simulator step (collision rule, GPS/compass) without sensors, and the
//! greedy follower's decision on the true navmesh. `modnav bench sim` measures whole episodes with
//! rendering (`modnav_eval::bench`).

use criterion::{criterion_group, criterion_main, Criterion};
use modnav_nav::{NavMesh, NavSettings, Navigator};
use modnav_sim::{Action, AgentConfig, GreedyFollower, NavSpace, SensorBackend, Simulator};
use std::sync::Arc;

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 0, rooms: 4, floors: 1, detail: 1 },
        dir.path(),
    )
    .expect("generate");
    let scene = Arc::new(modnav_scene::load_scene(&r.scene_instance, None).expect("load"));
    let nav = Arc::new(Navigator::new(
        NavMesh::build(&scene.collision_triangles(true), &NavSettings::objectnav()).expect("navmesh"),
    ));
    let mut rng = modnav_core::Rng::new(3);
    let start = nav.random_navigable_point(&mut rng, Some(0)).expect("point");
    let goal = nav.random_navigable_point(&mut rng, Some(0)).expect("point");
    let mut sim = Simulator::new(scene, nav.clone(), AgentConfig::default(), SensorBackend::None).expect("simulator");
    sim.reset(start, glam::Quat::IDENTITY).expect("reset");
    let mut g = c.benchmark_group("sim");
    g.sample_size(20);
    let actions = [Action::MoveForward, Action::TurnLeft, Action::MoveForward, Action::TurnRight];
    let mut i = 0;
    g.bench_function("step_without_sensors", |b| {
        b.iter(|| {
            i += 1;
            sim.step(actions[i % actions.len()]).expect("step")
        })
    });
    let mut follower = GreedyFollower::new(0.1, 0.25, 30.0);
    let goals = [goal];
    g.bench_function("greedy_follower_decision", |b| {
        b.iter(|| {
            let space = NavSpace { nav: &nav, goals: &goals, sliding: false };
            follower.next_action(&space, start, glam::Quat::IDENTITY)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
