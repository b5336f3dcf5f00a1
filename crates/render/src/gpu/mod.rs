//! The wgpu sensor renderer: one render pass with three colour targets (RGB, linear depth,
//! instance id) over a depth buffer, read back with wgpu's 256-byte row alignment handled.
//!
//! * [`backend`] — [`Backend`] (auto / Vulkan / GL, `MODNAV_BACKEND`) and opening a device.
//! * [`pipelines`] — GPU data layouts, target formats, one pipeline per sensor set × culling × texture.
//! * [`frame`] — [`Frame`], [`Sensors`] and the reusable render targets.
//! * [`cull`] — frustum culling and nearest-first draw order.
//! * [`upload`] — [`GpuScene`]: buffers, mipmapped textures, materials.
//! * [`draw`] — the passes, copies and readback of one submission.
//! * `exit_gate` — every device use holds a shared gate that process exit closes (Mesa's GL
//!   teardown at exit crashed threads still rendering).

pub mod backend;
pub mod cull;
pub mod draw;
mod exit_gate;
pub mod frame;
pub mod pipelines;
pub mod upload;

pub use backend::Backend;
pub use frame::{Frame, Sensors};
pub use upload::{mip_chain, GpuScene};

/// Ends device use for good before the process exits (`modnav` calls it when a command is done):
/// waits for the renders other threads have in flight; any later device use, a renderer's drop
/// included, blocks until the process is gone. Exiting while other threads may still render is
/// then safe on every backend (Mesa's GL teardown at exit would run under them). An `atexit`
/// handler does the same at `exit`, but runs after handlers registered later than the first
/// device (`exit_gate::close` says which). Call it with nothing left to drop.
pub fn close_for_exit() {
    exit_gate::close();
}

use crate::RenderError;
use frame::Targets;
use modnav_core::{Intrinsics, Pose};
use pipelines::{CameraUniform, Pipelines, DEPTH_BITS, DEPTH_LIN};

/// The most poses one submission renders ([`Renderer::render_batch`] splits longer lists).
pub const MAX_BATCH: usize = 16;

/// The renderer: a device, the sensor pipelines and reusable targets.
pub struct Renderer {
    /// The adapter in use, e.g. `Gl Cpu 'llvmpipe (LLVM 15.0.6, 256 bits)'`.
    pub adapter: String,
    inner: exit_gate::Gated<Inner>,
}

/// The device and everything made on it (dropped under the exit gate).
struct Inner {
    device: wgpu::Device,
    queue: wgpu::Queue,
    pipelines: Pipelines,
    camera_buf: wgpu::Buffer,
    camera_bg: wgpu::BindGroup,
    camera_stride: u32,
    /// Per-submission scratch: camera uniforms, and each view's view-projection and eye.
    scratch: (Vec<u8>, Vec<(glam::Mat4, glam::Vec3)>),
    sampler: wgpu::Sampler,
    targets: Option<Targets>,
    unlit: bool,
    /// Per-view scratch: visible draws as (distance key, draw index), nearest first.
    order: Vec<(u32, u32)>,
}

impl Renderer {
    /// Opens a device on the process' backend ([`Backend::from_env`]: `--backend`, else
    /// `MODNAV_BACKEND`, else auto).
    pub fn from_env() -> Result<Self, RenderError> {
        Self::new(Backend::from_env()?)
    }

