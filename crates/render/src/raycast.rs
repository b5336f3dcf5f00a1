//! The CPU reference sensor: z-depth and instance ids by casting one ray per pixel centre against
//! the scene's triangles with parry3d (rows in parallel). Tests use it as the independent reference
//! for the rasteriser; it is also usable where only depth is needed.

use glam::Vec3;
use modnav_core::{DepthF32, Intrinsics, Pose, SemanticU32};
use modnav_scene::{Owner, Scene};
use parry3d::query::{Ray, RayCast};
use parry3d::shape::TriMesh;
use rayon::prelude::*;

/// A ray-cast depth + semantic sensor over a scene.
pub struct RaycastSensor {
    mesh: TriMesh,
    /// Instance id per triangle (0 = stage).
    ids: Vec<u32>,
}

impl RaycastSensor {
    /// Builds the sensor's BVH over every triangle of `scene`; `None` when the scene has none.
    pub fn new(scene: &Scene) -> Option<Self> {
        let mut v = Vec::new();
        let mut t = Vec::new();
        let mut ids = Vec::new();
        for (m, owner) in scene.meshes.iter().zip(&scene.owners) {
            let id = match owner {
                Owner::Stage => 0,
                Owner::Object(i) => scene.objects[*i].id,
            };
            let base = v.len() as u32;
            v.extend_from_slice(&m.positions);
            for tri in &m.triangles {
                t.push(tri.map(|i| i + base));
                ids.push(id);
            }
        }
        if t.is_empty() {
            return None;
        }
        let mesh = TriMesh::new(v, t).ok()?;
        Some(Self { mesh, ids })
    }

    fn pixel(&self, pose: &Pose, k: &Intrinsics, f: f32, c: (f32, f32), u: u32, v: u32) -> (f32, u32) {
        // Camera-frame direction with unit length along the optical axis (−Z): time of impact = z-depth.
        let dir_cam = Vec3::new((u as f32 + 0.5 - c.0) / f, -(v as f32 + 0.5 - c.1) / f, -1.0);
        let ray = Ray::new(pose.position, pose.rotation * dir_cam);
        match self.mesh.cast_local_ray_and_get_normal(&ray, k.far, false) {
            // `subshape` is the index of the triangle that was hit.
            Some(hit) if hit.time_of_impact >= k.near => {
                (hit.time_of_impact, self.ids.get(hit.subshape as usize).copied().unwrap_or(0))
            }
            _ => (0.0, 0),
        }
    }

    /// z-depth and instance id at the given pixels only (what a full render would give there).
    pub fn pixels(&self, pose: &Pose, k: &Intrinsics, pixels: &[(u32, u32)]) -> Vec<(f32, u32)> {
        let (f, c) = (k.focal(), (k.width as f32 * 0.5, k.height as f32 * 0.5));
        pixels.iter().map(|&(u, v)| self.pixel(pose, k, f, c, u, v)).collect()
    }

    /// Renders z-depth (metres; 0 where no surface lies within `k.far`) and instance ids (0 there too).
    pub fn render(&self, pose: &Pose, k: &Intrinsics) -> (DepthF32, SemanticU32) {
        let (w, h) = (k.width, k.height);
        let f = k.focal();
        let (cx, cy) = (w as f32 * 0.5, h as f32 * 0.5);
        let rows: Vec<(Vec<f32>, Vec<u32>)> = (0..h)
            .into_par_iter()
            .map(|v| {
                let mut d = vec![0f32; w as usize];
                let mut s = vec![0u32; w as usize];
                for u in 0..w {
                    // Camera-frame direction with unit length along the optical axis (−Z).
                    (d[u as usize], s[u as usize]) = self.pixel(pose, k, f, (cx, cy), u, v);
                }
                (d, s)
            })
            .collect();
        let (mut depth, mut sem) = (Vec::with_capacity((w * h) as usize), Vec::with_capacity((w * h) as usize));
        for (d, s) in rows {
            depth.extend(d);
            sem.extend(s);
        }
        (DepthF32 { width: w, height: h, data: depth }, SemanticU32 { width: w, height: h, data: sem })
    }
}
