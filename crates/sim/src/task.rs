//! An ObjectNav episode in progress: start state, targets, measures and termination
//! (habitat-lab's `core/env.py`: every action is a step; the episode is over after `stop` or
//! `max_steps` steps).

use crate::agent::Action;
use crate::metrics::{DistanceTo, Measures, MetricConfig};
use crate::simulator::{Observation, Simulator};
use crate::SimError;
use glam::{Quat, Vec3};
use modnav_core::InputError;
use modnav_dataset::EpisodeRef;
use serde::Serialize;

/// What an episode needs from its dataset entry.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EpisodeSpec {
    /// Unique key (`<scene>:<id>`).
    pub key: String,
    /// habitat-lab's re-indexed episode id.
    pub episode_id: String,
    /// Scene id as written in the dataset.
    pub scene_id: String,
    /// Target category.
    pub category: String,
    /// Start position.
    pub start_position: Vec3,
    /// Start rotation.
    pub start_rotation: Quat,
    /// Every view point of every goal instance.
    pub view_points: Vec<Vec3>,
    /// Goal instance positions.
    pub goal_positions: Vec<Vec3>,
    /// Goal instance object ids.
    pub goal_object_ids: Vec<i64>,
}

impl EpisodeSpec {
    /// From a dataset episode; the error names the file's episode and the field.
    pub fn from_objectnav(e: &EpisodeRef<'_>) -> Result<Self, InputError> {
        let start_rotation = e.episode.start_rotation().map_err(|err| err.under(&format!("episode {}", e.id())))?;
        let start_position = e.episode.start_position();
        if !start_position.is_finite() {
            return Err(InputError::new("", format!("episode {}.start_position", e.id()), "three finite numbers"));
        }
        if e.goals.is_empty() {
            return Err(InputError::new(
                "",
                format!("episode {}.object_category", e.id()),
                format!(
                    "goals under `{}` in goals_by_category",
                    modnav_dataset::goals_key(&e.episode.scene_id, &e.episode.object_category)
                ),
            ));
        }
        Ok(Self {
            key: e.key(),
            episode_id: e.id(),
            scene_id: e.episode.scene_id.clone(),
            category: e.episode.object_category.clone(),
            start_position,
            start_rotation,
            view_points: e.view_point_positions(),
            goal_positions: e.goals.iter().map(|g| g.position()).collect(),
            goal_object_ids: e.goals.iter().filter_map(|g| g.object_id_int()).collect(),
        })
    }

    /// The DistanceToGoal targets for `mode`.
    pub fn targets(&self, mode: DistanceTo) -> &[Vec3] {
        match mode {
            DistanceTo::ViewPoints => &self.view_points,
            DistanceTo::Point => &self.goal_positions,
        }
    }
}

/// The result of one step.
#[derive(Debug, Clone)]
pub struct StepOutcome {
    /// The observation after the step.
    pub observation: Observation,
    /// Whether the episode is over.
    pub done: bool,
}

/// An episode being run on a simulator.
pub struct ObjectNavTask {
    /// The episode.
    pub spec: EpisodeSpec,
    /// Its measures.
    pub measures: Measures,
    /// Step limit (habitat-lab ObjectNav: 500).
    pub max_steps: u32,
    done: bool,
}

impl ObjectNavTask {
    /// Resets `sim` to the episode's start and measures `d0`.
    pub fn reset(
        sim: &mut Simulator,
        spec: EpisodeSpec,
        metrics: MetricConfig,
        max_steps: u32,
    ) -> Result<(Self, Observation), SimError> {
        let obs = sim.reset(spec.start_position, spec.start_rotation)?;
        let nav = sim.nav.clone();
        let targets = spec.targets(metrics.distance_to).to_vec();
        let measures = Measures::reset(metrics, spec.start_position, |p| nav.geodesic_distance_to_any(p, &targets));
        Ok((Self { spec, measures, max_steps, done: false }, obs))
    }

    /// Whether the episode is over.
    pub fn is_done(&self) -> bool {
        self.done
    }

    /// Takes `action` and updates the measures; after the episode is over it does nothing.
    pub fn step(&mut self, sim: &mut Simulator, action: Action) -> Result<StepOutcome, SimError> {
        let observation = if self.done { sim.observe(false)? } else { sim.step(action)? };
        if !self.done {
            let nav = sim.nav.clone();
            let targets = self.spec.targets(self.measures.config.distance_to);
            self.measures.update(observation.state.position, action == Action::Stop, observation.collided, |p| {
                nav.geodesic_distance_to_any(p, targets)
            });
            self.done = action == Action::Stop || self.measures.steps >= self.max_steps;
        }
        Ok(StepOutcome { observation, done: self.done })
    }
}
