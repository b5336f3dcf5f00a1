//! One entry point for every scene format.

use crate::error::Result;
use crate::model::{Asset, Scene};
use modnav_core::InputError;
use std::path::Path;

/// Loads a single asset file (`.glb`, `.gltf`, `.obj`) in its own frame.
pub fn load_asset(path: &Path) -> Result<Asset> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "glb" | "gltf" => crate::gltf::load_gltf(path),
        "obj" => crate::obj::load_obj(path),
        _ => Err(InputError::new(path, "(file name)", "a .glb, .gltf or .obj asset").found(format!(".{ext}")).into()),
    }
}

/// Loads a scene: a `.glb/.gltf/.obj` file (everything is stage), or a `.scene_instance.json`
/// with its dataset config (`dataset`, or found by walking up from the file).
pub fn load_scene(path: &Path, dataset: Option<&Path>) -> Result<Scene> {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    if name.ends_with(".scene_instance.json") {
        return crate::habitat::load_scene_instance(path, dataset);
    }
    let mut asset = load_asset(path)?;
    let warnings = std::mem::take(&mut asset.warnings);
    let mut scene = asset.into_scene(path.to_path_buf());
    for w in warnings {
        scene.warn(w);
    }
    Ok(scene)
}
