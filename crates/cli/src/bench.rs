//! `modnav bench scene`: load time and memory of a (generated) scene.

use anyhow::{bail, Context, Result};
use clap::Subcommand;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Subcommand)]
pub enum BenchCommand {
    /// Scene loading: wall time per load and peak resident memory.
    Scene {
        /// Scene to load; without it a synthetic scene is generated (in a child process) first.
        scene: Option<PathBuf>,
        /// Stage tessellation of the generated scene (21 gives over 1M triangles with 4 rooms).
        #[arg(long, default_value_t = 21)]
        detail: u32,
        /// Loads to time.
        #[arg(long, default_value_t = 3)]
        runs: u32,
        /// Print one JSON line.
        #[arg(long)]
        json: bool,
    },
}

/// Peak resident set size of this process in bytes (Linux `VmHWM`).
pub fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
}

pub fn run(cmd: BenchCommand) -> Result<()> {
    let BenchCommand::Scene { scene, detail, runs, json } = cmd;
    let scene = match scene {
        Some(s) => s,
        None => {
            let dir = std::env::temp_dir().join(format!("modnav-bench-scene-{detail}"));
            let si = dir.join("scenes/synth_0.scene_instance.json");
            if !si.exists() {
                let exe = std::env::current_exe()?;
                let st = std::process::Command::new(exe)
                    .args(["scene", "gen", "--seed", "0", "--detail", &detail.to_string(), "--out"])
                    .arg(&dir)
                    .status()
                    .context("running `modnav scene gen`")?;
                if !st.success() {
                    bail!("scene generation failed");
                }
            }
            si
        }
    };
    let rss0 = peak_rss().unwrap_or(0);
    let mut times = Vec::new();
    let mut info = (0, 0, 0, 0);
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        let s = modnav_scene::load_scene(&scene, None)?;
        times.push(t.elapsed().as_secs_f64());
        info = (s.triangle_count(), s.vertex_count(), s.objects.len(), s.heap_bytes());
    }
    times.sort_by(f64::total_cmp);
    let median = times[times.len() / 2];
    let rss = peak_rss().unwrap_or(0);
    if json {
        println!(
            "{}",
            serde_json::json!({"scene": scene, "triangles": info.0, "vertices": info.1, "objects": info.2, "load_s_median": median,
                               "load_s_min": times[0], "scene_bytes": info.3, "peak_rss_bytes": rss, "rss_before_bytes": rss0})
        );
    } else {
        println!(
            "| scene | triangles | objects | load (median of {}) | load (min) | scene data | peak RSS |",
            times.len()
        );
        println!("|---|---|---|---|---|---|---|");
        println!(
            "| {} | {} | {} | {:.3} s | {:.3} s | {:.1} MiB | {:.1} MiB |",
            scene.display(),
            info.0,
            info.2,
            median,
            times[0],
            info.3 as f64 / 1048576.0,
            rss as f64 / 1048576.0
        );
    }
    Ok(())
}
