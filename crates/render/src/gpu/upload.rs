//! Scenes on the GPU: one vertex and index buffer, per-mesh draws with their bounding boxes,
//! mipmapped base-colour textures and one bind group per material.

use super::pipelines::Vertex;
use bytemuck::Zeroable;
use modnav_scene::{Owner, Scene};

/// One mesh's range of indices, its material and bounding box.
pub(super) struct Draw {
    pub first: u32,
    pub count: u32,
    pub material: usize,
    pub min: glam::Vec3,
    pub max: glam::Vec3,
}

/// A scene uploaded to the GPU (its buffers are released under the exit gate).
pub struct GpuScene(pub(super) super::exit_gate::Gated<SceneBuffers>);

impl std::ops::Deref for GpuScene {
    type Target = SceneBuffers;
    fn deref(&self) -> &SceneBuffers {
        &self.0
    }
}

/// What [`GpuScene`] holds on the device.
pub struct SceneBuffers {
    pub(super) vertices: wgpu::Buffer,
    pub(super) indices: wgpu::Buffer,
    pub(super) draws: Vec<Draw>,
    pub(super) materials: Vec<wgpu::BindGroup>,
    /// Per material: its pipeline variant (culls back faces, samples a texture).
    pub(super) variant: Vec<(bool, bool)>,
    /// The distinct variants of `variant`.
    pub(super) variants: Vec<(bool, bool)>,
}

/// What an upload needs from the renderer.
pub(super) struct Uploader<'a> {
    /// Whether the device is a GL one (the scene's buffers are released under the GL lock).
    pub gl: bool,
    pub device: &'a wgpu::Device,
    pub queue: &'a wgpu::Queue,
    pub material_layout: &'a wgpu::BindGroupLayout,
    pub sampler: &'a wgpu::Sampler,
}

impl Uploader<'_> {
    /// Uploads a scene once: vertices, indices, textures and materials.
    pub fn scene(&self, scene: &Scene) -> GpuScene {
        use wgpu::util::DeviceExt;
        let mut vertices = Vec::with_capacity(scene.vertex_count());
        let mut indices: Vec<u32> = Vec::with_capacity(scene.triangle_count() * 3);
        let mut draws = Vec::new();
        let mut order: Vec<usize> = (0..scene.meshes.len()).collect();
        order.sort_by_key(|&i| scene.meshes[i].material);
        for i in order {
            let m = &scene.meshes[i];
            let id = match scene.owners[i] {
                Owner::Stage => 0,
                Owner::Object(k) => scene.objects[k].id,
            };
            let base = vertices.len() as u32;
            for (j, p) in m.positions.iter().enumerate() {
                vertices.push(Vertex {
                    position: p.to_array(),
                    normal: m.normals[j].to_array(),
                    uv: m.uvs[j].to_array(),
                    instance: id,
                });
            }
            let first = indices.len() as u32;
            indices.extend(m.triangles.iter().flat_map(|t| t.map(|k| k + base)));
            let b = modnav_scene::Aabb::from_points(m.positions.iter().copied());
            draws.push(Draw {
                first,
                count: m.triangles.len() as u32 * 3,
                material: m.material,
                min: b.min,
                max: b.max,
            });
        }
        if vertices.is_empty() {
            vertices.push(Vertex::zeroed());
        }
        if indices.is_empty() {
            indices.extend([0, 0, 0]);
        }
        let vbuf = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("vertices"),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        });
        let ibuf = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("indices"),
            contents: bytemuck::cast_slice(&indices),
            usage: wgpu::BufferUsages::INDEX,
        });
        let white = modnav_scene::Texture { name: "white".into(), width: 1, height: 1, rgba8: vec![255; 4] };
        let textures: Vec<wgpu::TextureView> =
            scene.textures.iter().chain(std::iter::once(&white)).map(|t| self.texture(t)).collect();
        let materials = scene
            .materials
            .iter()
            .map(|m| {
                let buf = self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("material"),
                    contents: bytemuck::cast_slice(&m.base_color),
                    usage: wgpu::BufferUsages::UNIFORM,
                });
                let view = &textures[m.base_color_texture.unwrap_or(textures.len() - 1).min(textures.len() - 1)];
                self.device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("material"),
                    layout: self.material_layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: buf.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(view) },
                        wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(self.sampler) },
                    ],
                })
            })
            .collect();
        let variant: Vec<(bool, bool)> =
            scene.materials.iter().map(|m| (!m.double_sided, m.base_color_texture.is_some())).collect();
        let mut variants = variant.clone();
        variants.sort_unstable();
        variants.dedup();
        GpuScene(super::exit_gate::Gated::new(
            SceneBuffers { vertices: vbuf, indices: ibuf, draws, materials, variant, variants },
            self.gl,
        ))
    }

    fn texture(&self, t: &modnav_scene::Texture) -> wgpu::TextureView {
        use wgpu::util::DeviceExt;
        let (levels, data) = mip_chain(t.width, t.height, &t.rgba8);
        let tex = self.device.create_texture_with_data(
            self.queue,
            &wgpu::TextureDescriptor {
                label: Some("base colour"),
                size: wgpu::Extent3d { width: t.width, height: t.height, depth_or_array_layers: 1 },
                mip_level_count: levels,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: wgpu::TextureFormat::Rgba8UnormSrgb,
                usage: wgpu::TextureUsages::TEXTURE_BINDING,
                view_formats: &[],
            },
            wgpu::util::TextureDataOrder::LayerMajor,
            &data,
        );
        tex.create_view(&Default::default())
    }
}

