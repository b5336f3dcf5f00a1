//! glTF 2.0 / GLB loading, including what gltfpack (HSSD's packer) writes:
//! `EXT_meshopt_compression` (decoded with the `meshopt` crate), `KHR_mesh_quantization`
//! (integer and normalized accessors, dequantized), `KHR_texture_transform` (applied to UVs) and
//! `KHR_texture_basisu` (KTX2 textures, see [`texture`]).
//!
//! A file that *requires* any other extension fails with an error naming the extension and the
//! file; extensions that are only *used* are ignored with a warning.

pub mod accessor;
pub mod meshopt;
pub mod texture;

use crate::error::{read_file, Result, SceneError};
use crate::model::{compute_normals, Asset, Material, Mesh, Texture};
use glam::{Mat3, Mat4, Vec2, Vec3};
use modnav_core::InputError;
use std::collections::HashMap;
use std::path::Path;

/// Required extensions this loader decodes.
pub const SUPPORTED_REQUIRED: &[&str] = &[
    "EXT_meshopt_compression",
    "KHR_mesh_quantization",
    "KHR_texture_basisu",
    "KHR_texture_transform",
    "KHR_materials_emissive_strength",
];

/// Loads a `.glb` or `.gltf` file.
pub fn load_gltf(path: &Path) -> Result<Asset> {
    let bytes = read_file(path)?;
    load_gltf_bytes(&bytes, path)
}

/// A GLB's JSON chunk and optional BIN chunk.
type GlbChunks<'a> = (std::borrow::Cow<'a, [u8]>, Option<Vec<u8>>);

fn split_glb<'a>(bytes: &'a [u8], file: &Path) -> Result<GlbChunks<'a>> {
    if bytes.starts_with(b"glTF") {
        let glb = gltf::binary::Glb::from_slice(bytes)
            .map_err(|e| InputError::new(file, "GLB header/chunks", "a well-formed GLB container").found(e))?;
        Ok((glb.json, glb.bin.map(|b| b.into_owned())))
    } else {
        Ok((std::borrow::Cow::Borrowed(bytes), None))
    }
}

