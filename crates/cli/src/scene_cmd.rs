//! `modnav scene info|gen`.

use anyhow::Result;
use clap::Subcommand;
use indicatif::{ProgressBar, ProgressStyle};
use modnav_scene::synth::{generate, GenOptions};
use serde_json::json;
use std::path::PathBuf;
use std::time::Duration;

#[derive(Subcommand)]
pub enum SceneCommand {
    /// Print triangle/vertex counts, bounds and objects of a scene.
    Info {
        /// A .glb/.gltf/.obj file or a .scene_instance.json.
        scene: PathBuf,
        /// The dataset config (default: found by walking up from the scene instance).
        #[arg(long)]
        dataset: Option<PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Generate a synthetic apartment as a Habitat scene dataset.
    Gen {
        /// Seed (same seed, same bytes).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Output dataset folder.
        #[arg(long)]
        out: PathBuf,
        /// Rooms per floor.
        #[arg(long, default_value_t = 4)]
        rooms: u32,
        /// Floors (1 or 2; two floors are joined by a ramp).
        #[arg(long, default_value_t = 1)]
        floors: u32,
        /// Number of scenes, seeds SEED..SEED+N.
        #[arg(long, default_value_t = 1)]
        scenes: u32,
        /// Tessellation of stage faces (k×k quads per face), for large benchmark scenes.
        #[arg(long, default_value_t = 1)]
        detail: u32,
    },
}

fn spinner(msg: String) -> ProgressBar {
    let pb = ProgressBar::new_spinner();
    pb.set_style(
        ProgressStyle::with_template("{spinner} {msg} [{elapsed}]")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    pb.set_message(msg);
    pb.enable_steady_tick(Duration::from_millis(120));
    pb
}

pub fn run(cmd: SceneCommand) -> Result<()> {
    match cmd {
        SceneCommand::Info { scene, dataset, json } => {
            let pb = spinner(format!("loading {}", scene.display()));
            let loaded = modnav_scene::load_scene(&scene, dataset.as_deref());
            pb.finish_and_clear();
            let s = loaded?;
            let b = s.bounds();
            if json {
                let objects: Vec<_> = s
                    .objects
                    .iter()
                    .map(|o| json!({"id": o.id, "template": o.template, "category": o.category, "name": o.name, "semantic_id": o.semantic_id,
                                    "aabb_min": o.aabb.min.to_array(), "aabb_max": o.aabb.max.to_array()}))
                    .collect();
                let out = json!({"triangles": s.triangle_count(), "vertices": s.vertex_count(),
                                 "bounds": {"min": b.min.to_array(), "max": b.max.to_array()}, "objects": objects});
                println!("{}", serde_json::to_string_pretty(&out)?);
            } else {
                println!("scene      {}", s.source.display());
                println!("triangles  {}", s.triangle_count());
                println!("vertices   {}", s.vertex_count());
                println!("bounds     min {:?} max {:?}", b.min.to_array(), b.max.to_array());
                println!("objects    {}", s.objects.len());
                for o in &s.objects {
                    println!("  {:>4}  {:<18} {}", o.id, o.category, o.name);
                }
                for w in &s.warnings {
                    println!("warning    {w}");
                }
            }
            Ok(())
        }
        SceneCommand::Gen { seed, out, rooms, floors, scenes, detail } => {
            let pb = ProgressBar::new(scenes as u64);
            pb.set_style(
                ProgressStyle::with_template("{bar:30} {pos}/{len} scenes {msg} [{elapsed}]")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            for i in 0..scenes {
                let r = generate(&GenOptions { seed: seed + i as u64, rooms, floors, detail }, &out)?;
                pb.set_message(r.scene.clone());
                pb.inc(1);
                pb.println(format!(
                    "wrote {} ({} objects, {} stage triangles)",
                    r.scene_instance.display(),
                    r.objects,
                    r.stage_triangles
                ));
            }
            pb.finish_and_clear();
            Ok(())
        }
    }
}
