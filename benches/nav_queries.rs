//! Criterion bench: navmesh build and geodesic queries on a generated apartment.
//! `modnav bench nav` prints the same figures (and more) as a table (`modnav_nav::bench`).

use criterion::{criterion_group, criterion_main, Criterion};
use modnav_nav::{NavMesh, NavSettings, Navigator};

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 0, rooms: 4, floors: 1, detail: 1 },
        dir.path(),
    )
    .expect("generate");
    let scene = modnav_scene::load_scene(&r.scene_instance, None).expect("load");
    let s = NavSettings::objectnav();
    let soup = scene.collision_triangles(s.include_static_objects);
    let mut g = c.benchmark_group("nav");
    g.sample_size(10);
    g.bench_function("build_apartment", |b| b.iter(|| NavMesh::build(&soup, &s).expect("navmesh")));
    let nav = Navigator::new(NavMesh::build(&soup, &s).expect("navmesh"));
    let mut rng = modnav_core::Rng::new(1);
    let pts: Vec<_> = (0..200).map(|_| nav.random_navigable_point(&mut rng, Some(0)).expect("point")).collect();
    let mut i = 0;
    g.bench_function("geodesic_point_to_point", |b| {
        b.iter(|| {
            i = (i + 2) % pts.len();
            nav.geodesic_distance(pts[i], pts[(i + 1) % pts.len()])
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