/// Loads glTF/GLB bytes; `file` names the source in errors and resolves relative URIs.
pub fn load_gltf_bytes(bytes: &[u8], file: &Path) -> Result<Asset> {
    let (json, blob) = split_glb(bytes, file)?;
    let mut root = gltf::json::Root::from_slice(&json)
        .map_err(|e| InputError::new(file, "glTF JSON", "valid glTF 2.0 JSON").found(e))?;
    let mut warnings = Vec::new();
    for ext in &root.extensions_required {
        if !SUPPORTED_REQUIRED.contains(&ext.as_str()) {
            return Err(InputError::new(
                file,
                "extensionsRequired",
                format!("only extensions modnav decodes ({})", SUPPORTED_REQUIRED.join(", ")),
            )
            .found(format!("required extension {ext}, which modnav does not decode"))
            .into());
        }
    }
    for ext in &root.extensions_used {
        if !SUPPORTED_REQUIRED.contains(&ext.as_str()) && !root.extensions_required.contains(ext) {
            warnings.push(format!("{}: optional glTF extension {ext} is ignored", file.display()));
        }
    }
    root.extensions_required.clear();
    root.extensions_used.clear();
    // gltf-json 1.4's validation indexes `accessors` with each POSITION index before checking it
    // (mesh.rs `primitive_validate_hook`), so out-of-range ones are rejected here first.
    for (mi, mesh) in root.meshes.iter().enumerate() {
        for (pi, prim) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &prim.attributes {
                if index.value() >= root.accessors.len() {
                    let name = match semantic {
                        gltf::json::validation::Checked::Valid(s) => s.to_string(),
                        gltf::json::validation::Checked::Invalid => "?".to_string(),
                    };
                    return Err(InputError::new(
                        file,
                        format!("meshes[{mi}].primitives[{pi}].attributes.{name}"),
                        format!("an accessor index < {}", root.accessors.len()),
                    )
                    .found(index.value())
                    .into());
                }
            }
        }
    }
    let doc = gltf::Document::from_json(root).map_err(|e| {
        let msg = match &e {
            gltf::Error::Validation(errs) => {
                errs.iter().take(3).map(|(p, err)| format!("{p}: {err}")).collect::<Vec<_>>().join("; ")
            }
            other => other.to_string(),
        };
        InputError::new(file, "glTF document", "a valid glTF 2.0 document").found(msg)
    })?;
    let base = file.parent().unwrap_or(Path::new("."));
    let mut buffers = load_buffers(&doc, blob, base, file)?;
    meshopt::decode_views(doc.as_json(), &mut buffers, file)?;

    let mut asset = Asset { warnings, ..Default::default() };
    let (materials, textures, tex_warnings) = load_materials(&doc, &buffers, base, file)?;
    asset.materials = materials;
    asset.textures = textures;
    asset.warnings.extend(tex_warnings);
    let default_material = asset.materials.len();
    asset.materials.push(Material::default());

    let scene = doc.default_scene().or_else(|| doc.scenes().next());
    let roots: Vec<gltf::Node> = match &scene {
        Some(s) => s.nodes().collect(),
        None => doc.nodes().filter(|n| !doc.nodes().any(|p| p.children().any(|c| c.index() == n.index()))).collect(),
    };
    let transforms: Vec<_> = doc.materials().map(|m| uv_transform(&m)).collect();
    let mut stack: Vec<(gltf::Node, Mat4, usize)> = roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 64 {
            return Err(InputError::new(
                file,
                format!("nodes[{}]", node.index()),
                "a node hierarchy at most 64 deep (no cycles)",
            )
            .into());
        }
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        if !local.is_finite() {
            return Err(InputError::new(file, node_field(&node), "a finite node transform")
                .found(format!("{:?}", local.to_cols_array()))
                .into());
        }
        let world = parent * local;
        if let Some(mesh) = node.mesh() {
            for prim in mesh.primitives() {
                let Some(m) = read_primitive(&prim, &buffers, file, &node, &mut asset.warnings)? else {
                    continue;
                };
                let material = prim.material().index().unwrap_or(default_material);
                let mut m = m;
                if let Some(t) = prim.material().index().and_then(|i| transforms[i]) {
                    for uv in &mut m.uvs {
                        *uv = t.transform_point2(*uv);
                    }
                }
                m.material = material;
                m.name = node.name().or(mesh.name()).unwrap_or("").to_string();
                asset.meshes.push(crate::model::transform_mesh(&m, &world, 0));
            }
        }
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child, world, depth + 1));
        }
    }
    Ok(asset)
}

fn node_field(node: &gltf::Node) -> String {
    match node.name() {
        Some(n) => format!("nodes[{}] (\"{n}\")", node.index()),
        None => format!("nodes[{}]", node.index()),
    }
}

/// KHR_texture_transform of a material's base colour texture as a 3×3 UV matrix.
fn uv_transform(m: &gltf::Material) -> Option<Mat3> {
    let info = m.pbr_metallic_roughness().base_color_texture()?;
    let t = info.texture_transform()?;
    let (o, r, s) = (t.offset(), t.rotation(), t.scale());
    let translation = Mat3::from_cols(Vec3::X, Vec3::Y, Vec3::new(o[0], o[1], 1.0));
    let (sin, cos) = r.sin_cos();
    // glTF's rotation matrix (row-major [cos sin 0; -sin cos 0; 0 0 1]) as columns.
    let rotation = Mat3::from_cols(Vec3::new(cos, -sin, 0.0), Vec3::new(sin, cos, 0.0), Vec3::Z);
    let scale = Mat3::from_diagonal(Vec3::new(s[0], s[1], 1.0));
    Some(translation * rotation * scale)
}

