//! Policies: what chooses the next action from an observation.

use crate::EvalError;
use modnav_core::Rng;
use modnav_nav::Fidelity;
use modnav_sim::{Action, DistanceTo, EpisodeSpec, GreedyFollower, Measures, NavSpace, Observation, Simulator};
use serde::{Deserialize, Serialize};

/// Seconds per part of the policy, summed over an episode.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct PolicyTiming {
    /// Image encoding.
    pub encode_s: f64,
    /// Map updates.
    pub map_s: f64,
    /// Of which the goal map (value map or IMPRINT grid).
    #[serde(default)]
    pub goal_map_s: f64,
    /// Target choice and planning.
    pub plan_s: f64,
}

/// A policy's map as pictures show it: every position is a world point (Habitat frame), whatever
/// frame the policy maps in.
#[derive(Default)]
pub struct MapView<'a> {
    /// The colour of the policy's own map at a world point (`None`: nothing known there).
    #[allow(clippy::type_complexity)]
    pub layer: Option<Box<dyn Fn(glam::Vec3) -> Option<[u8; 3]> + 'a>>,
    /// What each colour of `layer` means, for the legend.
    pub legend: Vec<(&'static str, [u8; 3])>,
    /// Frontier waypoints the policy chose from at its last decision.
    pub frontiers: Vec<glam::Vec3>,
    /// Its best places (IMPRINT: top cells; static: predictions; value map: best cells), best first.
    pub top: Vec<glam::Vec3>,
    /// The current target and whether it is a goal place (not a frontier).
    pub target: Option<(glam::Vec3, bool)>,
    /// The goal map's similarity to the query at a world point, in `range`.
    pub similarity: Option<Similarity<'a>>,
}

/// A similarity layer of a [`MapView`].
pub struct Similarity<'a> {
    /// Score at a world point (`None`: not mapped).
    #[allow(clippy::type_complexity)]
    pub score: Box<dyn Fn(glam::Vec3) -> Option<f32> + 'a>,
    /// Lowest and highest score mapped (the colour bar's ends).
    pub range: (f32, f32),
    /// What the query is made of (`images`, `text`, `text + images`); pictures add the goal.
    pub query: String,
}

impl<'a> Similarity<'a> {
    /// The similarity of per-cell `scores` on the grid `cells` of a map frame (`to_map`: world →
    /// that frame) for a query of `mode`; `None` when no cell is scored.
    pub fn of_cells(
        scores: Vec<(modnav_map::Cell, f32)>,
        cells: modnav_map::grid::GridSpec,
        to_map: impl Fn(glam::Vec3) -> glam::Vec3 + 'a,
        mode: modnav_map::QueryMode,
    ) -> Option<Self> {
        let scores: std::collections::HashMap<modnav_map::Cell, f32> = scores.into_iter().collect();
        let range = scores.values().fold((f32::MAX, f32::MIN), |(a, b), s| (a.min(*s), b.max(*s)));
        let score = move |p: glam::Vec3| {
            let m = to_map(p);
            scores.get(&cells.cell_of(m.x, m.y)?).copied()
        };
        (range.0 <= range.1).then(|| Similarity { score: Box::new(score), range, query: mode.label().to_string() })
    }
}

/// A policy the runner drives. It is reset at each episode start with a seeded generator.
pub trait Policy: Send {
    /// The policy's name for results.
    fn name(&self) -> &str;
    /// Whether it needs rendered observations (RGB/depth/semantic).
    fn needs_images(&self) -> bool;
    /// The sensors it reads when it needs images (default: RGB and depth; the semantic sensor is
    /// ground truth: the exploration policies read it for their failure taxonomy, and for their
    /// perception only with `--encoder ground-truth`).
    fn sensors(&self) -> modnav_render::Sensors {
        let on = self.needs_images();
        modnav_render::Sensors { rgb: on, depth: on, semantic: false }
    }
    /// Starts an episode.
    fn reset(&mut self, spec: &EpisodeSpec, sim: &Simulator, rng: Rng);
    /// The next action.
    fn act(&mut self, obs: &Observation, sim: &Simulator) -> Action;
    /// The next action, or why the policy cannot give one (an external agent that died or
    /// answered garbage): the episode then ends as a failure with that reason in `agent_error`.
    fn try_act(&mut self, obs: &Observation, sim: &Simulator) -> Result<Action, String> {
        Ok(self.act(obs, sim))
    }
    /// Called when an episode is over, with its measures.
    fn finish(&mut self, _measures: &Measures) {}
    /// Why the episode cannot run with this policy (checked after `reset`), e.g. no query images.
    fn setup_error(&self) -> Option<&EvalError> {
        None
    }
    /// Time spent per part in the current episode.
    fn timing(&self) -> PolicyTiming {
        Default::default()
    }
    /// What the policy's map shows now, in the world frame (episode pictures and video frames
    /// draw it; `with_similarity`: also the goal map's similarity layer, which pictures show and
    /// video frames do not); `None` when the policy keeps no map.
    fn map_view(&self, _with_similarity: bool) -> Option<MapView<'_>> {
        None
    }
    /// Bytes the policy's goal map (value map or IMPRINT grid) holds now (`None` without one).
    fn map_bytes(&self) -> Option<usize> {
        None
    }
    /// What the episode did, for `results.jsonl`'s `diagnostics` (read after
    /// [`Policy::finish`]); `None` for policies that keep no record.
    fn diagnostics(&self) -> Option<serde_json::Value> {
        None
    }
    /// Called before each episode's reset with the worker's simulator (e.g. to map the scene).
    fn prepare(&mut self, _sim: &mut Simulator) {}
    /// A static policy's ranked predictions (world positions, scores): the episode takes no step
    /// and is scored by the static metrics instead.
    fn static_predictions(&self) -> Option<Vec<(glam::Vec3, f32)>> {
        None
    }
}

