//! `*.scene_instance.json`: the stage instance and object instances of one scene.

use super::json::{self, Obj};
use crate::error::{read_file, Result};
use crate::model::{MotionType, TranslationOrigin};
use glam::{Quat, Vec3};
use modnav_core::{frame::quat_from_scene_instance, InputError};
use std::path::{Path, PathBuf};

/// One stage or object instance.
#[derive(Debug, Clone)]
pub struct InstanceSpec {
    /// `template_name`.
    pub template_name: String,
    /// `translation` (metres).
    pub translation: Vec3,
    /// `rotation`, read from `[w,x,y,z]`.
    pub rotation: Quat,
    /// `uniform_scale` × `non_uniform_scale`.
    pub scale: Vec3,
    /// Effective `translation_origin` (the instance's, else the scene's).
    pub translation_origin: TranslationOrigin,
    /// `motion_type` (STATIC when absent: without physics habitat-sim treats objects as static).
    pub motion_type: MotionType,
    /// JSON path, e.g. `object_instances[3]`, for errors.
    pub field: String,
}

/// A parsed scene instance.
#[derive(Debug, Clone)]
pub struct SceneInstance {
    /// The file.
    pub file: PathBuf,
    /// Scene name: the file name without `.scene_instance.json`.
    pub name: String,
    /// The stage instance, if any.
    pub stage: Option<InstanceSpec>,
    /// Object instances in file order.
    pub objects: Vec<InstanceSpec>,
    /// `semantic_scene_instance`, if set here.
    pub semantic_scene_instance: Option<String>,
}

fn origin(s: Option<&str>, o: &Obj<'_>, default: TranslationOrigin) -> Result<TranslationOrigin> {
    Ok(match s.map(str::to_ascii_lowercase).as_deref() {
        None | Some("default") | Some("unknown") => default,
        Some("asset_local") => TranslationOrigin::AssetLocal,
        Some("com") => TranslationOrigin::Com,
        Some(other) => {
            return Err(InputError::new(
                o.file,
                o.field("translation_origin"),
                "\"asset_local\", \"com\" or \"default\"",
            )
            .found(other)
            .into())
        }
    })
}

fn instance(o: Obj<'_>, scene_origin: TranslationOrigin) -> Result<InstanceSpec> {
    let template_name = o.req_str("template_name")?.to_string();
    let translation = o.vec3("translation")?.unwrap_or(Vec3::ZERO);
    let rotation = match o.array::<4>("rotation")? {
        Some(q) => quat_from_scene_instance(q).map_err(|e| InputError {
            file: o.file.into(),
            field: o.field("rotation"),
            ..e
        })?,
        None => Quat::IDENTITY,
    };
    let uniform = o.f32("uniform_scale")?.unwrap_or(1.0);
    let scale = o.vec3("non_uniform_scale")?.unwrap_or(Vec3::ONE) * uniform;
    if scale.abs().min_element() < 1e-9 {
        let f = if uniform.abs() < 1e-9 { "uniform_scale" } else { "non_uniform_scale" };
        return Err(InputError::new(o.file, o.field(f), "non-zero scale")
            .found(format!("{:?}", scale.to_array()))
            .into());
    }
    let motion_type = match o.str("motion_type")?.map(str::to_ascii_lowercase).as_deref() {
        None | Some("static") | Some("undefined") => MotionType::Static,
        Some("kinematic") => MotionType::Kinematic,
        Some("dynamic") => MotionType::Dynamic,
        Some(other) => {
            return Err(InputError::new(o.file, o.field("motion_type"), "\"static\", \"kinematic\" or \"dynamic\"")
                .found(other)
                .into())
        }
    };
    Ok(InstanceSpec {
        template_name,
        translation,
        rotation,
        scale,
        translation_origin: origin(o.str("translation_origin")?, &o, scene_origin)?,
        motion_type,
        field: o.path.to_string(),
    })
}

impl SceneInstance {
    /// Loads and validates a scene instance file.
    pub fn load(file: &Path) -> Result<Self> {
        Self::parse(&read_file(file)?, file)
    }

    /// Parses scene instance bytes; `file` is named in errors.
    pub fn parse(bytes: &[u8], file: &Path) -> Result<Self> {
        let v = json::parse(bytes, file)?;
        let root = json::root(&v, file)?;
        let scene_origin = origin(root.str("translation_origin")?, &root, TranslationOrigin::AssetLocal)?;
        let stage = match root.obj("stage_instance", "stage_instance")? {
            Some(s) => Some(instance(s, TranslationOrigin::AssetLocal)?),
            None => None,
        };
        let mut objects = Vec::new();
        for (i, item) in root.list("object_instances")?.iter().enumerate() {
            let path = format!("object_instances[{i}]");
            let map = item.as_object().ok_or_else(|| InputError::new(file, &path, "an object"))?;
            objects.push(instance(Obj { map, file, path: &path }, scene_origin)?);
        }
        let name =
            file.file_name().unwrap_or_default().to_string_lossy().trim_end_matches(".scene_instance.json").to_string();
        Ok(SceneInstance {
            file: file.into(),
            name,
            stage,
            objects,
            semantic_scene_instance: root.str("semantic_scene_instance")?.map(str::to_string),
        })
    }
}
