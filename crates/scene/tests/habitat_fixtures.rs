//! The habitat-sim fixture dataset and GLBs load as habitat-sim would place them. Expected values
//! come from the files' raw JSON and bytes, read in `common`, never from the loader.

mod common;

use common::*;
use glam::{Quat, Vec3};
use modnav_scene::{load_asset, load_scene, Owner};
use std::path::Path;

fn dataset0() -> std::path::PathBuf {
    fixtures().join("habitat-sim/dataset_tests/dataset_0")
}

#[test]
fn every_fixture_glb_has_the_right_triangles_and_node_transforms() {
    let mut n = 0;
    for entry in glob::glob(&format!("{}/habitat-sim/**/*.glb", fixtures().display())).unwrap() {
        let path = entry.unwrap();
        let (tris, lo, hi) = expected_glb(&path);
        let asset = load_asset(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert_eq!(asset.triangle_count(), tris, "{}", path.display());
        let b = asset.bounds();
        let tol = 1e-4 * (hi - lo).max_element().max(1.0);
        assert!(
            close(b.min, lo, tol) && close(b.max, hi, tol),
            "{}: {:?}..{:?} vs {lo:?}..{hi:?}",
            path.display(),
            b.min,
            b.max
        );
        n += 1;
    }
    assert!(n >= 14, "found only {n} fixture GLBs");
}

#[test]
fn five_boxes_hierarchy_places_children_under_parents() {
    // 5boxes.glb: "Cube" (root) holds "Cube.001" at (0,0,-4) whose child "Cube.002" is at (0,-4,0)
    // relative to it, i.e. (0,-4,-4) in the asset; each cube is 2 m wide, so that box spans y ∈ [-5,-3].
    let asset = load_asset(&fixtures().join("habitat-sim/objects/5boxes.glb")).unwrap();
    let child = asset.meshes.iter().find(|m| m.name == "Cube.002").expect("mesh of node Cube.002");
    let b = modnav_scene::Aabb::from_points(child.positions.iter().copied());
    assert!(close(b.center(), Vec3::new(0.0, -4.0, -4.0), 1e-4), "{:?}", b.center());
}

/// World AABB an instance should get, from the asset's raw vertices and the instance JSON.
fn expected_instance_aabb(
    glb: &Path,
    translation: Vec3,
    rotation_wxyz: [f32; 4],
    scale: Vec3,
    com: Option<Vec3>,
    origin_com: bool,
) -> (Vec3, Vec3) {
    let g = read_glb(glb);
    let q = Quat::from_xyzw(rotation_wxyz[1], rotation_wxyz[2], rotation_wxyz[3], rotation_wxyz[0]);
    let mut verts = Vec::new();
    for (mesh, m) in mesh_nodes(&g.json) {
        for p in g.json["meshes"][mesh]["primitives"].as_array().unwrap() {
            verts.extend(
                positions(&g, p["attributes"]["POSITION"].as_u64().unwrap() as usize)
                    .into_iter()
                    .map(|v| m.transform_point3(v) * scale),
            );
        }
    }
    let shift = if origin_com {
        com.map(|c| c * scale).unwrap_or_else(|| {
            let (lo, hi) =
                verts.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(l, h), v| (l.min(*v), h.max(*v)));
            (lo + hi) / 2.0
        })
    } else {
        Vec3::ZERO
    };
    verts.iter().fold((Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)), |(l, h), v| {
        let w = translation + q * (*v - shift);
        (l.min(w), h.max(w))
    })
}

#[test]
fn dataset_0_scene_places_objects_like_habitat_sim() {
    let si = dataset0().join("scenes/dataset_test_scene.scene_instance.json");
    let scene = load_scene(&si, None).unwrap();
    assert_eq!(scene.objects.len(), 2);
    // Instances are asset_local (overriding the scene-level "com"), no rotation, scale 1.
    let cases = [("dataset_test_object1", [0.1, 0.2, 0.3]), ("dataset_test_object2", [0.3, 0.4, 0.5])];
    for ((template, t), obj) in cases.iter().zip(&scene.objects) {
        assert_eq!(&obj.template, template);
        let glb = dataset0().join(format!("objects/{template}.glb"));
        let (lo, hi) = expected_instance_aabb(&glb, Vec3::from_array(*t), [1.0, 0.0, 0.0, 0.0], Vec3::ONE, None, false);
        assert!(
            close(obj.aabb.min, lo, 1e-4) && close(obj.aabb.max, hi, 1e-4),
            "{template}: {:?} vs {lo:?}..{hi:?}",
            obj.aabb
        );
    }
    assert_eq!(scene.objects[0].id, 1);
    assert_eq!(scene.objects[1].id, 2);
    // The stage is "modified_test_stage": dataset_test_stage.glb with scale overridden to 1.
    let (tris, lo, hi) = expected_glb(&dataset0().join("stages/dataset_test_stage.glb"));
    let stage: Vec<_> =
        scene.meshes.iter().zip(&scene.owners).filter(|(_, o)| **o == Owner::Stage).map(|(m, _)| m).collect();
    assert_eq!(stage.iter().map(|m| m.triangles.len()).sum::<usize>(), tris);
    let b = modnav_scene::Aabb::from_points(stage.iter().flat_map(|m| m.positions.iter().copied()));
    assert!(close(b.min, lo, 1e-4) && close(b.max, hi, 1e-4));
    // Region annotations come from the %%CONFIG_NAME_AS_ASSET_FILENAME%% semantic config.
    assert_eq!(scene.regions.len(), 2);
    assert_eq!(scene.regions[0].label, "bedroom");
}