/// The policies `modnav eval --agent` knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PolicyKind {
    /// The greedy geodesic follower on the true navmesh.
    Oracle,
    /// VLFM-style frontier exploration scored by the value map.
    Frontier,
    /// Random frontier choice (baseline).
    Random,
    /// IMPRINT: frontiers and goals from the similarity grid.
    Imprint,
    /// IMPRINT static: map the whole scene, then predict the top-k cells.
    ImprintStatic,
    /// A program speaking the agent protocol (`exec:CMD`; `external.command`).
    Exec,
    /// An ONNX policy (`onnx:FILE`; `external.onnx`).
    Onnx,
    /// An agent driving `modnav.Env` from Python (the Python package's runs; `modnav eval`
    /// cannot start one).
    Python,
}

impl PolicyKind {
    /// Every built-in policy, in table order.
    pub const ALL: [PolicyKind; 5] =
        [PolicyKind::Oracle, PolicyKind::Frontier, PolicyKind::Random, PolicyKind::Imprint, PolicyKind::ImprintStatic];

    /// The name results carry (`oracle`, `frontier`, `random`, `imprint`, `imprint-static`).
    pub fn name(self) -> &'static str {
        match self {
            PolicyKind::Oracle => "oracle",
            PolicyKind::Frontier => "frontier",
            PolicyKind::Random => "random",
            PolicyKind::Imprint => "imprint",
            PolicyKind::ImprintStatic => "imprint-static",
            PolicyKind::Exec => "exec",
            PolicyKind::Onnx => "onnx",
            PolicyKind::Python => "python",
        }
    }
}

impl std::str::FromStr for PolicyKind {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "oracle" => Ok(PolicyKind::Oracle),
            "frontier" => Ok(PolicyKind::Frontier),
            "random" => Ok(PolicyKind::Random),
            "imprint" => Ok(PolicyKind::Imprint),
            "imprint-static" => Ok(PolicyKind::ImprintStatic),
            "exec" => Ok(PolicyKind::Exec),
            "onnx" => Ok(PolicyKind::Onnx),
            other => {
                Err(format!("unknown agent `{other}` (expected: oracle, frontier, random, imprint, imprint-static, exec:CMD or onnx:FILE)"))
            }
        }
    }
}

/// The oracle: habitat-sim's greedy geodesic follower on the true navmesh, to the nearest view
/// point of any goal (DistanceToGoal's targets), stopping once the geodesic distance is below
/// `goal_radius` (the success distance by default): habitat-sim's follower in `habitat` fidelity;
/// in `physical` fidelity modnav's, which escapes wall-hugging dead ends instead of stopping on the
/// follower's ERROR (see [`GreedyFollower::escape_on_error`]).
pub struct OraclePolicy {
    follower: GreedyFollower,
    targets: Vec<glam::Vec3>,
    /// Whether the follower plans to view points or goal positions.
    pub distance_to: DistanceTo,
}

impl OraclePolicy {
    /// An oracle stopping below `goal_radius` metres, with the agent's step and turn sizes:
    /// habitat-sim's follower as it is (`fidelity` habitat: an ERROR is STOP, as habitat-lab's
    /// `ShortestPathFollower`), or modnav's own, which escapes wall-hugging dead ends (physical).
    pub fn new(goal_radius: f32, forward: f32, turn_deg: f32, distance_to: DistanceTo, fidelity: Fidelity) -> Self {
        let follower = match fidelity {
            Fidelity::Habitat => GreedyFollower::habitat(goal_radius, forward, turn_deg),
            Fidelity::Physical => {
                let mut f = GreedyFollower::new(goal_radius, forward, turn_deg);
                f.escape_on_error = true;
                f
            }
        };
        Self { follower, targets: Vec::new(), distance_to }
    }
}

impl Policy for OraclePolicy {
    fn name(&self) -> &str {
        PolicyKind::Oracle.name()
    }
    fn needs_images(&self) -> bool {
        false
    }
    fn reset(&mut self, spec: &EpisodeSpec, _sim: &Simulator, _rng: Rng) {
        self.follower.reset();
        self.targets = spec.targets(self.distance_to).to_vec();
    }
    fn act(&mut self, obs: &Observation, sim: &Simulator) -> Action {
        let space = NavSpace { nav: &sim.nav, goals: &self.targets, sliding: sim.config.allow_sliding };
        self.follower.next_action(&space, obs.state.position, obs.state.rotation).unwrap_or(Action::Stop)
    }
}
