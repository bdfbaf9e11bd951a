//! Controllers: an [`Observation`] in, a [`Command`] and a [`Diagnostics`] record out.
//!
//! No physics type appears in these signatures, so every controller runs unchanged on the
//! Rapier plant, on the model plant, and in unit tests. This module owns its parameter types
//! and the controller section (the world schema embeds them) and builds the built-in
//! controllers from them ([`ControllerSpec::build`]) and imports nothing from `world`, `sim` or `metrics`, so a
//! controller written in another crate sees exactly what the built-in ones see: implement
//! [`Controller`] and hand it to the simulation for a robot whose world says
//! `kind = "external"`.

pub mod impedance;
pub mod impedance_plus;
mod open_loop;
mod pid;
mod potential_field;
mod spec;

pub use impedance::{Impedance, ImpedanceSpec};
pub use impedance_plus::{ImpedancePlus, ImpedancePlusSpec};
pub use open_loop::{OpenLoop, OpenLoopSpec, Setpoint};
pub use pid::{Pid, PidSpec};
pub use potential_field::{PotentialField, PotentialFieldSpec};
pub use spec::{ControllerKind, ControllerSpec, Hardware};

use crate::math::Pose2;
use serde::{Deserialize, Serialize};

/// Parameters of model (2): `v' = (-psi2 v + v_d)/psi1`, `w' = (-psi4 w + w_d)/psi3`.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ModelSpec {
    /// Psi1 (Table I: 0.03).
    #[serde(default = "default_psi1")]
    pub psi1: f64,
    /// Psi2 (Table I: 0.10).
    #[serde(default = "default_psi2")]
    pub psi2: f64,
    /// Psi3 (Table I: 0.10).
    #[serde(default = "default_psi3")]
    pub psi3: f64,
    /// Psi4 (Table I: 0.10).
    #[serde(default = "default_psi4")]
    pub psi4: f64,
}

fn default_psi1() -> f64 {
    0.03
}
fn default_psi2() -> f64 {
    0.10
}
fn default_psi3() -> f64 {
    0.10
}
fn default_psi4() -> f64 {
    0.10
}

impl Default for ModelSpec {
    fn default() -> Self {
        Self {
            psi1: default_psi1(),
            psi2: default_psi2(),
            psi3: default_psi3(),
            psi4: default_psi4(),
        }
    }
}

/// Parameters of a controller the program supplies (`kind = "external"`): only what the
/// sandbox itself needs to measure the run.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ExternalSpec {
    /// The following distance rho_d the metrics measure errors against, m.
    pub desired_distance_m: f64,
}

impl Default for ExternalSpec {
    fn default() -> Self {
        Self {
            desired_distance_m: crate::proxemics::DEFAULT_RHO_D_M,
        }
    }
}

/// The robot's own state as its odometry reports it.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RobotState {
    /// Pose of the centroid (the point `d` ahead of the axle centre) in the world frame.
    pub pose: Pose2,
    /// Forward velocity along the heading, metres per second.
    pub v_mps: f64,
    /// Angular velocity, radians per second.
    pub w_radps: f64,
}

/// The target person as the robot perceives them.
///
/// Without a line-of-sight tracker the target is always `visible`. With one, after a
/// miss `visible` is false and `pose` is the tracker's prediction (constant velocity from its
/// last samples) `age_s` after it last saw them; `tracked_id` says who the tracker believes
/// the target is (with `association = "nearest"`, possibly someone else).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonObservation {
    /// Pose in the world frame.
    pub pose: Pose2,
    /// Velocity `[x, y]` in the world frame, metres per second.
    pub velocity_in_world_mps: [f64; 2],
    /// Turning rate, radians per second.
    pub w_radps: f64,
    /// Whether the tracker's latest sample saw the person.
    pub visible: bool,
    /// When the sample last seen was taken, seconds of simulation time.
    pub seen_at_s: f64,
    /// How old the prediction in `pose` is (time since `seen_at_s`) while unseen, seconds;
    /// 0 while seen.
    pub age_s: f64,
    /// Who the tracker believes the person is: a world-file person's index, or the number
    /// of world-file people plus a crowd member's serial; `None` where unknown.
    pub tracked_id: Option<usize>,
}

impl Default for PersonObservation {
    /// At the origin, at rest, seen now (what a test builds on).
    fn default() -> Self {
        Self {
            pose: Pose2::default(),
            velocity_in_world_mps: [0.0, 0.0],
            w_radps: 0.0,
            visible: true,
            seen_at_s: 0.0,
            age_s: 0.0,
            tracked_id: None,
        }
    }
}

/// Everything a controller may read at one control tick.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Observation {
    /// Simulation time of the tick, seconds.
    pub time_s: f64,
    /// Time since the previous tick, seconds (the first tick gets the nominal period).
    pub period_s: f64,
    /// The robot's state.
    pub robot: RobotState,
    /// The target person, when the world has one.
    pub target: Option<PersonObservation>,
    /// Obstacles as the robot's sensors (the lidar's clusters) estimate them; empty without a
    /// lidar.
    pub obstacles: Vec<ObstacleEstimate>,
}

