//! The wgpu renderer of proxemic, the one path to pixels: [`setup::Gpu`] opens the adapter
//! and device that the viewer's window and the offscreen target share; [`gpu::Renderer`]
//! draws a [`Frame`] (plain shapes in world metres, from the `proxemic-frame` crate) into any
//! `wgpu::TextureView`, the window's surface or an offscreen texture; [`offscreen`] reads it
//! back and writes PNGs; [`animation::AnimationWriter`] writes PNG frames and an animation
//! (GIF, or MP4 through `ffmpeg`); [`overlay`] lays out the text (labels, legend, title,
//! caption, stamp, scale bar) and [`text`] holds the font and glyph atlas. Its input is a
//! `Frame` and nothing else: no physics type reaches this crate.

#![warn(missing_docs)]

pub mod animation;
pub mod gpu;
pub mod offscreen;
pub mod overlay;
pub mod setup;
pub mod text;

pub use animation::{AnimationFormat, AnimationOutputs, AnimationWriter, Capture, frame_path};
pub use gpu::Renderer;
pub use offscreen::{Image, Offscreen};
pub use proxemic_frame::{
    self as frame, Camera, Disc, Frame, KeepClear, Label, Layers, LegendEntry, Line, Polyline,
    Rgba, RimMark, Swatch, View, palette,
};
pub use setup::Gpu;

use std::path::PathBuf;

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
    /// `ffmpeg` ran but failed (no error value: its exit status says so).
    #[error("ffmpeg failed writing {} ({status})", path.display())]
    Ffmpeg {
        /// The MP4 file.
        path: PathBuf,
        /// Its exit status.
        status: std::process::ExitStatus,
    },
    /// A file could not be written or read, or `ffmpeg` could not be run.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file (or `ffmpeg`).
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
