//! Which graphics backend the sensors use, and opening a device on it.

use crate::RenderError;

/// Which graphics backend to use.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// The fastest working adapter: a GPU through Vulkan if there is one; on machines without one,
    /// Mesa's llvmpipe through GL (1.1–2.2× lavapipe's frame rate on the sensor benchmark), else
    /// lavapipe.
    Auto,
    /// Vulkan only (lavapipe on machines without a GPU).
    Vulkan,
    /// OpenGL (llvmpipe through EGL) only.
    Gl,
}

static CHOSEN: std::sync::OnceLock<Backend> = std::sync::OnceLock::new();

/// The values [`Backend::parse`] accepts, for messages.
pub const ACCEPTED: &str = "auto, vulkan (vk) or gl (gles, opengl)";

impl Backend {
    /// The backend for this process: the one [`Backend::choose`] set (the CLI's `--backend`), else
    /// `MODNAV_BACKEND` (`auto`, `vulkan`, `gl`; unset or empty is `auto`). An unknown value is an
    /// error naming the variable and the accepted values.
    pub fn from_env() -> Result<Self, RenderError> {
        if let Some(b) = CHOSEN.get() {
            return Ok(*b);
        }
        let v = std::env::var("MODNAV_BACKEND").unwrap_or_default();
        Self::parse(&v).map_err(|_| RenderError::Backend(format!("MODNAV_BACKEND=`{v}`: expected {ACCEPTED}")))
    }

    /// `auto`, `vulkan` (`vk`) or `gl` (`gles`, `opengl`); empty is `auto`.
    pub fn parse(s: &str) -> Result<Self, String> {
        match s.trim().to_ascii_lowercase().as_str() {
            "" | "auto" => Ok(Backend::Auto),
            "vulkan" | "vk" => Ok(Backend::Vulkan),
            "gl" | "gles" | "opengl" => Ok(Backend::Gl),
            o => Err(format!("unknown backend `{o}` (expected {ACCEPTED})")),
        }
    }

    /// Fixes the backend every later [`Backend::from_env`] returns (first call wins).
    pub fn choose(self) {
        let _ = CHOSEN.set(self);
    }
}

/// An open device: the adapter's description, the device and its queue.
pub(super) struct Device {
    pub adapter: wgpu::Adapter,
    pub name: String,
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
}

/// What `Auto` resolved to in this process (probed once).
static AUTO: std::sync::OnceLock<wgpu::Backends> = std::sync::OnceLock::new();

/// An adapter on `backends`, or why there is none.
fn adapter_on(backends: wgpu::Backends) -> Result<wgpu::Adapter, String> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: None,
        apply_limit_buckets: false,
    }))
    .map_err(|e| format!("{backends:?}: {e}"))
}

/// `Auto`'s choice: Vulkan when it has a GPU (not a CPU adapter), else GL when it opens an adapter
/// (llvmpipe on CPU-only machines, faster than lavapipe), else Vulkan (lavapipe), else GL.
fn resolve_auto() -> wgpu::Backends {
    *AUTO.get_or_init(|| {
        let vulkan = adapter_on(wgpu::Backends::VULKAN).ok();
        let gpu = vulkan.as_ref().is_some_and(|a| a.get_info().device_type != wgpu::DeviceType::Cpu);
        drop(vulkan);
        if gpu {
            wgpu::Backends::VULKAN
        } else if adapter_on(wgpu::Backends::GL).is_ok() {
            wgpu::Backends::GL
        } else {
            wgpu::Backends::VULKAN
        }
    })
}

/// Opens a device on `backend`. Without any adapter, the error names `mesa-vulkan-drivers`.
pub(super) fn open(backend: Backend) -> Result<Device, RenderError> {
    // Both backends may be loaded in one process (Auto probes Vulkan, then opens GL): safe since
    // device use holds the exit gate (`exit_gate`: the crash at exit was Mesa's GL teardown under
    // a thread still rendering, not the two drivers side by side).
    let order: Vec<wgpu::Backends> = match backend {
        Backend::Auto => {
            let first = resolve_auto();
            vec![first, if first == wgpu::Backends::GL { wgpu::Backends::VULKAN } else { wgpu::Backends::GL }]
        }
        Backend::Vulkan => vec![wgpu::Backends::VULKAN],
        Backend::Gl => vec![wgpu::Backends::GL],
    };
    let mut last = String::from("no backend tried");
    let mut found = None;
    for backends in order {
        match adapter_on(backends) {
            Ok(a) => {
                found = Some(a);
                break;
            }
            Err(e) => last = e,
        }
    }
    let adapter = found.ok_or_else(|| {
        RenderError::NoAdapter(format!(
            "{last}; install Mesa's software Vulkan driver (apt-get install mesa-vulkan-drivers libvulkan1) or a GPU driver"
        ))
    })?;
    let info = adapter.get_info();
    let name = format!("{:?} {:?} '{}'", info.backend, info.device_type, info.name);
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("modnav"),
        required_features: wgpu::Features::empty(),
        required_limits: adapter.limits(),
        ..Default::default()
    }))
    .map_err(|e| RenderError::NoAdapter(format!("device on {name}: {e}")))?;
    Ok(Device { adapter, name, device, queue })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_unknown_ones_list_the_accepted_values() {
        assert_eq!(Backend::parse(" GL "), Ok(Backend::Gl));
        assert_eq!(Backend::parse(""), Ok(Backend::Auto));
        assert_eq!(Backend::parse("vk"), Ok(Backend::Vulkan));
        let e = Backend::parse("metal").unwrap_err();
        assert!(e.contains("metal") && e.contains(ACCEPTED), "{e}");
    }
}
