//! Helpers shared by the scene integration tests: paths, external tools, an independent GLB reader.
#![allow(dead_code)]

use glam::{Mat4, Quat, Vec3};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").canonicalize().unwrap()
}

/// The repository's `assets/fixtures/` (habitat-sim's test assets, habitat-challenge's val_mini).
pub fn fixtures() -> PathBuf {
    modnav_testkit::assets().join("fixtures")
}

/// A GLB split into its JSON and BIN chunk, read without the code under test.
pub struct RawGlb {
    pub json: Value,
    pub bin: Vec<u8>,
}

pub fn read_glb(path: &Path) -> RawGlb {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[0..4], b"glTF");
    let jl = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let json: Value = serde_json::from_slice(&b[20..20 + jl]).unwrap();
    let bin = if b.len() > 20 + jl + 8 { b[20 + jl + 8..].to_vec() } else { Vec::new() };
    RawGlb { json, bin }
}

fn f(v: &Value) -> f32 {
    v.as_f64().unwrap() as f32
}

/// A node's local matrix from its `matrix` or TRS (glTF quaternions are [x,y,z,w]).
pub fn node_matrix(n: &Value) -> Mat4 {
    if let Some(m) = n.get("matrix") {
        let a: Vec<f32> = m.as_array().unwrap().iter().map(f).collect();
        return Mat4::from_cols_array(&a.try_into().unwrap());
    }
    let t = n.get("translation").map(|t| Vec3::new(f(&t[0]), f(&t[1]), f(&t[2]))).unwrap_or(Vec3::ZERO);
    let r =
        n.get("rotation").map(|r| Quat::from_xyzw(f(&r[0]), f(&r[1]), f(&r[2]), f(&r[3]))).unwrap_or(Quat::IDENTITY);
    let s = n.get("scale").map(|s| Vec3::new(f(&s[0]), f(&s[1]), f(&s[2]))).unwrap_or(Vec3::ONE);
    Mat4::from_scale_rotation_translation(s, r, t)
}

/// (mesh index, world matrix) for every mesh node reachable from the default scene.
pub fn mesh_nodes(j: &Value) -> Vec<(usize, Mat4)> {
    let mut out = Vec::new();
    let scene = j["scene"].as_u64().unwrap_or(0) as usize;
    let mut stack: Vec<(usize, Mat4)> = j["scenes"][scene]["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .map(|n| (n.as_u64().unwrap() as usize, Mat4::IDENTITY))
        .collect();
    while let Some((i, parent)) = stack.pop() {
        let n = &j["nodes"][i];
        let m = parent * node_matrix(n);
        if let Some(mesh) = n.get("mesh") {
            out.push((mesh.as_u64().unwrap() as usize, m));
        }
        for c in n.get("children").and_then(|c| c.as_array()).into_iter().flatten() {
            stack.push((c.as_u64().unwrap() as usize, m));
        }
    }
    out
}

/// Float32 VEC3 positions of an accessor, read directly from the BIN chunk.
pub fn positions(g: &RawGlb, accessor: usize) -> Vec<Vec3> {
    let a = &g.json["accessors"][accessor];
    assert_eq!(a["componentType"], 5126, "fixture positions are float");
    let v = &g.json["bufferViews"][a["bufferView"].as_u64().unwrap() as usize];
    let off = v["byteOffset"].as_u64().unwrap_or(0) as usize + a["byteOffset"].as_u64().unwrap_or(0) as usize;
    let stride = v["byteStride"].as_u64().unwrap_or(12) as usize;
    (0..a["count"].as_u64().unwrap() as usize)
        .map(|i| {
            let p = off + i * stride;
            let r = |k: usize| f32::from_le_bytes(g.bin[p + 4 * k..p + 4 * k + 4].try_into().unwrap());
            Vec3::new(r(0), r(1), r(2))
        })
        .collect()
}

/// Expected triangle count and world-space vertex AABB of a GLB, computed from its raw JSON and bytes.
pub fn expected_glb(path: &Path) -> (usize, Vec3, Vec3) {
    let g = read_glb(path);
    let mut tris = 0;
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for (mesh, m) in mesh_nodes(&g.json) {
        for p in g.json["meshes"][mesh]["primitives"].as_array().unwrap() {
            let mode = p.get("mode").and_then(|m| m.as_u64()).unwrap_or(4);
            assert_eq!(mode, 4);
            let pos = p["attributes"]["POSITION"].as_u64().unwrap() as usize;
            let n = match p.get("indices") {
                Some(i) => g.json["accessors"][i.as_u64().unwrap() as usize]["count"].as_u64().unwrap() as usize,
                None => g.json["accessors"][pos]["count"].as_u64().unwrap() as usize,
            };
            tris += n / 3;
            for v in positions(&g, pos) {
                let w = m.transform_point3(v);
                lo = lo.min(w);
                hi = hi.max(w);
            }
        }
    }
    (tris, lo, hi)
}

pub fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

/// Assembles a GLB container (independently of the code under test).
pub fn make_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut js = serde_json::to_vec(json).unwrap();
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + js.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(js.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&js);
    out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
    out.extend_from_slice(b"BIN\0");
    out.extend_from_slice(&bin);
    out
}

/// Generates the synthetic scene `seed` into a fresh temp dir.
pub fn gen(seed: u64, floors: u32) -> (tempfile::TempDir, modnav_scene::synth::GenReport) {
    let dir = tempfile::tempdir().unwrap();
    let r = modnav_scene::synth::generate(
        &modnav_scene::synth::GenOptions { seed, rooms: 4, floors, detail: 1 },
        dir.path(),
    )
    .unwrap();
    (dir, r)
}
