//! What a render gives back ([`Frame`], [`Sensors`]) and the reusable render targets and readback
//! buffer behind it, with wgpu's 256-byte row alignment.

use super::pipelines::{COLOR, SEMANTIC};
use modnav_core::{DepthF32, Rgb8, SemanticU32};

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

impl Frame {
    /// A frame with no images (0×0), to be filled.
    pub fn empty() -> Self {
        Frame {
            rgb: Rgb8 { width: 0, height: 0, data: Vec::new() },
            depth: DepthF32 { width: 0, height: 0, data: Vec::new() },
            semantic: SemanticU32 { width: 0, height: 0, data: Vec::new() },
        }
    }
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

    /// The targets drawn: bit 0 RGB, 1 depth, 2 semantic (a frame with none asked for draws all three).
    pub fn mask(self) -> usize {
        match self.rgb as usize | (self.depth as usize) << 1 | (self.semantic as usize) << 2 {
            0 => 7,
            m => m,
        }
    }
}

/// The colour targets (array textures, one layer per pose of a batch), the depth buffer and the
/// readback buffer, reused while the size fits.
pub(super) struct Targets {
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    pub color: wgpu::Texture,
    pub depth_lin: wgpu::Texture,
    pub semantic: wgpu::Texture,
    /// Per layer: the three colour-target views.
    pub views: Vec<[wgpu::TextureView; 3]>,
    pub depth_view: wgpu::TextureView,
    pub readback: wgpu::Buffer,
    /// Padded bytes per row of the three images.
    pub row: [u32; 3],
    /// Bytes of one frame's three images in `readback`.
    pub frame_bytes: u64,
}

/// `bytes_per_row` rounded up to wgpu's copy alignment.
pub(super) fn padded(bytes_per_row: u32) -> u32 {
    bytes_per_row.div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT) * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT
}

impl Targets {
    /// Targets for `layers` frames of `w × h`; the linear depth in `depth_format`.
    pub fn new(device: &wgpu::Device, w: u32, h: u32, layers: u32, depth_format: wgpu::TextureFormat) -> Self {
        let mk = |format, usage, layers| {
            device.create_texture(&wgpu::TextureDescriptor {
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
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: frame_bytes * layers as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let (color, depth_lin, semantic) =
            (mk(COLOR, rt, layers), mk(depth_format, rt, layers), mk(SEMANTIC, rt, layers));
        let layer_view = |t: &wgpu::Texture, i: u32| {
            t.create_view(&wgpu::TextureViewDescriptor {
                dimension: Some(wgpu::TextureViewDimension::D2),
                base_array_layer: i,
                array_layer_count: Some(1),
                ..Default::default()
            })
        };
        let views =
            (0..layers).map(|i| [layer_view(&color, i), layer_view(&depth_lin, i), layer_view(&semantic, i)]).collect();
        let depth = mk(wgpu::TextureFormat::Depth32Float, wgpu::TextureUsages::RENDER_ATTACHMENT, 1);
        Targets {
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
        }
    }

    /// Whether these targets hold `layers` frames of `w × h`.
    pub fn fits(&self, w: u32, h: u32, layers: u32) -> bool {
        self.width == w && self.height == h && self.layers >= layers
    }
}
