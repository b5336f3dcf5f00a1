//! HSSD-rare-style ObjectNav datasets from scene datasets: view points for every target object,
//! then one episode per object (or K), written in habitat-lab's format.
//!
//! * Targets: every object instance (with `rare`, only those whose descriptive name is more than a
//!   bare main category). The episode's `object_category` is the object's descriptive name (HSSD's
//!   "main category: description", e.g. `Drinkware: teal enamel camping mug`); all instances with
//!   that name are the goals of the category.
//! * Goal `object_id` is the instance id the semantic sensor reports for the object
//!   ([`ObjectInstance::id`]: 1, 2, … in instancing order; the stage is 0).
//! * Starts: seeded navigable points on the island of the object's first view point whose geodesic
//!   distance to the nearest view point of the category lies in `[min, max]` (default 3–10 m); yaw
//!   uniform. `info` holds that geodesic distance, the Euclidean distance to the same view point and
//!   `closest_goal_object_id`, its owner.
//! * Parallel over objects; each object's view points are kept in `OUT/.work/<scene>/<id>.json`
//!   so `resume` skips finished objects. The split file is written last and the work folder removed,
//!   so a complete split file means a complete dataset.

use crate::objectnav::{num, nums3, nums4, DatasetFile, Episode, EpisodeInfo, ObjectGoal, ObjectNavDataset, ViewPoint};
use crate::viewpoints::{view_points, Candidate, DepthProbe, ViewPointConfig};
use crate::{DatasetError, Result};
use glam::{Quat, Vec3};
use indexmap::IndexMap;
use modnav_core::{InputError, Rng};
use modnav_nav::{NavSettings, Navigator};
use modnav_render::{GpuScene, RaycastSensor, Renderer};
use modnav_scene::{ObjectInstance, Scene};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// What reads depth for the line-of-sight test.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Los {
    /// wgpu depth images (GPU or lavapipe).
    Gpu,
    /// parry3d rays through the projected pixels.
    Raycast,
}

impl std::str::FromStr for Los {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Self, String> {
        match s {
            "gpu" => Ok(Los::Gpu),
            "raycast" => Ok(Los::Raycast),
            o => Err(format!("unknown line-of-sight backend `{o}` (expected gpu or raycast)")),
        }
    }
}

/// Options of `modnav dataset build`.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct BuildOptions {
    /// The scene dataset folder (holding `scenes/*.scene_instance.json`, or plain `.glb`/`.obj`).
    pub scenes: PathBuf,
    /// Output folder: `<split>.json.gz` and `content/`.
    pub out: PathBuf,
    /// Split name.
    pub split: String,
    /// Keep only long-tail objects.
    pub rare: bool,
    /// Seed.
    pub seed: u64,
    /// Worker threads.
    pub workers: usize,
    /// Continue an interrupted build.
    pub resume: bool,
    /// Episodes per object.
    pub episodes_per_object: usize,
    /// Geodesic start → nearest view point range, metres.
    pub geodesic_range: (f32, f32),
    /// Start samples tried per episode.
    pub max_start_tries: usize,
    /// View-point search.
    pub viewpoints: ViewPointConfig,
    /// Navmesh settings (ObjectNav's by default).
    pub nav: NavSettings,
    /// Depth backend of the line-of-sight test.
    pub los: Los,
    /// Navmesh cache.
    pub cache: PathBuf,
}

impl BuildOptions {
    /// Defaults for `scenes` → `out`.
    pub fn new(scenes: PathBuf, out: PathBuf) -> Self {
        Self {
            scenes,
            out,
            split: "val".into(),
            rare: false,
            seed: 0,
            workers: 1,
            resume: false,
            episodes_per_object: 1,
            geodesic_range: (3.0, 10.0),
            max_start_tries: 500,
            viewpoints: ViewPointConfig::default(),
            nav: NavSettings::objectnav(),
            los: Los::Raycast,
            cache: modnav_nav::io::default_cache_dir(),
        }
    }
}

/// Progress after each object.
#[derive(Debug, Clone, Default)]
pub struct BuildProgress {
    /// Scene being processed.
    pub scene: String,
    /// Objects done in this scene.
    pub done: usize,
    /// Objects in this scene.
    pub total: usize,
    /// Scene index.
    pub scene_index: usize,
    /// Scenes.
    pub scenes: usize,
}

/// What was built.
#[derive(Debug, Clone, Default, Serialize)]
pub struct BuildReport {
    /// Scenes.
    pub scenes: usize,
    /// Target objects considered.
    pub objects: usize,
    /// Objects with at least one view point.
    pub objects_with_view_points: usize,
    /// Candidates tested.
    pub candidates: usize,
    /// View points accepted.
    pub view_points: usize,
    /// Episodes written.
    pub episodes: usize,
    /// `(scene, object id, reason)` of objects without an episode.
    pub skipped: Vec<(String, u32, String)>,
}

