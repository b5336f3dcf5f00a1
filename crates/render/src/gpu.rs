//! The wgpu sensor renderer: one render pass with three colour targets (RGB, linear depth,
//! instance id) over a depth buffer, read back with wgpu's 256-byte row alignment handled.

use crate::RenderError;
use bytemuck::{Pod, Zeroable};
use modnav_core::{DepthF32, Intrinsics, Pose, Rgb8, SemanticU32};
use modnav_scene::{Owner, Scene};

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct Vertex {
    position: [f32; 3],
    normal: [f32; 3],
    uv: [f32; 2],
    instance: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
struct CameraUniform {
    view_proj: [[f32; 4]; 4],
    flags: [f32; 4],
}

/// Which graphics backend to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// Any: a GPU if there is one, else Mesa's software Vulkan (lavapipe) or GL (llvmpipe).
    Auto,
    /// Vulkan only (lavapipe on machines without a GPU).
    Vulkan,
    /// OpenGL (llvmpipe through EGL) only.
    Gl,
}

static CHOSEN: std::sync::OnceLock<Backend> = std::sync::OnceLock::new();

impl Backend {
    /// The backend for this process: the one [`Backend::choose`] set (the CLI's `--backend`), else
    /// `MODNAV_BACKEND` (`vulkan`, `gl`, `auto`), else `Auto`.
    pub fn from_env() -> Self {
        if let Some(b) = CHOSEN.get() {
            return *b;
        }
        Self::parse(&std::env::var("MODNAV_BACKEND").unwrap_or_default()).unwrap_or(Backend::Auto)
    }

    /// `auto`, `vulkan` (`vk`) or `gl` (`gles`, `opengl`); empty is `auto`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "" | "auto" => Ok(Backend::Auto),
            "vulkan" | "vk" => Ok(Backend::Vulkan),
            "gl" | "gles" | "opengl" => Ok(Backend::Gl),
            o => Err(format!("unknown backend `{o}` (expected auto, vulkan or gl)")),
        }
    }

    /// Fixes the backend every later [`Backend::from_env`] returns (first call wins).
    pub fn choose(self) {
        let _ = CHOSEN.set(self);
    }
}

/// An observation from the sensors.
#[derive(Debug, Clone)]
pub struct Frame {
    /// sRGB colour.
    pub rgb: Rgb8,
    /// z-depth in metres; 0 where nothing is drawn.
    pub depth: DepthF32,
    /// Instance ids; 0 for the stage and where nothing is drawn.
    pub semantic: SemanticU32,
}

struct Draw {
    first: u32,
    count: u32,
    material: usize,
    min: glam::Vec3,
    max: glam::Vec3,
}

/// Which sensors to read back (all three are drawn in one pass).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sensors {
    /// RGB.
    pub rgb: bool,
    /// Depth.
    pub depth: bool,
    /// Semantic.
    pub semantic: bool,
}

impl Sensors {
    /// All three.
    pub const ALL: Sensors = Sensors { rgb: true, depth: true, semantic: true };
}

/// Whether the box `[min, max]` lies entirely outside one of the frustum planes of `m` (view-projection).
pub(crate) fn outside_frustum(m: &glam::Mat4, min: glam::Vec3, max: glam::Vec3) -> bool {
    let r = [m.row(0), m.row(1), m.row(2), m.row(3)];
    // Left, right, bottom, top, near (z ≥ 0 in wgpu's NDC), far.
    let planes = [r[3] + r[0], r[3] - r[0], r[3] + r[1], r[3] - r[1], r[2], r[3] - r[2]];
    planes.iter().any(|p| {
        // The box corner farthest along the plane normal.
        let c = glam::Vec3::new(
            if p.x >= 0.0 { max.x } else { min.x },
            if p.y >= 0.0 { max.y } else { min.y },
            if p.z >= 0.0 { max.z } else { min.z },
        );
        p.truncate().dot(c) + p.w < 0.0
    })
}

