//! An ObjectNav episode in progress: start state, targets, measures and termination
//! (habitat-lab's `core/env.py`: every action is a step; the episode is over after `stop` or
//! `max_steps` steps).

use crate::agent::Action;
use crate::metrics::{DistanceTo, Measures, MetricConfig};
use crate::simulator::{Observation, Simulator};
use crate::SimError;
use glam::{Quat, Vec3};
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
    /// The category's task id (the dataset's `category_to_task_category_id`; habitat-lab's
    /// `objectgoal` observation), when the dataset has the map.
    pub category_id: Option<i64>,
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
