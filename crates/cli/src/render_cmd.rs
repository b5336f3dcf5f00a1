//! `modnav render` and `modnav bench render`.

use anyhow::{bail, Context, Result};
use modnav_core::{frame::quat_from_episode, Intrinsics, Pose};
use modnav_render::{Backend, Renderer, Sensors};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// NumPy `.npy` (format 1.0) bytes for a little-endian array of `dtype` with `shape`.
pub fn npy(dtype: &str, shape: &[usize], data: &[u8]) -> Vec<u8> {
    let dims = shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ");
    let mut header = format!(
        "{{'descr': '{dtype}', 'fortran_order': False, 'shape': ({dims}{}), }}",
        if shape.len() == 1 { "," } else { "" }
    );
    // Pad so that magic + lengths + header + newline is a multiple of 64.
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(data);
    out
}

fn png(path: &Path, w: u32, h: u32, rgb: Vec<u8>) -> Result<()> {
    let img = image::RgbImage::from_raw(w, h, rgb).context("image size")?;
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)?;
    modnav_scene::error::write_atomic(path, &bytes)?;
    Ok(())
}

/// Black for id 0 (stage / nothing), else a distinct colour per id.
fn palette(id: u32) -> [u8; 3] {
    if id == 0 {
        [0, 0, 0]
    } else {
        modnav_map::viz::palette(id as usize - 1)
    }
}

fn intrinsics(width: u32, height: u32, hfov: f32) -> Result<Intrinsics> {
    Ok(Intrinsics::new(width, height, hfov.to_radians(), 0.01, 100.0)?)
}

/// `modnav render`: one frame from one pose into `out`.
pub fn render(scene: &Path, position: [f32; 3], rotation: [f32; 4], k: (u32, u32, f32), out: &Path) -> Result<()> {
    let s = modnav_scene::load_scene(scene, None)?;
    let mut r = Renderer::new(Backend::from_env())?;
    let gpu = r.upload(&s);
    let pose = Pose::new(
        glam::Vec3::from(position),
        quat_from_episode(rotation).map_err(|e| anyhow::anyhow!("--rotation (x,y,z,w): {e}"))?,
    );
    let k = intrinsics(k.0, k.1, k.2)?;
    let f = r.render(&gpu, &pose, &k)?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    let (w, h) = (k.width, k.height);
    png(&out.join("rgb.png"), w, h, f.rgb.data.iter().flatten().copied().collect())?;
    let depth_bytes: Vec<u8> = f.depth.data.iter().flat_map(|d| d.to_le_bytes()).collect();
    modnav_scene::error::write_atomic(&out.join("depth.npy"), &npy("<f4", &[h as usize, w as usize], &depth_bytes))?;
    let far = f.depth.data.iter().cloned().fold(0f32, f32::max).max(1e-3);
    png(
        &out.join("depth.png"),
        w,
        h,
        f.depth.data.iter().flat_map(|d| if *d <= 0.0 { [0, 0, 0] } else { modnav_map::viz::heat(d / far) }).collect(),
    )?;
    let sem_bytes: Vec<u8> = f.semantic.data.iter().flat_map(|d| d.to_le_bytes()).collect();
    modnav_scene::error::write_atomic(&out.join("semantic.npy"), &npy("<u4", &[h as usize, w as usize], &sem_bytes))?;
    png(&out.join("semantic.png"), w, h, f.semantic.data.iter().flat_map(|id| palette(*id)).collect())?;
    println!("wrote rgb.png, depth.npy, depth.png, semantic.npy, semantic.png to {} ({})", out.display(), r.adapter);
    Ok(())
}

fn read_poses(path: &Path) -> Result<Vec<Pose>> {
    let v: serde_json::Value =
        serde_json::from_slice(&std::fs::read(path).with_context(|| format!("reading {}", path.display()))?)
            .with_context(|| format!("{}: expected JSON", path.display()))?;
    let list =
        v["poses"].as_array().with_context(|| format!("{}: field `poses`: expected an array", path.display()))?;
    list.iter()
        .enumerate()
        .map(|(i, p)| {
            let num = |key: &str, n: usize| -> Result<Vec<f32>> {
                let a = p[key]
                    .as_array()
                    .filter(|a| a.len() == n)
                    .with_context(|| format!("{}: field `poses[{i}].{key}`: expected {n} numbers", path.display()))?;
                a.iter()
                    .map(|x| {
                        x.as_f64()
                            .map(|f| f as f32)
                            .with_context(|| format!("{}: field `poses[{i}].{key}`: expected numbers", path.display()))
                    })
                    .collect()
            };
            let (t, q) = (num("position", 3)?, num("rotation", 4)?);
            let q = quat_from_episode([q[0], q[1], q[2], q[3]])
                .map_err(|e| anyhow::anyhow!("{}: field `poses[{i}].rotation`: {e}", path.display()))?;
            Ok(Pose::new(glam::Vec3::new(t[0], t[1], t[2]), q))
        })
        .collect()
}