/// A scene uploaded to the GPU.
pub struct GpuScene {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    draws: Vec<Draw>,
    materials: Vec<wgpu::BindGroup>,
    /// Per material: its pipeline variant (culls back faces, samples a texture).
    variant: Vec<(bool, bool)>,
    /// The distinct variants of `variant`.
    variants: Vec<(bool, bool)>,
}

struct Targets {
    width: u32,
    height: u32,
    layers: u32,
    color: wgpu::Texture,
    depth_lin: wgpu::Texture,
    semantic: wgpu::Texture,
    /// Per layer: the three colour-target views.
    views: Vec<[wgpu::TextureView; 3]>,
    depth_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    row: [u32; 3],
    /// Bytes of one frame's three images in `readback`.
    frame_bytes: u64,
}

/// The renderer: a device, the sensor pipeline and reusable targets.
pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The adapter in use, e.g. `Vulkan Cpu 'llvmpipe (LLVM 15.0.6, 256 bits)'`.
    pub adapter: String,
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    /// Per sensor set (bit 0 RGB, 1 depth, 2 semantic) × back-face culling × texture, made on first use.
    pipelines: Vec<Option<wgpu::RenderPipeline>>,
    depth_format: wgpu::TextureFormat,
    camera_buf: wgpu::Buffer,
    camera_bg: wgpu::BindGroup,
    camera_stride: u32,
    /// Per-submission scratch: camera uniforms, and each view's view-projection and eye.
    scratch: (Vec<u8>, Vec<(glam::Mat4, glam::Vec3)>),
    material_layout: wgpu::BindGroupLayout,
    sampler: wgpu::Sampler,
    targets: Option<Targets>,
    unlit: bool,
    /// Per-view scratch: visible draws as (distance key, draw index), nearest first.
    order: Vec<(u32, u32)>,
}

/// Index into `Renderer::pipelines` of the sensor set `mask` with or without back-face culling,
/// sampling a texture or not (without RGB nothing is sampled: one pipeline for both).
fn pipeline_slot(mask: usize, cull: bool, textured: bool) -> usize {
    (mask * 2 + cull as usize) * 2 + (textured && mask & 1 != 0) as usize
}

/// The most poses one submission renders ([`Renderer::render_batch`] splits longer lists).
pub const MAX_BATCH: usize = 16;

const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
const DEPTH_LIN: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// The depth target where R32Float cannot be rendered to (wgpu's GL backend): the f32's bits.
const DEPTH_BITS: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
const SEMANTIC: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

fn attach(view: &wgpu::TextureView, c: wgpu::Color) -> Option<wgpu::RenderPassColorAttachment<'_>> {
    let ops = wgpu::Operations { load: wgpu::LoadOp::Clear(c), store: wgpu::StoreOp::Store };
    Some(wgpu::RenderPassColorAttachment { view, depth_slice: None, resolve_target: None, ops })
}

