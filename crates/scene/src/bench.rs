//! `modnav bench scene`: wall time per load of a scene file and the process' peak resident memory.

use crate::error::Result;
use std::path::Path;
use std::time::Instant;

/// What `runs` loads of one scene measured.
#[derive(Debug, Clone)]
pub struct LoadBench {
    /// Triangles.
    pub triangles: usize,
    /// Vertices.
    pub vertices: usize,
    /// Object instances.
    pub objects: usize,
    /// Bytes of geometry and textures.
    pub scene_bytes: usize,
    /// Median load time, seconds.
    pub median_s: f64,
    /// Fastest load, seconds.
    pub min_s: f64,
    /// Loads timed.
    pub runs: usize,
    /// Peak resident memory before the first load and after the last, bytes (Linux).
    pub rss_before: Option<u64>,
    /// Peak resident memory after the loads, bytes.
    pub peak_rss: Option<u64>,
}

/// Loads `path` `runs` times (at least once).
pub fn load(path: &Path, runs: usize) -> Result<LoadBench> {
    let rss_before = modnav_core::fs::peak_rss_bytes();
    let mut times = Vec::new();
    let mut info = (0, 0, 0, 0);
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let s = crate::load_scene(path, None)?;
        times.push(t.elapsed().as_secs_f64());
        info = (s.triangle_count(), s.vertex_count(), s.objects.len(), s.heap_bytes());
    }
    times.sort_by(f64::total_cmp);
    Ok(LoadBench {
        triangles: info.0,
        vertices: info.1,
        objects: info.2,
        scene_bytes: info.3,
        median_s: times[times.len() / 2],
        min_s: times[0],
        runs: times.len(),
        rss_before,
        peak_rss: modnav_core::fs::peak_rss_bytes(),
    })
}

impl LoadBench {
    /// The Markdown table for scene `name`.
    pub fn markdown(&self, name: &str) -> String {
        format!(
            "| scene | triangles | objects | load (median of {}) | load (min) | scene data | peak RSS |\n|---|---|---|---|---|---|---|\n| {name} | {} | {} | {:.3} s | {:.3} s | {:.1} MiB | {:.1} MiB |\n",
            self.runs,
            self.triangles,
            self.objects,
            self.median_s,
            self.min_s,
            self.scene_bytes as f64 / 1048576.0,
            self.peak_rss.unwrap_or(0) as f64 / 1048576.0
        )
    }

    /// One JSON object (the fields of the old `--json` line).
    pub fn json(&self, name: &str) -> serde_json::Value {
        serde_json::json!({"scene": name, "triangles": self.triangles, "vertices": self.vertices, "objects": self.objects,
            "load_s_median": self.median_s, "load_s_min": self.min_s, "scene_bytes": self.scene_bytes,
            "peak_rss_bytes": self.peak_rss.unwrap_or(0), "rss_before_bytes": self.rss_before.unwrap_or(0)})
    }
}
