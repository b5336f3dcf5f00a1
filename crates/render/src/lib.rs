//! The simulator's eyes: RGB, z-depth (metres) and instance-id sensors rendered offscreen with
//! wgpu ([`Renderer`]; a GPU when there is one, else Mesa's software Vulkan, lavapipe), and a
//! parry3d ray-cast depth + semantic sensor ([`RaycastSensor`]) used as the independent reference, and
//! a CPU rasteriser for depth + semantic ([`CpuRasterizer`]: no driver, fastest on CPUs for big scenes).
//!
//! * [`gpu`] — the wgpu renderer ([`Renderer::from_env`], [`Renderer::render_batch`]).
//! * [`cpu`] — [`CpuRasterizer`]; [`raycast`] — [`RaycastSensor`], the reference.
//! * [`output`] — a frame as `rgb.png`, `depth.npy`, `semantic.npy` and pictures (`modnav render`).
//! * [`bench`] — frames per second (`modnav bench render`).
//! * [`service`] — [`SensorService`]: one device rendering many workers' poses in shared batches.
//! * [`pool`] — [`WorkerPool`]: worker threads that have ended before the process exits (GL).

pub mod bench;
pub mod cpu;
pub mod gpu;
pub mod output;
pub mod pool;
pub mod raycast;
pub mod service;

pub use cpu::CpuRasterizer;
pub use gpu::{close_for_exit, mip_chain, Backend, Frame, GpuScene, Renderer, Sensors, MAX_BATCH};
pub use pool::WorkerPool;
pub use raycast::RaycastSensor;
pub use service::{SensorClient, SensorService, ServiceStats};

/// Why rendering failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RenderError {
    /// No graphics adapter or device could be opened.
    #[error("no graphics adapter: {0}")]
    NoAdapter(String),
    /// The backend setting is not one of the accepted values.
    #[error("graphics backend: {0}")]
    Backend(String),
    /// The device failed while rendering.
    #[error("graphics device: {0}")]
    Device(String),
}
