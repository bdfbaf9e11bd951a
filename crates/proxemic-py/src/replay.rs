//! `RunResult.snapshot` and `RunResult.animation`: a finished run drawn afterwards from its
//! world and recorded traces, through the core's replay ([`proxemic_core::record::replay`],
//! `proxemic render RUN_DIR`'s own path), so no file of the run is needed: the traces are the
//! ones `proxemic.run` read back into the result, the same numbers `render` reads from disk.
//! One difference: the legend names a replayed external robot's controller "python", as the
//! run's own pictures did (`proxemic render` says "replay").

use crate::render::{RunAnimation, TRACE_S, checked_size, layers, render_error};
use crate::sim::{PYTHON_CONTROLLER_NAME, sim_error};
use crate::world::PyWorld;
use numpy::{PyReadonlyArray2, PyUntypedArrayMethods};
use proxemic_core::record::replay::{DRIFT_WARNING_M, Drift, REPLAY_COLUMNS, RecordedTick, Replay};
use proxemic_core::runner::ObserverError;
use proxemic_core::view::{self, Traces};
use proxemic_core::world::World;
use proxemic_render::{Camera, Offscreen};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Every robot's recorded ticks from `(n, 5)` arrays of [`REPLAY_COLUMNS`], `[robot]` first.
fn recorded_ticks(traces: &[PyReadonlyArray2<'_, f64>]) -> PyResult<Vec<Vec<RecordedTick>>> {
    traces
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let shape = t.shape();
            if shape.len() != 2 || shape[1] != REPLAY_COLUMNS.len() {
                return Err(PyValueError::new_err(format!(
                    "recorded trace {i}: an (n, {}) array of {REPLAY_COLUMNS:?} is needed, not \
                     one of shape {shape:?}",
                    REPLAY_COLUMNS.len()
                )));
            }
            let a = t.as_array();
            Ok(RecordedTick::from_rows(
                a.rows().into_iter().map(|r| [r[0], r[1], r[2], r[3], r[4]]),
            ))
        })
        .collect()
}

/// The replay's drift as Python gets it: the largest distance, m, and the warning to give
/// past [`DRIFT_WARNING_M`] (as `proxemic render` warns), if any.
fn drift_report(drift: Drift) -> (f64, Option<String>) {
    let warning = (drift.worst_m > DRIFT_WARNING_M).then(|| {
        format!(
            "the replay drifted {:.3} m from the recording by t = {:.2} s (an external \
             robot's commands are recorded to 6 decimals); the picture shows a nearby run, not \
             the recorded one",
            drift.worst_m, drift.worst_at_s
        )
    });
    (drift.worst_m, warning)
}

/// The run simulated again, its external robots' replayed controllers named as in the run
/// (Python's), so that the pictures' legend says what the run's own did.
fn replay_of(world: World, recorded: Vec<Vec<RecordedTick>>) -> PyResult<Replay> {
    Replay::with_controller_name(world, recorded, PYTHON_CONTROLLER_NAME).map_err(|e| sim_error(&e))
}

fn observer_error(e: ObserverError) -> PyErr {
    PyRuntimeError::new_err(e.to_string())
}

/// Writes the PNG `path` of `world`'s recorded run at `at_s` (the first physics step at or
/// after it), `size` pixels, as `proxemic snapshot --at` draws a run of a world: the arena
/// fitted, the last 10 s of paths, labels and legend unless `labels=False`. `traces` are the
/// robots' `(n, 5)` arrays of `time_s, robot_x_m, robot_y_m, v_ref, w_ref`, `[robot]` first.
/// Returns `(time_s, drift_m, warning)`: the time drawn, how far the replayed robots came
/// from their recorded positions, and the warning past 1 cm.
#[pyfunction]
#[pyo3(signature = (world, traces, path, at_s, size = (800, 600), labels = true))]
pub fn replay_snapshot<'py>(
    py: Python<'py>,
    world: PyRef<'py, PyWorld>,
    traces: Vec<PyReadonlyArray2<'py, f64>>,
    path: PathBuf,
    at_s: f64,
    size: (u32, u32),
    labels: bool,
) -> PyResult<(f64, f64, Option<String>)> {
    let size_px = checked_size([size.0, size.1])?;
    let recorded = recorded_ticks(&traces)?;
    let world = world.world.clone();
    py.detach(move || {
        let mut replay = replay_of(world, recorded)?;
        let mut shown = Traces::new(TRACE_S);
        replay
            .run_until(at_s, &mut [&mut shown])
            .map_err(observer_error)?;
        let frame = view::build_frame(replay.sim(), &layers(labels), Some(&shown));
        let image = Offscreen::new(size_px)
            .and_then(|mut o| o.render(&frame, &Camera::default()))
            .map_err(render_error)?;
        image.save_png(&path).map_err(render_error)?;
        let (drift_m, warning) = drift_report(replay.drift());
        Ok((replay.sim().time_s(), drift_m, warning))
    })
}

/// Writes the animation `path` (`.gif`, or `.mp4` through ffmpeg) of `world`'s recorded run
/// to `end_s`: a frame of `size` pixels every `every_ticks` control ticks, played at real
/// time, as `proxemic render RUN_DIR` draws it. `traces` as for [`replay_snapshot`]. Returns
/// `(frames, drift_m, warning)`.
#[pyfunction]
#[pyo3(signature = (world, traces, path, end_s, every_ticks = 5, size = (800, 600), labels = true))]
#[allow(clippy::too_many_arguments)]
pub fn replay_animation<'py>(
    py: Python<'py>,
    world: PyRef<'py, PyWorld>,
    traces: Vec<PyReadonlyArray2<'py, f64>>,
    path: PathBuf,
    end_s: f64,
    every_ticks: u64,
    size: (u32, u32),
    labels: bool,
) -> PyResult<(u64, f64, Option<String>)> {
    let recorded = recorded_ticks(&traces)?;
    let world = world.world.clone();
    let control_hz = world.spec.run.control_hz;
    let mut animation =
        RunAnimation::create(&path, [size.0, size.1], every_ticks, control_hz, labels)?;
    py.detach(move || {
        let mut replay = replay_of(world, recorded)?;
        replay
            .run_until(end_s, &mut [&mut animation])
            .map_err(observer_error)?;
        let frames = animation.finish()?;
        let (drift_m, warning) = drift_report(replay.drift());
        Ok((frames, drift_m, warning))
    })
}