fn read_primitive(
    prim: &gltf::Primitive,
    buffers: &[Vec<u8>],
    file: &Path,
    node: &gltf::Node,
    warnings: &mut Vec<String>,
) -> Result<Option<Mesh>> {
    use gltf::mesh::Mode;
    let mode = prim.mode();
    if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
        warnings.push(format!(
            "{}: {} primitive {} skipped: {mode:?} is not triangles",
            file.display(),
            node_field(node),
            prim.index()
        ));
        return Ok(None);
    }
    let Some(pos) = prim.get(&gltf::Semantic::Positions) else {
        warnings.push(format!(
            "{}: {} primitive {} has no POSITION; skipped",
            file.display(),
            node_field(node),
            prim.index()
        ));
        return Ok(None);
    };
    let (p, n) = accessor::read_f32(&pos, buffers, file)?;
    if n != 3 {
        return Err(InputError::new(file, format!("accessors[{}]", pos.index()), "VEC3 positions").into());
    }
    let positions: Vec<Vec3> = p.chunks_exact(3).map(Vec3::from_slice).collect();
    let count = positions.len();
    let flat: Vec<u32> = match prim.indices() {
        Some(acc) => accessor::read_indices(&acc, buffers, file)?,
        None => (0..count as u32).collect(),
    };
    if let Some(bad) = flat.iter().find(|&&i| i as usize >= count) {
        return Err(InputError::new(
            file,
            format!("{} primitive {} indices", node_field(node), prim.index()),
            format!("indices < {count} vertices"),
        )
        .found(bad)
        .into());
    }
    let triangles: Vec<[u32; 3]> = match mode {
        Mode::Triangles => flat.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect(),
        Mode::TriangleStrip => (2..flat.len())
            .map(|i| if i % 2 == 0 { [flat[i - 2], flat[i - 1], flat[i]] } else { [flat[i - 1], flat[i - 2], flat[i]] })
            .collect(),
        _ => (2..flat.len()).map(|i| [flat[0], flat[i - 1], flat[i]]).collect(),
    };
    let normals = match prim.get(&gltf::Semantic::Normals) {
        Some(acc) => {
            let (v, w) = accessor::read_f32(&acc, buffers, file)?;
            if w != 3 || v.len() != count * 3 {
                return Err(InputError::new(
                    file,
                    format!("accessors[{}]", acc.index()),
                    "VEC3 normals, one per vertex",
                )
                .into());
            }
            v.chunks_exact(3).map(|c| Vec3::from_slice(c).normalize_or(Vec3::Y)).collect()
        }
        None => compute_normals(&positions, &triangles),
    };
    let uvs = match prim.get(&gltf::Semantic::TexCoords(0)) {
        Some(acc) => {
            let (v, w) = accessor::read_f32(&acc, buffers, file)?;
            if w != 2 || v.len() != count * 2 {
                return Err(InputError::new(
                    file,
                    format!("accessors[{}]", acc.index()),
                    "VEC2 texture coordinates, one per vertex",
                )
                .into());
            }
            v.chunks_exact(2).map(Vec2::from_slice).collect()
        }
        None => vec![Vec2::ZERO; count],
    };
    Ok(Some(Mesh { name: String::new(), positions, normals, uvs, triangles, material: 0 }))
}

fn load_uri(uri: &str, base: &Path, file: &Path, field: &str) -> Result<Vec<u8>> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, data) =
            rest.split_once(";base64,").ok_or_else(|| InputError::new(file, field, "a base64 data: URI"))?;
        return base64_decode(data).ok_or_else(|| InputError::new(file, field, "valid base64 data").into());
    }
    if uri.contains("://") {
        return Err(InputError::new(file, field, "a relative file URI or a data: URI").found(uri).into());
    }
    let rel = percent_decode(uri);
    let path = base.join(&rel);
    std::fs::read(&path).map_err(|e| {
        SceneError::Input(InputError::new(file, field, format!("a readable file {}", path.display())).found(e))
    })
}

fn load_buffers(doc: &gltf::Document, mut blob: Option<Vec<u8>>, base: &Path, file: &Path) -> Result<Vec<Vec<u8>>> {
    let mut out = Vec::new();
    for buf in doc.buffers() {
        let field = format!("buffers[{}]", buf.index());
        let fallback = doc.as_json().buffers[buf.index()]
            .extensions
            .as_ref()
            .is_some_and(|e| e.others.contains_key("EXT_meshopt_compression"));
        let data = match buf.source() {
            gltf::buffer::Source::Uri(uri) => load_uri(uri, base, file, &field)?,
            gltf::buffer::Source::Bin if fallback => vec![0u8; buf.length()],
            gltf::buffer::Source::Bin => blob.take().ok_or_else(|| InputError::new(file, &field, "a GLB BIN chunk"))?,
        };
        if data.len() < buf.length() {
            return Err(InputError::new(file, field, format!("{} bytes", buf.length()))
                .found(format!("{} bytes", data.len()))
                .into());
        }
        out.push(data);
    }
    Ok(out)
}

