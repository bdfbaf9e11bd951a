//! The interactive viewer (`proxemic view`): a winit window stepping the simulation on a
//! fixed-step accumulator, drawn with the same renderer as the headless path, with egui panels
//! on top. State changes are [`session::UiCommand`]s, applied between steps by
//! [`session::Session`], which needs no window and is what the tests drive. [`pumped`] is the
//! other way in: a bare window that a loop outside winit's (Python's) draws into when it
//! likes, on the same surface set-up and renderer.

#![warn(missing_docs)]

pub mod panels;
pub mod pumped;
pub mod session;
pub mod window;

pub use session::{Session, UiCommand};

use std::path::PathBuf;

/// Options of `proxemic view`.
#[derive(Debug, Clone)]
pub struct ViewOptions {
    /// Window size, physical pixels.
    pub size_px: [u32; 2],
    /// Write a screenshot after this many drawn frames.
    pub screenshot_after_frames: Option<u64>,
    /// Where screenshots go (the panel's button and `--screenshot-after`).
    pub screenshot_path: PathBuf,
    /// Close the window once the `--screenshot-after` screenshot is written.
    pub exit_after_screenshot: bool,
    /// Folder whose `*.toml` files the world picker lists (`worlds` when `None`).
    pub worlds_dir: Option<PathBuf>,
    /// Start with the panels hidden (the H key toggles them).
    pub hide_panels: bool,
    /// Draw every panel every frame instead of at [`window::PANEL_HZ`] (how the viewer drew
    /// before the panel cache; for the frame-rate benchmark's comparison). `proxemic view`
    /// sets it when the environment has `PROXEMIC_VIEW_PANELS_EVERY_FRAME=1`.
    pub panels_every_frame: bool,
}

/// What a viewer session did, for the command line to print.
#[derive(Debug, Clone)]
pub struct ViewReport {
    /// Frames drawn.
    pub frames: u64,
    /// Mean frame rate over the frames after the first, frames per second.
    pub mean_fps: f64,
    /// The adapter the window ran on.
    pub adapter: String,
    /// The `--screenshot-after` screenshot, if written.
    pub screenshot: Option<PathBuf>,
    /// Simulation time at the end, s.
    pub sim_time_s: f64,
}

/// Why the viewer stopped with an error.
#[derive(Debug, thiserror::Error)]
pub enum AppError {
    /// No window (no display, or winit failed).
    #[error("cannot open a window: {0} (is DISPLAY set? under CI run it with xvfb-run)")]
    Window(#[from] WindowError),
    /// No GPU adapter or device for the window's surface.
    #[error("GPU: {0}")]
    Gpu(#[from] GpuError),
    /// Reading back or writing the screenshot failed.
    #[error("screenshot: {0}")]
    Screenshot(#[from] ScreenshotError),
}

/// Why winit could not make the event loop or the window.
#[derive(Debug, thiserror::Error)]
pub enum WindowError {
    /// The event loop could not be made or failed while running.
    #[error(transparent)]
    EventLoop(#[from] winit::error::EventLoopError),
    /// The window could not be created.
    #[error(transparent)]
    Os(#[from] winit::error::OsError),
}

/// Why the window's surface has no GPU to draw it.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No surface for the window.
    #[error(transparent)]
    Surface(#[from] wgpu::CreateSurfaceError),
    /// No adapter can present to the window's surface, or it refused to open a device (the
    /// renderer's one set-up, [`proxemic_render::Gpu::open`], says which).
    #[error(transparent)]
    Open(#[from] proxemic_render::RenderError),
    /// The surface has no configuration for the adapter (wgpu gives no error, only `None`).
    #[error("the surface does not suit the adapter")]
    SurfaceUnsuited,
    /// A screenshot was asked for, but the surface's textures cannot be copied from.
    #[error("this surface cannot be copied from (no COPY_SRC), so no screenshot")]
    NoCopySource,
}

/// Why a screenshot could not be read back or written.
#[derive(Debug, thiserror::Error)]
pub enum ScreenshotError {
    /// Its folder could not be created.
    #[error(transparent)]
    Folder(#[from] std::io::Error),
    /// Reading the surface texture back failed.
    #[error(transparent)]
    Readback(#[from] proxemic_render::ReadbackError),
    /// The PNG could not be encoded or written.
    #[error(transparent)]
    Save(#[from] proxemic_render::RenderError),
}

/// Opens the viewer on `world` and runs it until the window closes.
pub fn run(
    world: proxemic_core::world::World,
    options: ViewOptions,
) -> Result<ViewReport, AppError> {
    window::run(options, Session::new(world))
}