#[test]
fn rotation_scale_and_com_origin_follow_the_json() {
    let dir = tempfile::tempdir().unwrap();
    let si = dir.path().join("extra.scene_instance.json");
    let h = std::f32::consts::FRAC_1_SQRT_2;
    // [w,x,y,z] = 90° about +Y; a 90° about +X; com origin with and without a config COM.
    let json = serde_json::json!({
        "stage_instance": {"template_name": "dataset_test_stage"},
        "object_instances": [
            {"template_name": "dataset_test_object2", "translation": [1.0, 2.0, 3.0], "rotation": [h, 0.0, h, 0.0], "non_uniform_scale": [2.0, 1.0, 0.5]},
            {"template_name": "dataset_test_object2", "translation": [-1.0, 0.5, 0.0], "rotation": [h, h, 0.0, 0.0], "uniform_scale": 3.0, "translation_origin": "com"},
            {"template_name": "dataset_test_object1", "translation": [0.0, 1.0, 0.0], "rotation": [0.0, 0.0, 1.0, 0.0], "translation_origin": "com"}
        ]
    });
    std::fs::write(&si, serde_json::to_vec(&json).unwrap()).unwrap();
    let ds = dataset0().join("test_dataset_0.scene_dataset_config.json");
    let scene = load_scene(&si, Some(&ds)).unwrap();
    let o2 = dataset0().join("objects/dataset_test_object2.glb");
    let o1 = dataset0().join("objects/dataset_test_object1.glb");
    let expect = [
        expected_instance_aabb(&o2, Vec3::new(1.0, 2.0, 3.0), [h, 0.0, h, 0.0], Vec3::new(2.0, 1.0, 0.5), None, false),
        expected_instance_aabb(&o2, Vec3::new(-1.0, 0.5, 0.0), [h, h, 0.0, 0.0], Vec3::splat(3.0), None, true),
        // object1's config gives COM [0,0,0]: the asset origin goes to the translation.
        expected_instance_aabb(&o1, Vec3::new(0.0, 1.0, 0.0), [0.0, 0.0, 1.0, 0.0], Vec3::ONE, Some(Vec3::ZERO), true),
    ];
    for (obj, (lo, hi)) in scene.objects.iter().zip(expect) {
        assert!(
            close(obj.aabb.min, lo, 1e-4) && close(obj.aabb.max, hi, 1e-4),
            "{}: {:?} vs {lo:?}..{hi:?}",
            obj.template,
            obj.aabb
        );
    }
    // The com instance's box is centred on its translation.
    assert!(close(scene.objects[1].aabb.center(), Vec3::new(-1.0, 0.5, 0.0), 1e-4));
}

#[test]
fn z_up_config_is_reframed_to_y_up() {
    let dir = tempfile::tempdir().unwrap();
    let glb = fixtures().join("habitat-sim/objects/nested_box.glb");
    std::fs::copy(&glb, dir.path().join("box.glb")).unwrap();
    std::fs::create_dir_all(dir.path().join("objects")).unwrap();
    std::fs::copy(&glb, dir.path().join("objects/zup.glb")).unwrap();
    std::fs::write(
        dir.path().join("objects/zup.object_config.json"),
        r#"{"render_asset": "zup.glb", "up": [0,0,1], "front": [0,1,0]}"#,
    )
    .unwrap();
    std::fs::write(dir.path().join("d.scene_dataset_config.json"), r#"{"objects": {"paths": {".json": ["objects"]}}}"#)
        .unwrap();
    std::fs::write(dir.path().join("s.scene_instance.json"), r#"{"object_instances": [{"template_name": "zup"}]}"#)
        .unwrap();
    let scene = load_scene(&dir.path().join("s.scene_instance.json"), None).unwrap();
    let (_, lo, hi) = expected_glb(&glb);
    // Asset +Z becomes world +Y, asset +Y becomes world −Z: (x, y, z) -> (x, z, −y).
    let (elo, ehi) = (Vec3::new(lo.x, lo.z, -hi.y), Vec3::new(hi.x, hi.z, -lo.y));
    let b = scene.objects[0].aabb;
    assert!(close(b.min, elo, 1e-4) && close(b.max, ehi, 1e-4), "{b:?} vs {elo:?}..{ehi:?}");
}
