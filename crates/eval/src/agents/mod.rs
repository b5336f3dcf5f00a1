//! Users' own agents: any program speaking modnav's agent protocol on its stdin/stdout
//! (`--agent exec:CMD`, [`exec`]) and ONNX policies run natively (`--agent onnx:FILE`, [`onnx`]).
//! Both see the observations as habitat-lab's ObjectNav sensors name and shape them
//! ([`HabitatObservations`]); docs/agents.md is the user's guide.

pub mod exec;
pub mod onnx;
pub mod process;

use modnav_core::{DepthF32, Rgb8, SemanticU32};
use modnav_sim::simulator::habitat_depth;
use modnav_sim::{AgentConfig, Observation};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// How a run reaches an external agent (`[external]` in a run config).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ExternalAgent {
    /// `exec`: the command line, run by `sh -c` in the working directory.
    pub command: String,
    /// `onnx`: the policy's manifest (`policy.toml`) or its `.onnx` file (manifest beside it,
    /// same stem, `.toml`).
    pub onnx: PathBuf,
    /// Seconds an `exec` agent may take to answer one observation (and its hello).
    pub timeout_s: f64,
    /// How `exec` agents get images: `npy` (files in a folder the agent is told) or `none`
    /// (GPS, compass and the goal only; nothing is rendered for the agent).
    pub frames: Frames,
    /// Also send the semantic sensor (instance ids, `uint32`).
    pub semantic: bool,
    /// habitat-lab's `normalize_depth` (ObjectNav: true): depth clipped to `[min, max]` then
    /// mapped to `[0, 1]`; false: metres, clipped.
    pub normalize_depth: bool,
}

impl Default for ExternalAgent {
    fn default() -> Self {
        Self {
            command: String::new(),
            onnx: PathBuf::new(),
            timeout_s: 30.0,
            frames: Frames::Npy,
            semantic: false,
            normalize_depth: true,
        }
    }
}

/// How sensor arrays travel to an `exec` agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Frames {
    /// `.npy` files (numpy's format, readable with `numpy.load`) in a per-agent folder.
    Npy,
    /// No arrays: the agent gets GPS, compass and the goal only.
    None,
}

impl std::str::FromStr for Frames {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "npy" => Ok(Frames::Npy),
            "none" => Ok(Frames::None),
            o => Err(format!("unknown frames `{o}` (expected npy or none)")),
        }
    }
}

/// One observation as habitat-lab's ObjectNav task names and shapes it: `rgb` (H×W×3 uint8),
/// `depth` (H×W×1 float32, clipped and normalised as habitat-lab's depth sensor), `semantic`
/// (H×W×1 uint32, when asked), `objectgoal` (the category's task id, (1,) int64), `gps` ((2,) float32: habitat-lab's
/// EpisodicGPSSensor, `[-z, x]` of the start frame, i.e. metres forward and right of the start)
/// and `compass` ((1,) float32: radians, counter-clockwise from the start heading).
pub struct HabitatObservations<'a> {
    /// `rgb`.
    pub rgb: Option<&'a Rgb8>,
    /// `depth`, clipped (and normalised when asked).
    pub depth: Option<DepthF32>,
    /// `semantic`.
    pub semantic: Option<&'a SemanticU32>,
    /// `objectgoal`.
    pub objectgoal: i64,
    /// `gps`.
    pub gps: [f32; 2],
    /// `compass`.
    pub compass: f32,
}

impl<'a> HabitatObservations<'a> {
    /// The habitat-lab view of `obs` for an episode whose goal category has task id `objectgoal`.
    pub fn new(obs: &'a Observation, agent: &AgentConfig, ext: &ExternalAgent, objectgoal: i64) -> Self {
        Self {
            rgb: obs.rgb.as_ref(),
            depth: obs.depth.as_ref().map(|d| habitat_depth(d, agent.min_depth, agent.max_depth, ext.normalize_depth)),
            semantic: if ext.semantic { obs.semantic.as_ref() } else { None },
            objectgoal,
            gps: obs.gps,
            compass: obs.compass,
        }
    }
}

/// The task id of an episode's goal category: the dataset's `category_to_task_category_id` entry,
/// else `-1` (datasets without the map).
pub fn objectgoal_id(spec: &modnav_sim::EpisodeSpec) -> i64 {
    spec.category_id.unwrap_or(-1)
}
