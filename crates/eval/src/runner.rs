//! The evaluation runner: a dataset's episodes through a policy, in parallel, resumably.
//!
//! * Episodes are sorted by scene and run on `workers` threads, each with its own simulator (and
//!   renderer when the policy needs images); scenes and navmeshes are loaded once and shared.
//! * Each finished episode is appended to `results.jsonl` as one line written with a single
//!   `write` on a file opened for appending; a `kill -9` loses at most the episodes in flight. On
//!   `--resume` a torn last line (no newline or not JSON) is cut off, and finished episodes are
//!   skipped. When the run completes, `results.jsonl` is rewritten sorted by episode key, so the same
//!   seed gives the same file whatever the number of workers (wall times aside).
//! * `--shard i/n` keeps the episodes whose index in the dataset is `≡ i (mod n)`.
//! * An episode that cannot run (unknown scene, goals missing, malformed rotation, start off the
//!   navmesh) is recorded with `"error"` and its reason.

use crate::media::{self, picture, video, FloorPlan, VideoChoice};
use crate::options::{RetrievalChoice, RunOptions, SensorChoice};
use crate::policy::{OraclePolicy, Policy, PolicyKind};
use crate::report::{self, summarize, Summary};
use crate::results::{read_results, EpisodeResult, StaticEval, StaticTop, Timing, STATIC_KS, STATIC_THRESHOLDS};
use crate::EvalError;
use modnav_core::Rng;
use modnav_dataset::{resolve_scene_path, ObjectNavDataset};
use modnav_nav::Navigator;
use modnav_render::{Renderer, SensorClient, SensorService, Sensors};
use modnav_scene::Scene;
use modnav_sim::{EpisodeSpec, ObjectNavTask, SensorBackend, Simulator};
use rayon::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use std::io::Write;
use std::path::Path;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Instant;

/// What the progress callback sees after each episode.
#[derive(Debug, Clone, Copy, Default)]
pub struct Progress {
    /// Episodes finished in this run (resumed ones included).
    pub done: usize,
    /// Episodes in this run (after sharding; resumed ones included).
    pub total: usize,
    /// Successes so far.
    pub successes: usize,
    /// Σ SPL so far.
    pub spl_sum: f64,
    /// Episodes recorded as errors so far.
    pub errors: usize,
}

impl Progress {
    fn add(&mut self, r: &EpisodeResult) {
        self.done += 1;
        self.successes += (r.success == Some(true)) as usize;
        self.spl_sum += r.spl.unwrap_or(0.0);
        self.errors += r.error.is_some() as usize;
    }
}

type Loaded = Result<(Arc<Scene>, Arc<Navigator>), Arc<EvalError>>;

struct Worker {
    policy: Box<dyn Policy>,
    renderer: Option<Box<Renderer>>,
    /// This worker's handle on the run's shared sensor service (`shared_sensors`).
    client: Option<Arc<SensorClient>>,
    sim: Option<(String, Simulator)>,
    /// Floor plans of the episode pictures and videos, by scene and floor height (decimetres).
    plans: BTreeMap<(String, i64), Arc<FloorPlan>>,
}

struct Shared<'a> {
    opts: &'a RunOptions,
    scenes: BTreeMap<String, OnceLock<Loaded>>,
    render: bool,
    /// The sensors read back when rendering.
    which: Sensors,
}

impl Shared<'_> {
    fn scene(&self, scene_id: &str) -> &Loaded {
        self.scenes[scene_id].get_or_init(|| {
            let (scene, nav) = load_scene_nav(self.opts, scene_id)?;
            Ok((Arc::new(scene), Arc::new(nav)))
        })
    }
}

/// Loads `scene_id` (resolved under `opts.scenes`) and its navmesh for the run's agent
/// (built, or read from `opts.cache`).
pub fn load_scene_nav(
    opts: &RunOptions,
    scene_id: &str,
) -> Result<(modnav_scene::Scene, modnav_nav::Navigator), EvalError> {
    let path = resolve_scene_path(&opts.scenes, scene_id);
    let scene =
        modnav_scene::load_scene(&path, None).map_err(|source| EvalError::Scene { scene: scene_id.into(), source })?;
    let settings = opts.nav_settings();
    let soup = scene.collision_triangles(settings.include_static_objects);
    let (nav, _) = modnav_nav::io::load_or_build(&soup, &settings, &opts.cache)
        .map_err(|source| EvalError::Nav { scene: scene_id.into(), source })?;
    Ok((scene, nav))
}

