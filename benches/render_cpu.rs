//! Criterion bench: depth + semantic frames from the CPU rasteriser on a generated apartment at
//! 256×256. `modnav bench render --cpu` prints the same figure (`modnav_render::bench`), and
//! `modnav bench render` the wgpu sensors' frames per second.

use criterion::{criterion_group, criterion_main, Criterion};
use modnav_core::Intrinsics;

fn bench(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed: 0, rooms: 4, floors: 1, detail: 1 },
        dir.path(),
    )
    .expect("generate");
    let scene = modnav_scene::load_scene(&r.scene_instance, None).expect("load");
    let poses = modnav_render::bench::default_poses(&scene);
    let k = Intrinsics::from_hfov_deg(256, 256, 90.0).expect("intrinsics");
    let raster = modnav_render::CpuRasterizer::new(&scene);
    let (mut d, mut s) = raster.render(&poses[0], &k);
    let mut g = c.benchmark_group("render");
    g.sample_size(20);
    let mut i = 0;
    g.bench_function("cpu_depth_semantic_256", |b| {
        b.iter(|| {
            i = (i + 1) % poses.len();
            raster.render_into(&poses[i], &k, &mut d, &mut s)
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
