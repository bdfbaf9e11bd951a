//! The one GPU set-up of proxemic: an adapter and a device with the limits and features that
//! both the offscreen target and the viewer's window need, opened the same way for both.

use super::RenderError;

/// A device and queue, with the adapter they were opened on (cheap to clone: wgpu's handles
/// are shared, so several offscreen targets can draw on one device).
#[derive(Clone)]
pub struct Gpu {
    /// The adapter (a window configures its surface from it).
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter it runs on (name, backend, device type).
    pub adapter_info: wgpu::AdapterInfo,
}

impl Gpu {
    /// Opens the first suitable adapter of the backends `WGPU_BACKEND` allows (all by
    /// default), for offscreen images. Without one the error says which packages provide a
    /// software adapter.
    pub fn new() -> Result<Gpu, RenderError> {
        let desc = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
        let backends = desc.backends;
        Gpu::open(&wgpu::Instance::new(desc), backends, None)
    }

    /// Opens an adapter of `instance` (made for `backends`) that can present to
    /// `compatible_surface` when there is one (a window's), and a device on it.
    pub fn open(
        instance: &wgpu::Instance,
        backends: wgpu::Backends,
        compatible_surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Gpu, RenderError> {
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface,
            apply_limit_buckets: false,
        }))
        .map_err(|e| RenderError::NoAdapter {
            backends: if backends.is_empty() {
                "none: WGPU_BACKEND names no backend".to_string()
            } else {
                format!("{backends:?}")
            },
            source: e,
        })?;
        let adapter_info = adapter.get_info();
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("proxemic"),
            required_features: wgpu::Features::empty(),
            // WebGL2-level limits run on GL through llvmpipe too (and on Vulkan through
            // lavapipe); image and window sizes up to the adapter's own maximum.
            required_limits:
                wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(RenderError::Device)?;
        Ok(Gpu {
            adapter,
            device,
            queue,
            adapter_info,
        })
    }

    /// `"<adapter name> (<backend>, <device type>)"`, for logs and benchmark reports.
    pub fn describe(&self) -> String {
        let i = &self.adapter_info;
        format!("{} ({:?}, {:?})", i.name, i.backend, i.device_type)
    }
}
