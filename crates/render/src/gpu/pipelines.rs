//! The sensor pipelines: GPU data layouts, target formats, bind-group layouts and one render
//! pipeline per sensor set × back-face culling × texture, made on first use from
//! `shaders/sensors.wgsl`.

use bytemuck::{Pod, Zeroable};

/// One vertex as the shader reads it.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(super) struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    pub instance: u32,
}

/// One camera's uniform block.
#[repr(C)]
#[derive(Clone, Copy, Pod, Zeroable)]
pub(super) struct CameraUniform {
    pub view_proj: [[f32; 4]; 4],
    pub flags: [f32; 4],
}

pub(super) const COLOR: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;
pub(super) const DEPTH_LIN: wgpu::TextureFormat = wgpu::TextureFormat::R32Float;
/// The depth target where R32Float cannot be rendered to (wgpu's GL backend): the f32's bits.
pub(super) const DEPTH_BITS: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;
pub(super) const SEMANTIC: wgpu::TextureFormat = wgpu::TextureFormat::R32Uint;

/// The shader source every pipeline is made from.
pub const SHADER: &str = include_str!("../../../../shaders/sensors.wgsl");

/// Index into the pipeline table of the sensor set `mask` (bit 0 RGB, 1 depth, 2 semantic) with or
/// without back-face culling, sampling a texture or not (without RGB nothing is sampled: one
/// pipeline for both).
pub(super) fn pipeline_slot(mask: usize, cull: bool, textured: bool) -> usize {
    (mask * 2 + cull as usize) * 2 + (textured && mask & 1 != 0) as usize
}

/// The shader, its layouts and the pipelines made so far.
pub(super) struct Pipelines {
    shader: wgpu::ShaderModule,
    layout: wgpu::PipelineLayout,
    pub camera_layout: wgpu::BindGroupLayout,
    pub material_layout: wgpu::BindGroupLayout,
    /// The linear-depth target's format: [`DEPTH_LIN`], or [`DEPTH_BITS`] where it cannot be drawn to.
    pub depth_format: wgpu::TextureFormat,
    slots: Vec<Option<wgpu::RenderPipeline>>,
}

impl Pipelines {
    /// The shader and layouts on `device`; `depth_format` as [`Pipelines::depth_format`].
    pub fn new(device: &wgpu::Device, depth_format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("sensors.wgsl"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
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
        Self {
            shader,
            layout,
            camera_layout,
            material_layout,
            depth_format,
            slots: (0..=pipeline_slot(7, true, true)).map(|_| None).collect(),
        }
    }

    /// Makes (once) the pipeline drawing only the targets of `mask` (bit 0 RGB, 1 depth,
    /// 2 semantic; the others are left unbound and their shading is compiled out), culling back
    /// faces or not, sampling the base-colour texture or not.
    pub fn make(&mut self, device: &wgpu::Device, mask: usize, cull: bool, textured: bool) {
        let slot = pipeline_slot(mask, cull, textured);
        if self.slots[slot].is_some() {
            return;
        }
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
        let p = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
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
        self.slots[slot] = Some(p);
    }

    /// A pipeline [`Pipelines::make`] made.
    pub fn get(&self, mask: usize, cull: bool, textured: bool) -> &wgpu::RenderPipeline {
        self.slots[pipeline_slot(mask, cull, textured)].as_ref().expect("made before the pass")
    }
}
