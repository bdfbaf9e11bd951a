//! The window: a winit event loop that steps the [`Session`] on a fixed-step accumulator each
//! frame, draws the scene with the headless path's [`proxemic_render::Renderer`] straight into the surface
//! texture, then egui on top; screenshots read the surface texture back.
//!
//! On a software rasteriser (Mesa's lavapipe) drawing egui's panels costs far more than the
//! scene: filling their pixels every frame held the window to about 23 fps. So the panels are
//! drawn into a texture of their own at [`PANEL_HZ`] (but not within [`PANEL_MIN_FRAMES`]
//! frames of the last time; at once on input over them or a change of layout), and each frame
//! copies that texture's panel rectangles round the freshly drawn scene. What egui draws over the scene (tooltips, pop-ups) is drawn every frame.
//! Surfaces that cannot be copied into draw every panel every frame.
//!
//! The GPU resources (`window/gfx.rs`) come from the renderer's one set-up,
//! [`proxemic_render::Gpu`]; the frame's GPU steps are in `window/frame.rs`, and screenshots
//! (`window/screenshot.rs`) use the renderer's readback.

mod frame;
mod gfx;
pub(crate) mod screenshot;
pub(crate) mod surface;

use super::panels::{ControlsPanel, LessonPanel, Panels};
use super::session::{Session, UiCommand};
use super::{AppError, ViewOptions, ViewReport, WindowError};
use frame::{
    DrawnScene, PanelsLayout, draw_panel_cache, draw_surface, lay_out_panels, upload_egui_textures,
};
use gfx::Gfx;
use proxemic_core::sim::people::KeyboardInput;
use proxemic_render::{Camera, Frame, View};
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::WindowId;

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
            .map(|g| g.gpu.describe())
            .unwrap_or_default(),
        screenshot: app.screenshot_written.take(),
        sim_time_s: app.session.sim().time_s(),
    })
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
        // The GPU resources are lent to the frame's steps, which borrow the rest of the app.
        let Some(mut gfx) = self.gfx.take() else {
            return Ok(());
        };
        let drawn = self.draw_frame(&mut gfx, event_loop);
        self.gfx = Some(gfx);
        drawn
    }

    /// One frame, step by step: the clock, the panels' layout, the commands and the time
    /// step, the scene's frame and camera, the panel cache when due, then the surface (the
    /// scene, the cached panels, what egui draws over the scene) and the screenshot.
    fn draw_frame(&mut self, gfx: &mut Gfx, event_loop: &ActiveEventLoop) -> Result<(), AppError> {
        let now = Instant::now();
        let real_dt_s = self.tick_clock(now);
        // The lesson state the panels drawn this frame show (commands apply after them).
        let lesson_key = self.session.lesson_key();
        let mut ui = lay_out_panels(gfx, &self.session, &mut self.panels, self.fps);
        self.apply_commands(std::mem::take(&mut ui.out.commands), real_dt_s);
        let size_px = [gfx.config.width, gfx.config.height];
        let (frame, camera) = self.scene(&ui, size_px);

        self.frames += 1;
        let auto = self
            .options
            .screenshot_after_frames
            .is_some_and(|n| self.frames == n);
        let shot = ui
            .out
            .screenshot
            .take()
            .or_else(|| auto.then(|| self.options.screenshot_path.clone()));
        // A new caption, prediction point or answer shows at once, not at the timed redraw;
        // a screenshot shows the panels as they are now.
        let panels_changed = shot.is_some() || lesson_key != self.drawn_lesson_key;

        let screen = egui_wgpu::ScreenDescriptor {
            size_in_pixels: size_px,
            pixels_per_point: ui.full.pixels_per_point,
        };
        let texture_frees = upload_egui_textures(gfx, &mut ui.full.textures_delta);
        let (overlay, mut panel_shapes) = ui.split_shapes();
        let scene_rect_px = ui.scene_rect_px(size_px);
        let cached = gfx.can_copy_into_surface && !self.options.panels_every_frame;
        if cached && self.panels_due(gfx, &ui, now, size_px, scene_rect_px, panels_changed) {
            let shapes = std::mem::take(&mut panel_shapes);
            draw_panel_cache(gfx, &ui, shapes, &screen, scene_rect_px, now, self.frames);
            self.drawn_lesson_key = lesson_key;
        }
        let on_top = if cached && gfx.panel_cache.is_some() {
            overlay
        } else {
            // No cache: every shape, panels first, every frame.
            panel_shapes.into_iter().chain(overlay).collect()
        };
        let jobs = ui.ctx.tessellate(on_top, ui.full.pixels_per_point);
        let drawn = DrawnScene {
            frame: &frame,
            camera: &camera,
            size_px,
            cached,
            jobs: &jobs,
            screen: &screen,
        };
        if let Some(path) = draw_surface(gfx, &drawn, shot)? {
            self.screenshot_written = Some(path);
        }
        for id in &texture_frees {
            gfx.egui_renderer.free_texture(id);
        }
        if auto && self.options.exit_after_screenshot {
            event_loop.exit();
        }
        Ok(())
    }

    /// Starts the frame at `now`: the real time since the last one, s (0 for the first),
    /// with the smoothed frame rate updated.
    fn tick_clock(&mut self, now: Instant) -> f64 {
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
        real_dt_s
    }

    /// Applies the keys', the panels' (`from_panels`) and the script's commands due this
    /// frame, between steps; then time advances by `real_dt_s` and the lesson's checks
    /// report.
    fn apply_commands(&mut self, from_panels: Vec<UiCommand>, real_dt_s: f64) {
        let this_frame = self.frames + 1;
        let (due, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.script)
            .into_iter()
            .partition(|(f, _)| *f <= this_frame);
        self.script = later;
        for c in self
            .commands
            .drain(..)
            .chain(from_panels)
            .chain(due.into_iter().map(|(_, c)| c))
        {
            self.session.apply(c);
        }
        self.session.advance_real(real_dt_s);
        self.session.poll_checks();
    }

    /// The session's frame and the camera that fits it into the scene rect (the scene panel's
    /// pan and zoom applied), which the scene panel keeps for the next frame's pointer.
    fn scene(&mut self, ui: &PanelsLayout, size_px: [u32; 2]) -> (Frame, Camera) {
        let mut frame = self.session.frame();
        let rect_px = ui.scene_rect_in_px();
        // The stamp and scale bar go in the scene area, not under the panels.
        frame.overlay_rect_px = Some(rect_px);
        let camera = self.panels.scene.camera.apply(camera_for_rect(
            frame.bounds_in_world_m,
            rect_px,
            size_px,
        ));
        self.panels.scene.view = Some(View::new(&camera, &frame, size_px));
        (frame, camera)
    }

    /// Whether the panel cache is drawn again this frame: when it has none or another size
    /// or scene rect, when `changed` says so, on input over the panels, or at [`PANEL_HZ`].
    fn panels_due(
        &self,
        gfx: &Gfx,
        ui: &PanelsLayout,
        now: Instant,
        size_px: [u32; 2],
        scene_rect_px: [u32; 4],
        changed: bool,
    ) -> bool {
        let Some(c) = &gfx.panel_cache else {
            return true;
        };
        let ctx = &ui.ctx;
        let pointer_on_panels = ctx
            .input(|i| i.pointer.latest_pos())
            .is_some_and(|p| !ui.scene_rect.contains(p));
        let egui_wants_now = ui
            .full
            .viewport_output
            .get(&egui::ViewportId::ROOT)
            .is_some_and(|v| v.repaint_delay.is_zero());
        c.size_px != size_px
            || c.scene_rect_px != scene_rect_px
            || changed
            || (ui.had_events && (pointer_on_panels || ctx.egui_wants_keyboard_input()))
            || (egui_wants_now && pointer_on_panels)
            || (now - c.drawn_at >= Duration::from_secs_f64(1.0 / PANEL_HZ)
                && self.frames - c.drawn_at_frame >= PANEL_MIN_FRAMES)
    }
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