/// `modnav bench render`: frames per second for RGB, depth, semantic and all three.
pub fn bench(
    scene: &Path,
    poses: Option<PathBuf>,
    k: (u32, u32, f32),
    frames: usize,
    batch: usize,
    cpu: bool,
    json: bool,
) -> Result<()> {
    let batch = batch.max(1);
    let s = modnav_scene::load_scene(scene, None)?;
    let k = intrinsics(k.0, k.1, k.2)?;
    let poses = match poses {
        Some(p) => read_poses(&p)?,
        None => {
            let b = s.bounds();
            let c = b.center();
            (0..12)
                .map(|i| {
                    Pose::from_yaw(glam::Vec3::new(c.x, b.min.y + 1.25, c.z), i as f32 * std::f32::consts::PI / 6.0)
                })
                .collect()
        }
    };
    if poses.is_empty() {
        bail!("no poses");
    }
    // Frames are rendered `batch` poses per submission, cycling through the poses.
    let order: Vec<Pose> = (0..frames.max(1)).map(|i| poses[i % poses.len()]).collect();
    if cpu {
        return bench_cpu(scene, &s, &order, &k, json);
    }
    let mut r = Renderer::new(Backend::from_env())?;
    let gpu = r.upload(&s);
    // Frames are reused across batches, as a sensor loop would (no allocation per frame).
    let mut frames = Vec::new();
    let mut fps = |sensors: Sensors| -> Result<f64> {
        r.render_batch_into(&gpu, &order[..batch.min(order.len())], &k, sensors, &mut frames)?;
        let t = Instant::now();
        for chunk in order.chunks(batch) {
            r.render_batch_into(&gpu, chunk, &k, sensors, &mut frames)?;
        }
        Ok(order.len() as f64 / t.elapsed().as_secs_f64())
    };
    let all = fps(Sensors::ALL)?;
    let rgbd = fps(Sensors { rgb: true, depth: true, semantic: false })?;
    let rgb = fps(Sensors { rgb: true, depth: false, semantic: false })?;
    let depth = fps(Sensors { rgb: false, depth: true, semantic: false })?;
    let sem = fps(Sensors { rgb: false, depth: false, semantic: true })?;
    if json {
        println!(
            "{}",
            serde_json::json!({"fps": all, "fps_rgbd": rgbd, "fps_rgb": rgb, "fps_depth": depth, "fps_semantic": sem, "adapter": r.adapter, "renderer": format!("modnav (batch {batch})"), "triangles": s.triangle_count(), "width": k.width, "height": k.height, "batch": batch})
        );
    } else {
        println!(
            "| scene | triangles | resolution | batch | adapter | RGB+D+S fps | RGB+D fps | RGB fps | depth fps | semantic fps |"
        );
        println!("|---|---|---|---|---|---|---|---|---|---|");
        println!(
            "| {} | {} | {}×{} | {batch} | {} | {all:.1} | {rgbd:.1} | {rgb:.1} | {depth:.1} | {sem:.1} |",
            scene.display(),
            s.triangle_count(),
            k.width,
            k.height,
            r.adapter
        );
    }
    Ok(())
}

/// `modnav bench render --cpu`: depth + semantic frames per second from the CPU rasteriser.
fn bench_cpu(path: &Path, s: &modnav_scene::Scene, order: &[Pose], k: &Intrinsics, json: bool) -> Result<()> {
    let r = modnav_render::CpuRasterizer::new(s);
    let threads = rayon::current_num_threads();
    let (mut d, mut sem) = r.render(&order[0], k);
    let t = Instant::now();
    for p in order {
        r.render_into(p, k, &mut d, &mut sem);
    }
    let fps = order.len() as f64 / t.elapsed().as_secs_f64();
    let adapter = format!("CPU rasteriser, {threads} threads");
    if json {
        println!(
            "{}",
            serde_json::json!({"fps": fps, "fps_rgb": null, "fps_depth": fps, "fps_semantic": fps, "adapter": adapter, "renderer": "modnav CPU rasteriser (depth + semantic)", "triangles": s.triangle_count(), "width": k.width, "height": k.height})
        );
    } else {
        println!("| scene | triangles | resolution | adapter | depth + semantic fps |");
        println!("|---|---|---|---|---|");
        println!("| {} | {} | {}×{} | {adapter} | {fps:.1} |", path.display(), s.triangle_count(), k.width, k.height);
    }
    Ok(())
}
