//! What a run records: one [`EpisodeResult`] per line of `results.jsonl`, with its time split
//! ([`Timing`]) and, for static episodes, the predictions and SR@k ([`StaticEval`]); reading the
//! file back (a torn last line is cut off) and writing it atomically.

use crate::EvalError;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Seconds spent per part of the loop, summed over an episode's steps.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Timing {
    /// Simulator steps including rendering.
    pub sim_s: f64,
    /// Policy decisions (mapping, encoding, planning).
    pub policy_s: f64,
    /// Of which image encoding.
    #[serde(default)]
    pub encode_s: f64,
    /// Of which map updates.
    #[serde(default)]
    pub map_s: f64,
    /// Of which target choice and planning.
    #[serde(default)]
    pub plan_s: f64,
    /// Of the map updates, the goal map's (value map or IMPRINT grid).
    #[serde(default)]
    pub goal_map_s: f64,
    /// Episode pictures and video frames (not part of the step loop's other parts).
    #[serde(default)]
    pub media_s: f64,
}

/// One line of `results.jsonl`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// `<scene basename>:<episode id>`, unique in the dataset.
    pub key: String,
    /// habitat-lab's re-indexed episode id.
    pub episode_id: String,
    /// Scene id.
    pub scene_id: String,
    /// Target category.
    pub category: String,
    /// Policy name.
    pub policy: String,
    /// Success (absent on error).
    pub success: Option<bool>,
    /// SPL.
    pub spl: Option<f64>,
    /// SoftSPL.
    pub soft_spl: Option<f64>,
    /// Final DistanceToGoal (null when infinite).
    pub distance_to_goal: Option<f64>,
    /// DistanceToGoal at reset.
    pub d0: Option<f64>,
    /// Steps taken.
    pub steps: u32,
    /// Σ 3-D displacement, metres.
    pub path_length: f64,
    /// Steps that collided.
    pub collisions: u32,
    /// Wall time, seconds (the only field that differs between identical runs).
    pub wall_time_s: f64,
    /// Time breakdown.
    pub timing: Timing,
    /// Why the episode could not run.
    pub error: Option<String>,
    /// Bytes the policy's goal map (value map or IMPRINT grid) held at the end.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub map_bytes: Option<u64>,
    /// Whether the agent called STOP (for success at other thresholds).
    #[serde(default)]
    pub stop_called: Option<bool>,
    /// Where the agent ended (world), for audits and recomputing metrics.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub final_position: Option<[f32; 3]>,
    /// `imprint-static`: the ranked predictions and SR@{1,2,3} m / DTG for k ∈ {1,3,5}.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub static_eval: Option<StaticEval>,
    /// An external agent's failure (it exited, answered garbage or timed out): the episode ended
    /// there and counts as a failure; the reason names the step.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub agent_error: Option<String>,
    /// External agents (`exec`, `onnx`): the actions taken, one letter each ([`action_letter`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub actions: Option<String>,
    /// What an exploration policy did and why it failed (`explore::diagnose::Diagnostics`:
    /// `goal_seen_step`, `switch_step`, `collisions`, `longest_collision_run`, `end`, `failure`, …).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diagnostics: Option<serde_json::Value>,
}

/// The letter of an action in [`EpisodeResult::actions`]: `S`top, `F`orward, `L`eft, `R`ight,
/// `U`p, `D`own.
pub fn action_letter(a: modnav_sim::Action) -> char {
    use modnav_sim::Action::*;
    match a {
        Stop => 'S',
        MoveForward => 'F',
        TurnLeft => 'L',
        TurnRight => 'R',
        LookUp => 'U',
        LookDown => 'D',
    }
}

/// A static episode's predictions and metrics.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticEval {
    /// Predicted places, best first: `[x, y, z, score]` (world).
    pub predictions: Vec<[f32; 4]>,
    /// One row per k.
    pub top: Vec<StaticTop>,
}