type Materials = (Vec<Material>, Vec<Texture>, Vec<String>);

fn load_materials(doc: &gltf::Document, buffers: &[Vec<u8>], base: &Path, file: &Path) -> Result<Materials> {
    let mut textures = Vec::new();
    let mut warnings = Vec::new();
    let mut by_image: HashMap<usize, Option<usize>> = HashMap::new();
    let mut materials = Vec::new();
    for m in doc.materials() {
        let pbr = m.pbr_metallic_roughness();
        let mut mat = Material {
            name: m.name().unwrap_or("").to_string(),
            base_color: pbr.base_color_factor(),
            base_color_texture: None,
            double_sided: m.double_sided(),
        };
        if let Some(info) = pbr.base_color_texture() {
            let tex = info.texture();
            let image_index = match tex.source() {
                Some(img) => Some(img.index()),
                None => tex
                    .extension_value("KHR_texture_basisu")
                    .and_then(|v| v.get("source"))
                    .and_then(|v| v.as_u64())
                    .map(|v| v as usize),
            };
            if let Some(ii) = image_index {
                let slot = match by_image.get(&ii) {
                    Some(s) => *s,
                    None => {
                        let s = match load_image(doc, ii, buffers, base, file) {
                            Ok(t) => {
                                textures.push(t);
                                Some(textures.len() - 1)
                            }
                            Err(msg) => {
                                warnings.push(format!("{}: images[{ii}] not decoded ({msg}); material \"{}\" falls back to its base colour", file.display(), mat.name));
                                None
                            }
                        };
                        by_image.insert(ii, s);
                        s
                    }
                };
                mat.base_color_texture = slot;
            }
        }
        materials.push(mat);
    }
    for w in &warnings {
        tracing::warn!("{w}");
    }
    Ok((materials, textures, warnings))
}

fn load_image(
    doc: &gltf::Document,
    index: usize,
    buffers: &[Vec<u8>],
    base: &Path,
    file: &Path,
) -> std::result::Result<Texture, String> {
    let img = doc.images().nth(index).ok_or_else(|| format!("no image {index}"))?;
    let field = format!("images[{index}]");
    let bytes = match img.source() {
        gltf::image::Source::View { view, .. } => {
            let data = &buffers[view.buffer().index()];
            data.get(view.offset()..view.offset() + view.length()).ok_or("bufferView outside its buffer")?.to_vec()
        }
        gltf::image::Source::Uri { uri, .. } => load_uri(uri, base, file, &field).map_err(|e| e.to_string())?,
    };
    let name = img.name().map(str::to_string).unwrap_or_else(|| format!("{}#{field}", file.display()));
    texture::decode(&bytes, &name).map_err(|e| e.to_string())
}

fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' && i + 2 < b.len() {
            if let Ok(v) = u8::from_str_radix(&s[i + 1..i + 3], 16) {
                out.push(v);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Decodes standard base64 (with or without padding); `None` on any other character.
pub fn base64_decode(s: &str) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(s.len() * 3 / 4);
    let mut acc = 0u32;
    let mut bits = 0;
    for c in s.bytes().filter(|c| !c.is_ascii_whitespace()) {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' | b'-' => 62,
            b'/' | b'_' => 63,
            b'=' => break,
            _ => return None,
        } as u32;
        acc = (acc << 6) | v;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_and_percent_decoding() {
        assert_eq!(base64_decode("aGVsbG8=").unwrap(), b"hello");
        assert_eq!(base64_decode("aGk").unwrap(), b"hi");
        assert!(base64_decode("a*b").is_none());
        assert_eq!(percent_decode("a%20b.bin"), "a b.bin");
        assert_eq!(percent_decode("100%"), "100%");
    }
}
