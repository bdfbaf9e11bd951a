//! The wgpu renderer of proxemic: [`gpu::Renderer`] draws a [`Frame`] (plain shapes in world
//! metres, from the `proxemic-frame` crate) into any `wgpu::TextureView`, the window's surface
//! or an offscreen texture; [`offscreen`] reads it back and writes PNGs; [`FrameRecorder`]
//! writes a run's frames and its animation; [`overlay`] lays out the text (labels, legend,
//! title, caption, stamp, scale bar) and [`text`] holds the font and glyph atlas. Its input is a `Frame` and nothing else: no
//! physics type reaches this crate.

#![warn(missing_docs)]

pub mod gpu;
pub mod offscreen;
pub mod overlay;
pub mod text;

pub use gpu::Renderer;
pub use offscreen::{Gpu, Image, Offscreen};
pub use proxemic_frame::{
    self as frame, Camera, Disc, Frame, KeepClear, Label, Layers, LegendEntry, Line, Polyline,
    Rgba, RimMark, Swatch, View, palette,
};

use std::path::{Path, PathBuf};

/// What can go wrong while rendering.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No adapter of the enabled backends could be opened.
    #[error(
        "no GPU adapter (backends {backends}: {source}): install Mesa's software drivers \
         (`apt-get install -y mesa-vulkan-drivers libvulkan1` for Vulkan through lavapipe, or \
         `libegl1 libgl1-mesa-dri` for OpenGL through llvmpipe), or set WGPU_BACKEND=gl|vulkan"
    )]
    NoAdapter {
        /// The backends that were tried, as text: a special line says when `WGPU_BACKEND`
        /// names none.
        backends: String,
        /// wgpu's reason.
        #[source]
        source: wgpu::RequestAdapterError,
    },
    /// The adapter refused to open a device.
    #[error("cannot open a GPU device: {0}")]
    Device(#[source] wgpu::RequestDeviceError),
    /// Reading the image back failed.
    #[error("cannot read the image back from the GPU: {0}")]
    Readback(#[from] ReadbackError),
    /// PNG encoding failed.
    #[error("PNG: {0}")]
    PngEncode(#[source] png::EncodingError),
    /// A PNG file could not be decoded.
    #[error("PNG: {}: {source}", path.display())]
    PngDecode {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: png::DecodingError,
    },
    /// A PNG file decoded but is not 8-bit RGBA (no error value: the decoder succeeded).
    #[error("PNG: {}: expected 8-bit RGBA, found {color_type:?} {bit_depth:?}", path.display())]
    PngFormat {
        /// The file.
        path: PathBuf,
        /// Its colour type.
        color_type: png::ColorType,
        /// Its bit depth.
        bit_depth: png::BitDepth,
    },
    /// GIF encoding failed.
    #[error("GIF: {0}")]
    Gif(#[source] gif::EncodingError),
    /// The image is too large for a GIF, whose sides are 16-bit (no error value: the limit
    /// is the format's).
    #[error("GIF: {side} than 65535")]
    GifSize {
        /// `"wider"` or `"taller"`.
        side: &'static str,
    },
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

/// Why a rendered image could not be read back from the GPU (the offscreen texture or the
/// viewer's window): each wgpu step of mapping the readback buffer has its own error.
#[derive(Debug, thiserror::Error)]
pub enum ReadbackError {
    /// Waiting for the GPU failed.
    #[error(transparent)]
    Poll(#[from] wgpu::PollError),
    /// The buffer-mapping callback never reported (its channel closed).
    #[error(transparent)]
    Callback(#[from] std::sync::mpsc::RecvError),
    /// The buffer could not be mapped.
    #[error(transparent)]
    Map(#[from] wgpu::BufferAsyncError),
    /// The mapped range could not be viewed.
    #[error(transparent)]
    Range(#[from] wgpu::MapRangeError),
}

/// Writes the frames of a run: numbered PNGs into a folder and/or an animated GIF. Call
/// [`FrameRecorder::write`] for every frame and [`FrameRecorder::finish`] at the end.
pub struct FrameRecorder {
    offscreen: Offscreen,
    /// The camera of every frame.
    pub camera: Camera,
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
    /// A recorder on `offscreen` that writes to `outputs`.
    pub fn new(
        offscreen: Offscreen,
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
                    u16::try_from(w).map_err(|_| RenderError::GifSize { side: "wider" })?,
                    u16::try_from(h).map_err(|_| RenderError::GifSize { side: "taller" })?,
                );
                let mut encoder = gif::Encoder::new(std::io::BufWriter::new(file), w, h, &[])
                    .map_err(RenderError::Gif)?;
                encoder
                    .set_repeat(gif::Repeat::Infinite)
                    .map_err(RenderError::Gif)?;
                // GIF delays are in hundredths of a second; most viewers clamp below 2.
                let delay = (outputs.frame_interval_s * 100.0)
                    .round()
                    .clamp(2.0, 65535.0) as u16;
                Some((path, encoder, delay))
            }
        };
        Ok(FrameRecorder {
            offscreen,
            camera: Camera::default(),
            written: 0,
            png_dir: outputs.png_dir,
            gif,
        })
    }

    /// Renders `frame` and appends it to the outputs.
    pub fn write(&mut self, frame: &Frame) -> Result<(), RenderError> {
        let mut image = self.offscreen.render(frame, &self.camera)?;
        if let Some(dir) = &self.png_dir {
            image.save_png(&frame_path(dir, self.written))?;
        }
        if let Some((_, encoder, delay)) = &mut self.gif {
            let [w, h] = image.size_px;
            // Speed 10 of 1..=30 is NeuQuant's usual trade of quality against time.
            let mut gif_frame =
                gif::Frame::from_rgba_speed(w as u16, h as u16, &mut image.rgba, 10);
            gif_frame.delay = *delay;
            encoder.write_frame(&gif_frame).map_err(RenderError::Gif)?;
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
            let mut w = encoder.into_inner().map_err(RenderError::Gif)?;
            std::io::Write::flush(&mut w).map_err(|source| RenderError::Io { path, source })?;
        }
        Ok(self.written)
    }
}

/// `dir/frame_NNNNNN.png`, numbered from 0 in writing order.
pub fn frame_path(dir: &Path, index: u64) -> PathBuf {
    dir.join(format!("frame_{index:06}.png"))
}
