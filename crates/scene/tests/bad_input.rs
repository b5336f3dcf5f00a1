//! Bad input gives errors that name the file, the field and what was expected; nothing panics.

mod common;

use common::*;
use modnav_scene::{load_asset, load_scene};
use serde_json::json;
use std::path::Path;

fn err_of(r: modnav_scene::Result<impl std::fmt::Debug>) -> String {
    match r {
        Ok(v) => panic!("expected an error, got {v:?}"),
        Err(e) => e.to_string(),
    }
}

fn small_glb() -> (tempfile::TempDir, std::path::PathBuf) {
    let (dir, _) = gen(31, 1);
    let p = glob::glob(&format!("{}/objects/*/*.glb", dir.path().display())).unwrap().next().unwrap().unwrap();
    (dir, p)
}

#[test]
fn truncated_glb_names_the_file() {
    let (dir, p) = small_glb();
    let bytes = std::fs::read(&p).unwrap();
    for cut in [0usize, 3, 12, 20, 100, bytes.len() / 2, bytes.len() - 1] {
        let t = dir.path().join(format!("cut{cut}.glb"));
        std::fs::write(&t, &bytes[..cut]).unwrap();
        let e = err_of(load_asset(&t).map(|a| a.triangle_count()));
        assert!(e.contains(&format!("cut{cut}.glb")), "{e}");
    }
}

fn rewrite(p: &Path, out: &Path, f: impl FnOnce(&mut serde_json::Value)) {
    let mut g = read_glb(p);
    f(&mut g.json);
    std::fs::write(out, make_glb(&g.json, &g.bin)).unwrap();
}

#[test]
fn unknown_required_extension_is_named_and_optional_ones_warn() {
    let (dir, p) = small_glb();
    let t = dir.path().join("draco.glb");
    rewrite(&p, &t, |j| {
        j["extensionsUsed"] = json!(["KHR_draco_mesh_compression"]);
        j["extensionsRequired"] = json!(["KHR_draco_mesh_compression"]);
    });
    let e = err_of(load_asset(&t).map(|a| a.triangle_count()));
    assert!(e.contains("KHR_draco_mesh_compression") && e.contains("draco.glb"), "{e}");
    let t = dir.path().join("optional.glb");
    rewrite(&p, &t, |j| j["extensionsUsed"] = json!(["EXT_some_vendor_thing"]));
    let a = load_asset(&t).unwrap();
    assert!(a.warnings.iter().any(|w| w.contains("EXT_some_vendor_thing")), "{:?}", a.warnings);
}

#[test]
fn infinite_node_transform_names_the_node() {
    let (dir, p) = small_glb();
    let t = dir.path().join("inf.glb");
    rewrite(&p, &t, |j| j["nodes"][0]["translation"] = json!([1e39, 0.0, 0.0]));
    let e = err_of(load_asset(&t).map(|a| a.triangle_count()));
    assert!(e.contains("nodes[0]") && e.contains("finite"), "{e}");
}

#[test]
fn out_of_range_attribute_index_is_an_error_not_a_panic() {
    // Found by the glb_load fuzzer: gltf-json's validation indexed accessors unchecked.
    let (dir, p) = small_glb();
    let t = dir.path().join("badindex.glb");
    rewrite(&p, &t, |j| j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(999));
    let e = err_of(load_asset(&t).map(|a| a.triangle_count()));
    assert!(e.contains("meshes[0].primitives[0].attributes.POSITION") && e.contains("accessor index"), "{e}");
}

#[test]
fn out_of_range_accessor_data_is_an_error() {
    let (dir, p) = small_glb();
    let t = dir.path().join("short.glb");
    rewrite(&p, &t, |j| j["accessors"][0]["count"] = json!(1_000_000));
    let e = err_of(load_asset(&t).map(|a| a.triangle_count()));
    assert!(e.contains("short.glb") && e.contains("accessors[0]"), "{e}");
}

/// A generated dataset whose scene instance is replaced by `si`.
fn scene_with(si: serde_json::Value) -> (tempfile::TempDir, std::path::PathBuf, String) {
    let (dir, r) = gen(32, 1);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&r.scene_instance).unwrap()).unwrap();
    let template = v["object_instances"][0]["template_name"].as_str().unwrap().to_string();
    let text = si.to_string().replace("TEMPLATE", &template);
    std::fs::write(&r.scene_instance, text).unwrap();
    (dir, r.scene_instance, template)
}

