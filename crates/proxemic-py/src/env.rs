//! The Rust core of `proxemic.gym.FollowEnv`: one control period per step, the observation
//! vector, the reward, and a batch of environments stepped on all cores with the GIL released.
//!
//! The agent's action is the command of the tick due at the start of the step, held (zero-order
//! hold) through the physics steps up to the next tick, where the step returns that tick's
//! observation: the same sequence of states as a headless run of the world with the agent as
//! its `kind = "external"` controller ([`Runner::control_period`]).

use crate::render::{Painter, TRACE_S};
use crate::world::PyWorld;
use numpy::PyArray3;
use numpy::{PyArray1, PyArrayMethods};
use proxemic_core::control::impedance::ALPHA_D_RAD;
use proxemic_core::control::{Command, Controller, ModelSpec, Observation, Output};
use proxemic_core::experiment::with_controller;
use proxemic_core::metrics::Metrics;
use proxemic_core::proxemics::INTIMATE_M;
use proxemic_core::runner::divergence::{FASTEST_SHOVE_MPS, speed_bounds};
use proxemic_core::runner::{Observer, ObserverError, Runner};
use proxemic_core::sim::{ExternalControllers, Sim, relative_state};
use proxemic_core::view::{self, Traces};
use proxemic_core::world::limits::EXTENT_M;
use proxemic_core::world::{ControllerKind, PRIMARY_ROBOT_ID, World};
use proxemic_render::Frame;
use pyo3::exceptions::PyValueError;
use pyo3::intern;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::AtomicU64;
use std::sync::atomic::Ordering;

/// The agent's clipped action, written by `step` and read by the tick (two f64 as bits).
#[derive(Default)]
struct Action([AtomicU64; 2]);

impl Action {
    fn set(&self, pair: [f64; 2]) {
        for (slot, x) in self.0.iter().zip(pair) {
            slot.store(x.to_bits(), Ordering::Relaxed);
        }
    }
    fn get(&self) -> [f64; 2] {
        self.0
            .each_ref()
            .map(|slot| f64::from_bits(slot.load(Ordering::Relaxed)))
    }
}

/// `[robot]`'s controller in the environment: whatever the agent chose for this tick, as
/// references, or as velocities reached through `Command::tracking` as the pid and
/// potential-field followers reach theirs.
struct Agent {
    action: Arc<Action>,
    model: ModelSpec,
    /// The response time of velocity actions; `None`: the action is model (2)'s references.
    velocity_response_s: Option<f64>,
}

impl Controller for Agent {
    fn name(&self) -> &'static str {
        "agent"
    }
    fn tick(&mut self, obs: &Observation) -> Output {
        let [a, b] = self.action.get();
        let command = match self.velocity_response_s {
            Some(r) => Command::tracking(a, b, &obs.robot, &self.model, r),
            None => Command { v_ref: a, w_ref: b },
        };
        Output {
            command,
            diagnostics: Default::default(),
        }
    }
}

/// The reward's weights (each a constructor argument of `FollowEnv`; `docs/python.md` gives
/// the defaults and units).
#[derive(Debug, Clone, Copy)]
pub struct Weights {
    /// Per metre of distance error |rho - rho_d| per second.
    pub distance: f64,
    /// Per radian of the target's bearing from the robot's heading per second.
    pub bearing: f64,
    /// Per second in the intimate zone (rho < 0.45 m).
    pub intimate: f64,
    /// Per entry into the threshold zone (rho < rho_d).
    pub entry: f64,
    /// Per collision (a new contact with a wall, box, obstacle, person or robot).
    pub collision: f64,
    /// Reward per second of following: 1 at rho = rho_d, falling linearly to 0 at
    /// `follow_band_m` from it.
    pub follow: f64,
    /// How far from rho_d the following reward reaches, m.
    pub follow_band_m: f64,
    /// Reward per second at the place X_d (rho_d straight behind the target): 1 there,
    /// falling linearly to 0 at `follow_band_m` from it.
    pub follow_place: f64,
    /// Reward per metre by which a control period closes the distance error |rho - rho_d|
    /// (negative when it opens it): a potential-based shaping term, its sum over an episode
    /// the first sample's error less the last's.
    pub approach: f64,
    /// Reward per metre by which a control period closes the place error |X_r - X_d|, the
    /// distance from the robot to the point rho_d straight behind the target (potential-based
    /// shaping, as `approach`).
    pub place: f64,
    /// Whether a collision ends the episode (terminated); else it is only penalised.
    pub terminate_on_collision: bool,
}

