//! Rendering: [`frame`] turns `&Sim` into a plain [`Frame`] of shapes in world metres;
//! [`gpu::Renderer`] draws a frame into any `wgpu::TextureView`; [`offscreen`] renders to a
//! texture, reads it back and writes PNGs; [`FrameRecorder`] writes the frames and the
//! animation of a headless run. No rapier type appears here: the scene is read through
//! [`Sim`]'s getters only.

pub mod frame;
pub mod gpu;
pub mod offscreen;

pub use frame::{Camera, Disc, Frame, Layers, Line, Rgba, Traces, View, build_frame};
pub use gpu::Renderer;
pub use offscreen::{Gpu, Image, Offscreen};

use crate::sim::Sim;
use crate::world::World;
use std::path::{Path, PathBuf};

/// What can go wrong while rendering.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter of the enabled backends could be opened.
    #[error(
        "no GPU adapter (backends {backends}: {reason}): install Mesa's software drivers \
         (`apt-get install -y mesa-vulkan-drivers libvulkan1` for Vulkan through lavapipe, or \
         `libegl1 libgl1-mesa-dri` for OpenGL through llvmpipe), or set WGPU_BACKEND=gl|vulkan"
    )]
    NoAdapter {
        /// The backends that were tried.
        backends: String,
        /// wgpu's reason.
        reason: String,
    },
    /// The adapter refused to open a device.
    #[error("cannot open a GPU device: {0}")]
    Device(String),
    /// Reading the image back failed.
    #[error("cannot read the image back from the GPU: {0}")]
    Readback(String),
    /// PNG encoding or decoding failed.
    #[error("PNG: {0}")]
    Png(String),
    /// GIF encoding failed.
    #[error("GIF: {0}")]
    Gif(String),
    /// A file could not be written or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// Steps a fresh simulation of `world` to the first physics step at or after `at_s` with the
/// same loop as a headless run (tick, then advance), recording `traces` at every tick.
pub fn simulate_to(world: World, at_s: f64, traces: &mut Traces) -> Sim {
    let mut sim = Sim::new(world);
    loop {
        if sim.tick_if_due() {
            traces.record(&sim);
        }
        if sim.finished() || sim.time_s() >= at_s - 1e-9 {
            return sim;
        }
        sim.advance();
    }
}

/// Writes the frames of a run: PNGs every `every_ticks` control ticks into a folder and/or an
/// animated GIF. Call [`FrameRecorder::tick`] after every control tick and
/// [`FrameRecorder::finish`] at the end.
pub struct FrameRecorder {
    offscreen: Offscreen,
    /// Which layers the frames show.
    pub layers: Layers,
    /// The camera of every frame.
    pub camera: Camera,
    traces: Traces,
    every_ticks: u64,
    ticks: u64,
    written: u64,
    png_dir: Option<PathBuf>,
    gif: Option<(
        PathBuf,
        gif::Encoder<std::io::BufWriter<std::fs::File>>,
        u16,
    )>,
}

/// Where a [`FrameRecorder`] writes.
#[derive(Debug, Clone, Default)]
pub struct RecorderOutputs {
    /// Folder for `frame_NNNNNN.png` files (created if missing).
    pub png_dir: Option<PathBuf>,
    /// Path of an animated GIF.
    pub gif: Option<PathBuf>,
    /// Seconds between frames, for the GIF's frame delay.
    pub frame_interval_s: f64,
}

impl FrameRecorder {
    /// A recorder on `offscreen` that renders every `every_ticks` ticks (at least 1).
    pub fn new(
        offscreen: Offscreen,
        every_ticks: u64,
        outputs: RecorderOutputs,
    ) -> Result<FrameRecorder, RenderError> {
        if let Some(dir) = &outputs.png_dir {
            std::fs::create_dir_all(dir).map_err(|source| RenderError::Io {
                path: dir.clone(),
                source,
            })?;
        }
        let gif = match outputs.gif {
            None => None,
            Some(path) => {
                let file = std::fs::File::create(&path).map_err(|source| RenderError::Io {
                    path: path.clone(),
                    source,
                })?;
                let [w, h] = offscreen.size_px();
                let (w, h) = (
                    u16::try_from(w).map_err(|_| RenderError::Gif("wider than 65535".into()))?,
                    u16::try_from(h).map_err(|_| RenderError::Gif("taller than 65535".into()))?,
                );
                let mut encoder = gif::Encoder::new(std::io::BufWriter::new(file), w, h, &[])
                    .map_err(|e| RenderError::Gif(e.to_string()))?;
                encoder
                    .set_repeat(gif::Repeat::Infinite)
                    .map_err(|e| RenderError::Gif(e.to_string()))?;
                // GIF delays are in hundredths of a second; most viewers clamp below 2.
                let delay = (outputs.frame_interval_s * 100.0)
                    .round()
                    .clamp(2.0, 65535.0) as u16;
                Some((path, encoder, delay))
            }
        };
        Ok(FrameRecorder {
            offscreen,
            layers: Layers::default(),
            camera: Camera::default(),
            traces: Traces::default(),
            every_ticks: every_ticks.max(1),
            ticks: 0,
            written: 0,
            png_dir: outputs.png_dir,
            gif,
        })
    }

    /// Records the traces and, on every `every_ticks`-th tick (the first included), renders
    /// and writes a frame.
    pub fn tick(&mut self, sim: &Sim) -> Result<(), RenderError> {
        self.traces.record(sim);
        let due = self.ticks.is_multiple_of(self.every_ticks);
        self.ticks += 1;
        if !due {
            return Ok(());
        }
        let frame = build_frame(sim, &self.layers, Some(&self.traces));
        let mut image = self.offscreen.render(&frame, &self.camera)?;
        if let Some(dir) = &self.png_dir {
            image.save_png(&frame_path(dir, self.written))?;
        }
        if let Some((_, encoder, delay)) = &mut self.gif {
            let [w, h] = image.size_px;
            // Speed 10 of 1..=30 is NeuQuant's usual trade of quality against time.
            let mut gif_frame =
                gif::Frame::from_rgba_speed(w as u16, h as u16, &mut image.rgba, 10);
            gif_frame.delay = *delay;
            encoder
                .write_frame(&gif_frame)
                .map_err(|e| RenderError::Gif(e.to_string()))?;
        }
        self.written += 1;
        Ok(())
    }

    /// Frames written so far.
    pub fn frames_written(&self) -> u64 {
        self.written
    }

    /// Finishes the GIF (if any) and returns the number of frames written.
    pub fn finish(self) -> Result<u64, RenderError> {
        if let Some((path, encoder, _)) = self.gif {
            let mut w = encoder
                .into_inner()
                .map_err(|e| RenderError::Gif(e.to_string()))?;
            std::io::Write::flush(&mut w).map_err(|source| RenderError::Io { path, source })?;
        }
        Ok(self.written)
    }
}

/// `dir/frame_NNNNNN.png`, numbered from 0 in writing order.
pub fn frame_path(dir: &Path, index: u64) -> PathBuf {
    dir.join(format!("frame_{index:06}.png"))
}
