//! Habitat scene datasets as HSSD ships them: dataset config, stage/object configs, scene
//! instances, lexicon, `semantic_config` and `objects.csv`, placed as habitat-sim places them.
//!
//! Placement (habitat-sim `PhysicsManager::addObjectInstance`): with effective scale
//! `S = config.scale · uniform_scale · non_uniform_scale` and the config's reframe `F`,
//! * `asset_local`: `world = T(translation) · R(rotation) · S · F · asset`;
//! * `com`: `world = T(translation) · R · T(−COM) · S · F · asset`, COM = the config's `COM`
//!   (scaled) or the bounding-box centre of the scaled, reframed asset.
//!
//! The stage gets `S · F` only: habitat-sim ignores the stage instance's translation and rotation.

pub mod attributes;
pub mod dataset_config;
pub mod json;
pub mod scene_instance;
pub mod semantics;

use crate::error::{Result, SceneError};
use crate::model::{Asset, ObjectInstance, Owner, Scene, TranslationOrigin};
use attributes::AssetAttributes;
use dataset_config::DatasetConfig;
use glam::{Mat4, Vec3};
use modnav_core::InputError;
use rayon::prelude::*;
use scene_instance::SceneInstance;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// The token habitat-sim replaces by a config's own name.
const CONFIG_NAME_TOKEN: &str = "%%CONFIG_NAME_AS_ASSET_FILENAME%%";

/// Loads a `*.scene_instance.json` with its dataset config (given, or found by walking up).
pub fn load_scene_instance(file: &Path, dataset: Option<&Path>) -> Result<Scene> {
    let ds_path = match dataset {
        Some(d) => d.to_path_buf(),
        None => DatasetConfig::find_for(file).ok_or_else(|| {
            InputError::new(
                file,
                "(dataset)",
                "a *.scene_dataset_config.json in this or a parent directory (or pass --dataset FILE)",
            )
        })?,
    };
    let ds = DatasetConfig::load(&ds_path)?;
    let si = SceneInstance::load(file)?;
    build_scene(&ds, &si)
}

fn lookup_attrs(
    ds: &DatasetConfig,
    si: &SceneInstance,
    field: &str,
    name: &str,
    stage: bool,
) -> Result<AssetAttributes> {
    let reg = if stage { &ds.stages } else { &ds.objects };
    let kind = if stage { "stage" } else { "object" };
    let cfg = reg.lookup(name).ok_or_else(|| {
        InputError::new(
            &si.file,
            format!("{field}.template_name"),
            format!("a {kind} template registered by {}", ds.file.display()),
        )
        .found(name)
    })?;
    AssetAttributes::from_map(&cfg.attrs, &cfg.file, &cfg.handle)
}

/// Places a parsed scene instance using the dataset's configs.
pub fn build_scene(ds: &DatasetConfig, si: &SceneInstance) -> Result<Scene> {
    let mut scene = Scene { source: si.file.clone(), ..Default::default() };
    let stage_attrs = match &si.stage {
        Some(s) => Some((s, lookup_attrs(ds, si, &s.field, &s.template_name, true)?)),
        None => None,
    };
    let mut object_attrs = Vec::with_capacity(si.objects.len());
    for o in &si.objects {
        object_attrs.push(lookup_attrs(ds, si, &o.field, &o.template_name, false)?);
    }
    // Load every distinct asset once, in parallel.
    let mut paths: Vec<PathBuf> = stage_attrs
        .iter()
        .map(|(_, a)| a.render_asset.clone())
        .chain(object_attrs.iter().map(|a| a.render_asset.clone()))
        .collect();
    paths.sort();
    paths.dedup();
    let loaded: Vec<(PathBuf, Result<Asset>)> = paths
        .into_par_iter()
        .map(|p| {
            let a = crate::asset::load_asset(&p);
            (p, a)
        })
        .collect();
    let mut assets: HashMap<PathBuf, Asset> = HashMap::new();
    for (p, a) in loaded {
        let a = a?;
        for w in &a.warnings {
            scene.warn(w.clone());
        }
        assets.insert(p, a);
    }

    if let Some((s, attrs)) = &stage_attrs {
        if s.translation != Vec3::ZERO || s.rotation != glam::Quat::IDENTITY {
            scene.warn(format!(
                "{}: stage_instance translation/rotation ignored, as habitat-sim does",
                si.file.display()
            ));
        }
        let m = Mat4::from_scale(attrs.scale * s.scale) * Mat4::from_quat(attrs.reframe);
        scene.append_meshes(&assets[&attrs.render_asset], &m, Owner::Stage);
        scene.stage_template = s.template_name.clone();
    }
    let meta = read_meta(ds, si, &mut scene)?;
    for (i, (o, attrs)) in si.objects.iter().zip(&object_attrs).enumerate() {
        let asset = &assets[&attrs.render_asset];
        let scale = attrs.scale * o.scale;
        let local = Mat4::from_scale(scale) * Mat4::from_quat(attrs.reframe);
        let placed = match o.translation_origin {
            TranslationOrigin::AssetLocal => Mat4::from_rotation_translation(o.rotation, o.translation) * local,
            TranslationOrigin::Com => {
                let com = match attrs.com {
                    Some(c) => (local).transform_point3(c),
                    None => asset.bounds_after(&local).center(),
                };
                Mat4::from_rotation_translation(o.rotation, o.translation) * Mat4::from_translation(-com) * local
            }
        };
        let aabb = asset.bounds_after(&placed);
        let (category, name) = meta.describe(&o.template_name, attrs.semantic_id);
        scene.objects.push(ObjectInstance {
            id: i as u32 + 1,
            template: o.template_name.clone(),
            category,
            name,
            semantic_id: attrs.semantic_id,
            transform: placed,
            aabb,
            motion_type: o.motion_type,
        });
        scene.append_meshes(asset, &placed, Owner::Object(i));
    }
    Ok(scene)
}