/// An obstacle as sensed: a circle in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct ObstacleEstimate {
    /// Centre `[x, y]` in the world frame, m.
    pub center_in_world_m: [f64; 2],
    /// Radius, m (0 for a point).
    pub radius_m: f64,
}

/// The velocity references `u_d = [v_d, w_d]` that enter model (2). They are not velocities:
/// in steady state `v = v_d / psi2` and `w = w_d / psi4`.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Command {
    /// Forward reference v_d (model (2) units: m/s times psi2).
    pub v_ref: f64,
    /// Angular reference w_d (model (2) units: rad/s times psi4).
    pub w_ref: f64,
}

impl Command {
    /// The references that model (2) turns into the steady velocities `v_mps`, `w_radps`:
    /// `v_d = psi2 v`, `w_d = psi4 w`.
    pub fn for_velocities(v_mps: f64, w_radps: f64, model: &ModelSpec) -> Command {
        Command {
            v_ref: model.psi2 * v_mps,
            w_ref: model.psi4 * w_radps,
        }
    }
}

impl Command {
    /// References that bring the velocities to `v_mps`, `w_radps` faster than model (2)'s own
    /// lag: the steady-state reference plus a push `psi1 (v - v_now) / response_s` (and likewise
    /// for w). On model (2) each channel then settles with time constant
    /// `1 / (psi2/psi1 + 1/response_s)` instead of `psi1/psi2` (0.3 s) and `psi3/psi4` (1 s).
    pub fn tracking(
        v_mps: f64,
        w_radps: f64,
        now: &RobotState,
        model: &ModelSpec,
        response_s: f64,
    ) -> Command {
        Command {
            v_ref: model.psi2 * v_mps + model.psi1 * (v_mps - now.v_mps) / response_s,
            w_ref: model.psi4 * w_radps + model.psi3 * (w_radps - now.w_radps) / response_s,
        }
    }
}

/// What a controller reports about its own state at a tick; fields that a controller does not
/// compute stay `None` and leave their trace columns empty.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Diagnostics {
    /// Virtual interaction force F_i `[x, y]` in the world frame, newtons.
    pub interaction_force_n: Option<[f64; 2]>,
    /// Magnitude f of the repulsion (3), newtons.
    pub repulsion_n: Option<f64>,
    /// Heading compensator mu added to w_d.
    pub compensator_ref: Option<f64>,
    /// Whether the heading compensator acted at this tick (position error within delta).
    pub compensator_active: Option<bool>,
    /// Position error `[e_x, e_y] = R(theta_r)^T (X_d - X_r)` in the robot's body frame, m.
    pub position_error_in_robot_m: Option<[f64; 2]>,
    /// The Cartesian command u (the centroid acceleration the law asks for) `[x, y]` in the
    /// world frame, m/s^2.
    pub cartesian_command_mps2: Option<[f64; 2]>,
    /// Sum of the avoidance terms w_ob added to w_d.
    pub avoidance_ref: Option<f64>,
}

/// A controller's output at one tick.
#[derive(Debug, Clone, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Output {
    /// The references to hold until the next tick.
    pub command: Command,
    /// The controller's diagnostics.
    pub diagnostics: Diagnostics,
}

/// A feedback law evaluated at the control rate, with a zero-order hold in between.
pub trait Controller: Send {
    /// The name used in world files and summaries.
    fn name(&self) -> &'static str;
    /// Computes the command for this tick.
    fn tick(&mut self, observation: &Observation) -> Output;

    /// What the controller carries from one tick to the next (integrators, filters, memory
    /// of the person), for a checkpoint; [`encode_state`] makes the bytes. `None`, the
    /// default, says the controller cannot be checkpointed, and a run asked to checkpoint
    /// stops with an error that names it. A stateless controller returns an empty state.
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }

    /// Restores what [`Controller::save_state`] returned, into a controller built from the
    /// same world (its parameters are the world's; only the state between ticks is restored).
    fn restore_state(&mut self, state: &[u8]) -> Result<(), StateError> {
        let _ = state;
        Err(StateError(format!(
            "controller {:?} keeps no checkpoint state",
            self.name()
        )))
    }
}

/// Why a controller's saved state could not be restored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct StateError(pub String);

/// Encodes a controller's state for [`Controller::save_state`]: a compact binary form that
/// keeps every float bit for bit.
pub fn encode_state<T: Serialize + ?Sized>(state: &T) -> Vec<u8> {
    postcard::to_allocvec(state).expect("serialising to memory cannot fail")
}

/// Decodes what [`encode_state`] wrote, for [`Controller::restore_state`].
pub fn decode_state<T: serde::de::DeserializeOwned>(bytes: &[u8]) -> Result<T, StateError> {
    postcard::from_bytes(bytes).map_err(|e| StateError(format!("a damaged controller state: {e}")))
}