fn make_policy(opts: &RunOptions, maps: &Arc<crate::static_map::SceneMapCache>) -> Result<Box<dyn Policy>, EvalError> {
    use crate::explore::{ExploreKind, ExplorePolicy};
    let kind = match opts.policy {
        PolicyKind::Oracle => {
            return Ok(Box::new(OraclePolicy::new(
                opts.metrics.success_distance,
                opts.agent.forward_step,
                opts.agent.turn_angle_deg,
                opts.metrics.distance_to,
                opts.fidelity,
            )))
        }
        PolicyKind::Python => {
            return Err(EvalError::EnvState(
                "policy `python` is an agent driving modnav.Env from Python (python/): modnav eval cannot start it; use exec:CMD for a program".into(),
            ))
        }
        PolicyKind::Exec => return Ok(Box::new(crate::agents::exec::ExecPolicy::new(opts.external.clone()))),
        PolicyKind::Onnx => return Ok(Box::new(crate::agents::onnx::OnnxPolicy::open(&opts.external)?)),
        PolicyKind::Frontier => ExploreKind::Frontier,
        PolicyKind::Random => ExploreKind::Random,
        PolicyKind::Imprint | PolicyKind::ImprintStatic => ExploreKind::Imprint,
    };
    let encoder: Arc<dyn modnav_embed::Encoder> = opts.encoder.open()?;
    let retrieve = crate::queries::retriever(opts, Some(opts.out.join(crate::queries::RETRIEVAL_LOG)))?;
    if opts.policy == PolicyKind::ImprintStatic && opts.encoder == crate::EncoderChoice::GroundTruth {
        return Err(EvalError::EnvState(
            "--encoder ground-truth is for the dynamic policies (frontier, random, imprint): imprint-static maps each scene once, before any goal is known, so the semantic sensor cannot say which cells hold the goal".into(),
        ));
    }
    if opts.policy == PolicyKind::ImprintStatic {
        return Ok(Box::new(crate::static_map::StaticPolicy::new(
            opts.explore.clone(),
            opts.coverage,
            encoder,
            retrieve,
            maps.clone(),
        )));
    }
    let ground_truth = opts.encoder == crate::EncoderChoice::GroundTruth;
    Ok(Box::new(ExplorePolicy::new(kind, opts.explore.clone(), encoder, retrieve).with_ground_truth(ground_truth)))
}

/// The simulator in `slot` for `scene_id`, switching scenes when needed and keeping the renderer
/// across them (`render`: with wgpu sensors; `load`: the scene and its navmesh, called only on a
/// switch; `client`: render through a shared sensor service instead of an own renderer). The
/// runner's workers and [`crate::env::Env`] both keep theirs here.
pub(crate) fn switch_simulator<'a>(
    slot: &'a mut Option<(String, Simulator)>,
    renderer: &mut Option<Box<Renderer>>,
    client: Option<&Arc<SensorClient>>,
    scene_id: &str,
    render: bool,
    agent: &modnav_sim::AgentConfig,
    load: impl FnOnce() -> Result<(Arc<Scene>, Arc<Navigator>), EvalError>,
) -> Result<&'a mut Simulator, EvalError> {
    if slot.as_ref().is_none_or(|(s, _)| s != scene_id) {
        if let Some((_, old)) = slot.take() {
            if let SensorBackend::Gpu(r, _) = old.sensors {
                *renderer = Some(r);
            }
        }
        let (scene, nav) = load()?;
        let sensors = if let (true, Some(c)) = (render, client) {
            SensorBackend::Service(c.clone())
        } else if render {
            let r = match renderer.take() {
                Some(r) => r,
                None => Box::new(Renderer::from_env()?),
            };
            let g = r.upload(&scene);
            SensorBackend::Gpu(r, Box::new(g))
        } else {
            SensorBackend::None
        };
        let sim = Simulator::new(scene, nav, agent.clone(), sensors)?;
        *slot = Some((scene_id.to_string(), sim));
    }
    Ok(&mut slot.as_mut().expect("simulator").1)
}

