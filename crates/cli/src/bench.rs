//! `modnav bench …`: each benchmark's logic lives in the crate it measures (`modnav_scene::bench`,
//! `modnav_nav::bench`, `modnav_render::bench`, `modnav_map::bench`, `modnav_eval::bench`,
//! `modnav_embed::bench`, `modnav_retrieve::bench`); this module picks inputs and prints.

use anyhow::{bail, Context, Result};
use clap::Subcommand;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Subcommand)]
pub enum BenchCommand {
    /// Sensor frames per second (RGB, depth, semantic, and all three).
    Render {
        /// Scene.
        scene: PathBuf,
        /// Poses file (`{"poses": [{"position": [x,y,z], "rotation": [x,y,z,w]}, ...]}`).
        #[arg(long)]
        poses: Option<PathBuf>,
        /// Width.
        #[arg(long, default_value_t = 256)]
        width: u32,
        /// Height.
        #[arg(long, default_value_t = 256)]
        height: u32,
        /// Horizontal field of view (degrees).
        #[arg(long, default_value_t = 90.0)]
        hfov: f32,
        /// Frames per measurement.
        #[arg(long, default_value_t = 60)]
        frames: usize,
        /// Poses per submission (sensor batches, at most 16 per submission).
        #[arg(long, default_value_t = 1)]
        batch: usize,
        /// Depth and semantic from the CPU rasteriser instead of wgpu (no RGB; `fps` is depth + semantic).
        #[arg(long)]
        cpu: bool,
        /// One JSON line.
        #[arg(long)]
        json: bool,
    },
    /// Navmesh build time and memory, and geodesic queries per second.
    Nav {
        /// Scenes to measure (any format `scene info` takes); without any, a generated apartment.
        scenes: Vec<PathBuf>,
        /// Point-to-point queries to time.
        #[arg(long, default_value_t = 2000)]
        queries: usize,
        /// Goal points per multi-goal query.
        #[arg(long, default_value_t = 1000)]
        goals: usize,
        /// ObjectNav agent (radius 0.18, height 0.88) instead of habitat-sim's defaults.
        #[arg(long)]
        objectnav: bool,
        /// Navmesh rules: habitat (habitat-sim's Recast/Detour, the default) or physical.
        #[arg(long, default_value = "habitat")]
        fidelity: modnav_nav::Fidelity,
    },
    /// Mapper `update_map` time per frame at 256×256 and 640×480, and IMPRINT memory over 50 m.
    Map {
        /// Frames per mapper and resolution.
        #[arg(long, default_value_t = 24)]
        frames: usize,
        /// Embedding dimension for the IMPRINT grid.
        #[arg(long, default_value_t = 768)]
        dim: usize,
    },
    /// Simulator steps/s (render + step) and oracle episodes/min on generated apartments, at
    /// 256×256 and 640×480 with 1 and 2 workers; and view-point/episode generation rates.
    Sim {
        /// Episodes per measurement (taken from a dataset built from two generated apartments).
        #[arg(long, default_value_t = 40)]
        episodes: usize,
        /// Measure these policies instead (comma-separated, e.g. `oracle,imprint`): steps/s and
        /// the per-step split at each `--resolutions`, on the same episodes.
        #[arg(long, value_delimiter = ',')]
        policy: Vec<modnav_eval::PolicyKind>,
        /// Resolutions for `--policy` (comma-separated WxH).
        #[arg(long, value_delimiter = ',', default_value = "160x120,640x480")]
        resolutions: Vec<String>,
        /// Workers for `--policy` (comma-separated: a row per count, e.g. `1,2,4`).
        #[arg(long, value_delimiter = ',', default_value = "2")]
        workers: Vec<usize>,
        /// Print JSON lines.
        #[arg(long)]
        json: bool,
        /// Videos during the `--policy` runs: `none` (default), `failures` or `all` (their cost is
        /// the table's last column).
        #[arg(long, default_value = "none")]
        video: modnav_eval::media::VideoChoice,
        /// Rounds of `--policy` runs, interleaved (every policy at a resolution, then again): each
        /// figure is the median over rounds, "× oracle" the median of the rounds' ratios (the
        /// policies of one round run back to back, so a machine's drift moves both).
        #[arg(long, default_value_t = 1)]
        rounds: usize,
        /// Render every worker's observations through one shared sensor service (poses batched
        /// across workers).
        #[arg(long)]
        shared_sensors: bool,
    },
    /// Embeddings per second for each encoder at batch 1 and 16, and retrieval time from the cache
    /// for 15 images.
    Embed {
        /// Model manifest of the ONNX backend (default: the installed EfficientNet-Lite0).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Images per measurement.
        #[arg(long, default_value_t = 64)]
        images: usize,
    },
    /// Scene loading: wall time per load and peak resident memory.
    Scene {
        /// Scene to load; without it a synthetic scene is generated (in a child process) first.
        scene: Option<PathBuf>,
        /// Stage tessellation of the generated scene (60 gives over 1M triangles with 4 rooms).
        #[arg(long, default_value_t = 60)]
        detail: u32,
        /// Loads to time.
        #[arg(long, default_value_t = 3)]
        runs: u32,
        /// Print one JSON line.
        #[arg(long)]
        json: bool,
    },
}

