//! A minimal, deterministic GLB writer: one node, one mesh, one primitive per material,
//! embedded PNG textures. Its output passes the Khronos glTF validator.

use super::geometry::MeshBuilder;
use serde_json::{json, Value};

/// A material for the writer: linear base colour factor and optional embedded PNG.
#[derive(Debug, Clone)]
pub struct GlbMaterial {
    /// Name.
    pub name: String,
    /// Linear RGBA factor.
    pub base_color: [f32; 4],
    /// PNG bytes of the base colour texture.
    pub texture_png: Option<Vec<u8>>,
}

struct Bin {
    data: Vec<u8>,
    views: Vec<Value>,
}

impl Bin {
    fn push(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        while !self.data.len().is_multiple_of(4) {
            self.data.push(0);
        }
        let mut v = json!({"buffer": 0, "byteOffset": self.data.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            v["target"] = json!(t);
        }
        self.data.extend_from_slice(bytes);
        self.views.push(v);
        self.views.len() - 1
    }
}

fn f32_bytes(v: impl IntoIterator<Item = f32>) -> Vec<u8> {
    v.into_iter().flat_map(|f| f.to_le_bytes()).collect()
}

/// Serialises `parts` (mesh, material index) with `materials` into GLB bytes.
pub fn write_glb(name: &str, parts: &[(MeshBuilder, usize)], materials: &[GlbMaterial]) -> Vec<u8> {
    let mut bin = Bin { data: Vec::new(), views: Vec::new() };
    let mut accessors = Vec::new();
    let mut primitives = Vec::new();
    for (mesh, mat) in parts.iter().filter(|(m, _)| !m.indices.is_empty()) {
        let (mut lo, mut hi) = ([f32::INFINITY; 3], [f32::NEG_INFINITY; 3]);
        for p in &mesh.positions {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let n = mesh.positions.len();
        let pv = bin.push(&f32_bytes(mesh.positions.iter().flat_map(|p| p.to_array())), Some(34962));
        accessors
            .push(json!({"bufferView": pv, "componentType": 5126, "count": n, "type": "VEC3", "min": lo, "max": hi}));
        let nv = bin.push(&f32_bytes(mesh.normals.iter().flat_map(|p| p.normalize().to_array())), Some(34962));
        accessors.push(json!({"bufferView": nv, "componentType": 5126, "count": n, "type": "VEC3"}));
        let tv = bin.push(&f32_bytes(mesh.uvs.iter().flat_map(|p| p.to_array())), Some(34962));
        accessors.push(json!({"bufferView": tv, "componentType": 5126, "count": n, "type": "VEC2"}));
        let iv = bin.push(&mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect::<Vec<u8>>(), Some(34963));
        accessors.push(json!({"bufferView": iv, "componentType": 5125, "count": mesh.indices.len(), "type": "SCALAR"}));
        let a = accessors.len();
        primitives.push(json!({"attributes": {"POSITION": a - 4, "NORMAL": a - 3, "TEXCOORD_0": a - 2}, "indices": a - 1, "material": mat, "mode": 4}));
    }
    let mut images = Vec::new();
    let mut textures = Vec::new();
    let mut mats = Vec::new();
    for m in materials {
        let mut pbr = json!({"baseColorFactor": m.base_color, "metallicFactor": 0.0, "roughnessFactor": 0.9});
        if let Some(png) = &m.texture_png {
            let v = bin.push(png, None);
            images.push(json!({"bufferView": v, "mimeType": "image/png", "name": m.name}));
            textures.push(json!({"sampler": 0, "source": images.len() - 1}));
            pbr["baseColorTexture"] = json!({"index": textures.len() - 1});
        }
        mats.push(json!({"name": m.name, "pbrMetallicRoughness": pbr}));
    }
    while !bin.data.len().is_multiple_of(4) {
        bin.data.push(0);
    }
    let mut doc = json!({
        "asset": {"version": "2.0", "generator": "modnav scene gen"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [{"name": name, "mesh": 0}],
        "meshes": [{"name": name, "primitives": primitives}],
        "materials": mats,
        "accessors": accessors,
        "bufferViews": bin.views,
        "buffers": [{"byteLength": bin.data.len()}],
    });
    if !textures.is_empty() {
        doc["images"] = json!(images);
        doc["textures"] = json!(textures);
        doc["samplers"] = json!([{"magFilter": 9729, "minFilter": 9987, "wrapS": 10497, "wrapT": 10497}]);
    }
    let mut js = serde_json::to_vec(&doc).expect("json");
    while !js.len().is_multiple_of(4) {
        js.push(b' ');
    }
    crate::convert::glb_bytes(&js, &bin.data)
}
