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

/// Result alias for the scene crate.
pub type Result<T, E = SceneError> = std::result::Result<T, E>;

/// Reads a whole file, naming it in the error.
pub fn read_file(path: &std::path::Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|source| SceneError::Io { path: path.to_path_buf(), source })
}

/// Writes a file atomically: to a temporary sibling first, then renamed into place, so that a
/// crash never leaves a partial file under the final name. Safe for concurrent writers.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    let io = |source| SceneError::Io { path: path.to_path_buf(), source };
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    // Unique per process and thread, so concurrent writers of the same file never share a temporary.
    let thread = format!("{:?}", std::thread::current().id()).replace(|c: char| !c.is_ascii_alphanumeric(), "");
    let tmp = path.with_extension(format!(
        "{}.tmp{}{thread}",
        path.extension().and_then(|e| e.to_str()).unwrap_or(""),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}
