//! Frames of a running simulation as numpy images: the core's view of a `Sim` drawn by the
//! project's offscreen renderer (the same path as `proxemic snapshot`, so it works headless
//! on a software adapter). The layers, size check and array conversion here are shared with
//! the human-mode window (`show.rs`) and the replayed pictures of a run (`replay.rs`).

use numpy::IntoPyArray;
use numpy::PyArray3;
use numpy::ndarray::Array3;
use proxemic_core::runner::{Observer, ObserverError};
use proxemic_core::sim::Sim;
use proxemic_core::view::{self, Traces};
use proxemic_render::{
    AnimationFormat, AnimationOutputs, AnimationWriter, Camera, Capture, Image, Layers, Offscreen,
    RenderError,
};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::Path;

/// How long the drawn paths reach back, s: `proxemic snapshot`'s default (`--trace-s`).
pub const TRACE_S: f64 = 10.0;

/// An offscreen target kept between frames (opening the adapter is the slow part), made
/// again when the size changes.
#[derive(Default)]
pub struct Painter {
    offscreen: Option<Offscreen>,
}

impl Painter {
    /// `sim` now, with `traces`, as an `(H, W, 3)` uint8 array of `size_px = [W, H]`, with
    /// the labels and legend when `labels` (as `proxemic snapshot` draws them).
    pub fn render<'py>(
        &mut self,
        py: Python<'py>,
        sim: &Sim,
        traces: Option<&Traces>,
        size_px: [u32; 2],
        labels: bool,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let size_px = checked_size(size_px)?;
        let offscreen = match &mut self.offscreen {
            Some(o) if o.size_px() == size_px => o,
            slot => slot.insert(Offscreen::new(size_px).map_err(render_error)?),
        };
        let frame = view::build_frame(sim, &layers(labels), traces);
        let image = offscreen
            .render(&frame, &Camera::default())
            .map_err(render_error)?;
        Ok(rgb_array(py, &image))
    }
}

/// The layers of every picture the package draws: all of them, the labels and legend as asked
/// (`proxemic snapshot`'s and `proxemic render`'s, `--no-labels` being `labels=False`).
pub fn layers(labels: bool) -> Layers {
    Layers {
        labels,
        legend: labels,
        ..Layers::default()
    }
}

/// `size_px` when each side is 16 to 8192 pixels, else the error that says so.
pub fn checked_size(size_px: [u32; 2]) -> PyResult<[u32; 2]> {
    let [w, h] = size_px;
    if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
        return Err(PyValueError::new_err(format!(
            "size=({w}, {h}): each side must be 16 to 8192 pixels"
        )));
    }
    Ok(size_px)
}

/// A renderer error as Python's RuntimeError.
pub fn render_error(e: RenderError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// `image` as an `(H, W, 3)` uint8 array (the alpha dropped: every frame is opaque).
pub fn rgb_array<'py>(py: Python<'py>, image: &Image) -> Bound<'py, PyArray3<u8>> {
    let [w, h] = image.size_px;
    let rgb: Vec<u8> = image
        .rgba
        .chunks_exact(4)
        .flat_map(|p| [p[0], p[1], p[2]])
        .collect();
    Array3::from_shape_vec((h as usize, w as usize, 3), rgb)
        .expect("three bytes per pixel")
        .into_pyarray(py)
}

/// The animation of a run as it goes (`proxemic.run(..., animation=)`) or as it is replayed
/// (`RunResult.animation`): every `every_ticks` control ticks, the run as `proxemic run
/// --animation` and `proxemic render` draw it.
pub struct RunAnimation {
    capture: Capture,
    traces: Traces,
    layers: Layers,
}

impl RunAnimation {
    /// An animation into `file` (`.gif`, or `.mp4` through ffmpeg) of `size_px` pixels, a
    /// frame every `every_ticks` ticks at `control_hz`, with the labels layer when `labels`.
    pub fn create(
        file: &Path,
        size_px: [u32; 2],
        every_ticks: u64,
        control_hz: f64,
        labels: bool,
    ) -> PyResult<RunAnimation> {
        let format = match file.extension().and_then(|e| e.to_str()) {
            Some("gif") => AnimationFormat::Gif,
            Some("mp4") => AnimationFormat::Mp4,
            _ => {
                return Err(PyValueError::new_err(format!(
                    "animation={:?}: the file must end in .gif or .mp4",
                    file.display().to_string()
                )));
            }
        };
        let size_px = checked_size(size_px)?;
        let every_ticks = every_ticks.max(1);
        let offscreen = Offscreen::new(size_px).map_err(render_error)?;
        let outputs = AnimationOutputs {
            png_dir: None,
            animation: Some((file.to_path_buf(), format)),
            fps: control_hz / every_ticks as f64,
        };
        let writer = AnimationWriter::create(outputs, size_px).map_err(render_error)?;
        Ok(RunAnimation {
            capture: Capture::new(offscreen, Camera::default(), writer, every_ticks),
            traces: Traces::new(TRACE_S),
            layers: layers(labels),
        })
    }

    /// Finishes the file; the number of frames written.
    pub fn finish(self) -> PyResult<u64> {
        self.capture
            .finish()
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }
}

impl Observer for RunAnimation {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        self.traces.record(sim);
        if self.capture.due() {
            let frame = view::build_frame(sim, &self.layers, Some(&self.traces));
            self.capture.push(&frame)?;
        }
        Ok(())
    }
}
