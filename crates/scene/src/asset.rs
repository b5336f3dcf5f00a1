//! One entry point for single asset files (`.glb`, `.gltf`, `.obj`).

use crate::error::Result;
use crate::model::Asset;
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
