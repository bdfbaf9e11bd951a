//! The interactive viewer (`proxemic view`): a winit window stepping the simulation on a
//! fixed-step accumulator, drawn with the same renderer as the headless path, with egui panels
//! on top. State changes are [`session::UiCommand`]s, applied between steps by
//! [`session::Session`], which needs no window and is what the tests drive.

#![warn(missing_docs)]

pub mod panels;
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
    Window(String),
    /// No GPU adapter or device for the window's surface.
    #[error("GPU: {0}")]
    Gpu(String),
    /// Reading back or writing the screenshot failed.
    #[error("screenshot: {0}")]
    Screenshot(String),
}

/// Opens the viewer on `world` and runs it until the window closes.
pub fn run(
    world: proxemic_core::world::World,
    options: ViewOptions,
) -> Result<ViewReport, AppError> {
    window::run(options, Session::new(world))
}