/// The floor plan of `spec`'s floor (built once per worker, scene and floor).
fn floor_plan(
    plans: &mut BTreeMap<(String, i64), Arc<FloorPlan>>,
    sim: &Simulator,
    spec: &EpisodeSpec,
) -> Arc<FloorPlan> {
    let y = spec.start_position.y;
    let key = (spec.scene_id.clone(), (y * 10.0).round() as i64);
    plans.entry(key).or_insert_with(|| Arc::new(FloorPlan::new(&sim.scene, &sim.nav, y))).clone()
}

/// `episodes/<stem>.png` and its `.json` (best effort: a failure is logged).
fn write_picture(opts: &RunOptions, sim: &Simulator, plan: &FloorPlan, ep: picture::EpisodePicture<'_>) {
    let (img, meta) = picture::draw(plan, &sim.nav, &ep);
    let stem = opts.out.join("episodes").join(media::file_stem(&ep.spec.key));
    let json = serde_json::to_vec_pretty(&meta).expect("picture meta serialises");
    for (ext, bytes) in [("png", modnav_core::encode_png(&img)), ("json", json)] {
        if let Err(e) = modnav_core::write_atomic(&stem.with_extension(ext), &bytes) {
            tracing::warn!("episode picture {}: {e}", ep.spec.key);
        }
    }
}

impl Worker {
    fn run(&mut self, shared: &Shared<'_>, spec: &EpisodeSpec) -> EpisodeResult {
        let opts = shared.opts;
        let fail = |why: String| {
            EpisodeResult::error(
                spec.key.clone(),
                spec.episode_id.clone(),
                spec.scene_id.clone(),
                spec.category.clone(),
                opts.policy.name(),
                why,
            )
        };
        let t0 = Instant::now();
        let load = || shared.scene(&spec.scene_id).clone().map_err(EvalError::Shared);
        let sim = match switch_simulator(
            &mut self.sim,
            &mut self.renderer,
            self.client.as_ref(),
            &spec.scene_id,
            shared.render,
            &opts.agent,
            load,
        ) {
            Ok(s) => s,
            Err(why) => return fail(why.to_string()),
        };
        sim.which = shared.which;
        self.policy.prepare(sim);
        let (mut task, mut obs) = match ObjectNavTask::reset(sim, spec.clone(), opts.metrics, opts.max_steps) {
            Ok(x) => x,
            Err(e) => return fail(e.to_string()),
        };
        self.policy.reset(spec, sim, Rng::stream(opts.seed, &spec.key));
        if let Some(why) = self.policy.setup_error() {
            return fail(why.to_string());
        }
        let tm = Instant::now();
        let media = opts.episode_images || opts.video != VideoChoice::None;
        let plan = media.then(|| floor_plan(&mut self.plans, sim, spec));
        let mut trail = Vec::new();
        let mut media_s = tm.elapsed().as_secs_f64();
        if let Some(pred) = self.policy.static_predictions() {
            let mut r = static_result(spec, self.policy.as_ref(), &pred, t0);
            if let (Some(plan), true) = (&plan, opts.episode_images) {
                let ep = picture::EpisodePicture { spec, result: &r, trail: &[], view: self.policy.map_view(true) };
                write_picture(opts, sim, plan, ep);
                r.timing.media_s = tm.elapsed().as_secs_f64();
            }
            return r;
        }
        let tm = Instant::now();
        let query = match opts.policy {
            PolicyKind::Oracle => "none (the oracle plans on the true navmesh)".to_string(),
            PolicyKind::Exec | PolicyKind::Onnx | PolicyKind::Python => {
                format!("the agent's own (goal \"{}\")", spec.category)
            }
            _ => format!("{} of \"{}\"", opts.explore.query_mode.label(), spec.category),
        };
        let (w, h) = (sim.config.width, sim.config.image_height);
        let mut rec = match (&plan, opts.video) {
            (Some(plan), VideoChoice::All | VideoChoice::Failures) => {
                Some(video::VideoRecorder::new(plan, &sim.nav, spec, w, h, sim.config.max_depth))
            }
            _ => None,
        };
        if media {
            trail.push(obs.state.position);
        }
        media_s += tm.elapsed().as_secs_f64();
        let mut timing = Timing::default();
        let mut last: Option<&'static str> = None;
        let record = matches!(opts.policy, PolicyKind::Exec | PolicyKind::Onnx);
        let mut actions = String::new();
        let mut agent_error = None;
        while !task.is_done() {
            let tp = Instant::now();
            let action = match self.policy.try_act(&obs, sim) {
                Ok(a) => a,
                Err(why) => {
                    agent_error = Some(format!("step {}: {why}", task.measures.steps));
                    break;
                }
            };
            timing.policy_s += tp.elapsed().as_secs_f64();
            if record {
                actions.push(crate::results::action_letter(action));
            }
            if let (Some(r), Some(plan)) = (&mut rec, &plan) {
                let tm = Instant::now();
                let cap = video::Caption::after(&task.measures, last, &query);
                r.push(plan.y, spec, &obs, self.policy.map_view(false).as_ref(), &trail, &cap);
                media_s += tm.elapsed().as_secs_f64();
            }
            last = Some(action.name());
            let ts = Instant::now();
            match task.step(sim, action) {
                Ok(o) => obs = o.observation,
                Err(e) => return fail(format!("step {}: {e}", task.measures.steps)),
            }
            timing.sim_s += ts.elapsed().as_secs_f64();
            if media {
                trail.push(obs.state.position);
            }
        }
        let tm = Instant::now();
        let video_bytes = match (rec.take(), &plan) {
            (Some(mut r), Some(plan)) => {
                let cap = video::Caption::after(&task.measures, last, &query);
                r.push(plan.y, spec, &obs, self.policy.map_view(false).as_ref(), &trail, &cap);
                Some(r.finish())
            }
            _ => None,
        };
        media_s += tm.elapsed().as_secs_f64();
        self.policy.finish(&task.measures);
        let final_position = sim.state().position.to_array();
        let pt = self.policy.timing();
        (timing.encode_s, timing.map_s, timing.plan_s, timing.goal_map_s) =
            (pt.encode_s, pt.map_s, pt.plan_s, pt.goal_map_s);
        let m = &task.measures;
        let mut result = EpisodeResult::of_episode(spec, self.policy.name(), m, final_position, timing);
        result.map_bytes = self.policy.map_bytes().map(|b| b as u64);
        result.agent_error = agent_error;
        result.diagnostics = self.policy.diagnostics();
        result.actions = record.then_some(actions);
        let tm = Instant::now();
        let stem = opts.out.join("episodes").join(media::file_stem(&spec.key));
        if let Some(bytes) = video_bytes.filter(|_| opts.video == VideoChoice::All || !m.success) {
            if let Err(e) = modnav_core::write_atomic(&stem.with_extension("gif"), &bytes) {
                tracing::warn!("episode video {}: {e}", spec.key);
            }
        }
        if let (Some(plan), true) = (&plan, opts.episode_images) {
            let ep = picture::EpisodePicture { spec, result: &result, trail: &trail, view: self.policy.map_view(true) };
            write_picture(opts, sim, plan, ep);
        }
        result.timing.media_s = media_s + tm.elapsed().as_secs_f64();
        result.wall_time_s = t0.elapsed().as_secs_f64();
        result
    }
}

