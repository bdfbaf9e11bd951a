//! The window: a winit event loop that steps the [`Session`] on a fixed-step accumulator each
//! frame, draws the scene with the headless path's [`Renderer`] straight into the surface
//! texture, then egui on top; screenshots read the surface texture back.
//!
//! On a software rasteriser (Mesa's lavapipe) drawing egui's panels costs far more than the
//! scene: filling their pixels every frame held the window to about 23 fps. So the panels are
//! drawn into a texture of their own at [`PANEL_HZ`] (but not within [`PANEL_MIN_FRAMES`]
//! frames of the last time; at once on input over them or a change of layout), and each frame
//! copies that texture's panel rectangles round the freshly drawn scene. What egui draws over the scene (tooltips, pop-ups) is drawn every frame.
//! Surfaces that cannot be copied into draw every panel every frame.

use super::panels::{ControlsPanel, LessonPanel, PanelOutput, Panels};
use super::session::{Session, UiCommand};
use super::{AppError, GpuError, ScreenshotError, ViewOptions, ViewReport, WindowError};
use proxemic_core::sim::people::KeyboardInput;
use proxemic_render::offscreen::padded_row_bytes;
use proxemic_render::{Camera, Image, ReadbackError, Renderer, View};
use std::path::Path;
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// Walking speed of the keyboard person, m/s.
pub const WALK_MPS: f64 = 1.2;
/// Stepping-back speed, m/s.
pub const STEP_BACK_MPS: f64 = 0.5;
/// Turning rate, rad/s.
pub const TURN_RADPS: f64 = 1.5;

/// How often the panels are redrawn without input over them, Hz: their numbers and plots stay
/// live while the scene runs at the display's rate.
pub const PANEL_HZ: f64 = 5.0;

/// Fewest scene frames between two timed redraws of the panels: on a machine so loaded that
/// one panel drawing outlasts 1/[`PANEL_HZ`], the panels would otherwise be drawn every frame
/// and the scene with them.
pub const PANEL_MIN_FRAMES: u64 = 4;

/// Held movement keys.
#[derive(Debug, Default, Clone, Copy)]
struct Keys {
    forward: bool,
    back: bool,
    left: bool,
    right: bool,
}

impl Keys {
    fn input(&self) -> KeyboardInput {
        let forward_mps = match (self.forward, self.back) {
            (true, false) => WALK_MPS,
            (false, true) => -STEP_BACK_MPS,
            _ => 0.0,
        };
        let turn_radps = match (self.left, self.right) {
            (true, false) => TURN_RADPS,
            (false, true) => -TURN_RADPS,
            _ => 0.0,
        };
        KeyboardInput {
            forward_mps,
            turn_radps,
        }
    }
}

/// GPU resources of the window, kept apart from the session's state.
struct Gfx {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    device: wgpu::Device,
    queue: wgpu::Queue,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    egui_renderer: egui_wgpu::Renderer,
    egui_state: egui_winit::State,
    adapter: String,
    /// The panels drawn at [`PANEL_HZ`]; `None` when the surface cannot be copied into.
    panel_cache: Option<PanelCache>,
    can_copy_into_surface: bool,
}

/// The panels' last drawing, and the scene rect (surface pixels) it was drawn round.
struct PanelCache {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    size_px: [u32; 2],
    scene_rect_px: [u32; 4],
    drawn_at: Instant,
    /// The window's frame count when it was drawn.
    drawn_at_frame: u64,
}

