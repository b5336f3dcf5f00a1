//! `modnav nav build|query|show|export`.

use anyhow::{bail, Context, Result};
use clap::{Args, Subcommand};
use modnav_nav::{io, Fidelity, NavSettings, Navigator};
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Settings flags shared by every nav subcommand.
#[derive(Args, Clone)]
pub struct SettingsArgs {
    /// habitat-sim NavMeshSettings JSON to start from (default: habitat-sim's defaults).
    #[arg(long)]
    settings: Option<PathBuf>,
    /// Agent radius (m).
    #[arg(long)]
    agent_radius: Option<f32>,
    /// Agent height (m).
    #[arg(long)]
    agent_height: Option<f32>,
    /// Max climb (m).
    #[arg(long)]
    max_climb: Option<f32>,
    /// Max slope (degrees).
    #[arg(long)]
    max_slope: Option<f32>,
    /// Cell size (m).
    #[arg(long)]
    cell_size: Option<f32>,
    /// Navmesh rules: `habitat` (habitat-sim's Recast/Detour rules, the default) or `physical`
    /// (modnav's exact rules; docs/navigation.md).
    #[arg(long, default_value = "habitat")]
    fidelity: Fidelity,
    /// Leave STATIC objects out of the navmesh (they are in by default, as for HSSD ObjectNav).
    #[arg(long)]
    no_static_objects: bool,
    /// The dataset config of a scene instance (default: found by walking up).
    #[arg(long)]
    dataset: Option<PathBuf>,
    /// Navmesh cache folder (default: $MODNAV_CACHE/navmesh or ~/.cache/modnav/navmesh).
    #[arg(long)]
    cache: Option<PathBuf>,
    /// Build without reading or writing the cache.
    #[arg(long)]
    no_cache: bool,
}

impl SettingsArgs {
    fn settings(&self) -> Result<NavSettings> {
        let mut s = match &self.settings {
            Some(p) => {
                NavSettings::from_json(&std::fs::read(p).with_context(|| format!("reading {}", p.display()))?, p)?
            }
            None => NavSettings::default(),
        };
        s.include_static_objects = !self.no_static_objects;
        if let Some(v) = self.agent_radius {
            s.agent_radius = v;
        }
        if let Some(v) = self.agent_height {
            s.agent_height = v;
        }
        if let Some(v) = self.max_climb {
            s.agent_max_climb = v;
        }
        if let Some(v) = self.max_slope {
            s.agent_max_slope = v;
        }
        if let Some(v) = self.cell_size {
            s.cell_size = v;
        }
        s.fidelity = self.fidelity;
        s.validate()?;
        Ok(s)
    }

    fn load(&self, scene: &std::path::Path) -> Result<(modnav_scene::Scene, Navigator, bool)> {
        let s = modnav_scene::load_scene(scene, self.dataset.as_deref())?;
        let settings = self.settings()?;
        let soup = s.collision_triangles(settings.include_static_objects);
        let (nm, cached) = if self.no_cache {
            (Navigator::build(&soup, &settings), false)
        } else {
            match io::load_or_build(&soup, &settings, &self.cache.clone().unwrap_or_else(io::default_cache_dir)) {
                Ok((nm, cached)) => (Ok(nm), cached),
                Err(e) => (Err(e), false),
            }
        };
        let nm = nm.with_context(|| scene.display().to_string())?;
        Ok((s, nm, cached))
    }
}

#[derive(Subcommand)]
pub enum NavCommand {
    /// Build (or load from the cache) a scene's navmesh and print a summary.
    Build {
        /// Scene (.glb/.gltf/.obj or .scene_instance.json).
        scene: PathBuf,
        /// Also write the navmesh file here.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Print JSON: the walkable plan area, the 3-D area and each island's areas (m²).
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        s: SettingsArgs,
    },
    /// Geodesic distance and path between two points (snapped first), or --is-navigable / --snap.
    Query {
        /// Scene.
        scene: PathBuf,
        /// Start x,y,z.
        #[arg(long, value_parser = crate::args::floats::<3>, allow_hyphen_values = true)]
        from: Option<[f32; 3]>,
        /// End x,y,z.
        #[arg(long, value_parser = crate::args::floats::<3>, allow_hyphen_values = true)]
        to: Option<[f32; 3]>,
        /// Is this point navigable?
        #[arg(long, value_parser = crate::args::floats::<3>, allow_hyphen_values = true)]
        is_navigable: Option<[f32; 3]>,
        /// Snap this point to the navmesh.
        #[arg(long, value_parser = crate::args::floats::<3>, allow_hyphen_values = true)]
        snap: Option<[f32; 3]>,
        /// Print JSON.
        #[arg(long)]
        json: bool,
        #[command(flatten)]
        s: SettingsArgs,
    },
    /// Draw the navmesh top-down (islands in colours, geometry in grey, 1 m scale bar).
    Show {
        /// Scene.
        scene: PathBuf,
        /// PNG to write.
        #[arg(long)]
        png: PathBuf,
        /// Pixels per metre.
        #[arg(long, default_value_t = 40.0)]
        px_per_m: f32,
        #[command(flatten)]
        s: SettingsArgs,
    },
    /// Export the navigable surface as .obj or .glb.
    Export {
        /// Scene.
        scene: PathBuf,
        /// Output .obj or .glb.
        #[arg(long)]
        out: PathBuf,
        #[command(flatten)]
        s: SettingsArgs,
    },
}