fn static_result(spec: &EpisodeSpec, policy: &dyn Policy, pred: &[(glam::Vec3, f32)], t0: Instant) -> EpisodeResult {
    let pts: Vec<glam::Vec3> = pred.iter().map(|p| p.0).collect();
    let rows = modnav_sim::metrics::static_metrics(&pts, &spec.goal_positions, &STATIC_KS, &STATIC_THRESHOLDS);
    let top: Vec<StaticTop> = rows
        .into_iter()
        .map(|r| StaticTop { k: r.k, dtg: r.dtg.is_finite().then_some(r.dtg as f64), success: r.success })
        .collect();
    let pt = policy.timing();
    let first = &top[0];
    EpisodeResult {
        key: spec.key.clone(),
        episode_id: spec.episode_id.clone(),
        scene_id: spec.scene_id.clone(),
        category: spec.category.clone(),
        policy: policy.name().to_string(),
        // The headline figures of a static episode: top-1 within 1 m, and its DTG.
        success: Some(first.success[0].1),
        spl: None,
        soft_spl: None,
        distance_to_goal: first.dtg,
        d0: None,
        steps: 0,
        path_length: 0.0,
        collisions: 0,
        wall_time_s: t0.elapsed().as_secs_f64(),
        timing: Timing {
            encode_s: pt.encode_s,
            map_s: pt.map_s,
            policy_s: pt.encode_s + pt.map_s,
            ..Default::default()
        },
        error: None,
        map_bytes: policy.map_bytes().map(|b| b as u64),
        stop_called: None,
        final_position: None,
        agent_error: None,
        diagnostics: None,
        actions: None,
        static_eval: Some(StaticEval { predictions: pred.iter().map(|(p, s)| [p.x, p.y, p.z, *s]).collect(), top }),
    }
}