/// Static metrics for one k.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StaticTop {
    /// Predictions considered.
    pub k: usize,
    /// Distance from the nearest of them to the nearest goal instance (null: none).
    pub dtg: Option<f64>,
    /// `(threshold m, success)`.
    pub success: Vec<(f32, bool)>,
}

/// The k values of the static table.
pub const STATIC_KS: [usize; 3] = [1, 3, 5];
/// The success thresholds of the static table, metres.
pub const STATIC_THRESHOLDS: [f32; 3] = [1.0, 2.0, 3.0];

impl EpisodeResult {
    /// The result of an episode that ran: its measures `m` at the end, where the agent ended
    /// and the time breakdown (`wall_time_s`, `map_bytes`, `agent_error` and `actions` left for
    /// the caller).
    pub fn of_episode(
        spec: &modnav_sim::EpisodeSpec,
        policy: &str,
        m: &modnav_sim::Measures,
        final_position: [f32; 3],
        timing: Timing,
    ) -> Self {
        let finite = |v: f32| v.is_finite().then_some(v as f64);
        Self {
            key: spec.key.clone(),
            episode_id: spec.episode_id.clone(),
            scene_id: spec.scene_id.clone(),
            category: spec.category.clone(),
            policy: policy.to_string(),
            success: Some(m.success),
            spl: Some(m.spl as f64),
            soft_spl: Some(m.soft_spl as f64),
            distance_to_goal: finite(m.distance_to_goal),
            d0: finite(m.d0),
            steps: m.steps,
            path_length: m.path_length as f64,
            collisions: m.collisions,
            wall_time_s: 0.0,
            timing,
            error: None,
            map_bytes: None,
            stop_called: Some(m.stop_called),
            final_position: Some(final_position),
            static_eval: None,
            agent_error: None,
            diagnostics: None,
            actions: None,
        }
    }

    /// The result of an episode that could not run, with the reason.
    pub fn error(spec_key: String, id: String, scene: String, category: String, policy: &str, why: String) -> Self {
        Self {
            key: spec_key,
            episode_id: id,
            scene_id: scene,
            category,
            policy: policy.into(),
            success: None,
            spl: None,
            soft_spl: None,
            distance_to_goal: None,
            d0: None,
            steps: 0,
            path_length: 0.0,
            collisions: 0,
            wall_time_s: 0.0,
            timing: Timing::default(),
            error: Some(why),
            map_bytes: None,
            stop_called: None,
            final_position: None,
            static_eval: None,
            agent_error: None,
            diagnostics: None,
            actions: None,
        }
    }
}

/// Reads `results.jsonl`, cutting off a torn last line; returns the results.
pub fn read_results(path: &Path, repair: bool) -> Result<Vec<EpisodeResult>, EvalError> {
    let io = |source| EvalError::Io { path: path.into(), source };
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(io(e)),
    };
    let mut out = Vec::new();
    let mut good = 0usize;
    for (lineno, line) in bytes.split_inclusive(|b| *b == b'\n').enumerate() {
        let complete = line.ends_with(b"\n");
        match serde_json::from_slice::<EpisodeResult>(line) {
            Ok(r) if complete => {
                out.push(r);
                good += line.len();
            }
            _ if !complete => break, // torn by a kill: dropped below
            Err(e) => {
                return Err(modnav_core::InputError::new(path, format!("line {}", lineno + 1), "an episode result")
                    .found(e)
                    .into())
            }
            Ok(_) => unreachable!(),
        }
    }
    if repair && good < bytes.len() {
        tracing::warn!("{}: dropping a torn last line ({} bytes)", path.display(), bytes.len() - good);
        let f = std::fs::OpenOptions::new().write(true).open(path).map_err(io)?;
        f.set_len(good as u64).map_err(io)?;
    }
    Ok(out)
}

/// Writes results as JSON lines, atomically.
pub fn write_results(path: &Path, results: &[EpisodeResult]) -> Result<(), EvalError> {
    let mut bytes = Vec::new();
    for r in results {
        bytes.extend(serde_json::to_vec(r).expect("results serialise"));
        bytes.push(b'\n');
    }
    Ok(modnav_core::write_atomic(path, &bytes)?)
}
