//! `modnav render` and `modnav bench render`.

use anyhow::{bail, Context, Result};
use modnav_core::{frame::quat_from_episode, Intrinsics, Pose};
use modnav_render::Renderer;
use std::path::{Path, PathBuf};

/// `modnav render`: one frame from one pose into `out` (`modnav_render::output`).
pub fn render(scene: &Path, position: [f32; 3], rotation: [f32; 4], k: (u32, u32, f32), out: &Path) -> Result<()> {
    let s = modnav_scene::load_scene(scene, None)?;
    let mut r = Renderer::from_env()?;
    let gpu = r.upload(&s);
    let q = quat_from_episode(rotation).map_err(|e| anyhow::anyhow!("--rotation (x,y,z,w): {e}"))?;
    let k = Intrinsics::new(k.0, k.1, k.2.to_radians(), 0.01, 100.0)?;
    let f = r.render(&gpu, &Pose::new(glam::Vec3::from(position), q), &k)?;
    modnav_render::output::write_frame(&f, out)?;
    println!("wrote {} to {} ({})", modnav_render::output::FILES.join(", "), out.display(), r.adapter);
    Ok(())
}

/// `modnav bench render`: frames per second for RGB, depth, semantic and all three (`modnav_render::bench`).
pub fn bench(
    scene: &Path,
    poses: Option<PathBuf>,
    k: (u32, u32, f32),
    frames: usize,
    batch: usize,
    cpu: bool,
    json: bool,
) -> Result<()> {
    use modnav_render::bench;
    let s = modnav_scene::load_scene(scene, None)?;
    let k = Intrinsics::new(k.0, k.1, k.2.to_radians(), 0.01, 100.0)?;
    let poses = match poses {
        Some(p) => bench::read_poses(&p)?,
        None => bench::default_poses(&s),
    };
    if poses.is_empty() {
        bail!("no poses");
    }
    let fps = if cpu { bench::cpu_fps(&s, &poses, &k, frames) } else { bench::gpu_fps(&s, &poses, &k, frames, batch)? };
    if json {
        println!("{}", serde_json::to_string(&fps).context("JSON")?);
    } else {
        print!("{}", fps.markdown(&scene.display().to_string()));
    }
    Ok(())
}
