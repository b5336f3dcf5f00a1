//! Policies, pipelines and the evaluation runner.
//!
//! * [`policy`] — the [`Policy`] trait the runner drives, and the `oracle` policy (habitat-sim's
//!   greedy geodesic follower on the true navmesh to the nearest view point).
//! * [`runner`] — [`runner::run`]: episodes in parallel (one simulator per worker), per-episode
//!   results appended to `results.jsonl`, `--resume`, `--shard i/n`, errors recorded, not dropped.
//! * [`explore`] — the map-based policies (`frontier`, `random`, `imprint`); [`static_map`] —
//!   `imprint-static` (map the whole scene, then predict).
//! * [`report`] — `summary.json`, `summary.csv` and a Markdown table with per-category rows and
//!   95 % confidence intervals; [`report::merge`] combines shard outputs.

pub mod config;
pub mod demo;
pub mod explore;
pub mod policy;
pub mod report;
pub mod runner;
pub mod static_map;

pub use policy::{OraclePolicy, Policy, PolicyKind};
pub use report::{summarize, Summary};
pub use runner::{run, EpisodeResult, RunOptions};

/// Why a run could not start or finish.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// Bad input, naming file and field.
    #[error(transparent)]
    Input(#[from] modnav_core::InputError),
    /// The dataset could not be read.
    #[error(transparent)]
    Dataset(#[from] modnav_dataset::DatasetError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Something else, said in words.
    #[error("{0}")]
    Other(String),
}
