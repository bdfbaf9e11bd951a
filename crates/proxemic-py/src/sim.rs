//! `proxemic.Sim`: a simulation stepped from Python, its observations and state as numpy
//! arrays, and Python controllers (a callable, or an object with `tick`) driving the robots
//! whose world says `kind = "external"`.

use crate::render::{Painter, TRACE_S};
use crate::world::PyWorld;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use proxemic_core::control::{Command, Controller, Observation, Output, StateError};
use proxemic_core::metrics::Metrics;
use proxemic_core::record::{Checkpoint, state_bytes};
use proxemic_core::runner::Runner;
use proxemic_core::sim::sensing::LidarScan;
use proxemic_core::sim::{ExternalControllers, Sim, SimError};
use proxemic_core::view::Traces;
use proxemic_core::world::World;
use pyo3::exceptions::{PyIndexError, PyKeyError, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};
use std::sync::{Arc, Mutex};

/// The robot's own state as its odometry reports it (`Observation.robot`).
#[pyclass(name = "RobotState", module = "proxemic", frozen, get_all)]
#[derive(Clone, Copy)]
pub struct PyRobotState {
    /// Centroid position, world frame, m.
    pub x_m: f64,
    /// Centroid position, world frame, m.
    pub y_m: f64,
    /// Heading, world frame, rad.
    pub theta_rad: f64,
    /// Forward velocity, m/s.
    pub v_mps: f64,
    /// Angular velocity, rad/s.
    pub w_radps: f64,
}

/// The target person as the robot's tracker sees them (`Observation.target`).
#[pyclass(name = "Target", module = "proxemic", frozen, get_all)]
#[derive(Clone, Copy)]
pub struct PyTarget {
    /// Position, world frame, m.
    pub x_m: f64,
    /// Position, world frame, m.
    pub y_m: f64,
    /// Heading, world frame, rad.
    pub theta_rad: f64,
    /// Velocity along x, world frame, m/s.
    pub vx_mps: f64,
    /// Velocity along y, world frame, m/s.
    pub vy_mps: f64,
    /// Turning rate, rad/s.
    pub w_radps: f64,
    /// Whether the tracker's latest sample saw them (always, without a line-of-sight
    /// tracker); unseen, the pose and velocity are the tracker's prediction.
    pub visible: bool,
    /// When the sample last seen was taken, s.
    pub seen_at_s: f64,
    /// How old the prediction is while unseen (time since `seen_at_s`), s; 0 while seen.
    pub age_s: f64,
    /// Who the tracker believes the target is: a world-file person's index, or the number of
    /// world-file people plus a crowd member's serial; None where unknown.
    pub tracked_id: Option<usize>,
}

/// What a controller reads at a control tick (`proxemic.Observation`), as the Rust
/// controllers' `Observation`: time, the robot's odometry, the tracker's view of the target,
/// the lidar's obstacle estimates, and (from `Sim.observation`) the lidar ranges.
#[pyclass(name = "Observation", module = "proxemic", frozen, get_all)]
pub struct PyObservation {
    /// Simulation time, s.
    pub time_s: f64,
    /// Time since the previous tick, s (the nominal period at the first).
    pub period_s: f64,
    /// The robot's odometry.
    pub robot: Py<PyRobotState>,
    /// The target as tracked, or None (no target, or the tracker lost them).
    pub target: Option<Py<PyTarget>>,
    /// Obstacle estimates, shape (n, 3): centre x, centre y (world frame, m), radius (m).
    pub obstacles: Py<PyArray2<f64>>,
    /// Lidar range per beam, m (`inf` where the beam hit nothing in range), counter-clockwise
    /// from the first beam; None without a lidar, and in a controller's tick.
    pub lidar_ranges_m: Option<Py<PyArray1<f64>>>,
    /// Each beam's bearing in the world frame, rad (None as for the ranges).
    pub lidar_bearings_rad: Option<Py<PyArray1<f64>>>,
}

#[pymethods]
impl PyRobotState {
    fn __repr__(&self) -> String {
        format!(
            "RobotState(x_m={:.4}, y_m={:.4}, theta_rad={:.4}, v_mps={:.4}, w_radps={:.4})",
            self.x_m, self.y_m, self.theta_rad, self.v_mps, self.w_radps
        )
    }
}