impl Weights {
    /// The names `FollowEnv` gives the weights (`w_<name>`), in this struct's order.
    const NAMES: [&'static str; 11] = [
        "distance",
        "bearing",
        "intimate",
        "entry",
        "collision",
        "follow",
        "follow_band_m",
        "follow_place",
        "approach",
        "place",
        "terminate_on_collision",
    ];

    /// The weights of `given` (by the names of [`Weights::NAMES`]), each finite, none
    /// missing and no other (`terminate_on_collision` as 1 or 0).
    fn from_map(given: &HashMap<String, f64>) -> Result<Weights, String> {
        if let Some(unknown) = given.keys().find(|k| !Self::NAMES.contains(&k.as_str())) {
            return Err(format!(
                "unknown reward weight {unknown:?}: the weights are {:?}",
                Self::NAMES
            ));
        }
        let get = |name: &str| match given.get(name) {
            Some(v) if v.is_finite() => Ok(*v),
            Some(v) => Err(format!("reward weight {name:?} is {v}: it must be finite")),
            None => Err(format!("reward weight {name:?} is missing")),
        };
        let w = Weights {
            distance: get("distance")?,
            bearing: get("bearing")?,
            intimate: get("intimate")?,
            entry: get("entry")?,
            collision: get("collision")?,
            follow: get("follow")?,
            follow_band_m: get("follow_band_m")?,
            follow_place: get("follow_place")?,
            approach: get("approach")?,
            place: get("place")?,
            terminate_on_collision: get("terminate_on_collision")? != 0.0,
        };
        if w.follow_band_m <= 0.0 {
            return Err(format!(
                "follow_band_m is {}: it must be above 0 m",
                w.follow_band_m
            ));
        }
        Ok(w)
    }
}

/// The shape of the observation vector.
#[derive(Debug, Clone, Copy)]
pub struct Layout {
    /// Lidar sectors (each the nearest range of its beams).
    pub lidar_sectors: usize,
    /// Nearest people listed (x, y, present), the target excluded.
    pub nearby_people: usize,
}

impl Layout {
    /// Entries before the lidar: target x, y, vx, vy (robot frame), target seen, seconds
    /// since the target was seen, own v, w.
    const HEAD: usize = 8;

    pub(crate) fn len(&self) -> usize {
        Self::HEAD + self.lidar_sectors + 3 * self.nearby_people
    }

    /// The bounds of each entry in `sim`'s world (`docs/python.md` says why each holds):
    /// positions relative to the robot within twice the world's coordinate limit times
    /// sqrt 2 (every coordinate is within [`EXTENT_M`]), the target's velocity within a
    /// person's top speed ([`FASTEST_SHOVE_MPS`]), the time since the target was seen within
    /// the run's duration, the robot's own velocities within the
    /// speeds past which a run counts as diverged ([`speed_bounds`]), flags in [0, 1], lidar
    /// sectors in [0, range].
    fn bounds(&self, sim: &Sim) -> (Vec<f32>, Vec<f32>) {
        let position_m = (2.0 * std::f64::consts::SQRT_2 * EXTENT_M) as f32;
        let speed_mps = FASTEST_SHOVE_MPS as f32;
        let (v_mps, w_radps) = speed_bounds(sim.drive(), sim.world().spec.plant, sim.dt_s());
        let range_m = sim.world().spec.sensing.lidar.range_m as f32;
        // A sample is never older than the run.
        let duration_s = sim.world().spec.run.duration_s as f32;
        let mut high = vec![
            position_m,
            position_m,
            speed_mps,
            speed_mps,
            1.0,
            duration_s,
            v_mps as f32,
            w_radps as f32,
        ];
        let mut low: Vec<f32> = high.iter().map(|h| -h).collect();
        low[4] = 0.0;
        low[5] = 0.0;
        low.extend(std::iter::repeat_n(0.0, self.lidar_sectors));
        high.extend(std::iter::repeat_n(range_m, self.lidar_sectors));
        for _ in 0..self.nearby_people {
            low.extend([-position_m, -position_m, 0.0]);
            high.extend([position_m, position_m, 1.0]);
        }
        (low, high)
    }
}

