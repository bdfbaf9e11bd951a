//! A window and its configured surface on the renderer's one GPU set-up: what the viewer's
//! [`super::gfx::Gfx`] and the pumped window of [`crate::pumped`] both draw into.

use crate::{AppError, GpuError, WindowError};
use proxemic_render::Gpu;
use std::sync::Arc;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// A window with its surface configured for the adapter that presents to it.
pub(crate) struct WindowSurface {
    pub(crate) window: Arc<Window>,
    pub(crate) surface: wgpu::Surface<'static>,
    pub(crate) gpu: Gpu,
    pub(crate) config: wgpu::SurfaceConfiguration,
    /// Whether the surface's textures can be copied into (the viewer's panel cache).
    pub(crate) can_copy_into_surface: bool,
}

impl WindowSurface {
    /// Opens a window of `size_px` titled `title` and configures its surface.
    pub(crate) fn open(
        event_loop: &ActiveEventLoop,
        size_px: [u32; 2],
        title: &str,
    ) -> Result<WindowSurface, AppError> {
        let attrs = Window::default_attributes()
            .with_title(title)
            .with_inner_size(winit::dpi::PhysicalSize::new(size_px[0], size_px[1]));
        let window = Arc::new(event_loop.create_window(attrs).map_err(WindowError::from)?);
        let desc = wgpu::InstanceDescriptor::new_with_display_handle_from_env(Box::new(
            event_loop.owned_display_handle(),
        ));
        let backends = desc.backends;
        let instance = wgpu::Instance::new(desc);
        let surface = instance
            .create_surface(window.clone())
            .map_err(GpuError::from)?;
        // The same adapter and device set-up as the offscreen images, for this surface.
        let gpu = Gpu::open(&instance, backends, Some(&surface)).map_err(GpuError::from)?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or(GpuError::SurfaceUnsuited)?;
        let caps = surface.get_capabilities(&gpu.adapter);
        // A non-sRGB format blends in sRGB space, as the offscreen PNGs do, and is what egui
        // expects; its bytes read back straight into a PNG.
        if let Some(f) = caps.formats.iter().find(|f| {
            matches!(
                f,
                wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Rgba8Unorm
            )
        }) {
            config.format = *f;
        }
        if caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
            config.usage |= wgpu::TextureUsages::COPY_SRC;
        }
        let can_copy_into_surface = caps.usages.contains(wgpu::TextureUsages::COPY_DST);
        if can_copy_into_surface {
            config.usage |= wgpu::TextureUsages::COPY_DST;
        }
        surface.configure(&gpu.device, &config);
        Ok(WindowSurface {
            window,
            surface,
            gpu,
            config,
            can_copy_into_surface,
        })
    }

    /// Configures the surface for a new window size (a zero side, a minimised window, is
    /// left alone).
    pub(crate) fn resize(&mut self, w: u32, h: u32) {
        if w > 0 && h > 0 {
            self.config.width = w;
            self.config.height = h;
            self.surface.configure(&self.gpu.device, &self.config);
        }
    }
}
