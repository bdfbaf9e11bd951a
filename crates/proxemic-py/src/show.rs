//! `FollowEnv(render_mode="human")`'s window: the viewer's pumped window
//! ([`proxemic_viewer::pumped`]), drawn by the same renderer as `render()`'s frames, one frame
//! each time Python asks (every `reset` and `step`), with winit's events pumped then, so the
//! window stays responsive while Python keeps the loop.

use crate::env::PyFollowCore;
use crate::render::{checked_size, rgb_array};
use numpy::PyArray3;
use proxemic_render::Camera;
use proxemic_viewer::pumped::{PumpedWindow, ShowError, display_available};
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;

fn show_error(e: ShowError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// Why no window can be opened here (no display server), or None when one can.
#[pyfunction]
pub fn display_problem() -> Option<String> {
    display_available().err().map(|e| e.to_string())
}

/// A window showing an environment's episode as Python steps it. It belongs to the thread
/// that opened it (winit's event loop does).
#[pyclass(name = "HumanWindow", module = "proxemic", unsendable)]
pub struct PyHumanWindow {
    /// None once closed (by `close`; a window the user closed stays until then).
    window: Option<PumpedWindow>,
}

#[pymethods]
impl PyHumanWindow {
    /// Opens a window of `size = (W, H)` pixels titled `title`.
    #[new]
    fn new(size: (u32, u32), title: &str) -> PyResult<PyHumanWindow> {
        let size_px = checked_size([size.0, size.1])?;
        let window = PumpedWindow::open(size_px, title).map_err(show_error)?;
        Ok(PyHumanWindow {
            window: Some(window),
        })
    }

    /// Draws `env`'s episode now as `render()` draws it (fitted to the window's size) and
    /// shows it; False, drawing nothing, once the window is closed.
    fn draw(&mut self, env: PyRef<'_, PyFollowCore>) -> PyResult<bool> {
        let Some(window) = &mut self.window else {
            return Ok(false);
        };
        window
            .draw(&env.frame(true), &Camera::default())
            .map_err(show_error)
    }

    /// [`PyHumanWindow::draw`], also reading the shown picture back from the window's
    /// surface: an `(H, W, 3)` uint8 array, or None once the window is closed.
    fn draw_and_read_back<'py>(
        &mut self,
        py: Python<'py>,
        env: PyRef<'_, PyFollowCore>,
    ) -> PyResult<Option<Bound<'py, PyArray3<u8>>>> {
        let Some(window) = &mut self.window else {
            return Ok(None);
        };
        let image = window
            .draw_and_read_back(&env.frame(true), &Camera::default())
            .map_err(show_error)?;
        Ok(image.map(|i| rgb_array(py, &i)))
    }

    /// Whether the window is still shown (neither closed here nor by the user).
    #[getter]
    fn is_open(&self) -> bool {
        self.window.as_ref().is_some_and(PumpedWindow::is_open)
    }

    /// The window's drawable size now, `(W, H)` pixels (None once closed).
    #[getter]
    fn size(&self) -> Option<(u32, u32)> {
        let [w, h] = self.window.as_ref()?.size_px()?;
        Some((w, h))
    }

    /// Closes the window (nothing once closed).
    fn close(&mut self) {
        self.window = None;
    }
}
