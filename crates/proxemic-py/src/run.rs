//! `proxemic.run`: a world run to its end as `proxemic run` runs it, writing the same files,
//! with Python controllers for its external robots; and the cost of a Rust control tick.

use crate::render::RunAnimation;
use crate::sim::{ErrorSlot, external_controllers, raise_controller_error, sim_error};
use crate::world::PyWorld;
use numpy::IntoPyArray;
use proxemic_core::record::{
    RecordError, RunOptions, run_headless, run_headless_with, run_metrics,
};
use pyo3::exceptions::{PyOSError, PyRuntimeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::path::{Path, PathBuf};

/// A trace file's columns, in order: numbers as float arrays (empty cells NaN), text columns
/// (`zone`) as lists of str.
fn read_columns<'py>(py: Python<'py>, path: &Path) -> PyResult<Bound<'py, PyList>> {
    let io = |e: csv::Error| PyOSError::new_err(format!("{}: {e}", path.display()));
    let mut reader = csv::Reader::from_path(path).map_err(io)?;
    let header: Vec<String> = reader
        .headers()
        .map_err(io)?
        .iter()
        .map(str::to_string)
        .collect();
    let mut cells: Vec<Vec<String>> = vec![Vec::new(); header.len()];
    for record in reader.records() {
        let record = record.map_err(io)?;
        for (column, cell) in cells.iter_mut().zip(record.iter()) {
            column.push(cell.to_string());
        }
    }
    let out = PyList::empty(py);
    for (name, column) in header.into_iter().zip(cells) {
        let numbers: Option<Vec<f64>> = column
            .iter()
            .map(|c| {
                if c.is_empty() {
                    Some(f64::NAN)
                } else {
                    c.parse().ok()
                }
            })
            .collect();
        match numbers {
            Some(v) => out.append((name, v.into_pyarray(py)))?,
            None => out.append((name, column))?,
        }
    }
    Ok(out)
}

/// Runs `world` headless to its end into `out` (a temporary folder when None), with a Python
/// controller for each external robot. Returns `(summary_json, traces)` where `traces` maps
/// each robot id to its trace's columns; the Python half builds the result object.
///
/// With `animation` (a `.gif` or `.mp4` file) the run is drawn as it goes, a frame every
/// `every_ticks` control ticks of `size` pixels, as `proxemic run --animation` draws it.
#[pyfunction]
#[pyo3(signature = (world, controllers = None, out = None, animation = None, every_ticks = 5, size = (800, 600)))]
pub fn run_world<'py>(
    py: Python<'py>,
    world: PyRef<'_, PyWorld>,
    controllers: Option<&Bound<'py, PyDict>>,
    out: Option<PathBuf>,
    animation: Option<PathBuf>,
    every_ticks: u64,
    size: (u32, u32),
) -> PyResult<(String, Bound<'py, PyDict>)> {
    let mut animation = match &animation {
        Some(file) => Some(RunAnimation::create(
            file,
            [size.0, size.1],
            every_ticks,
            world.world.spec.run.control_hz,
            true,
        )?),
        None => None,
    };
    let error = ErrorSlot::default();
    let options = RunOptions {
        controllers: external_controllers(&world.world, controllers, &error)?,
        ..RunOptions::default()
    };
    let temp;
    let dir = match &out {
        Some(d) => d.as_path(),
        None => {
            temp = tempfile::tempdir().map_err(|e| PyOSError::new_err(e.to_string()))?;
            temp.path()
        }
    };
    let run = match &mut animation {
        Some(a) => run_headless_with(world.world.clone(), dir, options, &mut [a]),
        None => run_headless(world.world.clone(), dir, options),
    };
    let report = run.map_err(|e| match &e {
        RecordError::Sim(e) => sim_error(e),
        _ => PyRuntimeError::new_err(e.to_string()),
    });
    raise_controller_error(&error)?;
    let report = report?;
    if let Some(a) = animation {
        a.finish()?;
    }
    if out.is_some() {
        // The world as it ran (edits included), which `proxemic render DIR` reads back.
        let file = dir.join("world.toml");
        std::fs::write(&file, world.text())
            .map_err(|e| PyOSError::new_err(format!("{}: {e}", file.display())))?;
    }
    let traces = PyDict::new(py);
    traces.set_item("robot", read_columns(py, &report.trace)?)?;
    for r in &report.summary.robots {
        traces.set_item(&r.id, read_columns(py, &dir.join(&r.trace))?)?;
    }
    let json = serde_json::to_string(&report.summary).expect("a summary serialises");
    Ok((json, traces))
}

/// Wall-clock seconds per control tick of a headless Rust run of `world` (its built-in
/// controllers, no files written), the benchmark's reference for one environment step.
#[pyfunction]
pub fn control_tick_cost_s(py: Python<'_>, world: PyRef<'_, PyWorld>) -> PyResult<f64> {
    let w = world.world.clone();
    let summary = py
        .detach(move || run_metrics(w, RunOptions::default()))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok(summary.wall_time_s / summary.trace_rows.max(1) as f64)
}