/// Runs the evaluation; `progress` is called after every episode. Returns the summary written to
/// `summary.json`.
pub fn run(opts: &RunOptions, progress: &(dyn Fn(&Progress) + Sync)) -> Result<Summary, EvalError> {
    opts.validate()?;
    let ds = ObjectNavDataset::load(&opts.dataset)?;
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| EvalError::Io { path: p, source }
    };
    std::fs::create_dir_all(&opts.out).map_err(io(&opts.out))?;
    let results_path = opts.out.join("results.jsonl");
    let previous = if opts.resume {
        read_results(&results_path, true)?
    } else {
        if std::fs::metadata(&results_path).is_ok_and(|m| m.len() > 0) {
            return Err(EvalError::ResultsExist(results_path));
        }
        Vec::new()
    };
    write_run_options(opts)?;

    // Episodes of this shard, as specs or as errors.
    let specs = crate::episodes::of_run(&ds, opts);
    let done: BTreeSet<String> = previous.iter().map(|r| r.key.clone()).collect();
    let total = specs.len();
    let mut state = Progress { total, ..Default::default() };
    let keep: BTreeSet<String> = specs
        .iter()
        .map(|s| match s {
            Ok(s) => s.key.clone(),
            Err(r) => r.key.clone(),
        })
        .collect();
    for r in previous.iter().filter(|r| keep.contains(&r.key)) {
        state.add(r);
    }
    let mut todo: Vec<Result<EpisodeSpec, EpisodeResult>> = specs
        .into_iter()
        .filter(|s| {
            !done.contains(match s {
                Ok(s) => &s.key,
                Err(r) => &r.key,
            })
        })
        .collect();
    todo.sort_by(|a, b| {
        let k = |s: &Result<EpisodeSpec, EpisodeResult>| match s {
            Ok(s) => (s.scene_id.clone(), s.key.clone()),
            Err(r) => (r.scene_id.clone(), r.key.clone()),
        };
        k(a).cmp(&k(b))
    });

    // `--offline` web replays: every query must be cached, else stop before the first episode.
    if opts.retrieval == RetrievalChoice::Web && opts.web.offline && crate::queries::uses_images(opts) {
        let cfg = opts.web.config()?;
        let cache = modnav_retrieve::cache::Cache::new(opts.web.cache_root());
        for s in todo.iter().flatten() {
            if cache.get(&cfg.name, &s.category, opts.explore.images).is_none() {
                return Err(modnav_retrieve::RetrieveError::NotCached {
                    query: s.category.clone(),
                    cache: cache.root.display().to_string(),
                }
                .into());
            }
        }
    }

    // Built once here so that a bad encoder or model fails the run before any episode.
    let maps = Arc::new(crate::static_map::SceneMapCache::default());
    let probe = make_policy(opts, &maps)?;
    let render = match opts.sensors {
        SensorChoice::None => false,
        SensorChoice::Gpu => true,
        // Videos show the observations, so a run with videos renders them.
        SensorChoice::Auto => probe.needs_images() || opts.video != VideoChoice::None,
    };
    // `--sensors gpu` reads all three back (what `bench sim` compares policies on); otherwise only
    // what the policy reads, plus RGB and depth for videos (the others are not drawn: the same
    // images, tested in render's `a_batch_renders_exactly_what_single_renders_do`).
    let which = match opts.sensors {
        SensorChoice::Gpu => Sensors::ALL,
        _ => {
            let p = probe.sensors();
            let video = opts.video != VideoChoice::None;
            Sensors { rgb: p.rgb || video, depth: p.depth || video, semantic: p.semantic }
        }
    };
    drop(probe);
    // One device for every worker, their poses rendered in shared batches (`--shared-sensors`).
    let service = match (render, opts.shared_sensors) {
        (true, true) => Some(SensorService::new(Renderer::from_env()?, std::time::Duration::from_millis(2))),
        _ => None,
    };
    let scenes = todo.iter().filter_map(|s| s.as_ref().ok()).map(|s| (s.scene_id.clone(), OnceLock::new())).collect();
    let shared = Shared { opts, scenes, render, which };
    let file = std::fs::OpenOptions::new().create(true).append(true).open(&results_path).map_err(io(&results_path))?;
    let sink = Mutex::new((file, state));
    progress(&state);
    // Its threads have ended when it drops, before the process exits (they rendered on GL:
    // `modnav_render::pool`).
    let pool =
        modnav_render::WorkerPool::new(opts.workers, "modnav-worker").map_err(|e| EvalError::Workers(e.to_string()))?;
    let write_err: Mutex<Option<EvalError>> = Mutex::new(None);
    pool.install(|| {
        // Workers (policy, renderer, simulator) are kept in a pool and reused by every episode
        // job (rayon's `for_each_init` would build one per job, i.e. per episode here): at most
        // `workers` exist, and a worker keeps its renderer, its scene's simulator and an
        // external agent's process from one episode to the next.
        let idle: Mutex<Vec<Worker>> = Mutex::new(Vec::new());
        todo.par_iter().with_max_len(1).for_each(|item| {
            let taken = idle.lock().unwrap_or_else(|p| p.into_inner()).pop();
            let mut w = taken.unwrap_or_else(|| Worker {
                policy: make_policy(opts, &maps).expect("built once before the workers"),
                renderer: None,
                client: service.as_ref().map(|s| Arc::new(s.client())),
                sim: None,
                plans: BTreeMap::new(),
            });
            let r = match item {
                Ok(spec) => w.run(&shared, spec),
                Err(r) => r.clone(),
            };
            idle.lock().unwrap_or_else(|p| p.into_inner()).push(w);
            let mut line = serde_json::to_vec(&r).expect("results serialise");
            line.push(b'\n');
            let mut g = sink.lock().unwrap_or_else(|p| p.into_inner());
            if let Err(e) = g.0.write_all(&line) {
                *write_err.lock().unwrap_or_else(|p| p.into_inner()) = Some(io(&results_path)(e));
            }
            g.1.add(&r);
            progress(&g.1);
        })
    });
    drop(pool);
    if let Some(e) = write_err.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    drop(sink);
    // Sorted, complete results replace the append log atomically.
    let mut all = read_results(&results_path, true)?;
    write_sorted_results(&opts.out, &mut all)?;
    // The sheet before the summaries: summary.md links to it when it exists.
    if opts.episode_images || opts.video != VideoChoice::None || opts.out.join("episodes").is_dir() {
        media::sheet::write_sheet(&opts.out, &all)?;
    }
    write_summary(&opts.out, &all, crate::queries::query_label(opts))
}