pub fn run(cmd: BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Map { frames, dim } => {
            let times = modnav_map::bench::update_times(frames, dim)?;
            let mem = modnav_map::bench::grid_memory(dim)?;
            print!("{}", modnav_map::bench::markdown(&times, frames, &mem));
            Ok(())
        }
        BenchCommand::Render { scene, poses, width, height, hfov, frames, batch, cpu, json } => {
            crate::render_cmd::bench(&scene, poses, (width, height, hfov), frames, batch, cpu, json)
        }
        BenchCommand::Nav { scenes, queries, goals, objectnav, fidelity } => {
            bench_nav(scenes, queries, goals, objectnav, fidelity)
        }
        BenchCommand::Scene { scene, detail, runs, json } => bench_scene(scene, detail, runs, json),
        BenchCommand::Sim { episodes, policy, resolutions, workers, json, video, rounds, shared_sensors }
            if !policy.is_empty() =>
        {
            let res =
                resolutions.iter().map(|r| modnav_eval::options::parse_resolution(r)).collect::<Result<Vec<_>, _>>()?;
            let rows = modnav_eval::bench::policies(&modnav_eval::bench::PolicyBench {
                policies: policy,
                resolutions: res,
                episodes,
                workers,
                video,
                rounds,
                shared_sensors,
            })?;
            if json {
                for r in &rows {
                    println!("{}", serde_json::to_string(r)?);
                }
            } else {
                print!("{}", modnav_eval::bench::policies_markdown(&rows));
            }
            Ok(())
        }
        BenchCommand::Sim { episodes, json, .. } => {
            let b = modnav_eval::bench::sim(episodes)?;
            if json {
                for line in b.json_lines() {
                    println!("{line}");
                }
            } else {
                print!("{}", b.markdown());
            }
            Ok(())
        }
        BenchCommand::Embed { model, images } => bench_embed(model, images),
    }
}

fn bench_nav(
    mut scenes: Vec<PathBuf>,
    queries: usize,
    goals: usize,
    objectnav: bool,
    fidelity: modnav_nav::Fidelity,
) -> Result<()> {
    use modnav_nav::NavSettings;
    if scenes.is_empty() {
        let dir = std::env::temp_dir().join("modnav-bench-nav");
        let r = modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed: 0, rooms: 4, floors: 1, detail: 1 },
            &dir,
        )?;
        scenes.push(r.scene_instance);
    }
    let mut settings = if objectnav {
        NavSettings::objectnav()
    } else {
        NavSettings { include_static_objects: true, ..NavSettings::default() }
    };
    settings.fidelity = fidelity;
    println!("fidelity: {}", fidelity.name());
    print!("{}", modnav_nav::bench::NavBench::header(goals));
    for scene in scenes {
        let t = Instant::now();
        let s = modnav_scene::load_scene(&scene, None)?;
        let load = t.elapsed().as_secs_f64();
        let b = modnav_nav::bench::measure(
            &s.collision_triangles(settings.include_static_objects),
            &settings,
            queries,
            goals,
        )
        .with_context(|| scene.display().to_string())?;
        let name = scene.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        print!("{}", b.row(&name, load));
    }
    Ok(())
}

fn bench_scene(scene: Option<PathBuf>, detail: u32, runs: u32, json: bool) -> Result<()> {
    let scene = match scene {
        Some(s) => s,
        None => {
            // Generated in a child process, so this process' peak memory is the loader's alone.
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
    let b = modnav_scene::bench::load(&scene, runs as usize)?;
    let name = scene.display().to_string();
    if json {
        println!("{}", b.json(&name));
    } else {
        print!("{}", b.markdown(&name));
    }
    Ok(())
}

fn bench_embed(model: Option<PathBuf>, n: usize) -> Result<()> {
    use modnav_embed::Encoder;
    let frames = modnav_embed::bench::frames(n);
    let mut encoders: Vec<Box<dyn Encoder>> = vec![Box::new(modnav_embed::AppearanceEncoder)];
    let model = model.or_else(|| {
        modnav_core::fs::tools_dir().map(|t| t.join("models/efficientnet-lite0/model.toml")).filter(|m| m.is_file())
    });
    match model {
        Some(m) => encoders.push(Box::new(modnav_embed::OnnxEncoder::open(&m)?)),
        None => {
            eprintln!("note: no EfficientNet-Lite0 model found; ONNX rows skipped (scripts/setup-deps.sh installs it)")
        }
    }
    println!("| encoder | dim | batch | embeddings/s (640×480 input) |");
    println!("|---|---:|---:|---:|");
    for e in &encoders {
        for batch in [1usize, 16] {
            let rate = modnav_embed::bench::rate(e.as_ref(), &frames, batch)?;
            println!("| {} | {} | {batch} | {rate:.1} |", e.name(), e.dim());
        }
    }
    let dir = std::env::temp_dir().join(format!("modnav-bench-retrieve-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let images: Vec<_> = frames.iter().cycle().take(15).cloned().collect();
    let ms = modnav_retrieve::bench::cached_fetch_ms(&dir, &images, 10);
    let _ = std::fs::remove_dir_all(&dir);
    println!("\nretrieval from the cache, 15 JPEG images 640×480 (read, SHA-256 check, decode): {:.1} ms", ms?);
    Ok(())
}
