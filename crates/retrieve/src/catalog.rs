//! The catalogue source: the offline stand-in for product photos. The object whose descriptive name
//! (or, failing that, main category) matches the query is rendered alone on a plain black background
//! from `n` seeded random views — azimuth uniform, elevation 10–40°, distance fitting its bounding
//! sphere in the field of view — each with the object turned by a random yaw about its centre, which
//! moves the renderer's fixed light across it (random lighting).

use crate::{Fetched, ImageSource, Result, RetrieveError, Retrieved};
use glam::{Mat4, Quat, Vec3};
use modnav_core::{Intrinsics, Pose, Rng};
use modnav_render::Renderer;
use modnav_scene::{Owner, Scene};
use std::sync::{Arc, Mutex};

/// Renders objects of one scene.
pub struct CatalogSource {
    /// The scene.
    pub scene: Arc<Scene>,
    /// Image side, pixels.
    pub size: u32,
    /// Seed of the views.
    pub seed: u64,
    renderer: Mutex<Renderer>,
}

impl CatalogSource {
    /// A catalogue over `scene`, rendering `size`² images with a renderer on `MODNAV_BACKEND`.
    pub fn new(scene: Arc<Scene>, size: u32, seed: u64) -> Result<Self> {
        let r = Renderer::from_env()
            .map_err(|e| RetrieveError::Search { query: String::new(), reason: format!("catalogue renderer: {e}") })?;
        Ok(Self { scene, size, seed, renderer: Mutex::new(r) })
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

    /// The scene holding only object `index`, turned by `yaw` about its centre.
    fn alone(&self, index: usize, yaw: f32) -> Scene {
        let o = &self.scene.objects[index];
        let c = o.aabb.center();
        let m = Mat4::from_translation(c) * Mat4::from_rotation_y(yaw) * Mat4::from_translation(-c);
        let mut s = Scene {
            materials: self.scene.materials.clone(),
            textures: self.scene.textures.clone(),
            objects: vec![o.clone()],
            ..Default::default()
        };
        for (mesh, owner) in self.scene.meshes.iter().zip(&self.scene.owners) {
            if *owner == Owner::Object(index) {
                s.meshes.push(modnav_scene::model::transform_mesh(mesh, &m, 0));
                s.owners.push(Owner::Object(0));
            }
        }
        s
    }
}

impl ImageSource for CatalogSource {
    fn name(&self) -> &str {
        "catalog"
    }

    fn fetch(&self, query: &str, n: usize) -> Result<Fetched> {
        let found = self.matches(query);
        let Some(&index) = found.first() else {
            return Err(RetrieveError::Search {
                query: query.into(),
                reason: format!("no object of {} is named or categorised like that", self.scene.source.display()),
            });
        };
        let o = &self.scene.objects[index];
        let k = Intrinsics::from_hfov_deg(self.size, self.size, 60.0)?;
        let radius = (o.aabb.max - o.aabb.min).length().max(0.05) * 0.5;
        let dist = radius / (k.hfov * 0.5).sin() * 1.15;
        let mut rng = Rng::stream(self.seed, &format!("catalog/{query}"));
        let mut r = self.renderer.lock().unwrap_or_else(|p| p.into_inner());
        let mut out = Fetched::default();
        for v in 0..n {
            let yaw = rng.range(0.0, std::f32::consts::TAU);
            let az = rng.range(0.0, std::f32::consts::TAU);
            let el = rng.range(10f32.to_radians(), 40f32.to_radians());
            let centre = o.aabb.center();
            let eye = centre + dist * Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos());
            let view = glam::camera::rh::view::look_at_mat4(eye, centre, Vec3::Y);
            let pose = Pose::new(eye, Quat::from_mat4(&view.inverse()).normalize());
            let g = r.upload(&self.alone(index, yaw));
            let frame = r
                .render_sensors(&g, &pose, &k, modnav_render::Sensors { rgb: true, depth: false, semantic: false })
                .map_err(|e| RetrieveError::Search { query: query.into(), reason: format!("render: {e}") })?;
            let bytes: Vec<u8> = frame.rgb.data.iter().flatten().copied().collect();
            out.images.push(Retrieved {
                sha256: crate::sha256_hex(&bytes),
                image: frame.rgb,
                provenance: format!("catalog:{}#{}/{v}", self.scene.source.display(), o.id),
            });
        }
        Ok(out)
    }
}
