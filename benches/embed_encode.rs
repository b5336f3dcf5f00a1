//! Criterion bench: the built-in appearance encoder on 640×480 frames at batch 1 and 16.
//! `modnav bench embed` prints the same rates for every encoder (`modnav_embed::bench`).

use criterion::{criterion_group, criterion_main, Criterion};
use modnav_embed::Encoder;

fn bench(c: &mut Criterion) {
    let frames = modnav_embed::bench::frames(16);
    let enc = modnav_embed::AppearanceEncoder;
    let mut g = c.benchmark_group("embed");
    g.sample_size(10);
    g.bench_function("appearance_batch1", |b| b.iter(|| enc.embed_images(&frames[..1]).expect("embed")));
    g.bench_function("appearance_batch16", |b| b.iter(|| enc.embed_images(&frames).expect("embed")));
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
