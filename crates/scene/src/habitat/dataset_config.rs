//! `*.scene_dataset_config.json`: which stage/object/scene-instance configs a dataset registers
//! (`paths` with directories and globs, `default_attributes`, `configs` with `original_file`
//! overrides), and the semantic descriptors it names.

use super::json::{self, Obj};
use crate::error::{read_file, Result};
use modnav_core::InputError;
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Keys whose string values are asset paths relative to the config file that holds them.
const ASSET_KEYS: &[&str] =
    &["render_asset", "collision_asset", "semantic_asset", "nav_asset", "semantic_descriptor_filename"];

/// One registered stage or object config: its handle, the file it came from, and merged attributes.
#[derive(Debug, Clone)]
pub struct RegisteredConfig {
    /// Handle: the config's file name without its `.stage_config.json`/`.object_config.json` suffix,
    /// or the `template_handle` of a `configs` entry.
    pub handle: String,
    /// The handle's path relative to the dataset directory (e.g. `objects/2/abc`), for substring lookup.
    pub rel_handle: String,
    /// The file that defined it (for errors).
    pub file: PathBuf,
    /// Attributes, `default_attributes` merged under the file's own values; asset paths absolute.
    pub attrs: Map<String, Value>,
}

/// Configs of one kind (stages or objects), looked up like habitat-sim does.
#[derive(Debug, Clone, Default)]
pub struct Registry {
    /// Registered configs, sorted by handle.
    pub configs: Vec<RegisteredConfig>,
}

impl Registry {
    /// Resolves a `template_name`: exact handle, then exact relative handle, then the first handle
    /// (sorted) that contains it as a substring (habitat-sim's `getFullAttrNameFromStr`).
    pub fn lookup(&self, name: &str) -> Option<&RegisteredConfig> {
        let name = name.trim_end_matches(".object_config.json").trim_end_matches(".stage_config.json");
        self.configs
            .iter()
            .find(|c| c.handle == name || c.rel_handle == name)
            .or_else(|| self.configs.iter().find(|c| c.rel_handle.ends_with(&format!("/{name}"))))
            .or_else(|| self.configs.iter().find(|c| c.rel_handle.contains(name)))
    }
}

/// A parsed scene dataset config.
#[derive(Debug, Clone)]
pub struct DatasetConfig {
    /// The config file.
    pub file: PathBuf,
    /// Its directory; relative paths in the config are relative to it.
    pub dir: PathBuf,
    /// Stage configs.
    pub stages: Registry,
    /// Object configs.
    pub objects: Registry,
    /// Scene instance files found under `scene_instances.paths`.
    pub scene_instances: Vec<PathBuf>,
    /// `scene_instances.default_attributes`.
    pub scene_defaults: Map<String, Value>,
    /// `semantic_scene_descriptor_instances`: handle → file.
    pub semantic_descriptors: BTreeMap<String, PathBuf>,
    /// Files found under `semantic_scene_descriptor_instances.paths`.
    pub semantic_files: Vec<PathBuf>,
}

fn config_suffix(kind: &str) -> &'static str {
    match kind {
        "stages" => ".stage_config.json",
        "objects" => ".object_config.json",
        "scene_instances" => ".scene_instance.json",
        _ => ".semantic_config.json",
    }
}

/// Replaces relative asset paths by absolute ones where the file exists next to `base`.
fn absolutize(attrs: &mut Map<String, Value>, base: &Path) {
    for key in ASSET_KEYS {
        if let Some(Value::String(s)) = attrs.get(*key) {
            let p = base.join(s);
            if !Path::new(s).is_absolute() && (p.exists() || s.contains('.')) {
                attrs.insert((*key).to_string(), Value::String(p.to_string_lossy().into_owned()));
            }
        }
    }
}

/// Reads one stage/object config file as an attribute map with absolute asset paths.
pub fn read_config(file: &Path) -> Result<Map<String, Value>> {
    let v = json::parse(&read_file(file)?, file)?;
    let mut map = json::root(&v, file)?.map.clone();
    absolutize(&mut map, file.parent().unwrap_or(Path::new(".")));
    Ok(map)
}

fn merged(defaults: &Map<String, Value>, own: Map<String, Value>) -> Map<String, Value> {
    let mut m = defaults.clone();
    m.extend(own);
    m
}

/// Expands one `paths` entry (a directory, a file, or a glob) relative to `dir` into files ending in `suffix`.
fn expand(dir: &Path, entry: &str, suffix: &str) -> Vec<PathBuf> {
    let pattern = dir.join(entry);
    let mut hits: Vec<PathBuf> = match glob::glob(&pattern.to_string_lossy()) {
        Ok(paths) => paths.filter_map(|p| p.ok()).collect(),
        Err(_) => vec![pattern],
    };
    hits.sort();
    let mut files = Vec::new();
    for h in hits {
        if h.is_dir() {
            if let Ok(rd) = std::fs::read_dir(&h) {
                let mut v: Vec<PathBuf> = rd
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.to_string_lossy().ends_with(suffix))
                    .collect();
                v.sort();
                files.extend(v);
            }
        } else if h.to_string_lossy().ends_with(suffix) {
            files.push(h);
        }
    }
    files
}

fn rel(dir: &Path, p: &Path) -> String {
    p.strip_prefix(dir).unwrap_or(p).to_string_lossy().replace('\\', "/")
}

