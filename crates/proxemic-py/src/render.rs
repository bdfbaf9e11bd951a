//! Frames of a running simulation as numpy images: the core's view of a `Sim` drawn by the
//! project's offscreen renderer (the same path as `proxemic snapshot`, so it works headless
//! on a software adapter).

use numpy::IntoPyArray;
use numpy::PyArray3;
use numpy::ndarray::Array3;
use proxemic_core::sim::Sim;
use proxemic_core::view::{self, Traces};
use proxemic_render::{Camera, Layers, Offscreen};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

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
        let [w, h] = size_px;
        if !(16..=8192).contains(&w) || !(16..=8192).contains(&h) {
            return Err(PyValueError::new_err(format!(
                "size=({w}, {h}): each side must be 16 to 8192 pixels"
            )));
        }
        let offscreen = match &mut self.offscreen {
            Some(o) if o.size_px() == size_px => o,
            slot => slot.insert(
                Offscreen::new(size_px).map_err(|e| PyRuntimeError::new_err(e.to_string()))?,
            ),
        };
        let layers = Layers {
            labels,
            legend: labels,
            ..Layers::default()
        };
        let frame = view::build_frame(sim, &layers, traces);
        let image = offscreen
            .render(&frame, &Camera::default())
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        let rgb: Vec<u8> = image
            .rgba
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        let array = Array3::from_shape_vec((h as usize, w as usize, 3), rgb)
            .expect("three bytes per pixel");
        Ok(array.into_pyarray(py))
    }
}
