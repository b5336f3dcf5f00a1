//! The scene crate's error type.

use modnav_core::InputError;
use std::path::PathBuf;

/// Why a scene, asset or dataset could not be loaded or written.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// Bad user data: names the file, the field and what was expected.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A file could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// An external tool (e.g. `basisu`) is missing or failed.
    #[error("{0}")]
    Tool(String),
}

impl From<modnav_core::FileError> for SceneError {
    fn from(e: modnav_core::FileError) -> Self {
        SceneError::Io { path: e.path, source: e.source }
    }
}

/// Result alias for the scene crate.
pub type Result<T, E = SceneError> = std::result::Result<T, E>;

/// Reads a whole file, naming it in the error.
pub fn read_file(path: &std::path::Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| SceneError::Io { path: path.to_path_buf(), source })
}
