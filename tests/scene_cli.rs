//! End-to-end: the `modnav` binary generates a dataset and describes it as JSON.

mod common;

use common::modnav;
use serde_json::Value;

#[test]
fn scene_gen_then_info_json() {
    let dir = tempfile::tempdir().unwrap();
    let st = modnav().args(["scene", "gen", "--seed", "5", "--floors", "2", "--out"]).arg(dir.path()).output().unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    let si = dir.path().join("scenes/synth_5.scene_instance.json");
    let out = modnav().args(["scene", "info", "--json"]).arg(&si).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    let objects = v["objects"].as_array().unwrap();
    assert!(v["triangles"].as_u64().unwrap() > 1000 && v["vertices"].as_u64().unwrap() > 1000);
    let (min, max) = (&v["bounds"]["min"], &v["bounds"]["max"]);
    assert!(max[1].as_f64().unwrap() > 5.0 && min[1].as_f64().unwrap() < 0.0);
    // Every object id from the scene instance's order, with template, category and name.
    let raw: Value = serde_json::from_slice(&std::fs::read(&si).unwrap()).unwrap();
    let instances = raw["object_instances"].as_array().unwrap();
    assert_eq!(objects.len(), instances.len());
    for (i, (o, inst)) in objects.iter().zip(instances).enumerate() {
        assert_eq!(o["id"], i + 1);
        assert_eq!(o["template"], inst["template_name"]);
        for k in ["category", "name", "semantic_id", "aabb_min", "aabb_max"] {
            assert!(!o[k].is_null(), "{k}");
        }
        let t = inst["translation"].as_array().unwrap();
        // asset_local with the asset standing on y = 0: the box's bottom is at the translation's height.
        assert!((o["aabb_min"][1].as_f64().unwrap() - t[1].as_f64().unwrap()).abs() < 1e-3);
    }
}

#[test]
fn scene_info_on_a_plain_glb_and_a_bad_file() {
    let glb = modnav_testkit::fixture("habitat-sim/objects/chair.glb");
    let out = modnav().args(["scene", "info", "--json"]).arg(&glb).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["triangles"], 1008);
    assert_eq!(v["objects"].as_array().unwrap().len(), 0);
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("broken.glb");
    std::fs::write(&bad, b"glTF\x02\x00\x00\x00").unwrap();
    let out = modnav().args(["scene", "info"]).arg(&bad).output().unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("broken.glb") && err.contains("expected"), "{err}");
}

