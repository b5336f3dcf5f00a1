//! `modnav episodes …` and `modnav dataset …`.

use anyhow::{bail, Context, Result};
use clap::Subcommand;
use indicatif::{ProgressBar, ProgressStyle};
use modnav_dataset::builder::{build, BuildOptions, Los};
use modnav_dataset::viewpoints::{view_points, DepthProbe, ViewPointConfig};
use modnav_dataset::ObjectNavDataset;
use modnav_nav::NavSettings;
use std::path::{Path, PathBuf};

#[derive(Subcommand)]
pub enum EpisodesCommand {
    /// Counts of an ObjectNav dataset (split file or its folder).
    Info {
        /// The split file `<split>.json.gz` (content files are read from `content/` beside it).
        dataset: PathBuf,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
    /// Check every start is navigable, every goal has view points, every view point is navigable.
    Validate {
        /// The split file or its folder.
        dataset: PathBuf,
        /// Where scene ids are resolved.
        #[arg(long)]
        scenes: PathBuf,
        /// Agent radius of the navmesh (ObjectNav: 0.18).
        #[arg(long, default_value_t = 0.18)]
        agent_radius: f32,
        /// Agent height of the navmesh (ObjectNav: 0.88).
        #[arg(long, default_value_t = 0.88)]
        agent_height: f32,
        /// Navmesh cache folder.
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
    },
}

#[derive(Subcommand)]
pub enum DatasetCommand {
    /// View points of one object: candidates, verdicts, images.
    Viewpoints {
        /// Scene.
        scene: PathBuf,
        /// Object instance id (what the semantic sensor reports).
        #[arg(long)]
        object: u32,
        /// Top-down image of accepted (green) and rejected (red) candidates.
        #[arg(long)]
        png: Option<PathBuf>,
        /// Contact sheet of RGB frames from up to 12 accepted view points.
        #[arg(long)]
        sheet: Option<PathBuf>,
        /// Depth backend of the line-of-sight test: `raycast` (the default and the fastest: parry3d
        /// rays through the ≤ 14 projected pixels only, ~25× the candidates/s of a rendered depth
        /// image on a CPU-only machine) or `gpu` (wgpu depth images).
        #[arg(long, default_value = "raycast")]
        los: Los,
        /// Navmesh cache folder.
        #[arg(long)]
        cache: Option<PathBuf>,
    },
    /// Build an ObjectNav dataset (view points + episodes) from a scene dataset folder.
    Build {
        /// Scene dataset folder.
        #[arg(long)]
        scenes: PathBuf,
        /// Output folder (`<split>.json.gz`, `content/`).
        #[arg(long)]
        out: PathBuf,
        /// Keep only long-tail objects (a descriptive name, not a bare category).
        #[arg(long)]
        rare: bool,
        /// Seed.
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Worker threads.
        #[arg(long, default_value_t = 1)]
        workers: usize,
        /// Continue an interrupted build.
        #[arg(long)]
        resume: bool,
        /// Split name.
        #[arg(long, default_value = "val")]
        split: String,
        /// Episodes per object.
        #[arg(long, default_value_t = 1)]
        episodes_per_object: usize,
        /// Geodesic start → view point range, metres: MIN,MAX.
        #[arg(long, default_value = "3,10")]
        geodesic: String,
        /// Depth backend of the line-of-sight test: `raycast` (the default and the fastest: parry3d
        /// rays through the ≤ 14 projected pixels only, ~25× the candidates/s of a rendered depth
        /// image on a CPU-only machine) or `gpu` (wgpu depth images).
        #[arg(long, default_value = "raycast")]
        los: Los,
        /// Spacing of boundary points and of candidates along each radial line, metres.
        #[arg(long)]
        spacing: Option<f32>,
        /// Navmesh cache folder.
        #[arg(long)]
        cache: Option<PathBuf>,
        /// Navmesh rules of start points and geodesic distances: `habitat` (the default) or `physical`.
        #[arg(long, default_value = "habitat")]
        fidelity: modnav_nav::Fidelity,
    },
}

fn cache(c: Option<PathBuf>) -> PathBuf {
    c.unwrap_or_else(modnav_nav::io::default_cache_dir)
}

pub fn episodes(cmd: EpisodesCommand) -> Result<()> {
    match cmd {
        EpisodesCommand::Info { dataset, json } => {
            let ds = ObjectNavDataset::load(&dataset)?;
            let info = ds.info();
            if json {
                println!("{}", serde_json::to_string(&info)?);
            } else {
                println!("{} episodes, {} goals, {} view points", info.episodes, info.goals, info.view_points);
                println!("scenes: {}", info.scenes.join(", "));
                for (c, n) in &info.categories {
                    println!("  {n:>5}  {c}");
                }
            }
            Ok(())
        }
        EpisodesCommand::Validate { dataset, scenes, agent_radius, agent_height, cache: c, json } => {
            let ds = ObjectNavDataset::load(&dataset)?;
            let settings = NavSettings { agent_radius, agent_height, ..NavSettings::objectnav() };
            let report = modnav_dataset::check::validate(&ds, &scenes, &settings, &cache(c));
            if json {
                println!("{}", serde_json::to_string(&report)?);
            } else {
                for p in &report.problems {
                    println!("{p}");
                }
                println!(
                    "{} episodes, {} view points checked: {} problem(s)",
                    report.episodes,
                    report.view_points,
                    report.problems.len()
                );
            }
            if !report.is_valid() {
                std::process::exit(2);
            }
            Ok(())
        }
    }
}

fn bar(len: u64, template: &str) -> ProgressBar {
    let pb = ProgressBar::new(len);
    pb.set_style(ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar()));
    pb
}

