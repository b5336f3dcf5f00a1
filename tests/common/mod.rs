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

/// A generated apartment (`modnav scene gen --seed SEED --rooms ROOMS`) in `root/scenes` and its
/// long-tail ObjectNav dataset (`modnav dataset build --rare --los raycast [--seed DS_SEED]`) in
/// `root/ds`, navmeshes cached in `root/cache`; the build's standard output.
pub fn rare_world(root: &Path, seed: u64, rooms: u32, ds_seed: Option<u64>) -> String {
    let (seed, rooms) = (seed.to_string(), rooms.to_string());
    ok(modnav().args(["scene", "gen", "--seed", &seed, "--rooms", &rooms, "--out"]).arg(root.join("scenes")));
    let mut c = modnav();
    c.args(["dataset", "build", "--rare", "--los", "raycast"]);
    if let Some(s) = ds_seed {
        c.args(["--seed", &s.to_string()]);
    }
    ok(c.arg("--scenes")
        .arg(root.join("scenes"))
        .arg("--out")
        .arg(root.join("ds"))
        .arg("--cache")
        .arg(root.join("cache")))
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
