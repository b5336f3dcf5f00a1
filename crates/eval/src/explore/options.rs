//! Settings of the exploration policies (`[explore]` in run.toml, `--set explore.KEY=VALUE`).

use modnav_map::query::{QueryMode, Reduction};
use serde::{Deserialize, Serialize};

/// Settings of the exploration policies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExploreOptions {
    /// Navigate when the best place scores at least this (default: the encoder's calibrated value,
    /// else IMPRINT's 0.40).
    pub threshold: Option<f32>,
    /// STOP within this distance of the target place, metres (the thesis: 1.0, inclusive).
    pub stop_radius: f32,
    /// Force navigation to the best place after this many steps (default: never, as the thesis).
    pub force_after: Option<u32>,
    /// Initial left turns.
    pub look_around: u32,
    /// Re-plan every this many steps.
    pub replan_every: u32,
    /// Retrieved images per query.
    pub images: usize,
    /// Query vectors used.
    pub query_mode: QueryMode,
    /// Reduction of the similarities.
    pub reduction: Reduction,
    /// IMPRINT cell size, metres.
    pub cell_m: f32,
    /// Side of the square maps centred on the start, metres (VLFM: 50).
    pub map_size_m: f32,
    /// How IMPRINT scores a frontier: `{ mean_of_nearest = 3 }` (the thesis code) or `"own_cell"`
    /// (the thesis text).
    pub place_score: modnav_map::PlaceScore,
    /// `frontier`'s text prompt in the text and both modes (`{}` = the target): VLFM's.
    pub vlfm_prompt: String,
    /// Back-project every this-many-th depth pixel and row into the maps (default: the widest
    /// step that still hits every 5 cm obstacle cell in range, [`modnav_map::geometry::SensorSpec::pixel_stride`]: 1 at
    /// 160×120, 3 at 640×480); 1 projects every pixel.
    pub pixel_stride: Option<u32>,
    /// Depth points from this height above the floor up to the agent's height are obstacles,
    /// metres (VLFM's HM3D band starts at 0.61; 0.25 maps beds, couches and tables, which the
    /// navmesh's 0.2 m climb blocks).
    pub obstacle_min_height: f32,
    /// The own map keeps `agent radius + clearance_m` clear of obstacles (0.05: the navmesh's
    /// erosion at 5 cm cells).
    pub clearance_m: f32,
    /// A chosen place is reached through the nearest point of the own map within this distance
    /// of it that the agent can reach, metres; none: the place is given up.
    pub target_reach_m: f32,
    /// What a failed plan to a frontier does: `next` (give it up, choose another at once) or
    /// `turn-left` (turn and forget it, the earlier behaviour).
    pub failed_frontier: FailedFrontier,
}

/// What a failed plan to a frontier does (`explore.failed_frontier`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FailedFrontier {
    /// Give it up and choose another frontier at once.
    Next,
    /// Turn left and forget it (it may be chosen again).
    TurnLeft,
}

impl Default for ExploreOptions {
    fn default() -> Self {
        Self {
            threshold: None,
            stop_radius: 1.0,
            force_after: None,
            look_around: 12,
            replan_every: 6,
            images: 15,
            query_mode: QueryMode::Image,
            reduction: Reduction::Mean,
            cell_m: 1.0,
            map_size_m: 50.0,
            place_score: modnav_map::PlaceScore::MeanOfNearest(3),
            vlfm_prompt: VLFM_PROMPT.into(),
            pixel_stride: None,
            obstacle_min_height: 0.25,
            clearance_m: 0.05,
            target_reach_m: 2.0,
            failed_frontier: FailedFrontier::Next,
        }
    }
}

/// VLFM's text prompt (its value map scores frames against it); `{}` is the target.
pub const VLFM_PROMPT: &str = "Seems like there is a {} ahead.";

/// `template` (e.g. [`VLFM_PROMPT`]) for a target: `{}` replaced by the long-tail description
/// without its `Category: ` prefix.
pub fn vlfm_prompt(template: &str, category: &str) -> String {
    let target = category.split_once(": ").map_or(category, |(_, d)| d).trim();
    template.replace("{}", target)
}

/// The key of a query mode in `navigate_threshold` tables: `image`, `text`, `both`.
pub fn mode_key(m: QueryMode) -> &'static str {
    match m {
        QueryMode::Text => "text",
        QueryMode::Image => "image",
        QueryMode::Both => "both",
    }
}