    /// Opens a device on `backend`. Without any adapter, the error names `mesa-vulkan-drivers`.
    pub fn new(backend: Backend) -> Result<Self, RenderError> {
        // Opening takes the GL lock whatever the backend (Auto may end on GL).
        let _g = exit_gate::enter(true);
        let d = backend::open(backend)?;
        let gl = d.adapter.get_info().backend == wgpu::Backend::Gl;
        exit_gate::arm();
        let renderable = |f: wgpu::TextureFormat| {
            d.adapter.get_texture_format_features(f).allowed_usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
        };
        let depth_format = if renderable(DEPTH_LIN) { DEPTH_LIN } else { DEPTH_BITS };
        // Pipelines for the sensor sets asked for are made on first use.
        let pipelines = Pipelines::new(&d.device, depth_format);
        // One camera slot per pose of a batch, at the device's uniform offset alignment.
        let align = d.device.limits().min_uniform_buffer_offset_alignment;
        let camera_stride = (std::mem::size_of::<CameraUniform>() as u32).div_ceil(align) * align;
        let camera_buf = d.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: camera_stride as u64 * MAX_BATCH as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_bg = d.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera"),
            layout: &pipelines.camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &camera_buf,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<CameraUniform>() as u64),
                }),
            }],
        });
        let sampler = d.device.create_sampler(&wgpu::SamplerDescriptor {
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        Ok(Self {
            adapter: d.name,
            inner: exit_gate::Gated::new(
                Inner {
                    device: d.device,
                    queue: d.queue,
                    pipelines,
                    camera_buf,
                    camera_bg,
                    camera_stride,
                    scratch: Default::default(),
                    sampler,
                    targets: None,
                    unlit: false,
                    order: Vec::new(),
                },
                gl,
            ),
        })
    }

    /// Draw texture × base colour only, without lighting (for colour tests).
    pub fn set_unlit(&mut self, unlit: bool) {
        self.inner.unlit = unlit;
    }

    /// Uploads a scene once: vertices, indices, textures and materials.
    pub fn upload(&self, scene: &modnav_scene::Scene) -> GpuScene {
        let _g = exit_gate::enter(self.inner.gl());
        upload::Uploader {
            gl: self.inner.gl(),
            device: &self.inner.device,
            queue: &self.inner.queue,
            material_layout: &self.inner.pipelines.material_layout,
            sampler: &self.inner.sampler,
        }
        .scene(scene)
    }

    /// Renders RGB, depth and semantic from a camera `pose` (world frame, looking down its −Z).
    pub fn render(&mut self, scene: &GpuScene, pose: &Pose, k: &Intrinsics) -> Result<Frame, RenderError> {
        self.render_sensors(scene, pose, k, Sensors::ALL)
    }

    /// Renders and reads back only the `sensors` asked for (the others come back empty, 0×0).
    /// Meshes whose bounding box lies outside the view frustum are not drawn.
    pub fn render_sensors(
        &mut self,
        scene: &GpuScene,
        pose: &Pose,
        k: &Intrinsics,
        sensors: Sensors,
    ) -> Result<Frame, RenderError> {
        Ok(self.render_batch(scene, std::slice::from_ref(pose), k, sensors)?.remove(0))
    }

    /// Renders a batch of poses (several agents, or a pose sweep) with the same intrinsics: up to
    /// [`MAX_BATCH`] poses per submission, each into its own layer of the targets, all read back
    /// with one map; longer lists are split. Frames come back in pose order.
    pub fn render_batch(
        &mut self,
        scene: &GpuScene,
        poses: &[Pose],
        k: &Intrinsics,
        sensors: Sensors,
    ) -> Result<Vec<Frame>, RenderError> {
        let mut out = Vec::with_capacity(poses.len());
        self.render_batch_into(scene, poses, k, sensors, &mut out)?;
        Ok(out)
    }

    /// [`Renderer::render_batch`] into `frames`, reusing their images' memory: once warm, a loop
    /// over batches allocates nothing per frame. `frames` ends with one frame per pose.
    pub fn render_batch_into(
        &mut self,
        scene: &GpuScene,
        poses: &[Pose],
        k: &Intrinsics,
        sensors: Sensors,
        frames: &mut Vec<Frame>,
    ) -> Result<(), RenderError> {
        let mut g = exit_gate::enter(self.inner.gl());
        frames.truncate(poses.len());
        for (c, chunk) in poses.chunks(MAX_BATCH).enumerate() {
            self.inner.render_chunk(scene, chunk, k, sensors, (frames, c * MAX_BATCH), &mut g)?;
        }
        Ok(())
    }
}

impl Inner {
    /// One submission of at most [`MAX_BATCH`] poses into `out[first..]`.
    fn render_chunk(
        &mut self,
        scene: &GpuScene,
        poses: &[Pose],
        k: &Intrinsics,
        sensors: Sensors,
        (out, first): (&mut Vec<Frame>, usize),
        g: &mut exit_gate::Entered,
    ) -> Result<(), RenderError> {
        let proj =
            glam::camera::rh::proj::directx::perspective(k.vfov(), k.width as f32 / k.height as f32, k.near, k.far);
        let stride = self.camera_stride as usize;
        // Scratch kept across calls: no allocation per submission once warm.
        let (mut cams, mut vps) = std::mem::take(&mut self.scratch);
        cams.clear();
        cams.resize(stride * poses.len(), 0);
        vps.clear();
        for (i, pose) in poses.iter().enumerate() {
            let view = pose.matrix().inverse();
            let cam = CameraUniform {
                view_proj: (proj * view).to_cols_array_2d(),
                flags: [if self.unlit { 1.0 } else { 0.0 }, 0.0, 0.0, 0.0],
            };
            cams[i * stride..i * stride + std::mem::size_of::<CameraUniform>()]
                .copy_from_slice(bytemuck::bytes_of(&cam));
            vps.push((proj * view, pose.position));
        }
        self.queue.write_buffer(&self.camera_buf, 0, &cams);
        let result = self.draw_and_read(scene, &vps, k, sensors, (out, first), g);
        self.scratch = (cams, vps);
        result
    }

    /// Draws `vps.len()` views (cameras already uploaded) and reads them back into `out[first..]`.
    fn draw_and_read(
        &mut self,
        scene: &GpuScene,
        vps: &[(glam::Mat4, glam::Vec3)],
        k: &Intrinsics,
        sensors: Sensors,
        (out, first): (&mut Vec<Frame>, usize),
        g: &mut exit_gate::Entered,
    ) -> Result<(), RenderError> {
        // The (culling, texture) variants this scene's materials use, made before the pass borrows them.
        for &(cull, textured) in &scene.variants {
            self.pipelines.make(&self.device, sensors.mask(), cull, textured);
        }
        let (w, h, n) = (k.width, k.height, vps.len() as u32);
        if self.targets.as_ref().is_none_or(|t| !t.fits(w, h, n)) {
            self.targets = Some(Targets::new(&self.device, w, h, n, self.pipelines.depth_format));
        }
        let t = self.targets.as_ref().expect("targets");
        let views = draw::Views { vps, camera_bg: &self.camera_bg, stride: self.camera_stride as usize };
        let commands = draw::encode(&self.device, &self.pipelines, t, scene, &views, sensors, &mut self.order);
        self.queue.submit([commands]);
        draw::read_back(&self.device, t, vps.len(), (w, h), sensors, (out, first), g)
    }
}