/// Sums over one control period's physics steps (taken before each step, as the metrics do).
#[derive(Default, Clone, Copy)]
pub(crate) struct Tally {
    pub(crate) rho_d_m: f64,
    follow_band_m: f64,
    follow_s: f64,
    follow_place_s: f64,
    distance_m_s: f64,
    bearing_rad_s: f64,
    intimate_s: f64,
    entries: u64,
    in_threshold: bool,
    /// `(|rho - rho_d|, |X_r - X_d|)` at the latest sample (none before the episode's first),
    /// X_d rho_d straight behind the target.
    errors_m: Option<(f64, f64)>,
    /// How much each error fell from one sample to the next, summed from the episode's first
    /// sample: the first error less the latest, so that the shaping terms telescope.
    closed_m: f64,
    placed_m: f64,
}

impl Observer for Tally {
    fn on_step(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        let Some(t) = sim.target_index() else {
            return Ok(());
        };
        let dt = sim.dt_s();
        let robot = sim.robot_state_of(0).pose;
        let target = sim.people()[t].motion.pose;
        let (rho, _, _) = relative_state(&robot, &target);
        let bearing = robot.bearing_of(&target);
        let error_m = (rho - self.rho_d_m).abs();
        // X_d of the paper's (6), straight behind.
        let place = target.point_at(self.rho_d_m, ALPHA_D_RAD);
        let place_error_m = (robot.x_m - place[0]).hypot(robot.y_m - place[1]);
        if let Some((last_m, last_place_m)) = self.errors_m {
            self.closed_m += last_m - error_m;
            self.placed_m += last_place_m - place_error_m;
        }
        self.errors_m = Some((error_m, place_error_m));
        self.follow_place_s += (1.0 - place_error_m / self.follow_band_m).max(0.0) * dt;
        self.distance_m_s += error_m * dt;
        self.follow_s += (1.0 - error_m / self.follow_band_m).max(0.0) * dt;
        self.bearing_rad_s += bearing.abs() * dt;
        if rho < INTIMATE_M {
            self.intimate_s += dt;
        }
        let inside = rho < self.rho_d_m;
        self.entries += (inside && !self.in_threshold) as u64;
        self.in_threshold = inside;
        Ok(())
    }
}

/// One environment: a world with `[robot]` handed to the agent.
pub struct FollowCore {
    pub(crate) world: World,
    pub(crate) runner: Runner,
    action: Arc<Action>,
    pub(crate) tally: Tally,
    contacts: u64,
    weights: Weights,
    pub(crate) layout: Layout,
    /// Bounds of the action, `[[v_lo, w_lo], [v_hi, w_hi]]`.
    bounds: [[f64; 2]; 2],
    /// Actions are in [-1, 1] (0 stops, +-1 the bounds, linear on each side), else in the
    /// bounds' own units.
    pub(crate) normalize_actions: bool,
    /// The response time of velocity actions; `None`: references.
    velocity_response_s: Option<f64>,
    /// Control periods each step holds its action for.
    repeat: u32,
    /// Bounds of each observation entry, low then high; observations are clipped into them.
    pub(crate) observation_bounds: (Vec<f32>, Vec<f32>),
    /// The recent paths, kept only for an env that renders.
    traces: Option<Traces>,
    /// `[robot]`'s metrics of the episode, kept only when asked for (`keep_metrics`).
    metrics: Option<Metrics>,
}