struct Meta {
    csv: HashMap<String, semantics::ObjectMeta>,
    lexicon: HashMap<u32, String>,
}

impl Meta {
    fn describe(&self, template: &str, semantic_id: u32) -> (String, String) {
        let row = self.csv.get(template);
        let lex = (semantic_id != 0).then(|| self.lexicon.get(&semantic_id)).flatten();
        let category = row
            .map(|r| r.main_category.clone())
            .filter(|c| !c.is_empty())
            .or_else(|| lex.cloned())
            .unwrap_or_else(|| "unknown".to_string());
        let name = row.map(|r| r.name.clone()).filter(|n| !n.is_empty()).unwrap_or_else(|| template.to_string());
        (category, name)
    }
}

fn read_meta(ds: &DatasetConfig, si: &SceneInstance, scene: &mut Scene) -> Result<Meta> {
    let csv_path = ds.dir.join("semantics").join("objects.csv");
    let csv = if csv_path.exists() { semantics::read_objects_csv(&csv_path)? } else { HashMap::new() };
    let handle = si
        .semantic_scene_instance
        .clone()
        .or_else(|| ds.scene_defaults.get("semantic_scene_instance").and_then(|v| v.as_str()).map(str::to_string))
        .map(|h| h.replace(CONFIG_NAME_TOKEN, &si.name));
    let mut files: Vec<PathBuf> = Vec::new();
    if let Some(h) = handle.filter(|h| !h.is_empty()) {
        if let Some(p) = ds.semantic_descriptors.get(&h) {
            files.push(p.clone());
        } else if let Some(p) =
            ds.semantic_files.iter().find(|p| p.file_name().is_some_and(|n| n.to_string_lossy() == h))
        {
            files.push(p.clone());
        } else if ds.dir.join(&h).is_file() {
            files.push(ds.dir.join(&h));
        } else {
            scene.warn(format!(
                "{}: semantic_scene_instance `{h}` names no semantic file of {}",
                si.file.display(),
                ds.file.display()
            ));
        }
    }
    let mut lexicon = HashMap::new();
    let mut seen = 0;
    while let Some(f) = files.pop() {
        seen += 1;
        if seen > 4 || !f.is_file() {
            if !f.is_file() {
                return Err(SceneError::Input(
                    InputError::new(&ds.file, "semantic_scene_descriptor_instances", "an existing semantic file")
                        .found(f.display()),
                ));
            }
            break;
        }
        let sf = semantics::read_semantic_file(&f)?;
        lexicon.extend(sf.classes.iter().cloned());
        scene.regions.extend(sf.regions);
        files.extend(sf.descriptor);
    }
    let mut lex: Vec<(u32, String)> = lexicon.iter().map(|(k, v)| (*k, v.clone())).collect();
    lex.sort();
    scene.lexicon = lex;
    Ok(Meta { csv, lexicon })
}
