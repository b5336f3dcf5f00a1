//! habitat-lab's episode loop for an agent that drives modnav itself (the Python package's
//! `modnav.Env` and `modnav.Benchmark` are this, wrapped): [`Env::reset`] starts the next episode
//! of the dataset (in dataset order, after `shard` and `limit`) and returns its first observation,
//! [`Env::step`] takes an action, [`Env::episode_over`] and [`Env::metrics`] are habitat-lab's
//! `episode_over` and `get_metrics()`. Every episode that ended (or was left by a `reset`) is
//! recorded as `modnav eval` records it, with its actions; [`Env::close`] writes `results.jsonl`,
//! `run.json`/`run.toml` and the summaries to `out`, as `modnav eval` does (nothing is written before).

use crate::agents::HabitatObservations;
use crate::options::{RunOptions, SensorChoice};
use crate::results::{action_letter, EpisodeResult, Timing};
use crate::EvalError;
use modnav_dataset::ObjectNavDataset;
use modnav_render::Renderer;
use modnav_sim::{Action, EpisodeSpec, Measures, ObjectNavTask, Observation, Simulator};
use std::collections::BTreeMap;
use std::sync::Arc;
use std::time::Instant;

struct Current {
    index: usize,
    task: ObjectNavTask,
    obs: Observation,
    actions: String,
    t0: Instant,
    recorded: bool,
}

/// A simulator with habitat-lab's `Env` interface over a run's episodes.
pub struct Env {
    opts: RunOptions,
    specs: Vec<Result<EpisodeSpec, EpisodeResult>>,
    next: usize,
    scenes: BTreeMap<String, (Arc<modnav_scene::Scene>, Arc<modnav_nav::Navigator>)>,
    renderer: Option<Box<Renderer>>,
    sim: Option<(String, Simulator)>,
    current: Option<Current>,
    results: Vec<EpisodeResult>,
}

impl Env {
    /// Loads the run's dataset (episodes after `shard` and `limit`); scenes load when first
    /// needed. Fails when `out` already holds results.
    pub fn new(mut opts: RunOptions) -> Result<Self, EvalError> {
        opts.validate()?;
        opts.policy = crate::PolicyKind::Python;
        let results_path = opts.out.join("results.jsonl");
        if std::fs::metadata(&results_path).is_ok_and(|m| m.len() > 0) {
            return Err(EvalError::ResultsExist(results_path));
        }
        let ds = ObjectNavDataset::load(&opts.dataset)?;
        let specs = crate::episodes::of_run(&ds, &opts);
        Ok(Self {
            opts,
            specs,
            next: 0,
            scenes: BTreeMap::new(),
            renderer: None,
            sim: None,
            current: None,
            results: Vec::new(),
        })
    }

    /// The run's options.
    pub fn options(&self) -> &RunOptions {
        &self.opts
    }

    /// Episodes in the run.
    pub fn number_of_episodes(&self) -> usize {
        self.specs.len()
    }

    /// Episodes not yet started.
    pub fn episodes_left(&self) -> usize {
        self.specs.len() - self.next
    }

    fn record(&mut self) {
        let Some(c) = self.current.as_mut().filter(|c| !c.recorded) else { return };
        c.recorded = true;
        let Some((_, sim)) = &self.sim else { return };
        let Ok(spec) = &self.specs[c.index] else { return };
        let mut r = EpisodeResult::of_episode(
            spec,
            crate::PolicyKind::Python.name(),
            &c.task.measures,
            sim.state().position.to_array(),
            Timing::default(),
        );
        r.actions = Some(c.actions.clone());
        r.wall_time_s = c.t0.elapsed().as_secs_f64();
        self.results.push(r);
    }