/// What one step returns.
pub struct StepOut {
    pub(crate) reward: f64,
    pub(crate) terminated: bool,
    pub(crate) truncated: bool,
    pub(crate) collisions: u64,
    pub(crate) intimate_s: f64,
    pub(crate) entries: u64,
}

impl FollowCore {
    fn new(
        world: &World,
        weights: Weights,
        layout: Layout,
        actions: ActionArgs,
    ) -> Result<FollowCore, String> {
        let world = with_controller(world, ControllerKind::External);
        if world.target_index().is_none() {
            return Err(format!(
                "world {:?} has no target person (role = \"target\") to follow",
                world.name()
            ));
        }
        let action = Arc::new(Action::default());
        let runner = Self::build(
            &world,
            &action,
            actions.velocity_response_s,
            world.spec.run.seed,
        )?;
        let observation_bounds = layout.bounds(runner.sim());
        Ok(FollowCore {
            observation_bounds,
            traces: None,
            metrics: None,
            tally: Tally {
                rho_d_m: world.spec.controller.rho_d_m(),
                follow_band_m: weights.follow_band_m,
                ..Tally::default()
            },
            world,
            runner,
            action,
            contacts: 0,
            weights,
            layout,
            bounds: [actions.low, actions.high],
            normalize_actions: actions.normalize,
            velocity_response_s: actions.velocity_response_s,
            repeat: actions.repeat,
        })
    }

    fn build(
        world: &World,
        action: &Arc<Action>,
        velocity_response_s: Option<f64>,
        seed: u64,
    ) -> Result<Runner, String> {
        let mut w = world.clone();
        w.spec.run.seed = seed;
        let agent: Box<dyn Controller> = Box::new(Agent {
            action: action.clone(),
            model: world.spec.robot.model,
            velocity_response_s,
        });
        let controllers: ExternalControllers = [(PRIMARY_ROBOT_ID.to_string(), agent)].into();
        let mut sim = Sim::with_controllers(w, controllers).map_err(|e| e.to_string())?;
        sim.scan_for_tick();
        Ok(Runner::new(sim))
    }

    /// Starts a new episode, with `seed` (else the world's `run.seed`).
    pub(crate) fn reset(&mut self, seed: Option<u64>) -> Result<(), String> {
        self.runner = Self::build(
            &self.world,
            &self.action,
            self.velocity_response_s,
            seed.unwrap_or(self.world.spec.run.seed),
        )?;
        self.tally = Tally {
            rho_d_m: self.tally.rho_d_m,
            follow_band_m: self.tally.follow_band_m,
            ..Tally::default()
        };
        self.contacts = 0;
        if let Some(traces) = &mut self.traces {
            *traces = Traces::new(TRACE_S);
            traces.record(self.runner.sim());
        }
        if let Some(metrics) = &mut self.metrics {
            *metrics = Metrics::new(self.runner.sim(), self.tally.rho_d_m);
        }
        Ok(())
    }