pub fn dataset(cmd: DatasetCommand) -> Result<()> {
    match cmd {
        DatasetCommand::Viewpoints { scene, object, png, sheet, los, cache: c } => {
            viewpoints(&scene, object, png.as_deref(), sheet.as_deref(), los, &cache(c))
        }
        DatasetCommand::Build {
            scenes,
            out,
            rare,
            seed,
            workers,
            resume,
            split,
            episodes_per_object,
            geodesic,
            los,
            spacing,
            cache: c,
            fidelity,
        } => {
            let g: Vec<f32> = geodesic
                .split(',')
                .map(|s| s.trim().parse())
                .collect::<Result<_, _>>()
                .context("--geodesic expects MIN,MAX in metres")?;
            if g.len() != 2 || !(g[0] >= 0.0 && g[1] > g[0]) {
                bail!("--geodesic expects MIN,MAX with 0 ≤ MIN < MAX, got {geodesic}");
            }
            let mut opts = BuildOptions::new(scenes, out.clone());
            opts.rare = rare;
            opts.seed = seed;
            opts.workers = workers;
            opts.resume = resume;
            opts.split = split;
            opts.episodes_per_object = episodes_per_object;
            opts.geodesic_range = (g[0], g[1]);
            opts.los = los;
            if let Some(sp) = spacing {
                if sp.is_nan() || sp <= 0.0 {
                    bail!("--spacing must be positive, got {sp}");
                }
                opts.viewpoints.boundary_spacing = sp;
                opts.viewpoints.radial_spacing = sp;
            }
            opts.cache = cache(c);
            opts.nav.fidelity = fidelity;
            let pb = bar(0, "{msg} [{bar:30}] {pos}/{len} objects [{elapsed} < {eta}]");
            let t0 = std::time::Instant::now();
            let report = build(&opts, &|p| {
                pb.set_length(p.total as u64);
                pb.set_position(p.done as u64);
                pb.set_message(format!("scene {}/{} {}", p.scene_index + 1, p.scenes, p.scene));
            })?;
            pb.finish_and_clear();
            let secs = t0.elapsed().as_secs_f64();
            println!(
                "{} scenes, {} objects ({} with view points), {} candidates, {} view points, {} episodes in {:.1} s → {}",
                report.scenes,
                report.objects,
                report.objects_with_view_points,
                report.candidates,
                report.view_points,
                report.episodes,
                secs,
                out.display()
            );
            println!(
                "{:.0} candidates/s, {:.1} episodes/min",
                report.candidates as f64 / secs,
                report.episodes as f64 / secs * 60.0
            );
            for (s, id, why) in &report.skipped {
                println!("  skipped {s} object {id}: {why}");
            }
            Ok(())
        }
    }
}

fn viewpoints(
    scene: &Path,
    object: u32,
    png: Option<&Path>,
    sheet: Option<&Path>,
    los: Los,
    cache: &Path,
) -> Result<()> {
    let s = modnav_scene::load_scene(scene, None)?;
    let Some(o) = s.objects.iter().find(|o| o.id == object) else {
        bail!("{}: no object with instance id {object} (ids are 1..={})", scene.display(), s.objects.len());
    };
    let settings = NavSettings::objectnav();
    let soup = s.collision_triangles(settings.include_static_objects);
    let (nm, _) = modnav_nav::io::load_or_build(&soup, &settings, cache)?;
    let cfg = ViewPointConfig::default();
    let mut renderer = None;
    let cands = match los {
        Los::Raycast => {
            let rc = modnav_render::RaycastSensor::new(&s).context("the scene has no triangles")?;
            view_points(&nm, o, &mut DepthProbe::Raycast(&rc), &cfg)
        }
        Los::Gpu => {
            let mut r = modnav_render::Renderer::from_env()?;
            let g = r.upload(&s);
            let c = view_points(&nm, o, &mut DepthProbe::Gpu(&mut r, &g), &cfg);
            renderer = Some((r, g));
            c
        }
    };
    let accepted: Vec<_> = cands.iter().filter(|c| c.accepted).collect();
    println!(
        "{}",
        serde_json::json!({
            "object": object, "name": o.name, "candidates": cands.len(), "accepted": accepted.len(),
            "view_points": accepted.iter().map(|c| serde_json::json!({
                "position": c.position.to_array(), "rotation": modnav_core::quat_to_episode(c.rotation), "iou": c.score
            })).collect::<Vec<_>>()
        })
    );
    if let Some(path) = png {
        let img = modnav_dataset::pictures::candidates_picture(&nm, &s, o, &cands);
        modnav_core::write_atomic(path, &modnav_core::encode_png(&img))?;
    }
    if let Some(path) = sheet {
        let (mut r, g) = match renderer {
            Some(x) => x,
            None => {
                let r = modnav_render::Renderer::from_env()?;
                let g = r.upload(&s);
                (r, g)
            }
        };
        let Some(img) = modnav_dataset::pictures::contact_sheet(&mut r, &g, &accepted, &cfg)? else {
            bail!("no accepted view point to show in a contact sheet");
        };
        modnav_core::write_atomic(path, &modnav_core::encode_png(&img))?;
    }
    Ok(())
}
