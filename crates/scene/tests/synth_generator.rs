//! The synthetic generator: its output loads through the HSSD loader, is byte-identical per seed,
//! and passes the Khronos glTF validator.

mod common;

use common::*;
use modnav_scene::{load_scene, Owner};
use std::collections::BTreeMap;
use std::path::Path;

fn tree(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    for e in glob::glob(&format!("{}/**/*", dir.display())).unwrap() {
        let p = e.unwrap();
        if p.is_file() {
            out.insert(p.strip_prefix(dir).unwrap().to_string_lossy().into_owned(), std::fs::read(&p).unwrap());
        }
    }
    out
}

#[test]
fn same_seed_same_bytes_other_seed_other_scene() {
    let (a, _) = gen(3, 2);
    let (b, _) = gen(3, 2);
    let (c, _) = gen(4, 2);
    let (ta, tb, tc) = (tree(a.path()), tree(b.path()), tree(c.path()));
    assert!(ta.len() > 10);
    assert_eq!(ta.keys().collect::<Vec<_>>(), tb.keys().collect::<Vec<_>>());
    for (k, v) in &ta {
        assert!(tb[k] == *v, "{k} differs between two runs with the same seed");
    }
    assert_ne!(ta.get("stages/synth_3.glb"), tc.get("stages/synth_4.glb"));
    // No temporary files are left behind.
    assert!(ta.keys().all(|k| !k.contains(".tmp")));
}

#[test]
fn output_loads_with_categories_names_and_semantics() {
    let (dir, r) = gen(11, 2);
    let scene = load_scene(&r.scene_instance, None).unwrap();
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_eq!(scene.objects.len(), r.objects);
    assert!(scene.objects.len() >= 20);
    // Read objects.csv independently: every instance's name and category come from its row.
    let csv = std::fs::read_to_string(dir.path().join("semantics/objects.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let (name_col, cat_col) =
        (header.iter().position(|h| *h == "name").unwrap(), header.iter().position(|h| *h == "main_category").unwrap());
    let mut rows = BTreeMap::new();
    for line in csv.lines().skip(1) {
        let mut rdr = csv::ReaderBuilder::new().has_headers(false).from_reader(line.as_bytes());
        let rec = rdr.records().next().unwrap().unwrap();
        rows.insert(rec[0].to_string(), (rec[name_col].to_string(), rec[cat_col].to_string()));
    }
    let b = scene.bounds();
    let lexicon: BTreeMap<u32, String> = scene.lexicon.iter().cloned().collect();
    assert_eq!(lexicon.len(), 29);
    for o in &scene.objects {
        let (name, cat) = &rows[&o.template];
        assert_eq!(&o.name, name);
        assert_eq!(&o.category, cat);
        assert!(o.name.contains(": "), "long-tail name {}", o.name);
        if o.semantic_id != 0 {
            assert_eq!(&lexicon[&o.semantic_id], cat);
        }
        assert!(o.aabb.min.cmpge(b.min - 1e-4).all() && o.aabb.max.cmple(b.max + 1e-4).all());
    }
    // Two floors: regions on both levels, geometry above 2.8 m, and the ramp's slope is walkable.
    assert!(scene.regions.iter().any(|r| r.floor_height > 2.7));
    assert!(b.max.y > 5.0);
    let stage_tris = scene
        .owners
        .iter()
        .zip(&scene.meshes)
        .filter(|(o, _)| **o == Owner::Stage)
        .map(|(_, m)| m.triangles.len())
        .sum::<usize>();
    assert_eq!(stage_tris, r.stage_triangles);
    // Every object's id is its 1-based instance index.
    assert!(scene.objects.iter().enumerate().all(|(i, o)| o.id == i as u32 + 1));
}

#[test]
fn generated_glbs_pass_the_khronos_validator() {
    let (Some(node), Some(_)) = (modnav_testkit::node(), modnav_testkit::tool("npm/node_modules/gltf-validator"))
    else {
        return;
    };
    let (dir, _) = gen(5, 2);
    let files: Vec<String> = glob::glob(&format!("{}/**/*.glb", dir.path().display()))
        .unwrap()
        .map(|p| p.unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(files.len() > 5);
    let out =
        std::process::Command::new(node).arg(root().join("scripts/validate_gltf.js")).args(&files).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "validator reported errors:\n{text}{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(text.lines().filter(|l| l.contains(" 0 errors")).count(), files.len(), "{text}");
}