impl PanelCache {
    fn new(device: &wgpu::Device, format: wgpu::TextureFormat, size_px: [u32; 2]) -> Self {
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
    fn panel_rects(&self) -> Vec<[u32; 4]> {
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
}

struct App {
    options: ViewOptions,
    session: Session,
    panels: Panels,
    gfx: Option<Gfx>,
    keys: Keys,
    commands: Vec<UiCommand>,
    /// Scripted commands still to apply, by frame number.
    script: Vec<(u64, UiCommand)>,
    /// What the lesson panel showed when the panels were last drawn.
    drawn_lesson_key: Option<[usize; 4]>,
    last_frame: Option<Instant>,
    first_frame: Option<Instant>,
    frames: u64,
    fps: f64,
    error: Option<AppError>,
    screenshot_written: Option<std::path::PathBuf>,
}

/// Opens the window and runs until it is closed (or `--exit` after the screenshot).
pub fn run(options: ViewOptions, session: Session) -> Result<ViewReport, AppError> {
    run_scripted(options, session, Vec::new())
}

/// [`run`] with `script`: each `(frame, command)` is applied before frame number `frame`
/// (1 is the first) is stepped and drawn, as if its panel had asked for it; so a test or a
/// demo drives a real window the way a user would.
pub fn run_scripted(
    options: ViewOptions,
    session: Session,
    script: Vec<(u64, UiCommand)>,
) -> Result<ViewReport, AppError> {
    let event_loop = EventLoop::new().map_err(WindowError::from)?;
    event_loop.set_control_flow(ControlFlow::Poll);
    let worlds_dir = options
        .worlds_dir
        .clone()
        .unwrap_or_else(|| "worlds".into());
    let panels = Panels::new(
        ControlsPanel::new(&worlds_dir, &options.screenshot_path),
        LessonPanel::new(&session.world().file),
        options.hide_panels,
    );
    let mut app = App {
        options,
        session,
        panels,
        gfx: None,
        keys: Keys::default(),
        commands: Vec::new(),
        script,
        drawn_lesson_key: None,
        last_frame: None,
        first_frame: None,
        frames: 0,
        fps: 0.0,
        error: None,
        screenshot_written: None,
    };
    event_loop.run_app(&mut app).map_err(WindowError::from)?;
    if let Some(e) = app.error {
        return Err(e);
    }
    let elapsed_s = match (app.first_frame, app.last_frame) {
        (Some(a), Some(b)) => (b - a).as_secs_f64(),
        _ => 0.0,
    };
    Ok(ViewReport {
        frames: app.frames,
        // The first frame compiles shaders: the rate is over the frames after it.
        mean_fps: if app.frames > 1 && elapsed_s > 0.0 {
            (app.frames - 1) as f64 / elapsed_s
        } else {
            0.0
        },
        adapter: app
            .gfx
            .as_ref()
            .map(|g| g.adapter.clone())
            .unwrap_or_default(),
        screenshot: app.screenshot_written.take(),
        sim_time_s: app.session.sim().time_s(),
    })
}

impl Gfx {
    fn new(event_loop: &ActiveEventLoop, size_px: [u32; 2]) -> Result<Gfx, AppError> {
        let attrs = Window::default_attributes()
            .with_title("proxemic")
            .with_inner_size(winit::dpi::PhysicalSize::new(size_px[0], size_px[1]));
        let window = Arc::new(event_loop.create_window(attrs).map_err(WindowError::from)?);
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .map_err(GpuError::from)?;
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: Some(&surface),
            apply_limit_buckets: false,
        }))
        .map_err(GpuError::NoAdapter)?;
        let info = adapter.get_info();
        let adapter_name = format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("proxemic view"),
            required_features: wgpu::Features::empty(),
            required_limits:
                wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(GpuError::from)?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&adapter, size.width.max(1), size.height.max(1))
            .ok_or(GpuError::SurfaceUnsuited)?;
        let caps = surface.get_capabilities(&adapter);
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
        surface.configure(&device, &config);
        let renderer = Renderer::new(&device, config.format);
        let egui_renderer = egui_wgpu::Renderer::new(
            &device,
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
            Some(device.limits().max_texture_dimension_2d as usize),
        );
        Ok(Gfx {
            window,
            surface,
            device,
            queue,
            config,
            renderer,
            egui_renderer,
            egui_state,
            adapter: adapter_name,
            panel_cache: None,
            can_copy_into_surface,
        })
    }

    fn resize(&mut self, w: u32, h: u32) {
        if w > 0 && h > 0 {
            self.config.width = w;
            self.config.height = h;
            self.surface.configure(&self.device, &self.config);
        }
    }
}

/// A camera that fits the frame's arena into `rect_px` (`[x0, y0, x1, y1]` in surface pixels)
/// of a surface of `size_px`: the renderer centres on the surface, so the view centre is moved
/// by the rect's offset from the surface centre.
pub fn camera_for_rect(
    bounds_in_world_m: [f64; 4],
    rect_px: [f64; 4],
    size_px: [u32; 2],
) -> Camera {
    let margin_m = 0.5;
    let [x0, y0, x1, y1] = bounds_in_world_m;
    let span_x = (x1 - x0 + 2.0 * margin_m).max(1e-3);
    let span_y = (y1 - y0 + 2.0 * margin_m).max(1e-3);
    let (rw, rh) = (
        (rect_px[2] - rect_px[0]).max(1.0),
        (rect_px[3] - rect_px[1]).max(1.0),
    );
    let px_per_m = (rw / span_x).min(rh / span_y);
    let rect_center = [
        (rect_px[0] + rect_px[2]) / 2.0,
        (rect_px[1] + rect_px[3]) / 2.0,
    ];
    let offset = [
        rect_center[0] - size_px[0] as f64 / 2.0,
        rect_center[1] - size_px[1] as f64 / 2.0,
    ];
    Camera::Fixed {
        center_in_world_m: [
            (x0 + x1) / 2.0 - offset[0] / px_per_m,
            // Pixel y grows down, world y up.
            (y0 + y1) / 2.0 + offset[1] / px_per_m,
        ],
        px_per_m,
    }
}