#[test]
fn render_writes_images_and_numpy_arrays() {
    if modnav_testkit::available("a wgpu adapter", modnav_render::Renderer::from_env()).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let st = modnav().args(["scene", "gen", "--seed", "2", "--out"]).arg(dir.path()).output().unwrap();
    assert!(st.status.success());
    let si = dir.path().join("scenes/synth_2.scene_instance.json");
    let out = dir.path().join("frame");
    let st = modnav()
        .args(["render"])
        .arg(&si)
        .args([
            "--position",
            "2,1.2,2",
            "--rotation",
            "0,0.3826834,0,0.9238795",
            "--width",
            "64",
            "--height",
            "48",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(st.status.success(), "{}", String::from_utf8_lossy(&st.stderr));
    for f in ["rgb.png", "depth.png", "semantic.png"] {
        let img = image::open(out.join(f)).unwrap();
        assert_eq!((img.width(), img.height()), (64, 48), "{f}");
    }
    // depth.npy: NumPy 1.0 header, then 64×48 little-endian float32 metres.
    let npy = std::fs::read(out.join("depth.npy")).unwrap();
    assert_eq!(&npy[..8], b"\x93NUMPY\x01\x00");
    let hl = u16::from_le_bytes([npy[8], npy[9]]) as usize;
    let header = std::str::from_utf8(&npy[10..10 + hl]).unwrap();
    assert!(header.contains("'descr': '<f4'") && header.contains("(48, 64)"), "{header}");
    assert_eq!((10 + hl) % 64, 0);
    let body = &npy[10 + hl..];
    assert_eq!(body.len(), 64 * 48 * 4);
    let d: Vec<f32> = body.chunks(4).map(|b| f32::from_le_bytes(b.try_into().unwrap())).collect();
    assert!(d.iter().all(|v| v.is_finite() && *v >= 0.0 && *v < 30.0) && d.iter().any(|v| *v > 0.5));
    let sem = std::fs::read(out.join("semantic.npy")).unwrap();
    assert!(std::str::from_utf8(&sem[10..10 + hl]).unwrap().contains("'<u4'"));
}

/// A 20 m × 20 m floor slab (top at y = 0) as OBJ, faces counter-clockwise seen from outside.
fn floor_obj(dir: &std::path::Path) -> std::path::PathBuf {
    let (a, b, y0, y1) = (-10.0, 10.0, -0.1, 0.0);
    let v = [[a, y0, a], [b, y0, a], [b, y0, b], [a, y0, b], [a, y1, a], [b, y1, a], [b, y1, b], [a, y1, b]];
    let mut s = String::new();
    for p in v {
        s += &format!("v {} {} {}\n", p[0], p[1], p[2]);
    }
    // top (+y), bottom, four sides; 1-based.
    for f in [[5, 8, 7, 6], [1, 2, 3, 4], [1, 5, 6, 2], [2, 6, 7, 3], [3, 7, 8, 4], [4, 8, 5, 1]] {
        s += &format!("f {} {} {}\nf {} {} {}\n", f[0], f[1], f[2], f[0], f[2], f[3]);
    }
    let p = dir.join("floor.obj");
    std::fs::write(&p, s).unwrap();
    p
}

#[test]
fn nav_query_takes_negative_coordinates_as_values() {
    let dir = tempfile::tempdir().unwrap();
    let obj = floor_obj(dir.path());
    let cache = dir.path().join("cache");
    for from in [vec!["--from", "-8,0,-8"], vec!["--from=-8,0,-8"]] {
        let out = modnav()
            .args(["nav", "query"])
            .arg(&obj)
            .args(&from)
            .args(["--to", "8,0,8", "--json", "--cache"])
            .arg(&cache)
            .output()
            .unwrap();
        assert!(out.status.success(), "{from:?}: {}", String::from_utf8_lossy(&out.stderr));
        let v: Value = serde_json::from_slice(&out.stdout).unwrap();
        // Open floor: the geodesic is the straight line, 16·√2 m.
        let want = 16.0 * std::f64::consts::SQRT_2;
        let got = v["geodesic_distance"].as_f64().unwrap();
        assert!((got - want).abs() < 0.01 * want, "{got} vs {want}");
        assert!((v["snapped_from"][0].as_f64().unwrap() + 8.0).abs() < 0.05, "{v}");
    }
}

#[test]
fn an_invalid_backend_is_an_error_naming_the_accepted_values() {
    let dir = tempfile::tempdir().unwrap();
    let obj = floor_obj(dir.path());
    let out = modnav()
        .env("MODNAV_BACKEND", "metal")
        .args(["render"])
        .arg(&obj)
        .args(["--position", "0,1,0", "--rotation", "0,0,0,1", "--out"])
        .arg(dir.path().join("frame"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("MODNAV_BACKEND") && err.contains("metal") && err.contains("vulkan") && err.contains("gl"),
        "{err}"
    );
    assert!(!dir.path().join("frame").exists(), "nothing written on error");
}

#[test]
fn the_binary_needs_no_environment_script_for_mesa() {
    if modnav_testkit::available("a wgpu adapter", modnav_render::Renderer::from_env()).is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let obj = floor_obj(dir.path());
    for backend in ["gl", "vulkan", "auto"] {
        let out = modnav()
            .env_remove("XDG_RUNTIME_DIR")
            .env("MODNAV_BACKEND", backend)
            .args(["render"])
            .arg(&obj)
            .args(["--position", "0,1,0", "--rotation", "0,0,0,1", "--width", "32", "--height", "24", "--out"])
            .arg(dir.path().join(backend))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{backend}: {err}");
        assert!(!err.contains("XDG_RUNTIME_DIR"), "{backend}: Mesa complained: {err}");
    }
}
