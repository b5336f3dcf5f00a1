//! `modnav bench scene`: load time and memory of a (generated) scene.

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
        /// Print JSON lines.
        #[arg(long)]
        json: bool,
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

/// Peak resident set size of this process in bytes (Linux `VmHWM`).
pub fn peak_rss() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
}

pub fn run(cmd: BenchCommand) -> Result<()> {
    match cmd {
        BenchCommand::Map { frames, dim } => bench_map(frames, dim),
        BenchCommand::Render { scene, poses, width, height, hfov, frames, batch, cpu, json } => {
            crate::render_cmd::bench(&scene, poses, (width, height, hfov), frames, batch, cpu, json)
        }
        BenchCommand::Nav { scenes, queries, goals, objectnav } => bench_nav(scenes, queries, goals, objectnav),
        BenchCommand::Scene { scene, detail, runs, json } => bench_scene(scene, detail, runs, json),
        BenchCommand::Sim { episodes, json } => bench_sim(episodes, json),
        BenchCommand::Embed { model, images } => bench_embed(model, images),
    }
}

fn bench_nav(mut scenes: Vec<PathBuf>, queries: usize, goals: usize, objectnav: bool) -> Result<()> {
    use modnav_core::Rng;
    use modnav_nav::{NavMesh, NavSettings, Navigator};
    use rayon::prelude::*;
    if scenes.is_empty() {
        let dir = std::env::temp_dir().join("modnav-bench-nav");
        let r = modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed: 0, rooms: 4, floors: 1, detail: 1 },
            &dir,
        )?;
        scenes.push(r.scene_instance);
    }
    let settings = if objectnav {
        NavSettings::objectnav()
    } else {
        NavSettings { include_static_objects: true, ..NavSettings::default() }
    };
    println!("| scene | triangles | load | navmesh build | visibility graph | cells / corners / islands | navmesh memory | p2p queries/s (1 thread) | p2p queries/s (2 threads) | to-{goals}-goals queries/s |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for scene in scenes {
        let t = Instant::now();
        let s = modnav_scene::load_scene(&scene, None)?;
        let load = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mesh = NavMesh::build(&s, &settings)?;
        let build = t.elapsed().as_secs_f64();
        let t = Instant::now();
        let nav = Navigator::new(mesh);
        let graph = t.elapsed().as_secs_f64();
        let mut rng = Rng::new(1);
        let pts: Vec<_> = (0..queries * 2)
            .map(|_| nav.mesh.random_navigable_point(&mut rng, Some(0)).expect("navigable point"))
            .collect();
        let t = Instant::now();
        let mut finite = 0;
        for q in pts.chunks(2) {
            finite += nav.geodesic_distance(q[0], q[1]).is_finite() as usize;
        }
        let qps1 = queries as f64 / t.elapsed().as_secs_f64();
        let t = Instant::now();
        let par: usize = pts.par_chunks(2).map(|q| nav.geodesic_distance(q[0], q[1]).is_finite() as usize).sum();
        let qps2 = queries as f64 / t.elapsed().as_secs_f64();
        assert_eq!(par, finite);
        let goal_pts: Vec<_> =
            (0..goals).map(|_| nav.mesh.random_navigable_point(&mut rng, Some(0)).expect("navigable point")).collect();
        let n_multi = (queries / 20).max(10);
        let t = Instant::now();
        for q in pts.iter().take(n_multi) {
            let _ = nav.geodesic_distance_to_any(*q, &goal_pts);
        }
        let qpsm = n_multi as f64 / t.elapsed().as_secs_f64();
        println!(
            "| {} | {} | {:.2} s | {:.2} s | {:.2} s | {} / {} / {} | {:.1} MiB | {:.0} | {:.0} | {:.0} |",
            scene.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default(),
            s.triangle_count(),
            load,
            build,
            graph,
            nav.mesh.nodes.len(),
            nav.graph.corners.len(),
            nav.mesh.num_islands(),
            nav.mesh.heap_bytes() as f64 / 1048576.0,
            qps1,
            qps2,
            qpsm
        );
    }
    Ok(())
}