impl App {
    fn key(&mut self, code: KeyCode, pressed: bool) {
        let before = self.keys.input();
        match code {
            KeyCode::KeyW | KeyCode::ArrowUp => self.keys.forward = pressed,
            KeyCode::KeyS | KeyCode::ArrowDown => self.keys.back = pressed,
            KeyCode::KeyA | KeyCode::ArrowLeft => self.keys.left = pressed,
            KeyCode::KeyD | KeyCode::ArrowRight => self.keys.right = pressed,
            KeyCode::KeyT if pressed => self.commands.push(UiCommand::TakeOverTarget),
            KeyCode::KeyH if pressed => self.panels.hidden = !self.panels.hidden,
            _ => {}
        }
        let after = self.keys.input();
        if after != before {
            self.commands.push(UiCommand::KeyInput(after));
        }
    }

    fn redraw(&mut self, event_loop: &ActiveEventLoop) -> Result<(), AppError> {
        let Some(gfx) = self.gfx.as_mut() else {
            return Ok(());
        };
        let now = Instant::now();
        let real_dt_s = self.last_frame.map_or(0.0, |t| (now - t).as_secs_f64());
        if real_dt_s > 0.0 {
            // Smoothed over about ten frames, for the caption.
            self.fps = if self.fps == 0.0 {
                1.0 / real_dt_s
            } else {
                0.9 * self.fps + 0.1 / real_dt_s
            };
        }
        self.last_frame = Some(now);
        self.first_frame.get_or_insert(now);

        // The lesson state the panels drawn this frame show (commands apply after them).
        let lesson_key = self.session.lesson_key();
        let raw = gfx.egui_state.take_egui_input(&gfx.window);
        let had_events = !raw.events.is_empty();
        let mut out = PanelOutput::default();
        let mut scene_rect = egui::Rect::NOTHING;
        let ctx = gfx.egui_state.egui_ctx().clone();
        let (session, panels, fps) = (&self.session, &mut self.panels, self.fps);
        let full = ctx.run_ui(raw, |ui| {
            scene_rect = panels.ui(ui, session, fps, &mut out);
        });
        gfx.egui_state
            .handle_platform_output(&gfx.window, full.platform_output);

        // Commands from keys and panels apply between steps, then time advances.
        let this_frame = self.frames + 1;
        let (due, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.script)
            .into_iter()
            .partition(|(f, _)| *f <= this_frame);
        self.script = later;
        for c in self
            .commands
            .drain(..)
            .chain(out.commands)
            .chain(due.into_iter().map(|(_, c)| c))
        {
            self.session.apply(c);
        }
        self.session.advance_real(real_dt_s);
        self.session.poll_checks();
        // A new caption, prediction point or answer shows at once, not at the timed redraw.
        let lesson_changed = lesson_key != self.drawn_lesson_key;

        let size_px = [gfx.config.width, gfx.config.height];
        let ppp = full.pixels_per_point;
        let mut frame = self.session.frame();
        let rect_px = [
            (scene_rect.min.x * ppp) as f64,
            (scene_rect.min.y * ppp) as f64,
            (scene_rect.max.x * ppp) as f64,
            (scene_rect.max.y * ppp) as f64,
        ];
        // The stamp and scale bar go in the scene area, not under the panels.
        frame.overlay_rect_px = Some(rect_px);
        let camera = self.panels.scene.camera.apply(camera_for_rect(
            frame.bounds_in_world_m,
            rect_px,
            size_px,
        ));
        self.panels.scene.view = Some(View::new(&camera, &frame, size_px));

        self.frames += 1;
        let auto = self
            .options
            .screenshot_after_frames
            .is_some_and(|n| self.frames == n);
        let shot = out
            .screenshot
            .or_else(|| auto.then(|| self.options.screenshot_path.clone()));

        // What egui draws over the scene (tooltips, pop-ups) is drawn every frame; the rest is
        // the panels, drawn into their cache when due.
        let over_scene = scene_rect.shrink(0.5);
        let (overlay, mut panel_shapes): (Vec<_>, Vec<_>) =
            full.shapes.into_iter().partition(|c| {
                c.clip_rect
                    .intersect(c.shape.visual_bounding_rect())
                    .intersects(over_scene)
            });
        let scene_rect_px = [
            rect_px[0].round().clamp(0.0, size_px[0] as f64) as u32,
            rect_px[1].round().clamp(0.0, size_px[1] as f64) as u32,
            rect_px[2].round().clamp(0.0, size_px[0] as f64) as u32,
            rect_px[3].round().clamp(0.0, size_px[1] as f64) as u32,
        ];
        let pointer_on_panels = ctx
            .input(|i| i.pointer.latest_pos())
            .is_some_and(|p| !scene_rect.contains(p));
        let egui_wants_now = full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        let cached = gfx.can_copy_into_surface && !self.options.panels_every_frame;
        let panels_due = match &gfx.panel_cache {
            _ if !cached => true,
            None => true,
            Some(c) => {
                c.size_px != size_px
                    || c.scene_rect_px != scene_rect_px
                    || shot.is_some()
                    || lesson_changed
                    || (had_events && (pointer_on_panels || ctx.egui_wants_keyboard_input()))
                    || (egui_wants_now && pointer_on_panels)
                    || (now - c.drawn_at >= Duration::from_secs_f64(1.0 / PANEL_HZ)
                        && self.frames - c.drawn_at_frame >= PANEL_MIN_FRAMES)
            }
        };
        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size_px,
            pixels_per_point: ppp,
        };