/// Whether `o`'s descriptive name is long-tail: more than its bare main category.
pub fn is_long_tail(o: &ObjectInstance) -> bool {
    let norm = |s: &str| s.to_ascii_lowercase().replace(['_', '-'], " ").trim().to_string();
    let name = norm(&o.name);
    let cat = norm(&o.category);
    !name.is_empty() && name != cat && name != norm(&o.template)
}

/// The scene files of a scene dataset folder, sorted: `**/*.scene_instance.json`, else `*.glb`/`*.obj`.
pub fn scene_files(dir: &Path) -> Result<Vec<PathBuf>> {
    fn walk(d: &Path, out: &mut Vec<PathBuf>) -> std::io::Result<()> {
        for e in std::fs::read_dir(d)? {
            let p = e?.path();
            if p.is_dir() {
                walk(&p, out)?;
            } else if p.to_string_lossy().ends_with(".scene_instance.json") {
                out.push(p);
            }
        }
        Ok(())
    }
    let mut out = Vec::new();
    walk(dir, &mut out).map_err(|source| DatasetError::Io { path: dir.into(), source })?;
    if out.is_empty() {
        let rd = std::fs::read_dir(dir).map_err(|source| DatasetError::Io { path: dir.into(), source })?;
        out = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| matches!(p.extension().and_then(|e| e.to_str()), Some("glb" | "obj")))
            .collect();
    }
    out.sort();
    if out.is_empty() {
        return Err(InputError::new(dir, "", "a scene dataset folder with *.scene_instance.json (or .glb/.obj) files")
            .found("none")
            .into());
    }
    Ok(out)
}

fn scene_stem(scene_id: &str) -> String {
    let base = scene_id.rsplit('/').next().unwrap_or(scene_id);
    base.strip_suffix(".scene_instance.json").unwrap_or(base).to_string()
}

/// Renderers kept across objects and scenes (at most one per worker).
struct ProbePool {
    free: Mutex<Vec<Renderer>>,
}

