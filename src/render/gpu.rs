//! The GPU context: one per process, created on first use.
//!
//! The adapter honours `WGPU_BACKEND` (e.g. `vulkan`, `gl`); otherwise any
//! adapter is taken, software ones (Mesa's llvmpipe through Vulkan or
//! GL/EGL) included, so frames render on servers with no GPU and no display.

use crate::error::{InputError, SimError};
use std::sync::OnceLock;

/// The device and queue every renderer in the process shares.
pub struct Gpu {
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// What was chosen, for messages (`name (backend, device type)`).
    pub adapter_info: String,
}

/// Debian packages that provide a software adapter.
pub const ADAPTER_PACKAGES: &str = "`mesa-vulkan-drivers libvulkan1` (Vulkan) or `libegl1 libgl1-mesa-dri` (GL/EGL)";

static GPU: OnceLock<Result<Gpu, String>> = OnceLock::new();

/// The process's GPU context, created on the first call.
pub fn gpu() -> Result<&'static Gpu, SimError> {
    GPU.get_or_init(|| pollster::block_on(create()))
        .as_ref()
        .map_err(|e| SimError::Input(InputError::file("GPU", e.clone())))
}

async fn request(backends: wgpu::Backends) -> Result<wgpu::Adapter, wgpu::RequestAdapterError> {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    desc.backends = backends;
    let instance = wgpu::Instance::new(desc);
    match instance.request_adapter(&wgpu::RequestAdapterOptions::default()).await {
        Ok(a) => Ok(a),
        Err(_) => {
            instance
                .request_adapter(&wgpu::RequestAdapterOptions {
                    force_fallback_adapter: true,
                    ..Default::default()
                })
                .await
        }
    }
}

async fn create() -> Result<Gpu, String> {
    // `WGPU_BACKEND` decides when set; otherwise Vulkan first and GL only
    // if Vulkan has no adapter (probing GL/EGL first prints display
    // warnings on a headless machine).
    let adapter = match wgpu::Backends::from_env() {
        Some(backends) => request(backends).await,
        None => match request(wgpu::Backends::VULKAN).await {
            Ok(a) => Ok(a),
            Err(_) => request(wgpu::Backends::all()).await,
        },
    };
    let adapter = adapter.map_err(|e| {
        format!(
            "no graphics adapter found ({e}); install a software one: Debian packages {ADAPTER_PACKAGES}, \
             or pick a backend with WGPU_BACKEND"
        )
    })?;
    let info = adapter.get_info();
    let (device, queue) = adapter
        .request_device(&wgpu::DeviceDescriptor {
            label: Some("greyhound-sim"),
            required_limits: adapter.limits(),
            ..Default::default()
        })
        .await
        .map_err(|e| format!("the graphics adapter `{}` refused a device: {e}", info.name))?;
    Ok(Gpu {
        device,
        queue,
        adapter_info: format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type),
    })
}