        // Take the deltas out: a TexturesDelta dropped with unapplied ones asserts.
        let mut textures_delta = full.textures_delta;
        let texture_sets = std::mem::take(&mut textures_delta.set);
        let texture_frees = std::mem::take(&mut textures_delta.free);
        for (id, deltas) in &texture_sets {
            for delta in deltas {
                gfx.egui_renderer
                    .update_texture(&gfx.device, &gfx.queue, *id, delta);
            }
        }
        if cached && panels_due {
            let cache = match gfx.panel_cache.take() {
                Some(c) if c.size_px == size_px => c,
                _ => PanelCache::new(&gfx.device, gfx.config.format, size_px),
            };
            let jobs = ctx.tessellate(std::mem::take(&mut panel_shapes), ppp);
            let mut encoder = gfx
                .device
                .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                    label: Some("panels"),
                });
            // Its own submission: egui's vertex buffers are written again for the overlay.
            let extra = egui_pass(gfx, &mut encoder, &cache.view, &jobs, &screen, true);
            gfx.queue
                .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
            self.drawn_lesson_key = lesson_key;
            gfx.panel_cache = Some(PanelCache {
                scene_rect_px,
                drawn_at: now,
                drawn_at_frame: self.frames,
                ..cache
            });
        }
        let texture = match gfx.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                gfx.surface.configure(&gfx.device, &gfx.config);
                return Ok(());
            }
            _ => return Ok(()),
        };
        let view = texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        let mut encoder = gfx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("proxemic view"),
            });
        gfx.renderer.encode(
            &gfx.device,
            &gfx.queue,
            &mut encoder,
            &view,
            size_px,
            &frame,
            &camera,
        );
        let on_top = if let Some(cache) = gfx.panel_cache.as_ref().filter(|_| cached) {
            for [x, y, w, h] in cache.panel_rects() {
                let origin = wgpu::Origin3d { x, y, z: 0 };
                encoder.copy_texture_to_texture(
                    wgpu::TexelCopyTextureInfo {
                        texture: &cache.texture,
                        mip_level: 0,
                        origin,
                        aspect: wgpu::TextureAspect::All,
                    },
                    wgpu::TexelCopyTextureInfo {
                        texture: &texture.texture,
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
            overlay
        } else {
            // No cache: every shape, panels first, every frame.
            panel_shapes.into_iter().chain(overlay).collect()
        };
        let extra = if on_top.is_empty() {
            Vec::new()
        } else {
            let jobs = ctx.tessellate(on_top, ppp);
            egui_pass(gfx, &mut encoder, &view, &jobs, &screen, false)
        };
        let readback = shot.as_ref().map(|_| {
            let buffer = gfx.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("screenshot"),
                size: padded_row_bytes(size_px[0]) as u64 * size_px[1] as u64,
                usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
                mapped_at_creation: false,
            });
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &texture.texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded_row_bytes(size_px[0])),
                        rows_per_image: Some(size_px[1]),
                    },
                },
                wgpu::Extent3d {
                    width: size_px[0],
                    height: size_px[1],
                    depth_or_array_layers: 1,
                },
            );
            buffer
        });
        if shot.is_some() && !gfx.config.usage.contains(wgpu::TextureUsages::COPY_SRC) {
            return Err(GpuError::NoCopySource.into());
        }
        gfx.queue
            .submit(extra.into_iter().chain(std::iter::once(encoder.finish())));
        if let (Some(path), Some(buffer)) = (shot, readback) {
            let image = read_back(&gfx.device, &buffer, size_px, gfx.config.format)
                .map_err(ScreenshotError::from)?;
            save(&image, &path)?;
            self.screenshot_written = Some(path);
        }
        gfx.queue.present(texture);
        for id in &texture_frees {
            gfx.egui_renderer.free_texture(id);
        }
        if auto && self.options.exit_after_screenshot {
            event_loop.exit();
        }
        Ok(())
    }
}

