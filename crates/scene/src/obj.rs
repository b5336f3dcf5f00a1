//! Wavefront OBJ loading through `tobj`, with its MTL materials when present.
//! MTL `Kd` is taken as a linear colour factor (as Blender and most converters do).

use crate::error::{Result, SceneError};
use crate::model::{compute_normals, Asset, Material, Mesh};
use glam::{Vec2, Vec3};
use modnav_core::InputError;
use std::path::Path;

/// Loads an `.obj` file (triangulated; MTL diffuse colour and texture when present).
pub fn load_obj(path: &Path) -> Result<Asset> {
    let opts = tobj::LoadOptions { triangulate: true, single_index: true, ignore_points: true, ignore_lines: true };
    let (models, mtl) = tobj::load_obj(path, &opts).map_err(|e| match e {
        tobj::LoadError::OpenFileFailed => SceneError::Io {
            path: path.into(),
            source: std::io::Error::new(std::io::ErrorKind::NotFound, "cannot open"),
        },
        other => InputError::new(path, "OBJ", "a valid Wavefront OBJ file").found(other).into(),
    })?;
    let mut asset = Asset::default();
    let base = path.parent().unwrap_or(Path::new("."));
    match mtl {
        Ok(mats) => {
            for m in mats {
                let d = m.diffuse.unwrap_or([0.8, 0.8, 0.8]);
                let mut mat = Material {
                    name: m.name.clone(),
                    base_color: [d[0], d[1], d[2], m.dissolve.unwrap_or(1.0)],
                    base_color_texture: None,
                    double_sided: false,
                };
                if let Some(tex) = m.diffuse_texture.as_deref() {
                    let p = base.join(tex);
                    match std::fs::read(&p).map_err(|e| e.to_string()).and_then(|b| {
                        crate::gltf::texture::decode(&b, &p.display().to_string()).map_err(|e| e.to_string())
                    }) {
                        Ok(t) => {
                            asset.textures.push(t);
                            mat.base_color_texture = Some(asset.textures.len() - 1);
                            mat.base_color = [1.0, 1.0, 1.0, mat.base_color[3]];
                        }
                        Err(e) => asset.warnings.push(format!(
                            "{}: texture {} of material {} not loaded ({e}); using its colour",
                            path.display(),
                            p.display(),
                            m.name
                        )),
                    }
                }
                asset.materials.push(mat);
            }
        }
        Err(e) => {
            if !matches!(e, tobj::LoadError::GenericFailure) {
                asset.warnings.push(format!("{}: MTL not loaded ({e}); default material used", path.display()));
            }
        }
    }
    let default_material = asset.materials.len();
    asset.materials.push(Material::default());
    for (mi, model) in models.into_iter().enumerate() {
        let m = model.mesh;
        if m.positions.iter().any(|v| !v.is_finite()) {
            return Err(InputError::new(
                path,
                format!("object {} (\"{}\") vertices", mi, model.name),
                "finite coordinates",
            )
            .into());
        }
        let positions: Vec<Vec3> = m.positions.chunks_exact(3).map(Vec3::from_slice).collect();
        let triangles: Vec<[u32; 3]> = m.indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        if let Some(bad) = m.indices.iter().find(|&&i| i as usize >= positions.len()) {
            return Err(InputError::new(
                path,
                format!("object \"{}\" faces", model.name),
                format!("vertex indices < {}", positions.len()),
            )
            .found(bad)
            .into());
        }
        let normals = if m.normals.len() == m.positions.len() {
            m.normals.chunks_exact(3).map(|c| Vec3::from_slice(c).normalize_or(Vec3::Y)).collect()
        } else {
            compute_normals(&positions, &triangles)
        };
        let uvs = if m.texcoords.len() / 2 == positions.len() {
            // OBJ's v runs up; glTF's (and ours) runs down.
            m.texcoords.chunks_exact(2).map(|c| Vec2::new(c[0], 1.0 - c[1])).collect()
        } else {
            vec![Vec2::ZERO; positions.len()]
        };
        let material = m.material_id.filter(|&i| i < default_material).unwrap_or(default_material);
        asset.meshes.push(Mesh { name: model.name, positions, normals, uvs, triangles, material });
    }
    Ok(asset)
}
