//! The catalogue sources: the offline stand-in for web photos. Models are rendered alone on a
//! plain black background from `n` seeded random views — azimuth uniform, elevation 10–40°,
//! distance fitting the bounding sphere in the field of view — each with the model turned by a
//! random yaw about its centre, which moves the renderer's fixed light across it.
//!
//! Which models ([`CatalogMode`]):
//! * [`CatalogMode::HeldOut`] (`catalog`, the default): models that fit the description but are
//!   **never the goal** — for generated datasets, the generator's held-out catalogue
//!   (`heldout/index.json` beside `scenes/`, models placed in no scene); for other datasets (HSSD),
//!   the scene's objects of the same category whose template is not one the query names.
//! * [`CatalogMode::OwnModel`] (`catalog-self`): the goal object's own model — the query images are
//!   pictures of the answer, an upper bound, labelled so wherever it is used.
//!
//! Every image's provenance names the model it shows (`heldout:<file>#<view>`,
//! `catalog:<scene>#<object id>/<view>`), so a run records which models each query rendered.

use crate::{Fetched, ImageSource, Result, RetrieveError, Retrieved};
use glam::{Mat4, Quat, Vec3};
use modnav_core::{Intrinsics, Pose, Rgb8, Rng};
use modnav_render::Renderer;
use modnav_scene::{Owner, Scene};
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

/// Which models a catalogue renders for a query.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CatalogMode {
    /// Models that fit the description, never the goal's template or mesh.
    HeldOut,
    /// The goal object's own model (an upper bound).
    OwnModel,
}

/// One held-out model of the generator's catalogue.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct HeldOutModel {
    /// GLB file, relative to the catalogue's root.
    pub file: PathBuf,
    /// The model's own descriptive name.
    pub name: String,
}

/// A description's entry in `heldout/index.json`.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct HeldOutEntry {
    /// Main category.
    pub category: String,
    /// The scene templates with this description (the goals, never rendered).
    pub templates: Vec<String>,
    /// The held-out models.
    pub models: Vec<HeldOutModel>,
}

/// The generator's held-out catalogue (`heldout/index.json`).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct HeldOutIndex {
    /// Description → entry.
    pub descriptions: std::collections::BTreeMap<String, HeldOutEntry>,
    /// The folder the index's files are relative to (set when read).
    #[serde(skip)]
    pub root: PathBuf,
}

impl HeldOutIndex {
    /// Finds `heldout/index.json` in the folders above `scene_source` (the dataset root of a
    /// generated scene), if there is one; errors name the file.
    pub fn find(scene_source: &Path) -> Result<Option<Self>> {
        for dir in scene_source.ancestors().skip(1).take(4) {
            let p = dir.join("heldout").join("index.json");
            if p.is_file() {
                let text = std::fs::read_to_string(&p)
                    .map_err(|e| modnav_core::InputError::new(&p, "", "a readable held-out index").found(e))?;
                let mut idx: HeldOutIndex = serde_json::from_str(&text).map_err(|e| {
                    modnav_core::InputError::new(&p, "descriptions", "the generator's held-out index").found(e)
                })?;
                idx.root = dir.to_path_buf();
                return Ok(Some(idx));
            }
        }
        Ok(None)
    }
}

/// Renders catalogue models for queries about one scene.
pub struct CatalogSource {
    /// The scene.
    pub scene: Arc<Scene>,
    /// Image side, pixels.
    pub size: u32,
    /// Seed of the views.
    pub seed: u64,
    /// Which models.
    pub mode: CatalogMode,
    heldout: Option<HeldOutIndex>,
    renderer: Mutex<Renderer>,
}

/// A model to render: its meshes (in one scene), its name for provenance.
struct Model {
    scene: Scene,
    provenance: String,
}

impl CatalogSource {
    /// A catalogue over `scene`, rendering `size`² images with a renderer on `MODNAV_BACKEND`.
    pub fn new(scene: Arc<Scene>, size: u32, seed: u64, mode: CatalogMode) -> Result<Self> {
        let r = Renderer::from_env()
            .map_err(|e| RetrieveError::Search { query: String::new(), reason: format!("catalogue renderer: {e}") })?;
        let heldout = if mode == CatalogMode::HeldOut { HeldOutIndex::find(&scene.source)? } else { None };
        Ok(Self { scene, size, seed, mode, heldout, renderer: Mutex::new(r) })
    }

    /// The object indices matching `query`: by descriptive name, else by main category (case-insensitive).
    pub fn matches(&self, query: &str) -> Vec<usize> {
        let q = query.trim().to_ascii_lowercase();
        let by = |f: &dyn Fn(&modnav_scene::ObjectInstance) -> String| -> Vec<usize> {
            (0..self.scene.objects.len()).filter(|&i| f(&self.scene.objects[i]).to_ascii_lowercase() == q).collect()
        };
        let names = by(&|o| o.name.clone());
        if !names.is_empty() {
            return names;
        }
        by(&|o| o.category.replace('_', " ")).into_iter().chain(by(&|o| o.category.clone())).collect()
    }

    /// The scene's objects of the category of the objects named `query` whose template is none of
    /// theirs (the HSSD-style held-out rule), in scene order, one per template.
    pub fn same_category_others(&self, query: &str) -> Vec<usize> {
        let goals = self.matches(query);
        let Some(&g) = goals.first() else { return Vec::new() };
        let category = self.scene.objects[g].category.clone();
        let excluded: Vec<&str> = goals.iter().map(|&i| self.scene.objects[i].template.as_str()).collect();
        let mut seen = Vec::new();
        (0..self.scene.objects.len())
            .filter(|&i| {
                let o = &self.scene.objects[i];
                o.category == category && !excluded.contains(&o.template.as_str()) && {
                    let new = !seen.contains(&o.template);
                    seen.push(o.template.clone());
                    new
                }
            })
            .collect()
    }

