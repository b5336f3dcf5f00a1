//! The house rules of ARCHITECTURE.md, checked both ways:
//!
//! * every crate folder is in the layer table and every crate the table names exists;
//! * a crate depends (normal, build or dev) only on crates of a lower layer; the dev-only test kit
//!   depends on no in-house crate and is only ever a dev-dependency;
//! * every declared in-house dependency is used by the code it is declared for;
//! * a heavy third-party dependency appears only in the crates ARCHITECTURE.md allows it in;
//! * no import cycle between the files of any crate (`modnav_testkit::modgraph`);
//! * no source file over 600 lines without its reason written at its top.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    modnav_testkit::repo_root()
}

fn architecture() -> String {
    std::fs::read_to_string(root().join("ARCHITECTURE.md")).unwrap()
}

/// The rows of the table between `<!-- {name}:begin -->` and `<!-- {name}:end -->`.
fn table(text: &str, name: &str) -> Vec<Vec<String>> {
    let begin = format!("<!-- {name}:begin -->");
    let end = format!("<!-- {name}:end -->");
    let t = text.split(&begin).nth(1).unwrap_or_else(|| panic!("ARCHITECTURE.md has no {begin}"));
    let t = t.split(&end).next().unwrap();
    t.lines()
        .filter(|l| l.trim_start().starts_with('|') && !l.contains("---"))
        .skip(1)
        .map(|l| l.trim().trim_matches('|').split('|').map(|c| c.trim().trim_matches('`').to_string()).collect())
        .collect()
}

/// Layer of each crate; `None` for the dev-only crates.
fn layers(text: &str) -> BTreeMap<String, Option<u32>> {
    table(text, "layers")
        .into_iter()
        .map(|r| {
            let layer = if r[0] == "dev" { None } else { Some(r[0].parse::<u32>().expect("a layer number or `dev`")) };
            (r[1].clone(), layer)
        })
        .collect()
}

/// Heavy third-party dependency → the crates allowed to use it.
fn heavy(text: &str) -> BTreeMap<String, BTreeSet<String>> {
    table(text, "heavy")
        .into_iter()
        .map(|r| (r[0].clone(), r[1].split(',').map(|c| c.trim().trim_matches('`').to_string()).collect()))
        .collect()
}

/// A crate manifest's dependency sections: `(section, dependency name)` with section `normal`,
/// `dev` or `build`.
fn deps(toml_text: &str, file: &Path) -> Vec<(&'static str, String)> {
    let v: toml::Table = toml::from_str(toml_text).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
    let mut out = Vec::new();
    for (key, section) in [("dependencies", "normal"), ("dev-dependencies", "dev"), ("build-dependencies", "build")] {
        if let Some(t) = v.get(key).and_then(|d| d.as_table()) {
            out.extend(t.keys().map(|k| (section, k.clone())));
        }
    }
    out
}

