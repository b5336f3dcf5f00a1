//! `modnav bench render`: sensor frames per second on a scene, for every sensor subset on the GPU
//! path (wgpu) and for depth + semantic on the CPU rasteriser, over a list of poses (a poses file
//! as `scripts/make_perf_scenes.py` writes it, or twelve headings at the scene's centre).

use crate::{CpuRasterizer, Frame, RenderError, Renderer, Sensors};
use modnav_core::{frame::quat_from_episode, InputError, Intrinsics, Pose};
use modnav_scene::Scene;
use serde::Serialize;
use std::path::Path;
use std::time::Instant;

/// Reads `{"poses": [{"position": [x,y,z], "rotation": [x,y,z,w]}, ...]}` (episode quaternion order).
pub fn read_poses(path: &Path) -> Result<Vec<Pose>, InputError> {
    let bytes = std::fs::read(path).map_err(|e| InputError::new(path, "", "a readable poses file").found(e))?;
    let v: serde_json::Value =
        serde_json::from_slice(&bytes).map_err(|e| InputError::new(path, "", "JSON").found(e))?;
    let list = v["poses"].as_array().ok_or_else(|| InputError::new(path, "poses", "an array"))?;
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            let num = |key: &str, n: usize| -> Result<Vec<f32>, InputError> {
                let field = format!("poses[{i}].{key}");
                let a = p[key]
                    .as_array()
                    .filter(|a| a.len() == n)
                    .ok_or_else(|| InputError::new(path, &field, format!("{n} numbers")))?;
                a.iter()
                    .map(|x| x.as_f64().map(|f| f as f32).ok_or_else(|| InputError::new(path, &field, "numbers")))
                    .collect()
            };
            let (t, q) = (num("position", 3)?, num("rotation", 4)?);
            let q = quat_from_episode([q[0], q[1], q[2], q[3]])
                .map_err(|e| e.in_file(path).under(&format!("poses[{i}].rotation")))?;
            Ok(Pose::new(glam::Vec3::new(t[0], t[1], t[2]), q))
        })
        .collect()
}

/// Twelve headings (30° apart) at the centre of the scene's bounds, 1.25 m above its floor.
pub fn default_poses(scene: &Scene) -> Vec<Pose> {
    let b = scene.bounds();
    let c = b.center();
    (0..12)
        .map(|i| Pose::from_yaw(glam::Vec3::new(c.x, b.min.y + 1.25, c.z), i as f32 * std::f32::consts::PI / 6.0))
        .collect()
}

/// Frames per second of one measurement.
#[derive(Debug, Clone, Serialize)]
pub struct RenderFps {
    /// RGB + depth + semantic (for the CPU rasteriser: depth + semantic).
    pub fps: f64,
    /// RGB + depth (the peers' workload); `None` on the CPU rasteriser.
    pub fps_rgbd: Option<f64>,
    /// RGB only; `None` on the CPU rasteriser.
    pub fps_rgb: Option<f64>,
    /// Depth only.
    pub fps_depth: f64,
    /// Semantic only.
    pub fps_semantic: f64,
    /// The adapter (or `CPU rasteriser, N threads`).
    pub adapter: String,
    /// Which renderer measured.
    pub renderer: String,
    /// Triangles in the scene.
    pub triangles: usize,
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Poses per submission (GPU).
    pub batch: usize,
}

/// Frames per second on the GPU path: `frames` poses cycled from `poses`, `batch` per submission,
/// frames reused across batches as a sensor loop would (no allocation per frame).
pub fn gpu_fps(
    scene: &Scene,
    poses: &[Pose],
    k: &Intrinsics,
    frames: usize,
    batch: usize,
) -> Result<RenderFps, RenderError> {
    let batch = batch.max(1);
    let order: Vec<Pose> = (0..frames.max(1)).map(|i| poses[i % poses.len().max(1)]).collect();
    let mut r = Renderer::from_env()?;
    let gpu = r.upload(scene);
    let mut out: Vec<Frame> = Vec::new();
    let mut fps = |sensors: Sensors| -> Result<f64, RenderError> {
        r.render_batch_into(&gpu, &order[..batch.min(order.len())], k, sensors, &mut out)?;
        let t = Instant::now();
        for chunk in order.chunks(batch) {
            r.render_batch_into(&gpu, chunk, k, sensors, &mut out)?;
        }
        Ok(order.len() as f64 / t.elapsed().as_secs_f64())
    };
    let all = fps(Sensors::ALL)?;
    let rgbd = fps(Sensors { rgb: true, depth: true, semantic: false })?;
    let rgb = fps(Sensors { rgb: true, depth: false, semantic: false })?;
    let depth = fps(Sensors { rgb: false, depth: true, semantic: false })?;
    let semantic = fps(Sensors { rgb: false, depth: false, semantic: true })?;
    Ok(RenderFps {
        fps: all,
        fps_rgbd: Some(rgbd),
        fps_rgb: Some(rgb),
        fps_depth: depth,
        fps_semantic: semantic,
        adapter: r.adapter.clone(),
        renderer: format!("modnav (batch {batch})"),
        triangles: scene.triangle_count(),
        width: k.width,
        height: k.height,
        batch,
    })
}

/// Depth + semantic frames per second from the CPU rasteriser (all rayon threads).
pub fn cpu_fps(scene: &Scene, poses: &[Pose], k: &Intrinsics, frames: usize) -> RenderFps {
    let order: Vec<Pose> = (0..frames.max(1)).map(|i| poses[i % poses.len().max(1)]).collect();
    let r = CpuRasterizer::new(scene);
    let (mut d, mut sem) = r.render(&order[0], k);
    let t = Instant::now();
    for p in &order {
        r.render_into(p, k, &mut d, &mut sem);
    }
    let fps = order.len() as f64 / t.elapsed().as_secs_f64();
    RenderFps {
        fps,
        fps_rgbd: None,
        fps_rgb: None,
        fps_depth: fps,
        fps_semantic: fps,
        adapter: format!("CPU rasteriser, {} threads", rayon::current_num_threads()),
        renderer: "modnav CPU rasteriser (depth + semantic)".into(),
        triangles: scene.triangle_count(),
        width: k.width,
        height: k.height,
        batch: 1,
    }
}

impl RenderFps {
    /// The Markdown table `modnav bench render` prints for `scene`.
    pub fn markdown(&self, scene: &str) -> String {
        let opt = |v: Option<f64>| v.map(|v| format!("{v:.1}")).unwrap_or_else(|| "–".into());
        format!(
            "| scene | triangles | resolution | batch | adapter | RGB+D+S fps | RGB+D fps | RGB fps | depth fps | semantic fps |\n\
             |---|---|---|---|---|---|---|---|---|---|\n\
             | {scene} | {} | {}×{} | {} | {} | {:.1} | {} | {} | {:.1} | {:.1} |\n",
            self.triangles,
            self.width,
            self.height,
            self.batch,
            self.adapter,
            self.fps,
            opt(self.fps_rgbd),
            opt(self.fps_rgb),
            self.fps_depth,
            self.fps_semantic
        )
    }
}