    /// The scene holding only object `index` (its meshes, world frame).
    fn alone(&self, index: usize) -> Scene {
        let mut s = Scene {
            materials: self.scene.materials.clone(),
            textures: self.scene.textures.clone(),
            objects: vec![self.scene.objects[index].clone()],
            ..Default::default()
        };
        for (mesh, owner) in self.scene.meshes.iter().zip(&self.scene.owners) {
            if *owner == Owner::Object(index) {
                s.meshes.push(mesh.clone());
                s.owners.push(Owner::Object(0));
            }
        }
        s
    }

    /// The models `query` renders in this catalogue's mode.
    fn models(&self, query: &str) -> Result<Vec<Model>> {
        let none = |reason: String| RetrieveError::Search { query: query.into(), reason };
        let from_scene = |objects: Vec<usize>| -> Vec<Model> {
            objects
                .into_iter()
                .map(|i| Model {
                    scene: self.alone(i),
                    provenance: format!("catalog:{}#{}", self.scene.source.display(), self.scene.objects[i].id),
                })
                .collect()
        };
        match self.mode {
            CatalogMode::OwnModel => {
                let found = self.matches(query);
                if found.is_empty() {
                    return Err(none(format!(
                        "no object of {} is named or categorised like that",
                        self.scene.source.display()
                    )));
                }
                Ok(from_scene(found[..1].to_vec()))
            }
            CatalogMode::HeldOut => {
                if let Some(idx) = &self.heldout {
                    let q = query.trim().to_ascii_lowercase();
                    let entry = idx.descriptions.iter().find(|(d, _)| d.to_ascii_lowercase() == q).map(|(_, e)| e);
                    let Some(entry) = entry else {
                        return Err(none(format!(
                            "the held-out catalogue {} has no models for this description",
                            idx.root.join("heldout/index.json").display()
                        )));
                    };
                    return entry
                        .models
                        .iter()
                        .map(|m| {
                            let path = idx.root.join(&m.file);
                            let scene = modnav_scene::load_scene(&path, None)
                                .map_err(|e| none(format!("held-out model {}: {e}", path.display())))?;
                            Ok(Model { scene, provenance: format!("heldout:{}", m.file.display()) })
                        })
                        .collect();
                }
                let others = self.same_category_others(query);
                if others.is_empty() {
                    return Err(none(format!(
                        "{} has no other template of this object's category to show instead of the goal (and no held-out catalogue)",
                        self.scene.source.display()
                    )));
                }
                Ok(from_scene(others))
            }
        }
    }
}

/// `scene` turned by `yaw` about the centre `c`.
fn turned(scene: &Scene, c: Vec3, yaw: f32) -> Scene {
    let m = Mat4::from_translation(c) * Mat4::from_rotation_y(yaw) * Mat4::from_translation(-c);
    let mut s = Scene {
        materials: scene.materials.clone(),
        textures: scene.textures.clone(),
        objects: scene.objects.clone(),
        owners: scene.owners.clone(),
        ..Default::default()
    };
    s.meshes = scene.meshes.iter().map(|mesh| modnav_scene::model::transform_mesh(mesh, &m, 0)).collect();
    s
}

impl ImageSource for CatalogSource {
    fn name(&self) -> &str {
        match self.mode {
            CatalogMode::HeldOut => "catalog",
            CatalogMode::OwnModel => "catalog-self",
        }
    }

    fn fetch(&self, query: &str, n: usize) -> Result<Fetched> {
        let models = self.models(query)?;
        let k = Intrinsics::from_hfov_deg(self.size, self.size, 60.0)?;
        let mut rng = Rng::stream(self.seed, &format!("catalog/{query}"));
        let mut r = self.renderer.lock().unwrap_or_else(|p| p.into_inner());
        let mut out = Fetched::default();
        for v in 0..n {
            let model = &models[v % models.len()];
            let aabb = model.scene.bounds();
            let radius = (aabb.max - aabb.min).length().max(0.05) * 0.5;
            let dist = radius / (k.hfov * 0.5).sin() * 1.15;
            let yaw = rng.range(0.0, std::f32::consts::TAU);
            let az = rng.range(0.0, std::f32::consts::TAU);
            let el = rng.range(10f32.to_radians(), 40f32.to_radians());
            let centre = aabb.center();
            let eye = centre + dist * Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
            let view = glam::camera::rh::view::look_at_mat4(eye, centre, Vec3::Y);
            let pose = Pose::new(eye, Quat::from_mat4(&view.inverse()).normalize());
            let g = r.upload(&turned(&model.scene, centre, yaw));
            let frame = r
                .render_sensors(&g, &pose, &k, modnav_render::Sensors { rgb: true, depth: false, semantic: false })
                .map_err(|e| RetrieveError::Search { query: query.into(), reason: format!("render: {e}") })?;
            let image: Rgb8 = frame.rgb;
            let bytes: Vec<u8> = image.data.iter().flatten().copied().collect();
            out.images.push(Retrieved {
                sha256: crate::sha256_hex(&bytes),
                image,
                provenance: format!("{}/{v}", model.provenance),
            });
        }
        Ok(out)
    }
}
