//! Helpers the binary's end-to-end tests share: the `modnav` command, running it expecting
//! success, and a run's `results.jsonl` with its timings blanked.
#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The `modnav` binary under test.
pub fn modnav() -> Command {
    Command::new(env!("CARGO_BIN_EXE_modnav"))
}

/// Runs `c`, asserting it succeeds; its standard output.
pub fn ok(c: &mut Command) -> String {
    let out = c.output().unwrap();
    assert!(out.status.success(), "{:?}: {}", c, String::from_utf8_lossy(&out.stderr));
    String::from_utf8(out.stdout).unwrap()
}

/// The lines of `results.jsonl` at `p`, wall time and timing blanked (the fields that differ
/// between identical runs).
pub fn results(p: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .map(|l| {
            let mut v: serde_json::Value = serde_json::from_str(l).unwrap();
            v["wall_time_s"] = 0.into();
            v["timing"] = serde_json::Value::Null;
            v
        })
        .collect()
}