fn arr(v: glam::Vec3) -> [f32; 3] {
    v.to_array()
}

pub fn run(cmd: NavCommand) -> Result<()> {
    match cmd {
        NavCommand::Build { scene, out, json, s } => {
            let t = Instant::now();
            let (sc, nav, cached) = s.load(&scene)?;
            let secs = t.elapsed().as_secs_f64();
            if let Some(out) = out {
                let soup = sc.collision_triangles(nav.settings().include_static_objects);
                let key = io::cache_key(&soup, nav.settings());
                modnav_core::write_atomic(&out, &io::navigator_to_bytes(&nav, key))?;
            }
            let islands = nav.island_plan_areas();
            if json {
                let out = json!({
                    "scene": scene, "fidelity": nav.fidelity().name(),
                    "plan_area_m2": nav.area(), "area_3d_m2": nav.area_3d(),
                    "islands": islands.iter().enumerate().map(|(i, a)| json!({"island": i, "plan_area_m2": a, "area_3d_m2": nav.island_area(i)})).collect::<Vec<_>>(),
                    "seconds": secs, "from_cache": cached,
                });
                println!("{out}");
                return Ok(());
            }
            println!(
                "{} navmesh of {}: {:.2} m² plan ({:.2} m² 3-D), {} islands ({:.2} s{})",
                nav.fidelity().name(),
                scene.display(),
                nav.area(),
                nav.area_3d(),
                nav.num_islands(),
                secs,
                if cached { ", from cache" } else { "" }
            );
            for (i, a) in islands.iter().enumerate().take(10) {
                println!("  island {i}: {a:.2} m²");
            }
            Ok(())
        }
        NavCommand::Query { scene, from, to, is_navigable, snap, json, s } => {
            let (_, nav, _) = s.load(&scene)?;
            if let Some(p) = is_navigable {
                let v = nav.is_navigable(glam::Vec3::from(p));
                if json {
                    println!("{}", json!({"is_navigable": v}))
                } else {
                    println!("{v}")
                }
                return Ok(());
            }
            if let Some(p) = snap {
                let v = nav.snap_point(glam::Vec3::from(p)).map(arr);
                if json {
                    println!("{}", json!({"snapped": v}))
                } else {
                    println!("{v:?}")
                }
                return Ok(());
            }
            let (Some(a), Some(b)) = (from, to) else { bail!("give --from and --to, or --is-navigable, or --snap") };
            let (a, b) = (glam::Vec3::from(a), glam::Vec3::from(b));
            let path = nav.find_path(a, b);
            let d = path.length.is_finite().then_some(path.length);
            let out = json!({
                "fidelity": nav.fidelity().name(),
                "geodesic_distance": d,
                "euclidean_distance": (a - b).length(),
                "path": path.points.iter().map(|p| arr(*p)).collect::<Vec<_>>(),
                "snapped_from": nav.snap_point(a).map(arr),
                "snapped_to": nav.snap_point(b).map(arr),
                "from_island": nav.island_of(a),
                "to_island": nav.island_of(b),
            });
            if json {
                println!("{out}")
            } else {
                println!("{}", serde_json::to_string_pretty(&out)?)
            }
            Ok(())
        }
        NavCommand::Show { scene, png, px_per_m, s } => {
            let (sc, nm, _) = s.load(&scene)?;
            let img = modnav_nav::picture::top_down(&nm, Some(&sc.triangles()), px_per_m);
            modnav_core::write_atomic(&png, &modnav_core::encode_png(&img))?;
            println!("wrote {} ({}x{}, {} islands)", png.display(), img.width, img.height, nm.num_islands());
            Ok(())
        }
        NavCommand::Export { scene, out, s } => {
            let (_, nm, _) = s.load(&scene)?;
            let surface = io::surface(&nm);
            let bytes = match out.extension().and_then(|e| e.to_str()) {
                Some("obj") => surface.to_obj("navmesh").into_bytes(),
                Some("glb") => modnav_scene::export::soup_glb("navmesh", &surface, [0.2, 0.6, 0.9, 1.0]),
                _ => bail!("{}: expected a .obj or .glb output", out.display()),
            };
            modnav_core::write_atomic(&out, &bytes)?;
            println!("wrote {} ({} triangles)", out.display(), surface.triangles.len());
            Ok(())
        }
    }
}