    /// One control period with `action`: normalised (clipped to [-1, 1], then 0 stop and
    /// +-1 the bounds, linear on each side) or a command clipped to the bounds; a non-finite
    /// entry is 0.
    pub(crate) fn step(&mut self, action: [f64; 2]) -> StepOut {
        let clip = |k: usize| {
            let a = if action[k].is_finite() {
                action[k]
            } else {
                0.0
            };
            let (low, high) = (self.bounds[0][k], self.bounds[1][k]);
            if self.normalize_actions {
                let a = a.clamp(-1.0, 1.0);
                if a >= 0.0 { a * high } else { -a * low }
            } else {
                a.clamp(low, high)
            }
        };
        self.action.set([clip(0), clip(1)]);
        let before = self.tally;
        // The tally cannot fail, so neither can the period.
        let mut observers: Vec<&mut dyn Observer> = vec![&mut self.tally];
        if let Some(traces) = &mut self.traces {
            observers.push(traces);
        }
        if let Some(metrics) = &mut self.metrics {
            observers.push(metrics);
        }
        // The action is held through `repeat` periods, or to the end of the run or a
        // divergence, whichever comes first.
        for _ in 0..self.repeat {
            let _ = self.runner.control_period(&mut observers);
            if self.runner.finished() {
                break;
            }
        }
        self.runner.sim_mut().scan_for_tick();
        let sim = self.runner.sim();
        let contacts = sim.contacts_of(0).total();
        let collisions = contacts - self.contacts;
        self.contacts = contacts;
        let t = &self.tally;
        let w = &self.weights;
        let intimate_s = t.intimate_s - before.intimate_s;
        let entries = t.entries - before.entries;
        let closed_m = t.closed_m - before.closed_m;
        let placed_m = t.placed_m - before.placed_m;
        let reward = w.follow * (t.follow_s - before.follow_s)
            + w.follow_place * (t.follow_place_s - before.follow_place_s)
            + w.approach * closed_m
            + w.place * placed_m
            - (w.distance * (t.distance_m_s - before.distance_m_s)
                + w.bearing * (t.bearing_rad_s - before.bearing_rad_s)
                + w.intimate * intimate_s
                + w.entry * entries as f64
                + w.collision * collisions as f64);
        let terminated =
            (collisions > 0 && w.terminate_on_collision) || self.runner.divergence().is_some();
        StepOut {
            reward,
            terminated,
            truncated: !terminated && self.runner.finished(),
            collisions,
            intimate_s,
            entries,
        }
    }

    /// Writes the observation vector now (see `docs/python.md`) into `out` (of
    /// [`Layout::len`] entries), each entry clipped into its bounds; non-finite entries (a
    /// diverged state) are written as 0.
    pub(crate) fn observe(&self, out: &mut [f32]) {
        let mut k = 0;
        let (low, high) = &self.observation_bounds;
        let mut put = |x: f64| {
            out[k] = if x.is_finite() {
                (x as f32).clamp(low[k], high[k])
            } else {
                0.0
            };
            k += 1;
        };
        let sim = self.runner.sim();
        let obs = sim.observe_for(0);
        let r = obs.robot.pose;
        let (s, c) = r.theta_rad.sin_cos();
        let to_robot = |dx: f64, dy: f64| [c * dx + s * dy, -s * dx + c * dy];
        match obs.target {
            Some(t) => {
                let [x, y] = to_robot(t.pose.x_m - r.x_m, t.pose.y_m - r.y_m);
                let [vx, vy] = to_robot(t.velocity_in_world_mps[0], t.velocity_in_world_mps[1]);
                let seen = if t.visible { 1.0 } else { 0.0 };
                [x, y, vx, vy, seen, t.age_s].into_iter().for_each(&mut put);
            }
            None => [0.0; 6].into_iter().for_each(&mut put),
        }
        put(obs.robot.v_mps);
        put(obs.robot.w_radps);
        let range_m = sim.world().spec.sensing.lidar.range_m;
        let n = self.layout.lidar_sectors;
        let fresh;
        let scan = match sim.held_scan(0) {
            Some(s) => Some(s),
            None => {
                fresh = sim.lidar_scan_for(0);
                fresh.as_ref()
            }
        };
        match scan {
            Some(scan) if n > 0 => {
                let beams = &scan.beams;
                for k in 0..n {
                    let lo = k * beams.len() / n;
                    let hi = ((k + 1) * beams.len() / n).max(lo + 1).min(beams.len());
                    // A beam without a hit reads infinity, so the sector reads the range.
                    let nearest = beams[lo..hi].iter().fold(range_m, |m, &(_, hit)| {
                        m.min(crate::sim::beam_range(scan, hit))
                    });
                    put(nearest);
                }
            }
            _ => (0..n).for_each(|_| put(range_m)),
        }
        if self.layout.nearby_people > 0 {
            let target = sim.target_index();
            let mut near: Vec<(f64, [f64; 2])> = sim
                .people()
                .iter()
                .enumerate()
                .filter(|(i, _)| Some(*i) != target)
                .map(|(_, p)| p)
                .chain(sim.crowd())
                .map(|p| {
                    let q = p.motion.pose;
                    let rel = to_robot(q.x_m - r.x_m, q.y_m - r.y_m);
                    (rel[0].hypot(rel[1]), rel)
                })
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0));
            for k in 0..self.layout.nearby_people {
                match near.get(k) {
                    Some((_, rel)) => [rel[0], rel[1], 1.0].into_iter().for_each(&mut put),
                    None => [0.0; 3].into_iter().for_each(&mut put),
                }
            }
        }
    }

    /// The observation as a new numpy array.
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        let obs = PyArray1::zeros(py, self.layout.len(), false);
        // Safety: the array was made here and is not shared yet.
        self.observe(unsafe { obs.as_slice_mut() }.expect("a new contiguous array"));
        obs
    }
}