/// The full mip chain of an sRGB RGBA8 image (2×2 box filter in linear light, alpha linear),
/// level 0 first, as one buffer; returns the level count.
pub fn mip_chain(width: u32, height: u32, rgba: &[u8]) -> (u32, Vec<u8>) {
    let to_lin: Vec<f32> = (0..256).map(|v| modnav_core::srgb_to_linear(v as f32 / 255.0)).collect();
    let levels = 32 - width.max(height).max(1).leading_zeros();
    let mut out = rgba.to_vec();
    let (mut w, mut h) = (width as usize, height as usize);
    let mut prev: Vec<u8> = rgba.to_vec();
    for _ in 1..levels {
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let mut next = vec![0u8; nw * nh * 4];
        for y in 0..nh {
            for x in 0..nw {
                let mut acc = [0f32; 4];
                let mut n = 0.0;
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let (sx, sy) = ((2 * x + dx).min(w - 1), (2 * y + dy).min(h - 1));
                    let p = &prev[(sy * w + sx) * 4..(sy * w + sx) * 4 + 4];
                    for c in 0..3 {
                        acc[c] += to_lin[p[c] as usize];
                    }
                    acc[3] += p[3] as f32 / 255.0;
                    n += 1.0;
                }
                let o = &mut next[(y * nw + x) * 4..(y * nw + x) * 4 + 4];
                for c in 0..3 {
                    o[c] = (modnav_core::linear_to_srgb(acc[c] / n) * 255.0).round().clamp(0.0, 255.0) as u8;
                }
                o[3] = (acc[3] / n * 255.0).round().clamp(0.0, 255.0) as u8;
            }
        }
        out.extend_from_slice(&next);
        prev = next;
        (w, h) = (nw, nh);
    }
    (levels, out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_levels_and_linear_light_average() {
        // 2×2 black/white: level 1 is the linear mean 0.5, sRGB 188; 8×4 has 4 levels.
        let px = [[0u8, 0, 0, 255], [255, 255, 255, 255], [255, 255, 255, 255], [0, 0, 0, 255]];
        let (n, data) = mip_chain(2, 2, &px.concat());
        assert_eq!(n, 2);
        assert_eq!(&data[16..20], &[188, 188, 188, 255]);
        let (n, data) = mip_chain(8, 4, &[9u8; 8 * 4 * 4]);
        assert_eq!(n, 4);
        assert_eq!(data.len(), (32 + 8 + 2 + 1) * 4);
        assert!(data.iter().all(|v| *v == 9), "a flat image stays flat");
    }
}