/// Rust files under `dir` (recursively).
fn rust_files(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    let Ok(rd) = std::fs::read_dir(dir) else { return out };
    for e in rd.flatten() {
        let p = e.path();
        if p.is_dir() {
            out.extend(rust_files(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out.sort();
    out
}

/// The files a crate's dev-dependencies serve: its `tests/`, and the `[[test]]`/`[[bench]]`/
/// `[[example]]` targets its manifest names (with the folders beside them).
fn dev_files(dir: &Path, manifest: &toml::Table) -> Vec<PathBuf> {
    let mut files = rust_files(&dir.join("tests"));
    files.extend(rust_files(&dir.join("benches")));
    for kind in ["test", "bench", "example"] {
        for t in manifest.get(kind).and_then(|t| t.as_array()).into_iter().flatten() {
            if let Some(p) = t.get("path").and_then(|p| p.as_str()) {
                let p = dir.join(p);
                files.push(p.clone());
                if let Some(parent) = p.parent() {
                    // Helper modules beside a shared test file (e.g. `tests/oracle/`).
                    for sub in std::fs::read_dir(parent).into_iter().flatten().flatten() {
                        if sub.path().is_dir() {
                            files.extend(rust_files(&sub.path()));
                        }
                    }
                }
            }
        }
    }
    files
}

/// Whether any of `files` names the crate `name` (its Rust spelling, e.g. `modnav_core`).
fn used_in(files: &[PathBuf], name: &str) -> bool {
    let needle = name.replace('-', "_");
    files.iter().any(|f| {
        std::fs::read_to_string(f).is_ok_and(|s| {
            s.match_indices(&needle).any(|(i, _)| {
                let before = s[..i].chars().next_back();
                let after = s[i + needle.len()..].chars().next();
                !before.is_some_and(|c| c.is_alphanumeric() || c == '_')
                    && !after.is_some_and(|c| c.is_alphanumeric() || c == '_')
            })
        })
    })
}

struct Crate {
    name: String,
    dir: PathBuf,
    manifest: toml::Table,
    deps: Vec<(&'static str, String)>,
}

fn crates() -> Vec<Crate> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir(root().join("crates")).unwrap() {
        let dir = entry.unwrap().path();
        let name = dir.file_name().unwrap().to_string_lossy().to_string();
        let file = dir.join("Cargo.toml");
        let text = std::fs::read_to_string(&file).unwrap();
        assert!(text.contains(&format!("name = \"modnav_{name}\"")), "crates/{name} must be package modnav_{name}");
        let manifest: toml::Table = toml::from_str(&text).unwrap();
        let deps = deps(&text, &file);
        out.push(Crate { name, dir, manifest, deps });
    }
    out.sort_by(|a, b| a.name.cmp(&b.name));
    out
}

#[test]
fn every_crate_is_in_the_table_and_every_row_is_a_crate() {
    let layers = layers(&architecture());
    let found: BTreeSet<String> = crates().into_iter().map(|c| c.name).collect();
    for c in &found {
        assert!(layers.contains_key(c), "crates/{c} is missing from ARCHITECTURE.md's layer table");
    }
    for c in layers.keys() {
        assert!(found.contains(c), "ARCHITECTURE.md names crate `{c}`, but crates/{c} does not exist");
    }
    assert!(found.len() >= 10);
}

/// The layer violations of one crate's dependencies (in-house ones only).
fn layer_violations(name: &str, deps: &[(&str, String)], layers: &BTreeMap<String, Option<u32>>) -> Vec<String> {
    let mut bad = Vec::new();
    let own = layers.get(name).copied().unwrap_or_else(|| panic!("{name} is not in the layer table"));
    for (section, dep) in deps {
        let Some(d) = dep.strip_prefix("modnav_") else { continue };
        let Some(theirs) = layers.get(d).copied() else {
            bad.push(format!("{name} depends on unknown crate {d}"));
            continue;
        };
        match (own, theirs) {
            (None, _) => bad.push(format!("the dev-only crate {name} must not depend on {d}")),
            (Some(_), None) if *section != "dev" => {
                bad.push(format!("{name} must take the dev-only crate {d} as a dev-dependency only"))
            }
            (Some(_), None) => {}
            (Some(o), Some(t)) if t >= o => {
                bad.push(format!("crates/{name} (layer {o}) must not depend on {d} (layer {t}) [{section}]"))
            }
            _ => {}
        }
    }
    bad
}

#[test]
fn crates_only_depend_on_lower_layers() {
    let layers = layers(&architecture());
    let bad: Vec<String> = crates().iter().flat_map(|c| layer_violations(&c.name, &c.deps, &layers)).collect();
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn the_layer_check_catches_upward_and_dev_only_misuse() {
    let l = layers(&architecture());
    let d = |s: &str| vec![("normal", s.to_string())];
    assert!(layer_violations("scene", &d("modnav_sim"), &l)[0].contains("must not depend on sim"));
    assert!(layer_violations("sim", &d("modnav_sim"), &l)[0].contains("layer"), "a crate's own layer is not lower");
    assert!(layer_violations("core", &d("modnav_testkit"), &l)[0].contains("dev-dependency only"));
    assert!(layer_violations("testkit", &[("dev", "modnav_core".into())], &l)[0].contains("dev-only"));
    assert!(layer_violations("core", &[("dev", "modnav_testkit".into())], &l).is_empty());
    assert!(layer_violations("eval", &d("modnav_sim"), &l).is_empty());
}

#[test]
fn declared_in_house_dependencies_are_used() {
    let mut unused = Vec::new();
    for c in crates() {
        let src = rust_files(&c.dir.join("src"));
        let mut dev = dev_files(&c.dir, &c.manifest);
        dev.extend(src.iter().cloned());
        for (section, dep) in &c.deps {
            if !dep.starts_with("modnav_") {
                continue;
            }
            let files = if *section == "dev" { &dev } else { &src };
            if !used_in(files, dep) {
                unused.push(format!("crates/{}: {section} dependency {dep} is declared but never used", c.name));
            }
        }
    }
    assert!(unused.is_empty(), "{}", unused.join("\n"));
}

#[test]
fn heavy_dependencies_stay_in_their_crates() {
    let allowed = heavy(&architecture());
    assert!(allowed.contains_key("wgpu") && allowed.contains_key("ort") && allowed.contains_key("reqwest"));
    let mut bad = Vec::new();
    for c in crates() {
        for (section, dep) in &c.deps {
            if let Some(ok) = allowed.get(dep) {
                if !ok.contains(&c.name) {
                    bad.push(format!(
                        "crates/{} uses {dep} ({section}); ARCHITECTURE.md allows it only in {ok:?}",
                        c.name
                    ));
                }
            }
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn no_import_cycle_between_the_files_of_any_crate() {
    let mut report = Vec::new();
    for c in crates() {
        let lib = c.dir.join("src/lib.rs");
        let root_file = if lib.is_file() { lib } else { c.dir.join("src/main.rs") };
        let g = modnav_testkit::modgraph::crate_graph(&root_file).unwrap();
        assert!(g.modules.len() > 1 || c.name == "testkit", "crates/{}: no modules read", c.name);
        for cycle in g.cycles() {
            let names: Vec<String> =
                cycle.iter().map(|p| p.strip_prefix(&c.dir).unwrap().display().to_string()).collect();
            report.push(format!("crates/{}: {}", c.name, names.join(" ↔ ")));
        }
    }
    assert!(report.is_empty(), "import cycles between files:\n{}", report.join("\n"));
}

#[test]
fn no_source_file_over_600_lines_without_a_reason() {
    let mut long = Vec::new();
    let mut files = rust_files(&root().join("crates"));
    files.extend(rust_files(&root().join("tests")));
    files.extend(rust_files(&root().join("benches")));
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let n = text.lines().count();
        let reason = text.lines().take(12).any(|l| l.contains("Longer than 600 lines because"));
        if n > 600 && !reason {
            long.push(format!("{} has {n} lines and no `Longer than 600 lines because …` at its top", f.display()));
        }
    }
    assert!(long.is_empty(), "{}", long.join("\n"));
}

#[test]
fn the_usage_check_needs_the_crate_name_as_a_whole_word() {
    let d = tempfile::tempdir().unwrap();
    let f = d.path().join("a.rs");
    std::fs::write(&f, "use modnav_corex::A;\nlet x = my_modnav_core;\n").unwrap();
    assert!(!used_in(std::slice::from_ref(&f), "modnav_core"));
    std::fs::write(&f, "let p = modnav_core::Pose::IDENTITY;\n").unwrap();
    assert!(used_in(&[f], "modnav_core"));
}