#[pymethods]
impl PyTarget {
    fn __repr__(&self) -> String {
        format!(
            "Target(x_m={:.4}, y_m={:.4}, theta_rad={:.4}, vx_mps={:.4}, vy_mps={:.4}, \
             w_radps={:.4})",
            self.x_m, self.y_m, self.theta_rad, self.vx_mps, self.vy_mps, self.w_radps
        )
    }
}

#[pymethods]
impl PyObservation {
    fn __repr__(&self) -> String {
        let r = self.robot.get();
        format!(
            "Observation(t={:.4} s, robot=({:.3}, {:.3}, {:.3}), target={})",
            self.time_s,
            r.x_m,
            r.y_m,
            r.theta_rad,
            if self.target.is_some() {
                "seen"
            } else {
                "None"
            }
        )
    }
}

/// Each beam's range from the sensor, m (`inf` for no hit), and its bearing.
pub fn ranges(scan: &LidarScan) -> (Vec<f64>, Vec<f64>) {
    scan.beams
        .iter()
        .map(|&(bearing, hit)| (beam_range(scan, hit), bearing))
        .unzip()
}

/// The range of a beam of `scan` that hit `hit` (world frame), m; infinity for no hit.
pub fn beam_range(scan: &LidarScan, hit: Option<[f64; 2]>) -> f64 {
    let [ox, oy] = scan.origin_in_world_m;
    hit.map_or(f64::INFINITY, |[x, y]| (x - ox).hypot(y - oy))
}

/// `obs` as a Python object, with the lidar scan's ranges when one is given.
pub fn observation(
    py: Python<'_>,
    obs: &Observation,
    scan: Option<&LidarScan>,
) -> PyResult<PyObservation> {
    let r = &obs.robot;
    let robot = Py::new(
        py,
        PyRobotState {
            x_m: r.pose.x_m,
            y_m: r.pose.y_m,
            theta_rad: r.pose.theta_rad,
            v_mps: r.v_mps,
            w_radps: r.w_radps,
        },
    )?;
    let target = obs
        .target
        .map(|t| {
            Py::new(
                py,
                PyTarget {
                    x_m: t.pose.x_m,
                    y_m: t.pose.y_m,
                    theta_rad: t.pose.theta_rad,
                    vx_mps: t.velocity_in_world_mps[0],
                    vy_mps: t.velocity_in_world_mps[1],
                    w_radps: t.w_radps,
                    visible: t.visible,
                    seen_at_s: t.seen_at_s,
                    age_s: t.age_s,
                    tracked_id: t.tracked_id,
                },
            )
        })
        .transpose()?;
    let flat: Vec<f64> = obs
        .obstacles
        .iter()
        .flat_map(|o| [o.center_in_world_m[0], o.center_in_world_m[1], o.radius_m])
        .collect();
    let obstacles = Array2::from_shape_vec((obs.obstacles.len(), 3), flat)
        .expect("three numbers per obstacle")
        .into_pyarray(py)
        .unbind();
    let (lidar_ranges_m, lidar_bearings_rad) = match scan.map(ranges) {
        Some((r, b)) => (
            Some(r.into_pyarray(py).unbind()),
            Some(b.into_pyarray(py).unbind()),
        ),
        None => (None, None),
    };
    Ok(PyObservation {
        time_s: obs.time_s,
        period_s: obs.period_s,
        robot,
        target,
        obstacles,
        lidar_ranges_m,
        lidar_bearings_rad,
    })
}

/// The first error a Python controller raised in a run, re-raised when the run returns.
pub type ErrorSlot = Arc<Mutex<Option<PyErr>>>;

/// What a run's pictures call a Python controller (the legend's "robot (python)"); a
/// replayed Python run is drawn with it too.
pub const PYTHON_CONTROLLER_NAME: &str = "python";

/// A Python controller: `tick(observation) -> (v_d, w_d)` on an object, or a callable.
struct PyController {
    /// The robot it drives, for its errors.
    id: String,
    target: Py<PyAny>,
    error: ErrorSlot,
}

/// Why a sim could not be built, in a Python user's words: the Rust message of a missing
/// controller names `Sim::with_controllers`, which Python users never call.
pub fn sim_error(e: &SimError) -> PyErr {
    match e {
        SimError::MissingController { id } => PyValueError::new_err(format!(
            "robot {id:?} has kind = \"external\": pass its controller, as \
             controllers={{{id:?}: controller}} (a callable observation -> (v_d, w_d), or an \
             object with such a tick method)"
        )),
        other => PyValueError::new_err(other.to_string()),
    }
}

