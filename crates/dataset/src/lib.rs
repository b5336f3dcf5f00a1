//! Habitat-lab ObjectNav episode datasets: the `json.gz` format (split file plus
//! `content/<scene>.json.gz`), read and written losslessly, with structural and navmesh checks.
//!
//! * [`objectnav`] — the format: [`ObjectNavDataset`], [`DatasetFile`], [`Episode`],
//!   [`ObjectGoal`], [`ViewPoint`]; goals resolved by `basename(scene_id) + "_" + category`.
//! * [`check`] — structural problems ([`ObjectNavDataset::problems`]) and navmesh validation
//!   ([`check::validate_scene`]: starts and view points navigable, every goal with view points).
//! * [`viewpoints`] — view points by rendered-depth line of sight ([`viewpoints::view_points`]);
//!   [`pictures`] — their top-down picture and contact sheet.
//! * [`builder`] — HSSD-rare-style long-tail datasets from a scene folder ([`builder::build`]).

pub mod builder;
pub mod check;
pub mod objectnav;
pub mod pictures;
pub mod viewpoints;

pub use check::{Problem, ValidationReport};
pub use objectnav::{
    goals_key, resolve_scene_path, DatasetFile, Episode, EpisodeInfo, EpisodeRef, ObjectGoal, ObjectNavDataset,
    ViewPoint,
};

/// Why a dataset could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// Bad content, naming file, field and what was expected.
    #[error(transparent)]
    Input(#[from] modnav_core::InputError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

impl From<modnav_core::FileError> for DatasetError {
    fn from(e: modnav_core::FileError) -> Self {
        DatasetError::Io { path: e.path, source: e.source }
    }
}

/// Result alias for the dataset crate.
pub type Result<T, E = DatasetError> = std::result::Result<T, E>;