/// `run.json` and (when the options have a TOML form) `run.toml` in the run's `out`.
pub(crate) fn write_run_options(opts: &RunOptions) -> Result<(), EvalError> {
    let run_json = serde_json::to_vec_pretty(opts).expect("options serialise");
    modnav_core::write_atomic(&opts.out.join("run.json"), &run_json)?;
    if let Some(t) = crate::config::to_toml(opts) {
        modnav_core::write_atomic(&opts.out.join("run.toml"), t.as_bytes())?;
    }
    Ok(())
}

/// A finished run's results: `all` sorted by key (one result per key) replaces
/// `out/results.jsonl` atomically.
pub(crate) fn write_sorted_results(out: &Path, all: &mut Vec<EpisodeResult>) -> Result<(), EvalError> {
    all.sort_by(|a, b| a.key.cmp(&b.key));
    all.dedup_by(|a, b| a.key == b.key);
    crate::results::write_results(&out.join("results.jsonl"), all)
}

/// A finished run's summaries (`summary.json`, `.csv`, `.md`) with the peak memory and `query`;
/// the summary.
pub(crate) fn write_summary(out: &Path, all: &[EpisodeResult], query: Option<String>) -> Result<Summary, EvalError> {
    let mut summary = summarize(all);
    summary.peak_rss_mib = modnav_core::fs::peak_rss_bytes().map(|b| b as f64 / 1048576.0);
    summary.query = query;
    report::write_reports(out, &summary)?;
    Ok(summary)
}