impl PyController {
    fn call(&self, py: Python<'_>, obs: &Observation) -> PyResult<Command> {
        let time_s = obs.time_s;
        let obs = Py::new(py, observation(py, obs, None)?)?;
        let target = self.target.bind(py);
        let result = if target.hasattr("tick")? {
            target.call_method1("tick", (obs,))?
        } else {
            target.call1((obs,))?
        };
        let (v_ref, w_ref): (f64, f64) = result.extract().map_err(|_| {
            PyTypeError::new_err(format!(
                "a controller's tick must return (v_d, w_d), two floats; it returned {}",
                result.repr().map_or_else(|_| "?".into(), |r| r.to_string())
            ))
        })?;
        // Said here, as the controller's: a NaN would otherwise stop the run as a divergence
        // of the physics, with advice about the control rate.
        if !(v_ref.is_finite() && w_ref.is_finite()) {
            return Err(PyValueError::new_err(format!(
                "the controller of robot {:?} returned (v_d, w_d) = ({v_ref}, {w_ref}) at the \
                 tick at t = {:.4} s: a command must be two finite numbers",
                self.id, time_s
            )));
        }
        Ok(Command { v_ref, w_ref })
    }
}

impl Controller for PyController {
    fn name(&self) -> &'static str {
        PYTHON_CONTROLLER_NAME
    }

    // The Python object keeps whatever state it has; `Sim.save_state` saves the simulation
    // around it (the held command included), and the object given to `Sim.restore` goes on.
    fn save_state(&self) -> Option<Vec<u8>> {
        Some(Vec::new())
    }

    fn restore_state(&mut self, _state: &[u8]) -> Result<(), StateError> {
        Ok(())
    }

    fn tick(&mut self, obs: &Observation) -> Output {
        let command = Python::attach(|py| {
            self.call(py, obs).unwrap_or_else(|e| {
                let mut slot = self.error.lock().expect("the error slot");
                slot.get_or_insert(e);
                // A NaN command stops the run at this tick (a divergence); the error is raised.
                Command {
                    v_ref: f64::NAN,
                    w_ref: f64::NAN,
                }
            })
        });
        Output {
            command,
            diagnostics: Default::default(),
        }
    }
}

/// A Python controller (a callable or an object with a tick method) of robot `id`, reporting
/// its errors into `error`.
pub fn python_controller(id: &str, target: Py<PyAny>, error: ErrorSlot) -> Box<dyn Controller> {
    Box::new(PyController {
        id: id.to_string(),
        target,
        error,
    })
}

/// The Python controllers of `controllers` (robot id to controller) for `world`'s external
/// robots, all reporting errors into `error`.
pub fn external_controllers(
    world: &World,
    controllers: Option<&Bound<'_, PyDict>>,
    error: &ErrorSlot,
) -> PyResult<ExternalControllers> {
    let mut out = ExternalControllers::new();
    let Some(controllers) = controllers else {
        return Ok(out);
    };
    let ids = world.spec.external_robots();
    for (key, value) in controllers.iter() {
        let id: String = key.extract().map_err(|_| {
            PyTypeError::new_err("controllers are keyed by robot id (\"robot\" for [robot])")
        })?;
        if !ids.contains(&id.as_str()) {
            return Err(PyValueError::new_err(format!(
                "a controller was given for robot {id:?}, which is not a kind = \"external\" \
                 robot of this world (those are: {:?}); use world.with_controller(\"external\")",
                ids
            )));
        }
        if !value.hasattr("tick")? && !value.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "the controller for {id:?} is neither callable nor has a tick method"
            )));
        }
        out.insert(
            id.clone(),
            Box::new(PyController {
                id,
                target: value.unbind(),
                error: error.clone(),
            }),
        );
    }
    Ok(out)
}

/// Running `metrics` as `summary.json` would hold them if `sim`'s run ended now, as a dict.
pub fn metrics_now<'py>(
    py: Python<'py>,
    metrics: &Metrics,
    sim: &Sim,
) -> PyResult<Bound<'py, PyAny>> {
    let mut m = metrics.clone();
    m.finish(sim);
    let json = serde_json::to_string(&m).map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    py.import("json")?.call_method1("loads", (json,))
}