/// Encodes egui's `jobs` into `target`: cleared first (the panel cache) or over what is there
/// (the scene). Returns egui's extra command buffers, to submit before `encoder`'s.
fn egui_pass(
    gfx: &mut Gfx,
    encoder: &mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    jobs: &[egui::ClippedPrimitive],
    screen: &egui_wgpu::ScreenDescriptor,
    clear: bool,
) -> Vec<wgpu::CommandBuffer> {
    let extra = gfx
        .egui_renderer
        .update_buffers(&gfx.device, &gfx.queue, encoder, jobs, screen);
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
    gfx.egui_renderer.render(&mut pass, jobs, screen);
    extra
}

fn save(image: &Image, path: &Path) -> Result<(), ScreenshotError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir)?;
    }
    Ok(image.save_png(path)?)
}

/// Maps the copied surface texture and unpads its rows into RGBA (BGRA surfaces swizzled).
fn read_back(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    size_px: [u32; 2],
    format: wgpu::TextureFormat,
) -> Result<Image, ReadbackError> {
    let (tx, rx) = std::sync::mpsc::channel();
    buffer.map_async(wgpu::MapMode::Read, .., move |r| {
        // The receiver waits below; a send can only fail if it is gone.
        let _ = tx.send(r);
    });
    device
        .poll(wgpu::PollType::wait_indefinitely())
        .map_err(ReadbackError::from)?;
    rx.recv()
        .map_err(ReadbackError::from)?
        .map_err(ReadbackError::from)?;
    let row_bytes = padded_row_bytes(size_px[0]) as usize;
    let tight = size_px[0] as usize * 4;
    let bgra = matches!(
        format,
        wgpu::TextureFormat::Bgra8Unorm | wgpu::TextureFormat::Bgra8UnormSrgb
    );
    let mut rgba = Vec::with_capacity(tight * size_px[1] as usize);
    {
        let mapped = buffer.get_mapped_range(..).map_err(ReadbackError::from)?;
        for row in mapped.chunks_exact(row_bytes) {
            for px in row[..tight].chunks_exact(4) {
                let [a, b, c, _] = [px[0], px[1], px[2], px[3]];
                // The window is opaque: alpha from a compositor-less surface is meaningless.
                if bgra {
                    rgba.extend_from_slice(&[c, b, a, 255]);
                } else {
                    rgba.extend_from_slice(&[a, b, c, 255]);
                }
            }
        }
    }
    buffer.unmap();
    Ok(Image { size_px, rgba })
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.gfx.is_some() {
            return;
        }
        match Gfx::new(event_loop, self.options.size_px) {
            Ok(g) => {
                g.window.request_redraw();
                self.gfx = Some(g);
            }
            Err(e) => {
                self.error = Some(e);
                event_loop.exit();
            }
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(gfx) = self.gfx.as_mut() else {
            return;
        };
        let response = gfx.egui_state.on_window_event(&gfx.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => gfx.resize(size.width, size.height),
            WindowEvent::KeyboardInput { event, .. } if !response.consumed => {
                if let PhysicalKey::Code(code) = event.physical_key
                    && !event.repeat
                {
                    self.key(code, event.state == ElementState::Pressed);
                }
            }
            WindowEvent::RedrawRequested => {
                if let Err(e) = self.redraw(event_loop) {
                    self.error = Some(e);
                    event_loop.exit();
                }
            }
            _ => {}
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        // Continuous: the simulation moves even without input.
        if let Some(g) = &self.gfx {
            g.window.request_redraw();
        }
    }
}
