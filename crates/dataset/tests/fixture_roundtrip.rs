//! The real HM3D v2 val_mini ObjectNav fixture from habitat-challenge: reading, counts computed
//! independently from the raw JSON, habitat-lab's goal resolution and id re-indexing, and a
//! lossless round trip at the JSON value level.

use modnav_dataset::ObjectNavDataset;
use serde_json::Value;
use std::io::Read;
use std::path::{Path, PathBuf};

fn fixture() -> PathBuf {
    modnav_testkit::fixture("habitat-challenge/objectnav_hm3d_v2_val_mini")
}

fn raw(path: &Path) -> Value {
    let mut s = String::new();
    flate2::read::GzDecoder::new(std::fs::File::open(path).unwrap()).read_to_string(&mut s).unwrap();
    serde_json::from_str(&s).unwrap()
}

#[test]
fn counts_match_the_raw_json() {
    let ds = ObjectNavDataset::load(&fixture().join("val_mini.json.gz")).unwrap();
    let content = raw(&fixture().join("content/TEEsavR23oF.json.gz"));
    let eps = content["episodes"].as_array().unwrap();
    let goals = content["goals_by_category"].as_object().unwrap();
    let n_goals: usize = goals.values().map(|v| v.as_array().unwrap().len()).sum();
    let n_vp: usize =
        goals.values().flat_map(|v| v.as_array().unwrap()).map(|g| g["view_points"].as_array().unwrap().len()).sum();
    let info = ds.info();
    assert_eq!(info.episodes, eps.len());
    assert_eq!(info.goals, n_goals);
    assert_eq!(info.view_points, n_vp);
    assert_eq!(info.scenes, vec!["hm3d_v0.2/minival/00800-TEEsavR23oF/TEEsavR23oF.basis.glb".to_string()]);
    let mut cats = std::collections::BTreeMap::new();
    for e in eps {
        *cats.entry(e["object_category"].as_str().unwrap().to_string()).or_insert(0usize) += 1;
    }
    assert_eq!(info.categories, cats);
    assert!(ds.problems().is_empty(), "{:?}", ds.problems());
}

#[test]
fn goals_resolve_and_ids_reindex_as_habitat_lab() {
    let ds = ObjectNavDataset::load(&fixture().join("val_mini.json.gz")).unwrap();
    let content = raw(&fixture().join("content/TEEsavR23oF.json.gz"));
    for (i, e) in ds.episodes().iter().enumerate() {
        assert_eq!(e.id(), i.to_string(), "habitat-lab sets episode_id = str(index)");
        let cat = content["episodes"][i]["object_category"].as_str().unwrap();
        let key = format!("TEEsavR23oF.basis.glb_{cat}");
        assert_eq!(e.goals.len(), content["goals_by_category"][&key].as_array().unwrap().len());
        let closest = content["episodes"][i]["info"]["closest_goal_object_id"].as_i64().unwrap();
        assert!(e.goals.iter().any(|g| g.object_id_int() == Some(closest)));
        // The stored id is kept for writing.
        assert_eq!(e.episode.episode_id, content["episodes"][i]["episode_id"]);
        // start_rotation is [x, y, z, w] and yaw-only.
        let q = e.episode.start_rotation().unwrap();
        let r = &content["episodes"][i]["start_rotation"];
        assert!(
            (q.w - r[3].as_f64().unwrap() as f32).abs() < 1e-4 || (q.w + r[3].as_f64().unwrap() as f32).abs() < 1e-4
        );
        assert!(q.x.abs() < 1e-6 && q.z.abs() < 1e-6);
    }
}

#[test]
fn round_trip_is_lossless() {
    let ds = ObjectNavDataset::load(&fixture().join("val_mini.json.gz")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("val_mini/val_mini.json.gz");
    ds.save(&out).unwrap();
    for (a, b) in [
        (fixture().join("val_mini.json.gz"), out.clone()),
        (fixture().join("content/TEEsavR23oF.json.gz"), dir.path().join("val_mini/content/TEEsavR23oF.json.gz")),
    ] {
        assert_eq!(raw(&a), raw(&b), "{} differs after the round trip", a.display());
    }
    let again = ObjectNavDataset::load(&out).unwrap();
    assert_eq!(again.split, ds.split);
    assert_eq!(again.contents, ds.contents);
    // Writing is deterministic.
    let out2 = dir.path().join("b/val_mini.json.gz");
    again.save(&out2).unwrap();
    assert_eq!(std::fs::read(&out).unwrap(), std::fs::read(&out2).unwrap());
}

#[test]
fn bad_files_name_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.json.gz");
    std::fs::write(&p, [0x1f, 0x8b, 0x08, 0x00]).unwrap();
    let e = ObjectNavDataset::load(&p).unwrap_err().to_string();
    assert!(e.contains("bad.json.gz") && e.contains("gzip"), "{e}");
    let p = dir.path().join("b.json");
    std::fs::write(&p, br#"{"episodes":[{"episode_id":"0","scene_id":"s","start_position":[0,0,0],"start_rotation":"x","object_category":"c"}]}"#).unwrap();
    let e = ObjectNavDataset::load(&p).unwrap_err().to_string();
    assert!(e.contains("episodes[0].start_rotation"), "{e}");
    // Missing goals and a bad quaternion are problems, not panics.
    std::fs::write(&p, br#"{"episodes":[{"episode_id":"0","scene_id":"s","start_position":[0,0,0],"start_rotation":[0,0,0,3],"object_category":"c"}],"category_to_task_category_id":{"d":0}}"#).unwrap();
    let ds = ObjectNavDataset::load(&p).unwrap();
    let probs: Vec<String> = ds.problems().iter().map(|p| p.to_string()).collect();
    assert_eq!(probs.len(), 3, "{probs:?}");
    assert!(probs.iter().any(|p| p.contains("no goals for key `s_c`")));
    assert!(probs.iter().any(|p| p.contains("start_rotation")));
    assert!(probs.iter().any(|p| p.contains("not in category_to_task_category_id")));
}