/// Raises the error a Python controller raised, if one did.
pub fn raise_controller_error(error: &ErrorSlot) -> PyResult<()> {
    match error.lock().expect("the error slot").take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// A running simulation (`proxemic.Sim`).
#[pyclass(name = "Sim", module = "proxemic", unsendable)]
pub struct PySim {
    runner: Runner,
    error: ErrorSlot,
    /// Every robot's running metrics, fed at every step, for `metrics()` mid-run.
    metrics: Vec<Metrics>,
    /// The recent paths `render` draws, sampled at every control tick.
    traces: Traces,
    painter: Painter,
}

impl PySim {
    /// The index of `robot`: an id (`"robot"`, a `[[robots]]` id), as `controllers=` takes
    /// them, or an index from 0.
    fn robot_index(&self, robot: &Bound<'_, PyAny>) -> PyResult<usize> {
        let sim = self.runner.sim();
        let n = sim.robot_count();
        if let Ok(id) = robot.extract::<String>() {
            return (0..n).find(|&i| sim.robot_id(i) == id).ok_or_else(|| {
                let ids: Vec<&str> = (0..n).map(|i| sim.robot_id(i)).collect();
                PyKeyError::new_err(format!("no robot {id:?}: the robots are {ids:?}"))
            });
        }
        let robot: usize = robot.extract()?;
        if robot < n {
            Ok(robot)
        } else {
            Err(PyIndexError::new_err(format!(
                "robot {robot}: the world has {n} robot(s), numbered from 0"
            )))
        }
    }

    fn check(&self) -> PyResult<()> {
        raise_controller_error(&self.error)
    }
}

#[pymethods]
impl PySim {
    /// A simulation of `world` at t = 0, with `seed` (else the world's `run.seed`) and a
    /// Python controller for each `kind = "external"` robot, by robot id.
    #[new]
    #[pyo3(signature = (world, seed = None, controllers = None))]
    fn new(
        world: PyRef<'_, PyWorld>,
        seed: Option<u64>,
        controllers: Option<&Bound<'_, PyDict>>,
    ) -> PyResult<PySim> {
        let error = ErrorSlot::default();
        let external = external_controllers(&world.world, controllers, &error)?;
        let mut w = world.world.clone();
        if let Some(seed) = seed {
            w.spec.run.seed = seed;
        }
        let sim = Sim::with_controllers(w, external).map_err(|e| sim_error(&e))?;
        let metrics = Metrics::for_every_robot(&sim);
        Ok(PySim {
            runner: Runner::new(sim),
            error,
            metrics,
            traces: Traces::new(TRACE_S),
            painter: Painter::default(),
        })
    }

    /// One physics step (with the control tick it brings); False, doing nothing, at the end
    /// of the run or after a divergence.
    fn step(&mut self) -> PyResult<bool> {
        let stepped = self
            .runner
            .step(&mut [&mut self.metrics, &mut self.traces])
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        self.check()?;
        Ok(stepped)
    }

    /// Steps to the first physics step at or after `t_s` (or the end, or a divergence).
    fn run_until(&mut self, t_s: f64) -> PyResult<()> {
        self.runner
            .run_until(t_s, &mut [&mut self.metrics, &mut self.traces])
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        self.check()
    }

    /// The metrics of the run so far, as `summary.json`'s `metrics` would hold them if the
    /// run ended now: a dict, of `robot` (`[robot]`, the default) or of a `[[robots]]` id or
    /// index.
    #[pyo3(signature = (robot = None))]
    fn metrics<'py>(
        &self,
        py: Python<'py>,
        robot: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let i = match robot {
            Some(r) => self.robot_index(r)?,
            None => 0,
        };
        metrics_now(py, &self.metrics[i], self.runner.sim())
    }

    /// The whole state of the run now (simulation, random generators, the metrics so far),
    /// as bytes in the checkpoint format, for `Sim.restore`. A Python controller's own state
    /// is not in them: it stays with the object.
    fn save_state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        let bytes = state_bytes(self.runner.sim(), &self.metrics)
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(PyBytes::new(py, &bytes))
    }

    /// The run `state` (from `Sim.save_state`) holds, going on from where it was saved, with
    /// a Python controller for each `kind = "external"` robot as `Sim(...)` takes them. Steps
    /// from there are those the saved run would have taken.
    #[staticmethod]
    #[pyo3(signature = (state, controllers = None))]
    fn restore(state: &[u8], controllers: Option<&Bound<'_, PyDict>>) -> PyResult<PySim> {
        let bad = |e: proxemic_core::record::CheckpointError| PyValueError::new_err(e.to_string());
        let saved = Checkpoint::from_bytes(std::path::Path::new("<state>"), state).map_err(bad)?;
        let world = saved.world().map_err(bad)?;
        let error = ErrorSlot::default();
        let external = external_controllers(&world, controllers, &error)?;
        let sim = saved.restore(external).map_err(bad)?;
        let metrics = saved.metrics().map_err(bad)?;
        // Saved before the first step, the run's tick at t = 0 is still to come.
        let runner = if sim.ticks_run() == 0 {
            Runner::new(sim)
        } else {
            Runner::resume(sim)
        };
        Ok(PySim {
            runner,
            error,
            metrics,
            // The paths before the saved moment are not in the state: they start here.
            traces: Traces::new(TRACE_S),
            painter: Painter::default(),
        })
    }

    /// The simulation now as `proxemic snapshot` draws it (the arena fitted, the last 10 s
    /// of paths, labels and legend unless `labels=False`): an `(H, W, 3)` uint8 array for
    /// `size = (W, H)` pixels.
    #[pyo3(signature = (size = (800, 600), labels = true))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        size: (u32, u32),
        labels: bool,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        self.painter.render(
            py,
            self.runner.sim(),
            Some(&self.traces),
            [size.0, size.1],
            labels,
        )
    }

    /// Simulation time, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.runner.sim().time_s()
    }

    /// Physics time step, s.
    #[getter]
    fn dt_s(&self) -> f64 {
        self.runner.sim().dt_s()
    }

    /// Whether the run can go no further (its duration reached, or a divergence).
    #[getter]
    fn finished(&self) -> bool {
        self.runner.finished()
    }

    /// What diverged, or None.
    #[getter]
    fn divergence(&self) -> Option<String> {
        self.runner.divergence().map(|d| format!("{d:?}"))
    }

    /// The observation robot `robot`'s controller would get now, with the lidar's ranges;
    /// `robot` is an id (`"robot"`, the default, or a `[[robots]]` id) or an index.
    #[pyo3(signature = (robot = None))]
    fn observation(
        &self,
        py: Python<'_>,
        robot: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<PyObservation> {
        let i = match robot {
            Some(r) => self.robot_index(r)?,
            None => 0,
        };
        let sim = self.runner.sim();
        let fresh;
        let scan = match sim.held_scan(i) {
            Some(s) => Some(s),
            None => {
                fresh = sim.lidar_scan_for(i);
                fresh.as_ref()
            }
        };
        observation(py, &sim.observe_for(i), scan)
    }

    /// Every pose now: `people` (the world's people, then the crowd), `robots`, each an
    /// array of shape (n, 3) with x (m), y (m), heading (rad) in the world frame, and their
    /// ids (`people_ids`, `robot_ids`), plus `time_s`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let sim = self.runner.sim();
        let people: Vec<_> = sim.people().iter().chain(sim.crowd()).collect();
        let poses = |it: &mut dyn Iterator<Item = [f64; 3]>, n: usize| {
            Array2::from_shape_vec((n, 3), it.flatten().collect())
                .expect("three numbers per pose")
                .into_pyarray(py)
        };
        let d = PyDict::new(py);
        d.set_item("time_s", sim.time_s())?;
        d.set_item(
            "people",
            poses(
                &mut people.iter().map(|p| {
                    let q = p.motion.pose;
                    [q.x_m, q.y_m, q.theta_rad]
                }),
                people.len(),
            ),
        )?;
        d.set_item(
            "people_ids",
            people.iter().map(|p| p.id.clone()).collect::<Vec<_>>(),
        )?;
        let n = sim.robot_count();
        d.set_item(
            "robots",
            poses(
                &mut (0..n).map(|i| {
                    let q = sim.robot_state_of(i).pose;
                    [q.x_m, q.y_m, q.theta_rad]
                }),
                n,
            ),
        )?;
        d.set_item(
            "robot_ids",
            (0..n)
                .map(|i| sim.robot_id(i).to_string())
                .collect::<Vec<_>>(),
        )?;
        Ok(d)
    }
}
