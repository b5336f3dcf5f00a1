//! `modnav bench map`: `update_map` time per frame of every mapper at 256×256 and 640×480 on
//! synthetic frames ([`crate::bench_frames`]), and the IMPRINT grid's memory over a 50 m extent
//! against dense grids (computed).

use crate::bench_frames::{frame, pose};
use crate::*;
use std::time::Instant;

/// One mapper's update time.
#[derive(Debug, Clone)]
pub struct UpdateTime {
    /// Mapper name.
    pub mapper: &'static str,
    /// Width × height.
    pub resolution: (u32, u32),
    /// Milliseconds per `update_map`, mean over the frames.
    pub ms_per_frame: f64,
}

/// `update_map` time of every mapper over `frames` frames at 256×256 (90°) and 640×480 (79°),
/// IMPRINT with `dim`-dimensional embeddings.
pub fn update_times(frames: usize, dim: usize) -> Result<Vec<UpdateTime>, MapError> {
    let emb: Vec<f32> = (0..dim).map(|i| ((i * 7919) % 101) as f32 / 101.0).collect();
    let mut out = Vec::new();
    for (w, h, hfov) in [(256u32, 256u32, 90.0f32), (640, 480, 79.0)] {
        let f = frame(w, h, hfov, 4.0, 10.0);
        let mut mappers: Vec<(Box<dyn Mapper>, Payload<'_>)> = vec![
            (Box::new(ObstacleMap::new(ObstacleMapConfig::vlfm_hm3d(f.sensor))), Payload::None),
            (Box::new(ValueMap::new(ValueMapConfig::vlfm(f.sensor))), Payload::Score(0.5)),
            (Box::new(SemanticMap::new(SemanticMapConfig::semexp(f.sensor))), Payload::ClassMask(&f.classes)),
            (Box::new(EmbeddingGridMap::new(EmbeddingGridConfig::imprint(f.sensor))), Payload::Global(&emb)),
        ];
        for (m, payload) in &mut mappers {
            let t = Instant::now();
            for i in 0..frames {
                m.update_map(&f.rgb, &f.depth, &pose(i), payload)?;
            }
            out.push(UpdateTime {
                mapper: m.name(),
                resolution: (w, h),
                ms_per_frame: t.elapsed().as_secs_f64() * 1000.0 / frames.max(1) as f64,
            });
        }
    }
    Ok(out)
}

/// The IMPRINT grid's memory after a sweep over a 48 m × 48 m area (13 × 13 places, 4 headings).
#[derive(Debug, Clone)]
pub struct GridMemory {
    /// Embedding dimension.
    pub dim: usize,
    /// Cells written.
    pub cells: usize,
    /// Bytes the sparse grid holds.
    pub sparse_bytes: f64,
}

/// Measures [`GridMemory`] with `dim`-dimensional embeddings.
pub fn grid_memory(dim: usize) -> Result<GridMemory, MapError> {
    let emb: Vec<f32> = (0..dim).map(|i| ((i * 7919) % 101) as f32 / 101.0).collect();
    let f = frame(256, 256, 90.0, 10.0, 10.0);
    let mut grid = EmbeddingGridMap::new(EmbeddingGridConfig::imprint(f.sensor));
    for gx in 0..13 {
        for gy in 0..13 {
            for k in 0..4 {
                let p = CameraPose::level(
                    -24.0 + 4.0 * gx as f32,
                    -24.0 + 4.0 * gy as f32,
                    0.88,
                    k as f32 * std::f32::consts::FRAC_PI_2,
                );
                grid.update_map(&f.rgb, &f.depth, &p, &Payload::Global(&emb))?;
            }
        }
    }
    Ok(GridMemory { dim, cells: grid.len(), sparse_bytes: grid.get_map().bytes as f64 })
}

/// The two Markdown tables `modnav bench map` prints.
pub fn markdown(times: &[UpdateTime], frames: usize, mem: &GridMemory) -> String {
    let mut s = format!("| mapper | resolution | update_map (ms/frame, mean of {frames}) |\n|---|---|---|\n");
    for t in times {
        s += &format!("| {} | {}×{} | {:.2} |\n", t.mapper, t.resolution.0, t.resolution.1, t.ms_per_frame);
    }
    let dim = mem.dim;
    let dense_vlfm = 1000.0 * 1000.0 * dim as f64 * 4.0;
    let dense_1m = 50.0 * 50.0 * dim as f64 * 4.0;
    s += &format!("\n| map (50 m extent, {dim}-d f32) | cells | bytes | vs dense 5 cm |\n|---|---|---|---|\n");
    s += &format!(
        "| IMPRINT sparse 1 m grid (measured) | {} | {:.2} MiB | {:.3} % ({:.2} % reduction) |\n",
        mem.cells,
        mem.sparse_bytes / 1048576.0,
        100.0 * mem.sparse_bytes / dense_vlfm,
        100.0 - 100.0 * mem.sparse_bytes / dense_vlfm
    );
    s += &format!(
        "| dense 1 m grid (computed) | 2500 | {:.2} MiB | {:.3} % |\n",
        dense_1m / 1048576.0,
        100.0 * dense_1m / dense_vlfm
    );
    s += &format!(
        "| dense VLFM-resolution 5 cm map (computed) | 1000000 | {:.2} GiB | 100 % |\n",
        dense_vlfm / 1073741824.0
    );
    s
}