    /// Starts the next episode (recording the current one as it stands) and returns its first
    /// observation. Episodes that cannot start are recorded with their reason and skipped, as
    /// `modnav eval` records them.
    pub fn reset(&mut self) -> Result<&Observation, EvalError> {
        self.record();
        self.current = None;
        loop {
            let Some(item) = self.specs.get(self.next).cloned() else {
                return Err(EvalError::EnvState(format!(
                    "all {} episodes have run: no episode left to reset to",
                    self.specs.len()
                )));
            };
            let index = self.next;
            self.next += 1;
            let spec = match item {
                Ok(s) => s,
                Err(r) => {
                    self.results.push(r);
                    continue;
                }
            };
            let t0 = Instant::now();
            let (opts, scenes) = (&self.opts, &mut self.scenes);
            let load = || -> Result<_, EvalError> {
                if !scenes.contains_key(&spec.scene_id) {
                    let (scene, nav) = crate::runner::load_scene_nav(opts, &spec.scene_id)?;
                    scenes.insert(spec.scene_id.clone(), (Arc::new(scene), Arc::new(nav)));
                }
                Ok(scenes[&spec.scene_id].clone())
            };
            let render = opts.sensors != SensorChoice::None;
            let started = crate::runner::switch_simulator(
                &mut self.sim,
                &mut self.renderer,
                None,
                &spec.scene_id,
                render,
                &opts.agent,
                load,
            )
            .and_then(|sim| {
                ObjectNavTask::reset(sim, spec.clone(), opts.metrics, opts.max_steps).map_err(EvalError::from)
            });
            match started {
                Ok((task, obs)) => {
                    self.current = Some(Current { index, task, obs, actions: String::new(), t0, recorded: false });
                    return Ok(&self.current.as_ref().expect("current").obs);
                }
                Err(e) => self.results.push(EpisodeResult::error(
                    spec.key.clone(),
                    spec.episode_id.clone(),
                    spec.scene_id.clone(),
                    spec.category.clone(),
                    crate::PolicyKind::Python.name(),
                    e.to_string(),
                )),
            }
        }
    }

    /// Takes `action` and returns the observation after it; an error after the episode is over
    /// (habitat-lab raises there too) or before the first `reset`.
    pub fn step(&mut self, action: Action) -> Result<&Observation, EvalError> {
        let (Some(c), Some((_, sim))) = (self.current.as_mut(), self.sim.as_mut()) else {
            return Err(EvalError::EnvState("step before reset: call reset() first".into()));
        };
        if c.task.is_done() {
            return Err(EvalError::EnvState("the episode is over: call reset() to start the next one".into()));
        }
        let out = c.task.step(sim, action)?;
        c.obs = out.observation;
        c.actions.push(action_letter(action));
        if c.task.is_done() {
            self.record();
        }
        Ok(&self.current.as_ref().expect("current").obs)
    }

    /// Whether the current episode is over (STOP, or the step limit); true before any reset.
    pub fn episode_over(&self) -> bool {
        self.current.as_ref().is_none_or(|c| c.task.is_done())
    }

    /// The current episode's measures.
    pub fn measures(&self) -> Option<&Measures> {
        self.current.as_ref().map(|c| &c.task.measures)
    }

    /// habitat-lab's `get_metrics()` names and values: `success` (0/1), `spl`, `soft_spl`,
    /// `distance_to_goal`.
    pub fn metrics(&self) -> Option<Vec<(&'static str, f64)>> {
        let m = self.measures()?;
        Some(vec![
            ("distance_to_goal", m.distance_to_goal as f64),
            ("success", if m.success { 1.0 } else { 0.0 }),
            ("spl", m.spl as f64),
            ("soft_spl", m.soft_spl as f64),
        ])
    }

    /// The current episode.
    pub fn current_episode(&self) -> Option<&EpisodeSpec> {
        let c = self.current.as_ref()?;
        self.specs[c.index].as_ref().ok()
    }

    /// The current observation as habitat-lab's ObjectNav sensors name and shape it.
    pub fn observations(&self) -> Option<HabitatObservations<'_>> {
        let c = self.current.as_ref()?;
        let (_, sim) = self.sim.as_ref()?;
        let goal = self.current_episode().map(crate::agents::objectgoal_id).unwrap_or(-1);
        Some(HabitatObservations::new(&c.obs, &sim.config, &self.opts.external, goal))
    }

    /// The results recorded so far.
    pub fn results(&self) -> &[EpisodeResult] {
        &self.results
    }

    /// Records the current episode if it ended, writes `results.jsonl` (sorted by key),
    /// `run.json`/`run.toml` and the summaries to `out`, and returns the summary. An episode in progress is not
    /// recorded.
    pub fn close(&mut self) -> Result<crate::Summary, EvalError> {
        if !self.episode_over() {
            self.current = None;
        }
        self.record();
        std::fs::create_dir_all(&self.opts.out)
            .map_err(|source| EvalError::Io { path: self.opts.out.clone(), source })?;
        crate::runner::write_run_options(&self.opts)?;
        let mut all = self.results.clone();
        crate::runner::write_sorted_results(&self.opts.out, &mut all)?;
        crate::runner::write_summary(&self.opts.out, &all, None)
    }
}