#[test]
fn scene_instance_field_errors_name_the_json_path() {
    let cases = [
        (json!({"object_instances": [{"translation": [0, 0, 0]}]}), "object_instances[0].template_name"),
        (
            json!({"object_instances": [{"template_name": "TEMPLATE", "rotation": "identity"}]}),
            "object_instances[0].rotation",
        ),
        (
            json!({"object_instances": [{"template_name": "TEMPLATE", "rotation": [1, 0, 0]}]}),
            "object_instances[0].rotation",
        ),
        (
            json!({"object_instances": [{"template_name": "TEMPLATE", "rotation": [0, 0, 0, 0]}]}),
            "object_instances[0].rotation",
        ),
        (
            json!({"object_instances": [{"template_name": "TEMPLATE"}, {"template_name": "TEMPLATE", "translation": [0, 1e39, 0]}]}),
            "object_instances[1].translation",
        ),
        (
            json!({"object_instances": [{"template_name": "TEMPLATE", "non_uniform_scale": [1, 0, 1]}]}),
            "object_instances[0].non_uniform_scale",
        ),
        (
            json!({"object_instances": [{"template_name": "TEMPLATE", "uniform_scale": 0}]}),
            "object_instances[0].uniform_scale",
        ),
        (json!({"object_instances": [{"template_name": "no_such_template"}]}), "object_instances[0].template_name"),
        (
            json!({"object_instances": [{"template_name": "TEMPLATE", "translation_origin": "centre"}]}),
            "object_instances[0].translation_origin",
        ),
        (
            json!({"object_instances": [{"template_name": "TEMPLATE", "motion_type": "flying"}]}),
            "object_instances[0].motion_type",
        ),
        (json!({"object_instances": {"not": "a list"}}), "object_instances"),
        (json!([1, 2, 3]), "(root)"),
    ];
    for (si, field) in cases {
        let (_dir, path, _) = scene_with(si.clone());
        let e = err_of(load_scene(&path, None).map(|s| s.objects.len()));
        assert!(e.contains(&path.display().to_string()) && e.contains(field) && e.contains("expected"), "{si}: {e}");
    }
}

#[test]
fn broken_json_and_missing_assets_are_named() {
    let (dir, r) = gen(33, 1);
    std::fs::write(&r.scene_instance, "{\"object_instances\": [").unwrap();
    let e = err_of(load_scene(&r.scene_instance, None).map(|s| s.objects.len()));
    assert!(e.contains("valid JSON") && e.contains("line"), "{e}");
    // An object config whose render asset is gone.
    let (dir2, r2) = gen(34, 1);
    let glb = glob::glob(&format!("{}/objects/*/*.glb", dir2.path().display())).unwrap().next().unwrap().unwrap();
    std::fs::remove_file(&glb).unwrap();
    let e = err_of(load_scene(&r2.scene_instance, None).map(|s| s.objects.len()));
    assert!(e.contains("render_asset") && e.contains(".object_config.json"), "{e}");
    drop(dir);
    // No dataset config anywhere above the file.
    let lone = tempfile::tempdir().unwrap();
    let p = lone.path().join("a.scene_instance.json");
    std::fs::write(&p, "{}").unwrap();
    let e = err_of(load_scene(&p, None).map(|s| s.objects.len()));
    assert!(e.contains("scene_dataset_config"), "{e}");
}

