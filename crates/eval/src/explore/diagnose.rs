//! Why an exploration episode ended as it did: what the policy saw, when it switched to
//! navigating, where it went and how often it collided, and from those one failure class
//! ([`Failure`]) per episode, written to `results.jsonl` (`diagnostics`) and counted in the
//! summaries.
//!
//! "Saw the goal" is read from the semantic sensor (ground truth the evaluator renders for every
//! map policy; the policy itself only uses it with `--encoder ground-truth`).

use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Why an episode failed (or that it did not).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Failure {
    /// It succeeded.
    #[serde(rename = "success")]
    None,
    /// No goal pixel was ever observed.
    NeverSawGoal,
    /// The goal was observed, but the policy never switched to navigating.
    SawNeverSwitched,
    /// It navigated to a place more than [`WRONG_PLACE_M`] from every goal.
    WrongPlace,
    /// It stopped near the goal (within [`WRONG_PLACE_M`]) but not within the success distance of
    /// its view points.
    StoppedOffViewPoints,
    /// Its last chosen place could not be reached on its own map, and it ran out of steps.
    TargetUnreachable,
    /// It never called STOP and used its step budget.
    OutOfSteps,
}

impl Failure {
    /// Every class, in the order summaries list them.
    pub const ALL: [Failure; 7] = [
        Failure::None,
        Failure::NeverSawGoal,
        Failure::SawNeverSwitched,
        Failure::WrongPlace,
        Failure::StoppedOffViewPoints,
        Failure::TargetUnreachable,
        Failure::OutOfSteps,
    ];

    /// The name results and summaries use.
    pub fn key(self) -> &'static str {
        match self {
            Failure::None => "success",
            Failure::NeverSawGoal => "never-saw-goal",
            Failure::SawNeverSwitched => "saw-never-switched",
            Failure::WrongPlace => "wrong-place",
            Failure::StoppedOffViewPoints => "stopped-off-view-points",
            Failure::TargetUnreachable => "target-unreachable",
            Failure::OutOfSteps => "out-of-steps",
        }
    }
}

/// A place within this distance of a goal's position counts as the right place, metres (a goal's
/// view points lie around it, up to about this far).
pub const WRONG_PLACE_M: f32 = 1.5;

/// What an exploration episode did (`results.jsonl`'s `diagnostics`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Diagnostics {
    /// The first step whose frame showed a goal pixel.
    pub goal_seen_step: Option<u32>,
    /// The first step the policy navigated to a chosen place.
    pub switch_step: Option<u32>,
    /// How many times it switched from exploring to navigating.
    pub switches: u32,
    /// Places and frontiers given up because its own map had no way there.
    pub given_up: u32,
    /// Steps whose move collided.
    pub collisions: u32,
    /// The most collisions in a row.
    pub longest_collision_run: u32,
    /// How the policy ended the episode: `reached-place` (within the stop radius of its chosen
    /// place), `reached-target` (as near that place as its map lets it get), `no-frontier-left`
    /// (nothing left to explore and no place to go); absent when it never stopped.
    pub end: Option<String>,
    /// The chosen place's distance to the nearest goal position when it stopped or ran out of
    /// steps, metres (absent when it never chose one).
    pub place_to_goal_m: Option<f32>,
    /// Whether the last chosen place could not be reached when the episode ended.
    pub last_place_unreachable: bool,
    /// The failure class.
    pub failure: Option<Failure>,
    #[serde(skip)]
    run: u32,
}

impl Diagnostics {
    /// Counts one step's collision outcome.
    pub fn step(&mut self, collided: bool) {
        if collided {
            self.collisions += 1;
            self.run += 1;
            self.longest_collision_run = self.longest_collision_run.max(self.run);
        } else {
            self.run = 0;
        }
    }

    /// Records the chosen place (world frame) against the goal positions.
    pub fn place(&mut self, place: Vec3, goals: &[Vec3]) {
        let d = goals
            .iter()
            .map(|g| ((g.x - place.x).powi(2) + (g.z - place.z).powi(2)).sqrt())
            .fold(f32::INFINITY, f32::min);
        self.place_to_goal_m = d.is_finite().then_some(d);
    }

    /// Classifies the episode from its outcome.
    pub fn classify(&mut self, success: bool, stop_called: bool) -> Failure {
        let f = if success {
            Failure::None
        } else if self.goal_seen_step.is_none() && self.switch_step.is_none() {
            Failure::NeverSawGoal
        } else if self.switch_step.is_none() {
            if stop_called {
                Failure::SawNeverSwitched
            } else {
                Failure::OutOfSteps
            }
        } else if !stop_called {
            if self.last_place_unreachable {
                Failure::TargetUnreachable
            } else {
                Failure::OutOfSteps
            }
        } else if self.place_to_goal_m.is_none_or(|d| d > WRONG_PLACE_M) {
            Failure::WrongPlace
        } else {
            Failure::StoppedOffViewPoints
        };
        self.failure = Some(f);
        f
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_classes_follow_what_the_episode_did() {
        let mut d = Diagnostics::default();
        assert_eq!(d.classify(false, true), Failure::NeverSawGoal);
        assert_eq!(d.classify(true, true), Failure::None);
        d.goal_seen_step = Some(20);
        assert_eq!(d.classify(false, true), Failure::SawNeverSwitched);
        assert_eq!(d.classify(false, false), Failure::OutOfSteps);
        d.switch_step = Some(30);
        d.place(Vec3::new(3.0, 0.0, 4.0), &[Vec3::new(0.0, 1.0, 0.0)]);
        assert_eq!(d.place_to_goal_m, Some(5.0));
        assert_eq!(d.classify(false, true), Failure::WrongPlace);
        d.place(Vec3::new(0.6, 0.0, 0.8), &[Vec3::new(0.0, 1.0, 0.0), Vec3::new(9.0, 0.0, 9.0)]);
        assert_eq!(d.classify(false, true), Failure::StoppedOffViewPoints);
        d.last_place_unreachable = true;
        assert_eq!(d.classify(false, false), Failure::TargetUnreachable);
        // Collision runs: 2, then 3.
        for c in [true, true, false, true, true, true, false] {
            d.step(c);
        }
        assert_eq!((d.collisions, d.longest_collision_run), (5, 3));
    }
}
