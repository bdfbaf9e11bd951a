//! The window's GPU resources: the surface on the shared [`Gpu`] set-up (`surface.rs`, which
//! the pumped window shares), the scene's [`Renderer`], egui's renderer and state, and the
//! panel cache.

use super::surface::WindowSurface;
use crate::AppError;
use proxemic_render::{Gpu, Renderer};
use std::sync::Arc;
use std::time::Instant;
use winit::event_loop::ActiveEventLoop;
use winit::window::Window;

/// GPU resources of the window, kept apart from the session's state.
pub(super) struct Gfx {
    pub(super) window: Arc<Window>,
    pub(super) surface: wgpu::Surface<'static>,
    pub(super) gpu: Gpu,
    pub(super) config: wgpu::SurfaceConfiguration,
    pub(super) renderer: Renderer,
    pub(super) egui_renderer: egui_wgpu::Renderer,
    pub(super) egui_state: egui_winit::State,
    /// The panels drawn at [`super::PANEL_HZ`]; `None` when the surface cannot be copied into.
    pub(super) panel_cache: Option<PanelCache>,
    pub(super) can_copy_into_surface: bool,
}

/// The panels' last drawing, and the scene rect (surface pixels) it was drawn round.
pub(super) struct PanelCache {
    pub(super) texture: wgpu::Texture,
    pub(super) view: wgpu::TextureView,
    pub(super) size_px: [u32; 2],
    pub(super) scene_rect_px: [u32; 4],
    pub(super) drawn_at: Instant,
    /// The window's frame count when it was drawn.
    pub(super) drawn_at_frame: u64,
}

impl PanelCache {
    pub(super) fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        size_px: [u32; 2],
    ) -> Self {
        let (texture, view) =
            proxemic_render::offscreen::render_target(device, "panels", format, size_px);
        Self {
            texture,
            view,
            size_px,
            scene_rect_px: [0; 4],
            drawn_at: Instant::now(),
            drawn_at_frame: 0,
        }
    }

    /// The rectangles round the scene, `[x, y, w, h]` in pixels: above, below, left, right.
    pub(super) fn panel_rects(&self) -> Vec<[u32; 4]> {
        let [w, h] = self.size_px;
        let [x0, y0, x1, y1] = self.scene_rect_px;
        [
            [0, 0, w, y0],
            [0, y1, w, h.saturating_sub(y1)],
            [0, y0, x0, y1.saturating_sub(y0)],
            [x1, y0, w.saturating_sub(x1), y1.saturating_sub(y0)],
        ]
        .into_iter()
        .filter(|r| r[2] > 0 && r[3] > 0)
        .collect()
    }

    /// Encodes the copy of its panel rectangles onto `target`, the surface texture.
    pub(super) fn copy_panels(&self, encoder: &mut wgpu::CommandEncoder, target: &wgpu::Texture) {
        for [x, y, w, h] in self.panel_rects() {
            let origin = wgpu::Origin3d { x, y, z: 0 };
            encoder.copy_texture_to_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.texture,
                    mip_level: 0,
                    origin,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyTextureInfo {
                    texture: target,
                    mip_level: 0,
                    origin,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
            );
        }
    }
}

impl Gfx {
    pub(super) fn new(event_loop: &ActiveEventLoop, size_px: [u32; 2]) -> Result<Gfx, AppError> {
        let WindowSurface {
            window,
            surface,
            gpu,
            config,
            can_copy_into_surface,
        } = WindowSurface::open(event_loop, size_px, "proxemic")?;
        let renderer = Renderer::new(&gpu.device, config.format);
        let egui_renderer = egui_wgpu::Renderer::new(
            &gpu.device,
            config.format,
            egui_wgpu::RendererOptions::default(),
        );
        let ctx = egui::Context::default();
        // Dark panels set the scene's light arena apart (and do not depend on the desktop).
        ctx.set_theme(egui::Theme::Dark);
        let egui_state = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            None,
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        Ok(Gfx {
            window,
            surface,
            gpu,
            config,
            renderer,
            egui_renderer,
            egui_state,
            panel_cache: None,
            can_copy_into_surface,
        })
    }

    pub(super) fn resize(&mut self, w: u32, h: u32) {
        if w > 0 && h > 0 {
            self.config.width = w;
            self.config.height = h;
            self.surface.configure(&self.gpu.device, &self.config);
        }
    }

    /// Encodes egui's `jobs` into `target`: cleared first (the panel cache) or over what is
    /// there (the scene). Returns egui's extra command buffers, to submit before `encoder`'s.
    pub(super) fn egui_pass(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        jobs: &[egui::ClippedPrimitive],
        screen: &egui_wgpu::ScreenDescriptor,
        clear: bool,
    ) -> Vec<wgpu::CommandBuffer> {
        let extra = self.egui_renderer.update_buffers(
            &self.gpu.device,
            &self.gpu.queue,
            encoder,
            jobs,
            screen,
        );
        let mut pass = encoder
            .begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("egui"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: if clear {
                            wgpu::LoadOp::Clear(wgpu::Color::BLACK)
                        } else {
                            wgpu::LoadOp::Load
                        },
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            })
            .forget_lifetime();
        self.egui_renderer.render(&mut pass, jobs, screen);
        extra
    }
}