/// The action arguments both Python classes share.
pub(crate) struct ActionArgs {
    /// Bounds of the action in its own units.
    pub(crate) low: [f64; 2],
    pub(crate) high: [f64; 2],
    /// Actions in [-1, 1], scaled to the bounds.
    pub(crate) normalize: bool,
    /// Velocity actions reached with this response time, s; `None`: references.
    pub(crate) velocity_response_s: Option<f64>,
    /// Control periods each action is held for (at least 1).
    pub(crate) repeat: u32,
}

/// The constructor arguments both Python classes share.
pub(crate) fn core_from_args(
    world: &PyWorld,
    lidar_sectors: usize,
    nearby_people: usize,
    weights: &HashMap<String, f64>,
    actions: ActionArgs,
) -> PyResult<FollowCore> {
    if let Some(r) = actions.velocity_response_s
        && !(r.is_finite() && r > 0.0)
    {
        return Err(PyValueError::new_err(format!(
            "velocity_response_s is {r}: give a time above 0 s"
        )));
    }
    if actions.repeat == 0 {
        return Err(PyValueError::new_err(
            "action_repeat is 0: give at least 1 control period per step",
        ));
    }
    // NaN bounds fail too.
    if !(0..2).all(|k| actions.low[k] < actions.high[k]) {
        return Err(PyValueError::new_err(
            "action_low must be below action_high in both entries",
        ));
    }
    FollowCore::new(
        &world.world,
        Weights::from_map(weights).map_err(PyValueError::new_err)?,
        Layout {
            lidar_sectors,
            nearby_people,
        },
        actions,
    )
    .map_err(PyValueError::new_err)
}

/// One environment (`proxemic._proxemic.FollowCore`; `proxemic.gym.FollowEnv` wraps it).
#[pyclass(name = "FollowCore", module = "proxemic", unsendable)]
pub struct PyFollowCore {
    core: FollowCore,
    painter: Painter,
}

impl PyFollowCore {
    /// The episode now as `render` draws it (with its recent paths once `keep_traces` is
    /// on), for the human-mode window.
    pub(crate) fn frame(&self, labels: bool) -> Frame {
        view::build_frame(
            self.core.runner.sim(),
            &crate::render::layers(labels),
            self.core.traces.as_ref(),
        )
    }
}