impl DatasetConfig {
    /// Loads a `*.scene_dataset_config.json`.
    pub fn load(file: &Path) -> Result<Self> {
        let v = json::parse(&read_file(file)?, file)?;
        let root = json::root(&v, file)?;
        let dir = file.parent().unwrap_or(Path::new(".")).to_path_buf();
        let mut ds = DatasetConfig {
            file: file.to_path_buf(),
            dir: dir.clone(),
            stages: Registry::default(),
            objects: Registry::default(),
            scene_instances: Vec::new(),
            scene_defaults: Map::new(),
            semantic_descriptors: BTreeMap::new(),
            semantic_files: Vec::new(),
        };
        ds.stages = Self::registry(root, "stages", &dir)?;
        ds.objects = Self::registry(root, "objects", &dir)?;
        if let Some(sec) = root.obj("scene_instances", "scene_instances")? {
            if let Some(d) = sec.obj("default_attributes", "scene_instances.default_attributes")? {
                ds.scene_defaults = d.map.clone();
            }
            ds.scene_instances = Self::paths(sec, &dir, ".json", config_suffix("scene_instances"))?;
        }
        if let Some(sec) = root.obj("semantic_scene_descriptor_instances", "semantic_scene_descriptor_instances")? {
            for (k, v) in sec.map {
                match (k.as_str(), v) {
                    ("paths" | "default_attributes", _) => {}
                    (_, Value::String(s)) => {
                        ds.semantic_descriptors.insert(k.clone(), dir.join(s));
                    }
                    _ => return Err(InputError::new(file, sec.field(k), "a file path string").into()),
                }
            }
            ds.semantic_files = Self::paths(sec, &dir, ".json", ".json")?;
        }
        Ok(ds)
    }

    fn paths(sec: Obj<'_>, dir: &Path, ext: &str, suffix: &str) -> Result<Vec<PathBuf>> {
        let mut out = Vec::new();
        let Some(paths) = sec.obj("paths", "paths")? else {
            return Ok(out);
        };
        let field = format!("{}.paths[\"{ext}\"]", sec.path);
        for (i, e) in paths.list(ext)?.iter().enumerate() {
            let s = e
                .as_str()
                .ok_or_else(|| InputError::new(sec.file, format!("{field}[{i}]"), "a path or glob string"))?;
            out.extend(expand(dir, s, suffix));
        }
        Ok(out)
    }

    fn registry(root: Obj<'_>, kind: &'static str, dir: &Path) -> Result<Registry> {
        let mut reg = Registry::default();
        let Some(sec) = root.obj(kind, kind)? else {
            return Ok(reg);
        };
        let defaults = match sec.obj("default_attributes", "default_attributes")? {
            Some(d) => d.map.clone(),
            None => Map::new(),
        };
        let suffix = config_suffix(kind);
        for f in Self::paths(sec, dir, ".json", suffix)? {
            let name = f.file_name().unwrap_or_default().to_string_lossy();
            let handle = name.trim_end_matches(suffix).to_string();
            let rel_handle = rel(dir, &f).trim_end_matches(suffix).to_string();
            reg.configs.push(RegisteredConfig {
                handle,
                rel_handle,
                file: f.clone(),
                attrs: merged(&defaults, read_config(&f)?),
            });
        }
        if kind == "stages" {
            // Bare GLBs registered as default-configured stages.
            for f in Self::paths(sec, dir, ".glb", ".glb")? {
                let handle = f.file_stem().unwrap_or_default().to_string_lossy().into_owned();
                let mut attrs = defaults.clone();
                attrs.insert("render_asset".into(), Value::String(f.to_string_lossy().into_owned()));
                reg.configs.push(RegisteredConfig {
                    rel_handle: rel(dir, &f).trim_end_matches(".glb").to_string(),
                    handle,
                    file: f,
                    attrs,
                });
            }
        }
        for (i, c) in sec.list("configs")?.iter().enumerate() {
            let path = format!("{kind}.configs[{i}]");
            let c = c
                .as_object()
                .map(|map| Obj { map, file: root.file, path: &path })
                .ok_or_else(|| InputError::new(root.file, &path, "an object"))?;
            let handle = c.req_str("template_handle")?.to_string();
            let mut own = match c.str("original_file")? {
                Some(orig) => {
                    let of = dir.join(orig);
                    if !of.exists() {
                        return Err(InputError::new(root.file, c.field("original_file"), "an existing config file")
                            .found(of.display())
                            .into());
                    }
                    read_config(&of)?
                }
                None => Map::new(),
            };
            if let Some(a) = c.obj("attributes", "attributes")? {
                let mut a = a.map.clone();
                absolutize(&mut a, dir);
                own.extend(a);
            }
            reg.configs.push(RegisteredConfig {
                rel_handle: handle.clone(),
                handle,
                file: root.file.to_path_buf(),
                attrs: merged(&defaults, own),
            });
        }
        reg.configs.sort_by(|a, b| a.handle.cmp(&b.handle));
        Ok(reg)
    }

    /// Finds the dataset config for a scene instance by walking up from its directory.
    pub fn find_for(scene_instance: &Path) -> Option<PathBuf> {
        let mut dir = scene_instance.parent();
        while let Some(d) = dir {
            if let Ok(rd) = std::fs::read_dir(d) {
                let mut hits: Vec<PathBuf> = rd
                    .filter_map(|e| e.ok().map(|e| e.path()))
                    .filter(|p| p.to_string_lossy().ends_with(".scene_dataset_config.json"))
                    .collect();
                hits.sort();
                if let Some(h) = hits.into_iter().next() {
                    return Some(h);
                }
            }
            dir = d.parent();
        }
        None
    }
}
