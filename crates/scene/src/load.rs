//! One entry point for every scene format.

use crate::asset::load_asset;
use crate::error::Result;
use crate::model::Scene;
use std::path::Path;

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