#[test]
fn mistyped_config_field_names_file_and_field() {
    let (dir, r) = gen(35, 1);
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(&r.scene_instance).unwrap()).unwrap();
    let t = v["object_instances"][0]["template_name"].as_str().unwrap();
    let cfg = dir.path().join("objects").join(&t[..1]).join(format!("{t}.object_config.json"));
    std::fs::write(&cfg, format!(r#"{{"render_asset": "{t}.glb", "up": "y"}}"#)).unwrap();
    let e = err_of(load_scene(&r.scene_instance, None).map(|s| s.objects.len()));
    assert!(e.contains(&cfg.display().to_string()) && e.contains("`up`") && e.contains("3 finite numbers"), "{e}");
    std::fs::write(&cfg, format!(r#"{{"render_asset": "{t}.glb", "scale": [1, 0, 1]}}"#)).unwrap();
    let e = err_of(load_scene(&r.scene_instance, None).map(|s| s.objects.len()));
    assert!(e.contains("`scale`") && e.contains("non-zero"), "{e}");
}

#[test]
fn obj_with_mtl_loads_and_bad_obj_is_named() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("m.mtl"), "newmtl red\nKd 0.8 0.1 0.1\n").unwrap();
    std::fs::write(
        dir.path().join("quad.obj"),
        "mtllib m.mtl\no quad\nv 0 0 0\nv 2 0 0\nv 2 0 -3\nv 0 0 -3\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl red\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    let s = load_scene(&dir.path().join("quad.obj"), None).unwrap();
    assert_eq!(s.triangle_count(), 2);
    let b = s.bounds();
    assert_eq!((b.min.to_array(), b.max.to_array()), ([0.0, 0.0, -3.0], [2.0, 0.0, 0.0]));
    assert_eq!(s.materials[s.meshes[0].material].base_color, [0.8, 0.1, 0.1, 1.0]);
    // Counter-clockwise seen from above: normals point up.
    assert!(s.meshes[0].normals.iter().all(|n| n.y > 0.99));
    std::fs::write(dir.path().join("bad.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    let e = err_of(load_scene(&dir.path().join("bad.obj"), None).map(|s| s.triangle_count()));
    assert!(e.contains("bad.obj"), "{e}");
}

#[test]
fn gltf_with_external_buffer_and_texture_loads() {
    // A .gltf whose buffer and PNG texture are separate files (the loader resolves them next to it).
    let dir = tempfile::tempdir().unwrap();
    let pos: Vec<f32> = vec![0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0];
    let uv: Vec<f32> = vec![0.0, 0.0, 1.0, 0.0, 0.0, 1.0];
    let mut bin: Vec<u8> = pos.iter().chain(&uv).flat_map(|f| f.to_le_bytes()).collect();
    bin.extend([0u16, 1, 2, 0].iter().flat_map(|i| i.to_le_bytes()));
    std::fs::write(dir.path().join("tri data.bin"), &bin).unwrap();
    let mut png = Vec::new();
    image::RgbImage::from_pixel(2, 2, image::Rgb([10, 200, 30]))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    std::fs::write(dir.path().join("tex.png"), &png).unwrap();
    let j = json!({
        "asset": {"version": "2.0"},
        "scene": 0, "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0, "translation": [5.0, 0.0, 0.0]}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "indices": 2, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "baseColorFactor": [1.0, 0.5, 1.0, 1.0]}}],
        "textures": [{"source": 0}], "images": [{"uri": "tex.png"}],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0.0, 0.0, -1.0], "max": [1.0, 0.0, 0.0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": 3, "type": "SCALAR"}
        ],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 24}, {"buffer": 0, "byteOffset": 60, "byteLength": 6}],
        "buffers": [{"uri": "tri%20data.bin", "byteLength": 68}]
    });
    std::fs::write(dir.path().join("tri.gltf"), serde_json::to_vec(&j).unwrap()).unwrap();
    let a = load_asset(&dir.path().join("tri.gltf")).unwrap();
    assert_eq!(a.triangle_count(), 1);
    assert_eq!(a.bounds().min.x, 5.0);
    let t = &a.textures[a.materials[a.meshes[0].material].base_color_texture.unwrap()];
    assert_eq!((t.width, &t.rgba8[..4]), (2, &[10u8, 200, 30, 255][..]));
    assert_eq!(a.materials[0].base_color, [1.0, 0.5, 1.0, 1.0]);
    // Remove the texture: the material falls back to its colour with a warning naming the image.
    std::fs::remove_file(dir.path().join("tex.png")).unwrap();
    let a = load_asset(&dir.path().join("tri.gltf")).unwrap();
    assert!(a.textures.is_empty() && a.warnings.iter().any(|w| w.contains("images[0]")), "{:?}", a.warnings);
}

#[test]
fn objects_csv_columns_are_read_by_header_name() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("objects.csv");
    std::fs::write(&p, "super_category,main_category,isArticulatable,name,id\nfurniture,chair,False,\"Chair: red, with arms\",abc123\n").unwrap();
    let rows = modnav_scene::habitat::semantics::read_objects_csv(&p).unwrap();
    assert_eq!(rows["abc123"].main_category, "chair");
    assert_eq!(rows["abc123"].name, "Chair: red, with arms");
    std::fs::write(&p, "name,main_category\nx,y\n").unwrap();
    let e = err_of(modnav_scene::habitat::semantics::read_objects_csv(&p));
    assert!(e.contains("objects.csv") && e.contains("`id`"), "{e}");
}
