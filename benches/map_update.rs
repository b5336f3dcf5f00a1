//! Criterion bench: `update_map` per frame for each ModNav mapper at 256×256 and 640×480.
//! `modnav bench map` prints the same figures as a table, with IMPRINT's memory over 50 m.

use criterion::{criterion_group, criterion_main, Criterion};
use modnav_map::bench_frames::{frame, pose};
use modnav_map::*;

fn bench(c: &mut Criterion) {
    let emb = vec![0.1f32; 768];
    for (w, h, hfov) in [(256u32, 256u32, 90.0f32), (640, 480, 79.0)] {
        let f = frame(w, h, hfov, 4.0, 10.0);
        let mut g = c.benchmark_group(format!("update_map_{w}x{h}"));
        g.sample_size(10);
        let mut run = |name: &str, m: &mut dyn Mapper, p: Payload<'_>| {
            let mut i = 0;
            g.bench_function(name, |b| {
                b.iter(|| {
                    i += 1;
                    m.update_map(&f.rgb, &f.depth, &pose(i), &p).expect("update")
                })
            });
        };
        run("vlfm_obstacle", &mut ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(f.sensor)), Payload::None);
        run("vlfm_value", &mut ValueMap::new(ValueMapConfig::vlfm(f.sensor)), Payload::Score(0.5));
        run(
            "semexp_semantic",
            &mut SemanticMap::new(SemanticMapConfig::semexp(f.sensor)),
            Payload::ClassMask(&f.classes),
        );
        run("imprint_grid", &mut EmbeddingGridMap::new(EmbeddingGridConfig::imprint(f.sensor)), Payload::Global(&emb));
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
