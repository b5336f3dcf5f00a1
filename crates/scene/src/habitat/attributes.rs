//! Stage and object config attributes that affect geometry: render/collision assets, the
//! `up`/`front` reframe, `scale`, `COM`, `semantic_id`.

use super::json::Obj;
use crate::error::Result;
use glam::{Quat, Vec3};
use modnav_core::{frame::reframe_rotation, InputError};
use serde_json::{Map, Value};
use std::path::{Path, PathBuf};

/// Geometry-relevant attributes of a stage or object config.
#[derive(Debug, Clone)]
pub struct AssetAttributes {
    /// The render asset file.
    pub render_asset: PathBuf,
    /// The collision asset file, when it names a file (not a primitive handle).
    pub collision_asset: Option<PathBuf>,
    /// Rotation mapping the declared `up`/`front` to world +Y/−Z.
    pub reframe: Quat,
    /// `scale` (component-wise).
    pub scale: Vec3,
    /// `COM` in asset coordinates, when given.
    pub com: Option<Vec3>,
    /// `semantic_id` (lexicon class), 0 when absent.
    pub semantic_id: u32,
    /// `units_to_meters`: stored, not applied (habitat-sim does not scale geometry by it).
    pub units_to_meters: f32,
}

impl AssetAttributes {
    /// Reads attributes from a merged config map; `file` is named in errors.
    pub fn from_map(map: &Map<String, Value>, file: &Path, handle: &str) -> Result<Self> {
        let o = Obj { map, file, path: "" };
        let render = o.str("render_asset")?.ok_or_else(|| {
            InputError::new(file, "render_asset", format!("a render asset for template `{handle}` (field is missing)"))
        })?;
        let render_asset = PathBuf::from(render);
        if !render_asset.exists() {
            return Err(InputError::new(file, "render_asset", "an existing asset file")
                .found(render_asset.display())
                .into());
        }
        let collision_asset = o.str("collision_asset")?.map(PathBuf::from).filter(|p| p.exists());
        let up = o.vec3("up")?.unwrap_or(Vec3::Y);
        let front = o.vec3("front")?.unwrap_or(Vec3::NEG_Z);
        let reframe = reframe_rotation(up, front).map_err(|e| e.in_file(file))?;
        let scale = o.vec3("scale")?.unwrap_or(Vec3::ONE);
        if scale.abs().min_element() < 1e-9 {
            return Err(InputError::new(file, "scale", "non-zero scale components")
                .found(format!("{:?}", scale.to_array()))
                .into());
        }
        Ok(Self {
            render_asset,
            collision_asset,
            reframe,
            scale,
            com: o.vec3("COM")?,
            semantic_id: o.u32("semantic_id")?.unwrap_or(0),
            units_to_meters: o.f32("units_to_meters")?.unwrap_or(1.0),
        })
    }
}