fn padded(bytes_per_row: u32) -> u32 {
    bytes_per_row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

impl Renderer {
    /// Opens a device on `backend`. Without any adapter, the error names `mesa-vulkan-drivers`.
    pub fn new(backend: Backend) -> Result<Self, RenderError> {
        // Auto tries Vulkan (a GPU, else lavapipe) first and GL only when Vulkan has no adapter:
        // initialising EGL next to Vulkan for nothing logs errors and has crashed Mesa at exit.
        let order: &[wgpu::Backends] = match backend {
            Backend::Auto => &[wgpu::Backends::VULKAN, wgpu::Backends::GL],
            Backend::Vulkan => &[wgpu::Backends::VULKAN],
            Backend::Gl => &[wgpu::Backends::GL],
        };
        let mut last = String::from("no backend tried");
        let mut found = None;
        for &backends in order {
            let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
            desc.backends = backends;
            let instance = wgpu::Instance::new(desc);
            match pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: None,
                apply_limit_buckets: false,
            })) {
                Ok(a) => {
                    found = Some(a);
                    break;
                }
                Err(e) => last = format!("{backends:?}: {e}"),
            }
        }
        let adapter = found.ok_or_else(|| {
            RenderError::NoAdapter(format!(
                "{last}; install Mesa's software Vulkan driver (apt-get install mesa-vulkan-drivers libvulkan1) or a GPU driver"
            ))
        })?;
        let info = adapter.get_info();
        let adapter_name = format!("{:?} {:?} '{}'", info.backend, info.device_type, info.name);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("modnav"),
            required_features: wgpu::Features::empty(),
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| RenderError::NoAdapter(format!("device on {adapter_name}: {e}")))?;
        let renderable = |f: wgpu::TextureFormat| {
            adapter.get_texture_format_features(f).allowed_usages.contains(wgpu::TextureUsages::RENDER_ATTACHMENT)
        };
        let depth_format = if renderable(DEPTH_LIN) { DEPTH_LIN } else { DEPTH_BITS };
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sensors.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../../shaders/sensors.wgsl").into()),
        });
        let camera_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("camera"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<CameraUniform>() as u64),
                },
                count: None,
            }],
        });
        let material_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("sensors"),
            bind_group_layouts: &[Some(&camera_layout), Some(&material_layout)],
            immediate_size: 0,
        });
        // Pipelines for the sensor sets asked for are made on first use (see `pipeline`).
        // One camera slot per pose of a batch, at the device's uniform offset alignment.
        let camera_stride = (std::mem::size_of::<CameraUniform>() as u32)
            .div_ceil(device.limits().min_uniform_buffer_offset_alignment)
            * device.limits().min_uniform_buffer_offset_alignment;
        let camera_buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("camera"),
            size: camera_stride as u64 * MAX_BATCH as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let camera_bg = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("camera"),
            layout: &camera_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &camera_buf,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<CameraUniform>() as u64),
                }),
            }],
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            address_mode_u: wgpu::AddressMode::Repeat,
            address_mode_v: wgpu::AddressMode::Repeat,
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        Ok(Self {
            device,
            queue,
            adapter: adapter_name,
            shader,
            layout,
            pipelines: (0..=pipeline_slot(7, true, true)).map(|_| None).collect(),
            depth_format,
            camera_buf,
            camera_bg,
            camera_stride,
            scratch: Default::default(),
            material_layout,
            sampler,
            targets: None,
            unlit: false,
            order: Vec::new(),
        })
    }

    /// The pipeline drawing only the targets of `mask` (bit 0 RGB, 1 depth, 2 semantic; the others
    /// are left unbound and their shading is compiled out), culling back faces or not, sampling the
    /// base-colour texture or not.
    fn pipeline(&mut self, mask: usize, cull: bool, textured: bool) -> &wgpu::RenderPipeline {
        let slot = pipeline_slot(mask, cull, textured);
        if self.pipelines[slot].is_none() {
            let on = |bit: usize| mask & (1 << bit) != 0;
            let vertex_layout = wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Vertex>() as u64,
                step_mode: wgpu::VertexStepMode::Vertex,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Uint32],
            };
            let target = |bit: usize, format| {
                on(bit).then_some(wgpu::ColorTargetState { format, blend: None, write_mask: wgpu::ColorWrites::ALL })
            };
            let flag = |b: bool| if b { 1.0 } else { 0.0 };
            let constants = [("SHADE_RGB", flag(on(0))), ("TEXTURED", flag(on(0) && textured))];
            let compilation_options = wgpu::PipelineCompilationOptions { constants: &constants, ..Default::default() };
            let bits = self.depth_format != DEPTH_LIN;
            let p = self.device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("sensors"),
                layout: Some(&self.layout),
                vertex: wgpu::VertexState {
                    module: &self.shader,
                    entry_point: Some("vs_main"),
                    buffers: &[Some(vertex_layout)],
                    compilation_options: Default::default(),
                },
                fragment: Some(wgpu::FragmentState {
                    module: &self.shader,
                    entry_point: Some(if bits { "fs_main_bits" } else { "fs_main" }),
                    targets: &[target(0, COLOR), target(1, self.depth_format), target(2, SEMANTIC)],
                    compilation_options,
                }),
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: cull.then_some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: wgpu::TextureFormat::Depth32Float,
                    depth_write_enabled: Some(true),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                multiview_mask: None,
                cache: None,
            });
            self.pipelines[slot] = Some(p);
        }
        self.pipelines[slot].as_ref().expect("made above")
    }

    /// Draw texture × base colour only, without lighting (for colour tests).
    pub fn set_unlit(&mut self, unlit: bool) {
        self.unlit = unlit;
    }

    /// Uploads a scene once: vertices, indices, textures and materials.
    pub fn upload(&self, scene: &Scene) -> GpuScene {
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
                    layout: &self.material_layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: buf.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(view) },
                        wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&self.sampler) },
                    ],
                })
            })
            .collect();
        let variant: Vec<(bool, bool)> =
            scene.materials.iter().map(|m| (!m.double_sided, m.base_color_texture.is_some())).collect();
        let mut variants = variant.clone();
        variants.sort_unstable();
        variants.dedup();
        GpuScene { vertices: vbuf, indices: ibuf, draws, materials, variant, variants }
    }

    fn texture(&self, t: &modnav_scene::Texture) -> wgpu::TextureView {
        use wgpu::util::DeviceExt;
        let (levels, data) = mip_chain(t.width, t.height, &t.rgba8);
        let tex = self.device.create_texture_with_data(
            &self.queue,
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

    fn targets(&mut self, w: u32, h: u32, layers: u32) -> &Targets {
        if self.targets.as_ref().is_none_or(|t| t.width != w || t.height != h || t.layers < layers) {
            let mk = |format, usage, layers| {
                self.device.create_texture(&wgpu::TextureDescriptor {
                    label: None,
                    size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: layers },
                    mip_level_count: 1,
                    sample_count: 1,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage,
                    view_formats: &[],
                })
            };
            let rt = wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC;
            let row = [padded(w * 4), padded(w * 4), padded(w * 4)];
            let frame_bytes = (row.iter().sum::<u32>() * h) as u64;
            let readback = self.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("readback"),
                size: frame_bytes * layers as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            let (color, depth_lin, semantic) =
                (mk(COLOR, rt, layers), mk(self.depth_format, rt, layers), mk(SEMANTIC, rt, layers));
            let layer_view = |t: &wgpu::Texture, i: u32| {
                t.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: i,
                    array_layer_count: Some(1),
                    ..Default::default()
                })
            };
            let views = (0..layers)
                .map(|i| [layer_view(&color, i), layer_view(&depth_lin, i), layer_view(&semantic, i)])
                .collect();
            let depth = mk(wgpu::TextureFormat::Depth32Float, wgpu::TextureUsages::RENDER_ATTACHMENT, 1);
            self.targets = Some(Targets {
                width: w,
                height: h,
                layers,
                depth_view: depth.create_view(&Default::default()),
                color,
                depth_lin,
                semantic,
                views,
                readback,
                row,
                frame_bytes,
            });
        }
        self.targets.as_ref().expect("targets")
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
        frames.truncate(poses.len());
        for (c, chunk) in poses.chunks(MAX_BATCH).enumerate() {
            self.render_chunk(scene, chunk, k, sensors, frames, c * MAX_BATCH)?;
        }
        Ok(())
    }

    fn render_chunk(
        &mut self,
        scene: &GpuScene,
        poses: &[Pose],
        k: &Intrinsics,
        sensors: Sensors,
        out: &mut Vec<Frame>,
        first: usize,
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
        let result = self.draw_and_read(scene, &vps, k, sensors, out, first);
        self.scratch = (cams, vps);
        result
    }

    /// Draws `vps.len()` views (view-projection and eye; cameras already uploaded) into `out[first..]`
    /// (grown as needed).
    fn draw_and_read(
        &mut self,
        scene: &GpuScene,
        vps: &[(glam::Mat4, glam::Vec3)],
        k: &Intrinsics,
        sensors: Sensors,
        out: &mut Vec<Frame>,
        first: usize,
    ) -> Result<(), RenderError> {
        let stride = self.camera_stride as usize;
        let (w, h) = (k.width, k.height);
        // Only the targets asked for are drawn (a frame with none asked for draws all three).
        let mask = match sensors.rgb as usize | (sensors.depth as usize) << 1 | (sensors.semantic as usize) << 2 {
            0 => 7,
            m => m,
        };
        // The (culling, texture) variants this scene's materials use, made before the pass borrows them.
        for &(cull, textured) in &scene.variants {
            self.pipeline(mask, cull, textured);
        }
        self.targets(w, h, vps.len() as u32);
        let t = self.targets.as_ref().expect("targets");
        let mut enc = self.device.create_command_encoder(&Default::default());
        let wanted = [sensors.rgb, sensors.depth, sensors.semantic];
        let mut order = std::mem::take(&mut self.order);
        for (i, (vp, eye)) in vps.iter().enumerate() {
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
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_bind_group(0, &self.camera_bg, &[(i * stride) as u32]);
                pass.set_vertex_buffer(0, scene.vertices.slice(..));
                pass.set_index_buffer(scene.indices.slice(..), wgpu::IndexFormat::Uint32);
                let (mut bound, mut variant) = (usize::MAX, None);
                // Visible draws nearest first: the depth test then rejects hidden fragments before
                // they are shaded (software rasterisers gain most at high resolutions).
                order.clear();
                order.extend(scene.draws.iter().enumerate().filter(|(_, d)| !outside_frustum(vp, d.min, d.max)).map(
                    |(j, d)| {
                        // A box around the eye (the stage's rooms) goes last: it lies behind the rest.
                        let near = eye.clamp(d.min, d.max);
                        let dist = if near == *eye { f32::INFINITY } else { (near - *eye).length_squared() };
                        (dist.to_bits(), j as u32)
                    },
                ));
                order.sort_unstable();
                for &(_, j) in order.iter() {
                    let d = &scene.draws[j as usize];
                    if let Some(bg) = scene.materials.get(d.material) {
                        // Every material has a bind group and a variant (both made in `upload`).
                        let (cull, textured) = scene.variant[d.material];
                        if variant != Some((cull, textured)) {
                            let p = self.pipelines[pipeline_slot(mask, cull, textured)].as_ref().expect("made above");
                            pass.set_pipeline(p);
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
                        wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
                    );
                }
                offset += (row * h) as u64;
            }
        }
        self.queue.submit([enc.finish()]);
        self.order = order;
        let used = t.frame_bytes * vps.len() as u64;
        let slice = t.readback.slice(..used);
        slice.map_async(wgpu::MapMode::Read, |_| {});
        self.device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Device(e.to_string()))?;
        {
            let data = slice.get_mapped_range().map_err(|e| RenderError::Device(format!("readback: {e:?}")))?;
            for i in 0..vps.len() {
                let base = (t.frame_bytes * i as u64) as usize;
                let at = |k: usize| base + t.row[..k].iter().map(|r| (r * h) as usize).sum::<usize>();
                let (cb, db, sb) = (at(0), at(1), at(2));
                let (cr, dr, sr) = (t.row[0] as usize, t.row[1] as usize, t.row[2] as usize);
                if out.len() <= first + i {
                    out.push(Frame {
                        rgb: Rgb8 { width: 0, height: 0, data: Vec::new() },
                        depth: DepthF32 { width: 0, height: 0, data: Vec::new() },
                        semantic: SemanticU32 { width: 0, height: 0, data: Vec::new() },
                    });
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
        }
        t.readback.unmap();
        Ok(())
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
