//! Criterion bench: loading a generated ≥1M-triangle synthetic scene through the HSSD loader.
//! Run with `cargo bench -p modnav_scene --bench scene_load`; `modnav bench scene` prints the same
//! figure with peak memory.

use criterion::{criterion_group, criterion_main, Criterion};
use modnav_scene::synth::{generate, GenOptions};

fn bench_load(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let r = generate(&GenOptions { seed: 0, rooms: 4, floors: 1, detail: 60 }, dir.path()).expect("generate");
    let scene = modnav_scene::load_scene(&r.scene_instance, None).expect("load");
    assert!(scene.triangle_count() >= 1_000_000, "only {} triangles", scene.triangle_count());
    let mut g = c.benchmark_group("scene_load");
    g.sample_size(10);
    g.bench_function(format!("synth_detail60_{}k_tris", scene.triangle_count() / 1000), |b| {
        b.iter(|| modnav_scene::load_scene(&r.scene_instance, None).expect("load"))
    });
    g.finish();
}

criterion_group!(benches, bench_load);
criterion_main!(benches);