fn bench_map(frames: usize, dim: usize) -> Result<()> {
    use modnav_map::bench_frames::{frame, pose};
    use modnav_map::*;
    println!("| mapper | resolution | update_map (ms/frame, mean of {frames}) |");
    println!("|---|---|---|");
    let emb: Vec<f32> = (0..dim).map(|i| ((i * 7919) % 101) as f32 / 101.0).collect();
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
            println!("| {} | {w}×{h} | {:.2} |", m.name(), t.elapsed().as_secs_f64() * 1000.0 / frames as f64);
        }
    }
    // Memory: IMPRINT over a 50 m extent, mapped by a sweep over a 48 m × 48 m area.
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
    let sparse = grid.get_map().bytes as f64;
    let dense_vlfm = 1000.0 * 1000.0 * dim as f64 * 4.0;
    let dense_1m = 50.0 * 50.0 * dim as f64 * 4.0;
    println!();
    println!("| map (50 m extent, {dim}-d f32) | cells | bytes | vs dense 5 cm |");
    println!("|---|---|---|---|");
    println!(
        "| IMPRINT sparse 1 m grid (measured) | {} | {:.2} MiB | {:.3} % ({:.2} % reduction) |",
        grid.len(),
        sparse / 1048576.0,
        100.0 * sparse / dense_vlfm,
        100.0 - 100.0 * sparse / dense_vlfm
    );
    println!(
        "| dense 1 m grid (computed) | 2500 | {:.2} MiB | {:.3} % |",
        dense_1m / 1048576.0,
        100.0 * dense_1m / dense_vlfm
    );
    println!("| dense VLFM-resolution 5 cm map (computed) | 1000000 | {:.2} GiB | 100 % |", dense_vlfm / 1073741824.0);
    Ok(())
}

