//! Files written whole or not at all, and the folders modnav keeps its caches in.

use std::fmt;
use std::path::{Path, PathBuf};

/// A file operation that failed, with the file it was about.
#[derive(Debug)]
pub struct FileError {
    /// The file.
    pub path: PathBuf,
    /// The cause.
    pub source: std::io::Error,
}

impl fmt::Display for FileError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}", self.path.display(), self.source)
    }
}

impl std::error::Error for FileError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(&self.source)
    }
}

/// Writes a file atomically: its parent folders are created, the bytes go to a temporary sibling
/// first, then it is renamed into place, so that a crash never leaves a partial file under the
/// final name. Safe for concurrent writers of the same file (each has its own temporary).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let err = |source| FileError { path: path.to_path_buf(), source };
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(err)?;
    }
    // Unique per process and thread, so concurrent writers of the same file never share a temporary.
    let thread = format!("{:?}", std::thread::current().id()).replace(|c: char| !c.is_ascii_alphanumeric(), "");
    let tmp = path.with_extension(format!(
        "{}.tmp{}{thread}",
        path.extension().and_then(|e| e.to_str()).unwrap_or(""),
        std::process::id()
    ));
    std::fs::write(&tmp, bytes).map_err(err)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })
}

/// The folder of one of modnav's caches (`navmesh`, `retrieval`, `embeddings`, …):
/// `$MODNAV_CACHE/<name>`, else `$XDG_CACHE_HOME/modnav/<name>`, else `~/.cache/modnav/<name>`
/// (empty variables count as unset, as the XDG specification says).
pub fn cache_dir(name: &str) -> PathBuf {
    let var = |k: &str| std::env::var_os(k).filter(|v| !v.is_empty()).map(PathBuf::from);
    if let Some(d) = var("MODNAV_CACHE") {
        return d.join(name);
    }
    let base =
        var("XDG_CACHE_HOME").unwrap_or_else(|| var("HOME").unwrap_or_else(|| PathBuf::from(".")).join(".cache"));
    base.join("modnav").join(name)
}

/// The folder where the set-up step (`scripts/setup-deps.sh`) installs tools, models and runtime
/// libraries: `$MODNAV_TOOLS`, else the first `.tools/` folder found walking up from the running
/// program and then from the working directory (so a checkout's binaries, tests and scripts find
/// it without `scripts/env.sh`). `None` when there is none.
pub fn tools_dir() -> Option<PathBuf> {
    if let Some(d) = std::env::var_os("MODNAV_TOOLS").filter(|v| !v.is_empty()) {
        return Some(PathBuf::from(d));
    }
    let exe = std::env::current_exe().ok().and_then(|p| p.parent().map(Path::to_path_buf));
    let cwd = std::env::current_dir().ok();
    for start in [exe, cwd].into_iter().flatten() {
        for dir in start.ancestors() {
            let t = dir.join(".tools");
            if t.is_dir() {
                return Some(t);
            }
        }
    }
    None
}

/// This process's peak resident memory in bytes (Linux `VmHWM`); `None` where `/proc` has no answer.
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    line.split_whitespace().nth(1)?.parse::<u64>().ok().map(|kb| kb * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn atomic_write_creates_folders_replaces_and_leaves_no_temporary() {
        let d = std::env::temp_dir().join(format!("modnav-core-fs-{}", std::process::id()));
        let p = d.join("a/b/file.json");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(p.parent().unwrap()).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names, vec![std::ffi::OsString::from("file.json")]);
        // A folder in the way: the error names the file.
        let e = write_atomic(&d.join("a"), b"x").unwrap_err();
        assert_eq!(e.path, d.join("a"));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn peak_memory_is_read_on_linux() {
        if cfg!(target_os = "linux") {
            assert!(peak_rss_bytes().is_some_and(|b| b > 1 << 20));
        }
    }
}
