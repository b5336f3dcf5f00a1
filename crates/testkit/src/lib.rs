//! modnav's test kit (a dev-dependency only): the one place tests find the repository's fixtures,
//! the tools the set-up step installs, and renderers, and the one place that decides what happens
//! when something is missing.
//!
//! * [`fixture`], [`assets`], [`repo_root`] — files in the repository (`assets/fixtures/` holds the
//!   habitat-sim and habitat-challenge files). These are always there: a missing fixture fails.
//! * [`tool`], [`node`], [`onnx_runtime`], [`model`], [`darknet_photos`] — what
//!   `scripts/setup-deps.sh` installs into `.tools/` (or `$MODNAV_TOOLS`).
//! * [`available`] — any other probe (a wgpu adapter, a server program).
//! * When something is missing: with `MODNAV_REQUIRE_TOOLS=1` (which `scripts/test.sh` sets) the
//!   test fails with a message naming the missing thing and the set-up command; otherwise it writes
//!   one line `SKIPPED <test>: …` to stderr (past the test harness' capture, so it is seen under a
//!   plain `cargo test`), appends it to `$MODNAV_SKIP_LOG` when that is set (`scripts/test.sh`
//!   counts them), and the helper returns `None` so the test can return early.
//! * [`modgraph`] — a crate's module graph read from its `mod` and `use` items, and the import
//!   cycles between its files (`tests/architecture.rs`).

pub mod modgraph;

use std::fmt::Display;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The command that installs everything the tests may need.
pub const SETUP: &str = "bash scripts/setup-deps.sh";

/// The repository root (the folder holding `Cargo.toml`, `crates/`, `assets/`).
pub fn repo_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    here.canonicalize().unwrap_or(here)
}

/// `assets/` in the repository.
pub fn assets() -> PathBuf {
    repo_root().join("assets")
}

/// A file or folder under `assets/fixtures/`; panics (the repository is incomplete) when absent.
pub fn fixture(rel: &str) -> PathBuf {
    let p = assets().join("fixtures").join(rel);
    assert!(p.exists(), "fixture assets/fixtures/{rel} is missing from the repository ({})", p.display());
    p
}

/// Whether missing tools fail tests (`MODNAV_REQUIRE_TOOLS=1`) instead of skipping them.
pub fn required() -> bool {
    std::env::var("MODNAV_REQUIRE_TOOLS").as_deref() == Ok("1")
}

fn test_name() -> String {
    std::thread::current().name().unwrap_or("<test>").to_string()
}

/// Reports that `what` is missing (`why`): fails the test under `MODNAV_REQUIRE_TOOLS=1`, else
/// reports the test skipped (see the crate docs).
pub fn missing(what: &str, why: impl Display) {
    if required() {
        panic!("{}", failure_message(what, &why));
    }
    let line = skip_line(&test_name(), what, &why);
    // Straight to the stream: `eprintln!` would be captured by the test harness.
    let _ = std::io::stderr().write_all(line.as_bytes());
    if let Some(log) = std::env::var_os("MODNAV_SKIP_LOG") {
        if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(log) {
            let _ = f.write_all(line.as_bytes());
        }
    }
}

fn failure_message(what: &str, why: &dyn Display) -> String {
    format!("{what} is missing ({why}): run `{SETUP}` (MODNAV_REQUIRE_TOOLS=1 makes this a failure)")
}

fn skip_line(test: &str, what: &str, why: &dyn Display) -> String {
    format!("SKIPPED {test}: {what} is missing ({why}); run `{SETUP}`\n")
}

/// `Some(value)` when the probe `r` succeeded; otherwise [`missing`]`(what, error)` and `None`.
pub fn available<T, E: Display>(what: &str, r: Result<T, E>) -> Option<T> {
    match r {
        Ok(v) => Some(v),
        Err(e) => {
            missing(what, e);
            None
        }
    }
}

/// Where the set-up step installs tools: `$MODNAV_TOOLS`, else `.tools/` in the repository.
pub fn tools_dir() -> PathBuf {
    std::env::var_os("MODNAV_TOOLS").map(PathBuf::from).unwrap_or_else(|| repo_root().join(".tools"))
}

/// A file under [`tools_dir`] (e.g. `npm/node_modules/.bin/gltfpack`), when installed.
pub fn tool(rel: &str) -> Option<PathBuf> {
    let p = tools_dir().join(rel);
    if p.exists() {
        Some(p)
    } else {
        missing(rel, format_args!("{} does not exist", p.display()));
        None
    }
}

/// Node.js, when it runs.
pub fn node() -> Option<PathBuf> {
    let ran = match std::process::Command::new("node").arg("--version").output() {
        Ok(o) if o.status.success() => Ok(PathBuf::from("node")),
        Ok(o) => Err(format!("`node --version` exited with {}", o.status)),
        Err(e) => Err(format!("`node --version`: {e}")),
    };
    available("node (Node.js)", ran)
}

/// ONNX Runtime's shared library: `$ORT_DYLIB_PATH`, else the one the set-up step installs.
pub fn onnx_runtime() -> Option<PathBuf> {
    let p = std::env::var_os("ORT_DYLIB_PATH")
        .map(PathBuf::from)
        .unwrap_or_else(|| tools_dir().join("onnxruntime/libonnxruntime.so"));
    if p.is_file() {
        Some(p)
    } else {
        missing("ONNX Runtime (libonnxruntime.so)", format_args!("{} does not exist", p.display()));
        None
    }
}

/// An installed model's `model.toml` (`.tools/models/<name>/model.toml`), with ONNX Runtime.
pub fn model(name: &str) -> Option<PathBuf> {
    onnx_runtime()?;
    tool(&format!("models/{name}/model.toml"))
}

/// The folder of Debian's darknet test photos (`dog.jpg`, `eagle.jpg`, …).
pub fn darknet_photos() -> Option<PathBuf> {
    tool("darknet/usr/share/darknet/data/dog.jpg").map(|p| p.parent().expect("a folder").to_path_buf())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixtures_are_found_in_the_repository() {
        assert!(fixture("habitat-sim/test_navmeshsettings.json").is_file());
        assert!(fixture("habitat-challenge/objectnav_hm3d_v2_val_mini/val_mini.json.gz").is_file());
    }

    #[test]
    #[should_panic(expected = "missing from the repository")]
    fn a_missing_fixture_fails() {
        fixture("no/such/file");
    }

    #[test]
    fn messages_name_the_missing_thing_and_the_set_up_command() {
        let f = failure_message("a wgpu adapter", &"no adapter found");
        assert_eq!(f, "a wgpu adapter is missing (no adapter found): run `bash scripts/setup-deps.sh` (MODNAV_REQUIRE_TOOLS=1 makes this a failure)");
        let s = skip_line("render::t", "node (Node.js)", &"not found");
        assert!(s.starts_with("SKIPPED render::t: node (Node.js) is missing (not found)") && s.ends_with('\n'));
        assert_eq!(available("a probe", Ok::<_, String>(3)), Some(3));
    }
}