#[pymethods]
impl PyFollowCore {
    /// An environment on `world`; see `FollowEnv` for the arguments.
    #[new]
    #[pyo3(signature = (world, lidar_sectors, nearby_people, weights, action_low, action_high, normalize_actions = false, velocity_response_s = None, action_repeat = 1))]
    // The Python constructor's arguments, one for one.
    #[allow(clippy::too_many_arguments)]
    fn new(
        world: PyRef<'_, PyWorld>,
        lidar_sectors: usize,
        nearby_people: usize,
        weights: HashMap<String, f64>,
        action_low: [f64; 2],
        action_high: [f64; 2],
        normalize_actions: bool,
        velocity_response_s: Option<f64>,
        action_repeat: u32,
    ) -> PyResult<PyFollowCore> {
        Ok(PyFollowCore {
            core: core_from_args(
                &world,
                lidar_sectors,
                nearby_people,
                &weights,
                ActionArgs {
                    low: action_low,
                    high: action_high,
                    normalize: normalize_actions,
                    velocity_response_s,
                    repeat: action_repeat,
                },
            )?,
            painter: Painter::default(),
        })
    }

    /// Length of the observation vector.
    #[getter]
    fn obs_len(&self) -> usize {
        self.core.layout.len()
    }

    /// Keeps `[robot]`'s metrics from the next reset on, for `metrics`.
    fn keep_metrics(&mut self) {
        if self.core.metrics.is_none() {
            self.core.metrics = Some(Metrics::new(
                self.core.runner.sim(),
                self.core.tally.rho_d_m,
            ));
        }
    }

    /// `[robot]`'s metrics of the episode so far, as `summary.json`'s `metrics` would hold
    /// them if the episode ended now (None before `keep_metrics`).
    fn metrics<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.core
            .metrics
            .as_ref()
            .map(|m| crate::sim::metrics_now(py, m, self.core.runner.sim()))
            .transpose()
    }

    /// Keeps the recent paths from the next reset on, for `render`.
    fn keep_traces(&mut self) {
        self.core.traces.get_or_insert_with(|| Traces::new(TRACE_S));
    }

    /// The episode now as `Sim.render` draws it: an `(H, W, 3)` uint8 array.
    #[pyo3(signature = (size = (800, 600), labels = true))]
    fn render<'py>(
        &mut self,
        py: Python<'py>,
        size: (u32, u32),
        labels: bool,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        self.painter.render(
            py,
            self.core.runner.sim(),
            self.core.traces.as_ref(),
            [size.0, size.1],
            labels,
        )
    }

    /// The observation's bounds, `(low, high)`, each an array of `obs_len` entries.
    #[getter]
    fn observation_bounds<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>) {
        let (low, high) = &self.core.observation_bounds;
        (
            PyArray1::from_slice(py, low),
            PyArray1::from_slice(py, high),
        )
    }

    /// Simulation time, s.
    #[getter]
    fn time_s(&self) -> f64 {
        self.core.runner.sim().time_s()
    }

    /// A new episode with `seed` (else the world's); returns the first observation.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        self.core.reset(seed).map_err(PyValueError::new_err)?;
        Ok(self.core.observation(py))
    }

    /// One control period with the command `(v_d, w_d)`: returns Gymnasium's `(observation,
    /// reward, terminated, truncated, info)`, `info` with `time_s`, `collisions`,
    /// `intimate_s` and `threshold_entries` (built here: one step's Python work is the
    /// environment's overhead on top of the tick).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        v_d: f64,
        w_d: f64,
    ) -> PyResult<(
        Bound<'py, PyArray1<f32>>,
        f64,
        bool,
        bool,
        Bound<'py, PyDict>,
    )> {
        let out = self.core.step([v_d, w_d]);
        let info = PyDict::new(py);
        info.set_item(intern!(py, "time_s"), self.core.runner.sim().time_s())?;
        info.set_item(intern!(py, "collisions"), out.collisions)?;
        info.set_item(intern!(py, "intimate_s"), out.intimate_s)?;
        info.set_item(intern!(py, "threshold_entries"), out.entries)?;
        Ok((
            self.core.observation(py),
            out.reward,
            out.terminated,
            out.truncated,
            info,
        ))
    }
}
