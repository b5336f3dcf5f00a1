//! One submission: a render pass per view into its layer of the targets (visible meshes nearest
//! first), copies into the readback buffer, then one map and the copy into [`Frame`]s.

use super::cull::visible_nearest_first;
use super::frame::{Frame, Sensors, Targets};
use super::pipelines::Pipelines;
use super::upload::GpuScene;
use crate::RenderError;

fn attach(view: &wgpu::TextureView, c: wgpu::Color) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    let ops = wgpu::Operations { load: wgpu::LoadOp::Clear(c), store: wgpu::StoreOp::Store };
    Some(wgpu::RenderPassColorAttachment { view, depth_slice: None, resolve_target: None, ops })
}

/// The views of a submission: view-projection and eye per view, their cameras already uploaded
/// at `stride` bytes apart behind `camera_bg`.
pub(super) struct Views<'a> {
    pub vps: &'a [(glam::Mat4, glam::Vec3)],
    pub camera_bg: &'a wgpu::BindGroup,
    pub stride: usize,
}

/// Records the passes and copies of `views` (pipelines for `scene.variants` already made).
pub(super) fn encode(
    device: &wgpu::Device,
    pipelines: &Pipelines,
    t: &Targets,
    scene: &GpuScene,
    views: &Views<'_>,
    sensors: Sensors,
    order: &mut Vec<(u32, u32)>,
) -> wgpu::CommandBuffer {
    let mask = sensors.mask();
    let h = t.height;
    let mut enc = device.create_command_encoder(&Default::default());
    let wanted = [sensors.rgb, sensors.depth, sensors.semantic];
    for (i, (vp, eye)) in views.vps.iter().enumerate() {
        {
            let v = &t.views[i];
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("sensors"),
                color_attachments: &[
                    attach(&v[0], wgpu::Color::BLACK).filter(|_| mask & 1 != 0),
                    attach(&v[1], wgpu::Color::TRANSPARENT).filter(|_| mask & 2 != 0),
                    attach(&v[2], wgpu::Color::TRANSPARENT).filter(|_| mask & 4 != 0),
                ],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &t.depth_view,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, views.camera_bg, &[(i * views.stride) as u32]);
            pass.set_vertex_buffer(0, scene.vertices.slice(..));
            pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
            let (mut bound, mut variant) = (usize::MAX, None);
            visible_nearest_first(scene.draws.iter().enumerate().map(|(j, d)| (j, d.min, d.max)), vp, *eye, order);
            for &(_, j) in order.iter() {
                let d = &scene.draws[j as usize];
                if let Some(bg) = scene.materials.get(d.material) {
                    // Every material has a bind group and a variant (both made in the upload).
                    let (cull, textured) = scene.variant[d.material];
                    if variant != Some((cull, textured)) {
                        pass.set_pipeline(pipelines.get(mask, cull, textured));
                        variant = Some((cull, textured));
                    }
                    if bound != d.material {
                        pass.set_bind_group(1, bg, &[]);
                        bound = d.material;
                    }
                    pass.draw_indexed(d.first..d.first + d.count, 0, 0..1);
                }
            }
        }
        let mut offset = t.frame_bytes * i as u64;
        for ((tex, row), want) in [&t.color, &t.depth_lin, &t.semantic].into_iter().zip(t.row).zip(wanted) {
            if want {
                let mut src = tex.as_image_copy();
                src.origin.z = i as u32;
                enc.copy_texture_to_buffer(
                    src,
                    wgpu::TexelCopyBufferInfo {
                        buffer: &t.readback,
                        layout: wgpu::TexelCopyBufferLayout {
                            offset,
                            bytes_per_row: Some(row),
                            rows_per_image: Some(h),
                        },
                    },
                    wgpu::Extent3d { width: t.width, height: h, depth_or_array_layers: 1 },
                );
            }
            offset += (row * h) as u64;
        }
    }
    enc.finish()
}

/// Maps the readback buffer once and copies `n` frames of `w × h` into `out[first..]` (grown as
/// needed), reusing the frames' image memory; sensors not asked for come back 0×0.
pub(super) fn read_back(
    device: &wgpu::Device,
    t: &Targets,
    n: usize,
    (w, h): (u32, u32),
    sensors: Sensors,
    (out, first): (&mut Vec<Frame>, usize),
    g: &mut super::exit_gate::Entered,
) -> Result<(), RenderError> {
    let used = t.frame_bytes * n as u64;
    let slice = t.readback.slice(..used);
    slice.map_async(wgpu::MapMode::Read, |_| {});
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Device(e.to_string()))?;
    let data = slice.get_mapped_range().map_err(|e| RenderError::Device(format!("readback: {e:?}")))?;
    // Decoding is CPU work on mapped memory: another thread may draw meanwhile.
    g.without_gl(|| {
        for i in 0..n {
            let base = (t.frame_bytes * i as u64) as usize;
            let at = |k: usize| base + t.row[..k].iter().map(|r| (r * h) as usize).sum::<usize>();
            let (cb, db, sb) = (at(0), at(1), at(2));
            let (cr, dr, sr) = (t.row[0] as usize, t.row[1] as usize, t.row[2] as usize);
            if out.len() <= first + i {
                out.push(Frame::empty());
            }
            let f = &mut out[first + i];
            let dims = |on: bool| if on { (w, h) } else { (0, 0) };
            (f.rgb.width, f.rgb.height) = dims(sensors.rgb);
            (f.depth.width, f.depth.height) = dims(sensors.depth);
            (f.semantic.width, f.semantic.height) = dims(sensors.semantic);
            let (rgb, depth, sem) = (&mut f.rgb.data, &mut f.depth.data, &mut f.semantic.data);
            rgb.clear();
            depth.clear();
            sem.clear();
            for y in 0..h as usize {
                if sensors.rgb {
                    let c = &data[cb + y * cr..cb + y * cr + w as usize * 4];
                    rgb.extend(c.chunks_exact(4).map(|p| [p[0], p[1], p[2]]));
                }
                if sensors.depth {
                    let d = &data[db + y * dr..db + y * dr + w as usize * 4];
                    depth.extend(d.chunks_exact(4).map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]])));
                }
                if sensors.semantic {
                    let s = &data[sb + y * sr..sb + y * sr + w as usize * 4];
                    sem.extend(s.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]])));
                }
            }
        }
    });
    drop(data);
    t.readback.unmap();
    Ok(())
}
