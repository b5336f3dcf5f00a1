//! Policies, pipelines, the evaluation runner and its reports.
//!
//! Types first, behaviour after (no module uses one that uses it back):
//!
//! * [`options`] — [`RunOptions`], what a run is (saved as `run.json`/`run.toml`), and the choices
//!   it names; [`config`] — TOML run configurations, `--set`, `--sweep`.
//! * [`results`] — [`EpisodeResult`], one line of `results.jsonl`, read and written.
//! * [`episodes`] — dataset episodes as the simulator's `EpisodeSpec`.
//! * [`policy`] — the [`Policy`] trait the runner drives, [`policy::PolicyTiming`], and the
//!   `oracle` (habitat-sim's greedy geodesic follower on the true navmesh to the nearest view point).
//! * [`explore`] — the map-based policies (`frontier`, `random`, `imprint`); [`static_map`] —
//!   `imprint-static` (map the whole scene, then predict).
//! * [`runner`] — [`runner::run`]: episodes in parallel (one simulator per worker), per-episode
//!   results appended to `results.jsonl`, `--resume`, `--shard i/n`, errors recorded, not dropped.
//! * [`report`] — `summary.json`, `summary.csv` and a Markdown table with per-category rows and
//!   95 % confidence intervals; [`report::merge`] combines shard outputs; [`compare`] — two runs
//!   on the same episodes, paired (bootstrap intervals, McNemar's exact test).
//! * [`stats`] — intervals (Wilson, bootstrap, normal) and McNemar's exact test.
//! * [`env`] — [`env::Env`], habitat-lab's episode loop (`reset`, `step`, `episode_over`,
//!   `get_metrics`) for agents that drive modnav themselves (the Python package); [`agents`] —
//!   users' own agents run by the runner (`exec:` protocol, `onnx:` policies).
//! * [`demo`] — `modnav demo`; [`bench`] — `modnav bench sim`.

/// The README's library example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../../../README.md")]
pub struct ReadmeDoctests;

pub mod agents;
pub mod bench;
pub mod calibrate;
pub mod compare;
pub mod config;
pub mod demo;
pub mod env;
pub mod episodes;
pub mod explore;
pub mod ground_truth;
pub mod media;
pub mod options;
pub mod policy;
pub mod queries;
pub mod report;
pub mod results;
pub mod runner;
pub mod static_map;
pub mod stats;

pub use options::{AgentArg, EncoderChoice, RetrievalChoice, RunOptions, SensorChoice};
pub use policy::{OraclePolicy, Policy, PolicyKind, PolicyTiming};
pub use report::{summarize, Summary};
pub use results::EpisodeResult;
pub use runner::run;

use std::path::PathBuf;
use std::sync::Arc;

/// Why a run, an episode's setup or a pipeline step could not go on.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// Bad input, naming file and field.
    #[error(transparent)]
    Input(#[from] modnav_core::InputError),
    /// The dataset could not be read or built.
    #[error(transparent)]
    Dataset(#[from] modnav_dataset::DatasetError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A scene could not be loaded or generated.
    #[error("scene `{scene}`: {source}")]
    Scene {
        /// The scene id or path.
        scene: String,
        /// The cause.
        source: modnav_scene::SceneError,
    },
    /// A scene's navmesh could not be built.
    #[error("scene `{scene}`: {source}")]
    Nav {
        /// The scene id.
        scene: String,
        /// The cause.
        source: modnav_nav::NavError,
    },
    /// The sensors could not be opened.
    #[error("renderer: {0}")]
    Render(#[from] modnav_render::RenderError),
    /// The simulator refused a reset or step.
    #[error(transparent)]
    Sim(#[from] modnav_sim::SimError),
    /// The encoder failed.
    #[error(transparent)]
    Embed(#[from] modnav_embed::EmbedError),
    /// Query images could not be retrieved.
    #[error(transparent)]
    Retrieve(#[from] modnav_retrieve::RetrieveError),
    /// A map update or query failed.
    #[error(transparent)]
    Map(#[from] modnav_map::MapError),
    /// The query of an episode has no images.
    #[error("no images retrieved for `{0}`")]
    NoQueryImages(String),
    /// A scene has nothing to map for the static evaluation.
    #[error("scene {scene}: no island of at least {min_island_m2} m² to map")]
    NothingToMap {
        /// The scene.
        scene: String,
        /// The smallest island mapped.
        min_island_m2: f32,
    },
    /// A sensor the pipeline needs is not rendered.
    #[error("{0} needs RGB and depth sensors")]
    NeedsImages(&'static str),
    /// The output folder already holds results and `--resume` was not given.
    #[error("{0} already holds results: pass --resume to continue it, or choose another --out")]
    ResultsExist(PathBuf),
    /// `eval merge` or `eval compare` was given a folder without results.
    #[error("{0}: no results.jsonl")]
    NoResults(PathBuf),
    /// `eval merge` found one episode in two inputs.
    #[error("episode {key} is in both {first} and {second}: shards must not overlap")]
    Overlap {
        /// The episode key.
        key: String,
        /// The first folder holding it.
        first: PathBuf,
        /// The second.
        second: PathBuf,
    },
    /// `eval compare` was given runs it cannot pair (named, with the reason).
    #[error("{0}")]
    Incomparable(String),
    /// The worker threads could not be started.
    #[error("worker pool: {0}")]
    Workers(String),
    /// [`env::Env`] used out of order (a step after the episode ended, a reset past the last
    /// episode).
    #[error("{0}")]
    EnvState(String),
    /// An error shared by every episode that needed the same thing (a scene, a scene map).
    #[error("{0}")]
    Shared(Arc<EvalError>),
    /// `modnav demo` was asked for what it cannot run (an unknown run name, too few episodes).
    #[error("{0}")]
    Demo(String),
}

impl From<modnav_core::FileError> for EvalError {
    fn from(e: modnav_core::FileError) -> Self {
        EvalError::Io { path: e.path, source: e.source }
    }
}