/// Computes (or, with `resume`, reads) the view points of every object in `targets`.
fn scene_view_points(
    opts: &BuildOptions,
    scene: &Scene,
    nav: &Navigator,
    targets: &[usize],
    work: &Path,
    pool: &ProbePool,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<BTreeMap<u32, Vec<Candidate>>> {
    let raycast = match opts.los {
        Los::Raycast => RaycastSensor::new(scene),
        Los::Gpu => None,
    };
    let uploads: Mutex<Vec<(Renderer, GpuScene)>> = Mutex::new(Vec::new());
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<Result<(u32, Vec<Candidate>)>> = targets
        .par_iter()
        .map(|&oi| {
            let o = &scene.objects[oi];
            let file = work.join(format!("{}.json", o.id));
            if opts.resume {
                if let Ok(bytes) = std::fs::read(&file) {
                    if let Ok(c) = serde_json::from_slice::<Vec<Candidate>>(&bytes) {
                        progress(done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1);
                        return Ok((o.id, c));
                    }
                }
            }
            let cands = match opts.los {
                Los::Raycast => match &raycast {
                    Some(rc) => view_points(nav, o, &mut DepthProbe::Raycast(rc), &opts.viewpoints),
                    None => Vec::new(),
                },
                Los::Gpu => {
                    let taken = uploads.lock().unwrap_or_else(|p| p.into_inner()).pop();
                    let (mut r, g) = match taken {
                        Some(x) => x,
                        None => {
                            let r = match pool.free.lock().unwrap_or_else(|p| p.into_inner()).pop() {
                                Some(r) => r,
                                None => Renderer::from_env().map_err(|e| DatasetError::Io {
                                    path: opts.scenes.clone(),
                                    source: std::io::Error::other(e.to_string()),
                                })?,
                            };
                            let g = r.upload(scene);
                            (r, g)
                        }
                    };
                    let c = view_points(nav, o, &mut DepthProbe::Gpu(&mut r, &g), &opts.viewpoints);
                    uploads.lock().unwrap_or_else(|p| p.into_inner()).push((r, g));
                    c
                }
            };
            modnav_core::write_atomic(&file, &serde_json::to_vec(&cands).expect("candidates serialise"))?;
            progress(done.fetch_add(1, std::sync::atomic::Ordering::SeqCst) + 1);
            Ok((o.id, cands))
        })
        .collect();
    for (r, _) in uploads.into_inner().unwrap_or_else(|p| p.into_inner()) {
        pool.free.lock().unwrap_or_else(|p| p.into_inner()).push(r);
    }
    results.into_iter().collect::<Result<Vec<_>>>().map(|v| v.into_iter().collect())
}

/// One scene's content file and its report.
#[allow(clippy::too_many_arguments)]
fn scene_episodes(
    opts: &BuildOptions,
    scene: &Scene,
    nav: &Navigator,
    scene_id: &str,
    dataset_config: Option<String>,
    targets: &[usize],
    vps: &BTreeMap<u32, Vec<Candidate>>,
    report: &mut BuildReport,
) -> DatasetFile {
    // Goals by category name: every target instance with its accepted view points.
    let mut by_cat: IndexMap<String, Vec<&ObjectInstance>> = IndexMap::new();
    for &oi in targets {
        by_cat.entry(scene.objects[oi].name.clone()).or_default().push(&scene.objects[oi]);
    }
    by_cat.sort_keys();
    let mut goals_by_category: IndexMap<String, Vec<ObjectGoal>> = IndexMap::new();
    let mut cat_targets: BTreeMap<String, (Vec<Vec3>, Vec<u32>)> = BTreeMap::new();
    for (cat, objs) in &by_cat {
        let mut goals = Vec::new();
        let (mut pts, mut owners) = (Vec::new(), Vec::new());
        for o in objs {
            let accepted: Vec<&Candidate> =
                vps.get(&o.id).map(|c| c.iter().filter(|c| c.accepted).collect()).unwrap_or_default();
            if accepted.is_empty() {
                continue;
            }
            let mut extra = Map::new();
            extra.insert("radius".into(), Value::Null);
            extra.insert("object_name".into(), Value::String(format!("{}_{}", o.template, o.id)));
            extra.insert("object_name_id".into(), Value::Null);
            extra.insert("room_id".into(), Value::Null);
            extra.insert("room_name".into(), Value::Null);
            for c in &accepted {
                pts.push(c.position);
                owners.push(o.id);
            }
            goals.push(ObjectGoal {
                position: nums3(o.aabb.center()),
                object_id: Value::from(o.id),
                object_category: Some(cat.clone()),
                view_points: accepted.iter().map(|c| ViewPoint::new(c.position, c.rotation, c.score)).collect(),
                extra,
            });
        }
        if !goals.is_empty() {
            goals_by_category.insert(crate::objectnav::goals_key(scene_id, cat), goals);
            cat_targets.insert(cat.clone(), (pts, owners));
        }
    }
    let mut episodes = Vec::new();
    for &oi in targets {
        let o = &scene.objects[oi];
        report.objects += 1;
        let own: Vec<&Candidate> =
            vps.get(&o.id).map(|c| c.iter().filter(|c| c.accepted).collect()).unwrap_or_default();
        report.candidates += vps.get(&o.id).map_or(0, |c| c.len());
        report.view_points += own.len();
        if own.is_empty() {
            report.skipped.push((scene_id.into(), o.id, "no view point passed the line-of-sight test".into()));
            continue;
        }
        report.objects_with_view_points += 1;
        let (pts, owners) = &cat_targets[&o.name];
        let island = nav.island_of(own[0].position);
        for k in 0..opts.episodes_per_object {
            let mut rng = Rng::stream(opts.seed, &format!("{scene_id}/{}/{k}", o.id));
            let mut found = None;
            for _ in 0..opts.max_start_tries {
                let Some(p) = nav.random_navigable_point(&mut rng, island) else { break };
                let (path, idx) = nav.shortest_path_to_any(p, pts);
                let d = path.length;
                if d >= opts.geodesic_range.0 && d <= opts.geodesic_range.1 {
                    if let Some(i) = idx {
                        found = Some((p, d, i));
                        break;
                    }
                }
            }
            let Some((p, d, i)) = found else {
                report.skipped.push((
                    scene_id.into(),
                    o.id,
                    format!(
                        "no start within {}–{} m geodesic in {} tries",
                        opts.geodesic_range.0, opts.geodesic_range.1, opts.max_start_tries
                    ),
                ));
                continue;
            };
            let yaw = rng.range(0.0, std::f32::consts::TAU);
            let mut extra = Map::new();
            extra.insert("additional_obj_config_paths".into(), Value::Array(vec![]));
            extra.insert("start_room".into(), Value::Null);
            extra.insert("shortest_paths".into(), Value::Null);
            episodes.push(Episode {
                episode_id: Value::String(episodes.len().to_string()),
                scene_id: scene_id.into(),
                scene_dataset_config: dataset_config.clone(),
                start_position: nums3(p),
                start_rotation: nums4(Quat::from_rotation_y(yaw)),
                info: Some(EpisodeInfo {
                    geodesic_distance: Some(num(d)),
                    euclidean_distance: Some(num((pts[i] - p).length())),
                    closest_goal_object_id: Some(Value::from(owners[i])),
                    extra: Map::new(),
                }),
                goals: Some(vec![]),
                object_category: o.name.clone(),
                extra,
            });
            report.episodes += 1;
        }
    }
    DatasetFile { episodes, goals_by_category: Some(goals_by_category), ..Default::default() }
}

/// Builds the dataset; `progress` is told about every object.
pub fn build(opts: &BuildOptions, progress: &(dyn Fn(&BuildProgress) + Sync)) -> Result<BuildReport> {
    let split_path = opts.out.join(format!("{}.json.gz", opts.split));
    if split_path.exists() && !opts.resume {
        return Err(DatasetError::Io {
            path: split_path,
            source: std::io::Error::new(
                std::io::ErrorKind::AlreadyExists,
                "a dataset is already there (pass --resume to rebuild it in place, or choose another --out)",
            ),
        });
    }
    let files = scene_files(&opts.scenes)?;
    let work_root = opts.out.join(".work");
    let pool = ProbePool { free: Mutex::new(Vec::new()) };
    // Its threads have ended when it drops (they may have rendered on GL: `modnav_render::pool`).
    let threads = modnav_render::WorkerPool::new(opts.workers, "modnav-dataset")
        .map_err(|e| DatasetError::Io { path: opts.out.clone(), source: std::io::Error::other(e.to_string()) })?;
    let mut report = BuildReport { scenes: files.len(), ..Default::default() };
    let mut contents = Vec::new();
    let mut categories = std::collections::BTreeSet::new();
    for (si, file) in files.iter().enumerate() {
        let scene_id = file.strip_prefix(&opts.scenes).unwrap_or(file).to_string_lossy().replace('\\', "/");
        let scene = modnav_scene::load_scene(file, None)
            .map_err(|e| DatasetError::Input(InputError::new(file, "", "a loadable scene").found(e)))?;
        let (nav, _) = modnav_nav::io::load_or_build(
            &scene.collision_triangles(opts.nav.include_static_objects),
            &opts.nav,
            &opts.cache,
        )
        .map_err(|e| DatasetError::Input(InputError::new(file, "navmesh", "a navigable surface").found(e)))?;
        let targets: Vec<usize> =
            (0..scene.objects.len()).filter(|&i| !opts.rare || is_long_tail(&scene.objects[i])).collect();
        let stem = scene_stem(&scene_id);
        let work = work_root.join(&stem);
        let total = targets.len();
        progress(&BuildProgress { scene: stem.clone(), done: 0, total, scene_index: si, scenes: files.len() });
        let tell = |done: usize| {
            progress(&BuildProgress { scene: stem.clone(), done, total, scene_index: si, scenes: files.len() })
        };
        let vps = threads.install(|| scene_view_points(opts, &scene, &nav, &targets, &work, &pool, &tell))?;
        let dataset_config = dataset_config_of(&opts.scenes);
        let content = scene_episodes(opts, &scene, &nav, &scene_id, dataset_config, &targets, &vps, &mut report);
        categories.extend(content.episodes.iter().map(|e| e.object_category.clone()));
        contents.push((format!("{stem}.json.gz"), content));
    }
    let ids: IndexMap<String, Value> =
        categories.iter().enumerate().map(|(i, c)| (c.clone(), Value::from(i))).collect();
    for (_, c) in contents.iter_mut() {
        c.category_to_task_category_id = Some(ids.clone());
        c.category_to_scene_annotation_category_id = Some(ids.clone());
    }
    let split = DatasetFile {
        episodes: vec![],
        category_to_task_category_id: Some(ids.clone()),
        category_to_scene_annotation_category_id: Some(ids),
        ..Default::default()
    };
    let ds = ObjectNavDataset { path: split_path.clone(), split, contents };
    ds.save(&split_path)?;
    let _ = std::fs::remove_dir_all(&work_root);
    Ok(report)
}

/// The dataset config a scene instance belongs to, relative to the scenes folder (habitat's
/// `scene_dataset_config` field), when there is one.
fn dataset_config_of(root: &Path) -> Option<String> {
    let rd = std::fs::read_dir(root).ok()?;
    let mut found: Vec<PathBuf> = rd
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.to_string_lossy().ends_with(".scene_dataset_config.json"))
        .collect();
    found.sort();
    found.first().map(|p| format!("./{}", p.file_name().unwrap_or_default().to_string_lossy()))
}