fn bench_scene(scene: Option<PathBuf>, detail: u32, runs: u32, json: bool) -> Result<()> {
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

fn bench_sim(episodes: usize, json: bool) -> Result<()> {
    use modnav_dataset::builder::{build, BuildOptions, Los};
    use modnav_eval::runner::{run, RunOptions, SensorChoice};
    let dir = tempfile_dir("modnav-bench-sim")?;
    for (seed, floors) in [(41u64, 1u32), (42, 2)] {
        modnav_scene::synth::generate(
            &modnav_scene::synth::GenOptions { seed, rooms: 4, floors, detail: 1 },
            &dir.join("scenes"),
        )?;
    }
    let cache = dir.join("cache");
    println!("| what | backend / resolution | workers | rate |");
    println!("|---|---|---:|---:|");
    // Dataset generation: view points (candidates tested) per second and episodes per minute.
    for (los, name) in [(Los::Raycast, "raycast"), (Los::Gpu, "gpu")] {
        for workers in [1usize, 2] {
            let mut o = BuildOptions::new(dir.join("scenes"), dir.join(format!("ds_{name}_{workers}")));
            o.rare = true;
            o.los = los;
            o.workers = workers;
            o.cache = cache.clone();
            let t0 = std::time::Instant::now();
            let r = build(&o, &|_| {})?;
            let s = t0.elapsed().as_secs_f64();
            let (vps, epm) = (r.candidates as f64 / s, r.episodes as f64 / s * 60.0);
            if json {
                println!(
                    "{}",
                    serde_json::json!({"bench": "dataset", "los": name, "workers": workers, "candidates_per_s": vps, "view_points": r.view_points, "episodes_per_min": epm, "seconds": s})
                );
            } else {
                println!("| dataset build: candidates tested/s | {name} 640×480 | {workers} | {vps:.0} |");
                println!("| dataset build: episodes/min | {name} 640×480 | {workers} | {epm:.0} |");
            }
        }
    }
    let ds = dir.join("ds_raycast_1/val.json.gz");
    for (w, h) in [(256u32, 256u32), (640, 480)] {
        for workers in [1usize, 2] {
            let out = dir.join(format!("run_{w}_{workers}"));
            let _ = std::fs::remove_dir_all(&out);
            let mut o = RunOptions::new(ds.clone(), dir.join("scenes"), out);
            o.sensors = SensorChoice::Gpu;
            o.agent.width = w;
            o.agent.image_height = h;
            o.workers = workers;
            o.limit = Some(episodes);
            o.cache = cache.clone();
            let t0 = std::time::Instant::now();
            let s = run(&o, &|_| {})?;
            let secs = t0.elapsed().as_secs_f64();
            let steps_s = s.time.steps as f64 / secs;
            let epm = (s.overall.episodes + s.overall.errors) as f64 / secs * 60.0;
            if json {
                println!(
                    "{}",
                    serde_json::json!({"bench": "sim", "width": w, "height": h, "workers": workers, "steps_per_s": steps_s, "episodes_per_min": epm, "sim_ms_per_step": s.time.sim_ms, "policy_ms_per_step": s.time.policy_ms, "success": s.overall.success.mean})
                );
            } else {
                println!(
                    "| oracle: simulator steps/s (RGB-D-semantic + step) | wgpu {w}×{h} | {workers} | {steps_s:.0} |"
                );
                println!("| oracle: episodes/min | wgpu {w}×{h} | {workers} | {epm:.1} |");
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}

fn tempfile_dir(name: &str) -> Result<PathBuf> {
    let d = std::env::temp_dir().join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d)?;
    Ok(d)
}

fn bench_embed(model: Option<PathBuf>, n: usize) -> Result<()> {
    use modnav_embed::Encoder;
    // 640×480 frames with structure (gradients and a few blocks), as a sensor would give.
    let frames: Vec<modnav_core::Rgb8> = (0..n)
        .map(|k| {
            let (w, h) = (640u32, 480u32);
            let data = (0..w * h)
                .map(|i| {
                    let (x, y) = (i % w, i / w);
                    let block = ((x / 80 + y / 60 + k as u32) % 3) as u8;
                    [(x / 3) as u8 ^ (block * 60), (y / 2) as u8, (k as u8).wrapping_mul(37) ^ (block * 80)]
                })
                .collect();
            modnav_core::Rgb8 { width: w, height: h, data }
        })
        .collect();
    let mut encoders: Vec<Box<dyn Encoder>> = vec![Box::new(modnav_embed::AppearanceEncoder)];
    let default_model = std::env::var("MODNAV_TOOLS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(".tools"))
        .join("models/efficientnet-lite0/model.toml");
    let model = model.unwrap_or(default_model);
    if model.is_file() {
        encoders.push(Box::new(modnav_embed::OnnxEncoder::open(&model)?));
    } else {
        eprintln!("note: {} not found; ONNX rows skipped (scripts/setup-deps.sh installs it)", model.display());
    }
    println!("| encoder | dim | batch | embeddings/s (640×480 input) |");
    println!("|---|---:|---:|---:|");
    for e in &encoders {
        for batch in [1usize, 16] {
            let _ = e.embed_images(&frames[..batch.min(frames.len())])?; // warm-up
            let t0 = Instant::now();
            let mut done = 0;
            for chunk in frames.chunks(batch) {
                done += e.embed_images(chunk)?.len();
            }
            let rate = done as f64 / t0.elapsed().as_secs_f64();
            println!("| {} | {} | {batch} | {rate:.1} |", e.name(), e.dim());
        }
    }
    // Retrieval from the cache: 15 JPEG images (640×480) stored, then read back offline.
    use modnav_retrieve::ImageSource;
    let dir = tempfile_dir("modnav-bench-retrieve")?;
    let cache = modnav_retrieve::cache::Cache::new(&dir);
    let mut entries = Vec::new();
    for (i, f) in frames.iter().cycle().take(15).enumerate() {
        let im = image::RgbImage::from_fn(f.width, f.height, |x, y| image::Rgb(f.data[(y * f.width + x) as usize]));
        let mut bytes = std::io::Cursor::new(Vec::new());
        image::DynamicImage::ImageRgb8(im).write_to(&mut bytes, image::ImageFormat::Jpeg)?;
        let mut b = bytes.into_inner();
        b.push(i as u8); // distinct content
        entries.push(cache.put_image(&format!("http://127.0.0.1/{i}.jpg"), &b)?);
    }
    cache.put_manifest(&modnav_retrieve::cache::Manifest {
        query: "bench".into(),
        source: "generic".into(),
        fetched_at: 0,
        requested: 15,
        images: entries,
    })?;
    let mut cfg = modnav_retrieve::web::WebConfig::generic("http://127.0.0.1:9/?q={query}");
    cfg.offline = true;
    let web = modnav_retrieve::web::WebSource::new(cfg, cache)?;
    let runs = 10;
    let t0 = Instant::now();
    for _ in 0..runs {
        let got = web.fetch("bench", 15)?;
        anyhow::ensure!(got.images.len() == 15, "expected 15 cached images");
    }
    println!(
        "\nretrieval from the cache, 15 JPEG images 640×480 (read, SHA-256 check, decode): {:.1} ms",
        t0.elapsed().as_secs_f64() * 1e3 / runs as f64
    );
    let _ = std::fs::remove_dir_all(&dir);
    Ok(())
}
