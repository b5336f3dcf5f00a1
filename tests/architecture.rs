//! Fails when a crate depends on a crate of the same or a higher layer than its own, or when a
//! crate folder is missing from ARCHITECTURE.md's layer table.

use std::collections::BTreeMap;
use std::path::Path;

fn root() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn layers() -> BTreeMap<String, u32> {
    let text = std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap();
    let table = text.split("<!-- layers:begin -->").nth(1).unwrap().split("<!-- layers:end -->").next().unwrap();
    table
        .lines()
        .filter_map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            let layer = cells.get(1)?.parse::<u32>().ok()?;
            Some((cells.get(2)?.to_string(), layer))
        })
        .collect()
}

/// In-house dependencies named in any dependency section of a Cargo.toml.
fn modnav_deps(toml: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut in_deps = false;
    for line in toml.lines() {
        let l = line.trim();
        if l.starts_with('[') {
            in_deps = l.contains("dependencies");
            continue;
        }
        if in_deps {
            if let Some(name) = l.split(['=', '.', ' ']).next().and_then(|n| n.strip_prefix("modnav_")) {
                out.push(name.to_string());
            }
        }
    }
    out
}

#[test]
fn crates_only_depend_on_lower_layers() {
    let layers = layers();
    assert!(layers.len() >= 10, "layer table not found");
    let mut checked = 0;
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let toml = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap();
        assert!(toml.contains(&format!("name = \"modnav_{name}\"")), "crates/{name} must be package modnav_{name}");
        let own = *layers.get(&name).unwrap_or_else(|| panic!("crates/{name} is missing from ARCHITECTURE.md"));
        for dep in modnav_deps(&toml) {
            let theirs = *layers.get(&dep).unwrap_or_else(|| panic!("{name} depends on unknown crate {dep}"));
            assert!(theirs < own, "crates/{name} (layer {own}) must not depend on {dep} (layer {theirs})");
        }
        checked += 1;
    }
    assert!(checked >= 3);
}

#[test]
fn the_check_catches_an_upward_dependency() {
    let deps = modnav_deps(
        "[dependencies]\nmodnav_core.workspace = true\n[dev-dependencies]\nmodnav_sim = { path = \"../sim\" }\n",
    );
    assert_eq!(deps, ["core", "sim"]);
    let l = layers();
    assert!(l["sim"] > l["scene"], "so scene -> sim would fail the main test");
}
