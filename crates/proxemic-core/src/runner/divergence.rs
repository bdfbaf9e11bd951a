//! The check that ends a run whose state has left physics: the first non-finite pose,
//! velocity or controller command of a robot or person, or a robot faster than its hardware
//! could ever go. [`super::Runner`] runs it after every physics step and every control tick,
//! so every caller of the run loop gets it.

use crate::control::{Command, RobotState};
use crate::sim::Sim;
use crate::sim::robot::DriveParams;
use crate::world::{PersonMotion, PlantKind};
use serde::{Serialize, Serializer};
use std::fmt;

/// The fastest a contact may shove a robot on the physics plant, m/s: a sprinter's peak speed
/// (about 12.4 m/s), rounded up. Walls, boxes and obstacles are fixed and inelastic, so they
/// only take speed away; what moves in a world (people, crowd walkers, other robots) pushes a
/// robot inelastically, so it gives at most its own speed, and no person runs faster. A robot
/// of the same hardware is no faster than [`DriveParams::top_speed_mps`] plus its overshoot,
/// which [`speed_bounds`] takes where that is faster still.
pub const FASTEST_SHOVE_MPS: f64 = 12.5;

/// On the model plant, how far past its hardware's top speed and top turn rate a robot may go
/// before the run counts as diverged. Model (2) has no wheel limits (it is the paper's ideal
/// plant, and shows what the law asks for), so no hardware bound exists there: the law as
/// written asks for up to 2.8x the top speed and 3.8x the top turn rate in runs that then
/// settle (the Fig. 6 starts at 50-200 Hz, `tests/control_rate.rs`), while a diverging loop
/// grows by a factor every tick and passes any fixed multiple within a few ticks. Ten times
/// clears the settling transients by more than 2.5x.
pub const MODEL_PLANT_BOUND_FACTOR: f64 = 10.0;

/// Who blew up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum AgentKind {
    /// A robot (`[robot]` or one of `[[robots]]`).
    Robot,
    /// A person (`[[people]]` or a crowd member).
    Person,
}

/// Which quantity blew up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// Position x, m.
    XM,
    /// Position y, m.
    YM,
    /// Heading, rad.
    ThetaRad,
    /// A robot's forward speed, m/s.
    VMps,
    /// Turn rate, rad/s.
    WRadps,
    /// A person's velocity along x, m/s.
    VxMps,
    /// A person's velocity along y, m/s.
    VyMps,
    /// A person's forward speed, m/s.
    SpeedMps,
    /// The controller's forward reference v_d.
    VRef,
    /// The controller's angular reference w_d.
    WRef,
}

impl Quantity {
    /// The name `summary.json` and the trace use.
    pub fn as_str(self) -> &'static str {
        match self {
            Quantity::XM => "x_m",
            Quantity::YM => "y_m",
            Quantity::ThetaRad => "theta_rad",
            Quantity::VMps => "v_mps",
            Quantity::WRadps => "w_radps",
            Quantity::VxMps => "vx_mps",
            Quantity::VyMps => "vy_mps",
            Quantity::SpeedMps => "speed_mps",
            Quantity::VRef => "v_ref",
            Quantity::WRef => "w_ref",
        }
    }
}

/// Why a run stopped early: the first state that left physics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Divergence {
    /// Simulation time of the state that failed the check, s.
    pub at_s: f64,
    /// Physics steps taken when it failed.
    pub step: u64,
    /// Robot or person.
    pub agent: AgentKind,
    /// Its id (`"robot"` for `[robot]`).
    pub id: String,
    /// The quantity that blew up.
    pub quantity: Quantity,
    /// Its value (NaN and infinities are written as strings in JSON).
    #[serde(serialize_with = "float_or_name")]
    pub value: f64,
    /// The bound it exceeded, when it was finite but too large.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bound: Option<f64>,
    /// What to change in the world.
    pub hint: String,
}

/// JSON has no NaN or infinity: write those as `"NaN"`, `"inf"`, `"-inf"`.
fn float_or_name<S: Serializer>(x: &f64, s: S) -> Result<S::Ok, S::Error> {
    if x.is_finite() {
        s.serialize_f64(*x)
    } else {
        s.serialize_str(&x.to_string())
    }
}

impl fmt::Display for Divergence {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let who = match self.agent {
            AgentKind::Robot => "robot",
            AgentKind::Person => "person",
        };
        write!(
            f,
            "diverged at t = {:.3} s (step {}): {who} {:?} {} = {}",
            self.at_s,
            self.step,
            self.id,
            self.quantity.as_str(),
            self.value
        )?;
        if let Some(b) = self.bound {
            write!(
                f,
                " (beyond the bound {b:.2} that no robot of its hardware reaches)"
            )?;
        }
        write!(f, "; {}", self.hint)
    }
}

/// The largest speed (m/s) and turn rate (rad/s) a robot with `drive` may reach on `plant`,
/// stepped with `dt_s`, before its run counts as diverged.
///
/// On the physics plant the drive itself holds [`DriveParams::top_speed_mps`] and
/// [`DriveParams::top_turn_rate_radps`] within [`DriveParams::overshoot_bounds`], under any
/// references; only a contact can take it further, by at most the speed `u` of what shoves it
/// ([`FASTEST_SHOVE_MPS`]). An inelastic shove at the contact point removes the closing speed
/// `u` there: an impulse `P` with lever arm `rho` about the centroid gives `P/m` and
/// `P rho / I`, with `P (1/m + rho^2/I) = u`, so the speed gains at most `u` and the turn rate
/// at most `u rho / (k^2 + rho^2) <= u / (2 k)`, `k = sqrt(I/m)` the radius of gyration.
/// The bounds are the drive's own limits plus one such shove.
///
/// On the model plant (no wheel limits) they are [`MODEL_PLANT_BOUND_FACTOR`] times the
/// wheels' top speed and top turn rate.
pub fn speed_bounds(drive: &DriveParams, plant: PlantKind, dt_s: f64) -> (f64, f64) {
    let (top_mps, top_radps) = (drive.top_speed_mps(), drive.top_turn_rate_radps());
    match plant {
        PlantKind::Model => (
            MODEL_PLANT_BOUND_FACTOR * top_mps,
            MODEL_PLANT_BOUND_FACTOR * top_radps,
        ),
        PlantKind::Physics => {
            let (dv, dw) = drive.overshoot_bounds(dt_s);
            let own = (top_mps + dv, top_radps + dw);
            let shove_mps = FASTEST_SHOVE_MPS.max(own.0);
            let gyration_m = (drive.inertia_kgm2 / drive.mass_kg).sqrt();
            (own.0 + shove_mps, own.1 + shove_mps / (2.0 * gyration_m))
        }
    }
}

/// What failed in one agent's state, before it is placed in time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Failure {
    /// The quantity.
    pub quantity: Quantity,
    /// Its value.
    pub value: f64,
    /// The bound it exceeded, if finite.
    pub bound: Option<f64>,
}

fn first_non_finite(values: &[(Quantity, f64)]) -> Option<Failure> {
    values
        .iter()
        .find(|(_, v)| !v.is_finite())
        .map(|&(quantity, value)| Failure {
            quantity,
            value,
            bound: None,
        })
}

/// The first problem with a robot's state: a non-finite pose or velocity, else a speed or
/// turn rate beyond `bounds` (m/s, rad/s, from [`speed_bounds`]).
pub fn check_robot(state: &RobotState, bounds: (f64, f64)) -> Option<Failure> {
    let p = &state.pose;
    first_non_finite(&[
        (Quantity::XM, p.x_m),
        (Quantity::YM, p.y_m),
        (Quantity::ThetaRad, p.theta_rad),
        (Quantity::VMps, state.v_mps),
        (Quantity::WRadps, state.w_radps),
    ])
    .or_else(|| {
        [
            (Quantity::VMps, state.v_mps, bounds.0),
            (Quantity::WRadps, state.w_radps, bounds.1),
        ]
        .into_iter()
        .find(|(_, v, b)| v.abs() > *b)
        .map(|(quantity, value, b)| Failure {
            quantity,
            value,
            bound: Some(b),
        })
    })
}

/// A non-finite reference in a controller's command.
pub fn check_command(command: &Command) -> Option<Failure> {
    first_non_finite(&[
        (Quantity::VRef, command.v_ref),
        (Quantity::WRef, command.w_ref),
    ])
}

/// A non-finite pose or velocity of a person.
pub fn check_person(motion: &PersonMotion) -> Option<Failure> {
    let p = &motion.pose;
    first_non_finite(&[
        (Quantity::XM, p.x_m),
        (Quantity::YM, p.y_m),
        (Quantity::ThetaRad, p.theta_rad),
        (Quantity::VxMps, motion.velocity_mps[0]),
        (Quantity::VyMps, motion.velocity_mps[1]),
        (Quantity::WRadps, motion.w_radps),
        (Quantity::SpeedMps, motion.speed_mps),
    ])
}

/// Checks every robot's state and every person's (the world's and the crowd's) in `sim` now.
pub fn check_state(sim: &Sim) -> Option<Divergence> {
    let bounds = speed_bounds(sim.drive(), sim.world().spec.plant, sim.dt_s());
    for i in 0..sim.robot_count() {
        if let Some(f) = check_robot(&sim.robot_state_of(i), bounds) {
            return Some(robot_divergence(sim, i, f));
        }
    }
    sim.people()
        .iter()
        .chain(sim.crowd())
        .find_map(|p| check_person(&p.motion).map(|f| (p, f)))
        .map(|(p, f)| Divergence {
            at_s: sim.time_s(),
            step: sim.step_index(),
            agent: AgentKind::Person,
            id: p.id.clone(),
            quantity: f.quantity,
            value: f.value,
            bound: None,
            // People only blow up when the crowd's forces are integrated too coarsely.
            hint: format!(
                "a person's motion left physics: lower [run] dt_s (now {} s), or soften the \
                 crowd's forces in [crowd.model]",
                sim.dt_s()
            ),
        })
}

/// Checks every robot's latest controller command in `sim`.
pub fn check_commands(sim: &Sim) -> Option<Divergence> {
    (0..sim.robot_count())
        .find_map(|i| check_command(&sim.output_of(i).command).map(|f| robot_divergence(sim, i, f)))
}

fn robot_divergence(sim: &Sim, index: usize, f: Failure) -> Divergence {
    let spec = &sim.world().spec;
    let table = match index {
        0 => "controller".to_string(),
        i => format!("robots[{}].controller", i - 1),
    };
    let kind = spec.controller_of(index).kind.as_str();
    Divergence {
        at_s: sim.time_s(),
        step: sim.step_index(),
        agent: AgentKind::Robot,
        id: sim.robot_id(index).to_string(),
        quantity: f.quantity,
        value: f.value,
        bound: f.bound,
        hint: format!(
            "the control loop is unstable: lower the control period (raise [run] control_hz, now \
             {} Hz), or limit the follower with max_speed_mps and max_turn_rate_radps in \
             [{table}.{kind}]",
            spec.run.control_hz
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Pose2;

    fn state(x_m: f64, v_mps: f64, w_radps: f64) -> RobotState {
        RobotState {
            pose: Pose2::new(x_m, 0.0, 0.0),
            v_mps,
            w_radps,
        }
    }

    #[test]
    fn a_finite_state_within_the_bounds_passes() {
        assert_eq!(check_robot(&state(1.0, 2.0, 3.0), (21.6, 86.4)), None);
        assert_eq!(
            check_command(&Command {
                v_ref: 1e3,
                w_ref: -1e3
            }),
            None
        );
    }

    #[test]
    fn the_first_non_finite_quantity_is_named() {
        let f = check_robot(&state(f64::NAN, f64::INFINITY, 0.0), (21.6, 86.4)).unwrap();
        assert_eq!(f.quantity, Quantity::XM);
        assert!(f.value.is_nan());
        assert_eq!(f.bound, None);
        let f = check_robot(&state(0.0, 0.0, f64::NEG_INFINITY), (21.6, 86.4)).unwrap();
        assert_eq!((f.quantity, f.value), (Quantity::WRadps, f64::NEG_INFINITY));
        let f = check_command(&Command {
            v_ref: 0.0,
            w_ref: f64::NAN,
        })
        .unwrap();
        assert_eq!(f.quantity, Quantity::WRef);
        let mut motion = PersonMotion {
            pose: Pose2::new(0.0, 0.0, 0.0),
            velocity_mps: [0.0, 0.0],
            w_radps: 0.0,
            speed_mps: 0.0,
        };
        assert_eq!(check_person(&motion), None);
        motion.velocity_mps[1] = f64::NAN;
        assert_eq!(check_person(&motion).unwrap().quantity, Quantity::VyMps);
    }

    #[test]
    fn the_bounds_are_the_hardware_plus_one_shove_on_the_physics_plant() {
        // 10 rad/s wheels of 0.1 m radius, 0.5 m apart: 1 m/s and 4 rad/s at the top.
        let drive = DriveParams {
            mass_kg: 1.0,
            inertia_kgm2: 0.04,
            wheel_radius_m: 0.1,
            track_width_m: 0.5,
            centroid_offset_m: 0.0,
            max_wheel_torque_nm: 1.0,
            max_wheel_speed_radps: 10.0,
            lateral_friction_limit_n: 1.0,
            model: Default::default(),
        };
        let dt = 1.0 / 240.0;
        // d = 0: no overshoot; k = 0.2 m, so a 12.5 m/s shove adds at most 31.25 rad/s.
        assert_eq!(drive.overshoot_bounds(dt), (0.0, 0.0));
        let bounds = speed_bounds(&drive, PlantKind::Physics, dt);
        assert!((bounds.0 - 13.5).abs() < 1e-12 && (bounds.1 - 35.25).abs() < 1e-9);
        assert_eq!(check_robot(&state(0.0, -13.4, 35.2), bounds), None);
        let f = check_robot(&state(0.0, -13.6, 0.0), bounds).unwrap();
        assert_eq!((f.quantity, f.value), (Quantity::VMps, -13.6));
        let f = check_robot(&state(0.0, 0.0, 35.3), bounds).unwrap();
        assert_eq!(f.quantity, Quantity::WRadps);
    }

    #[test]
    fn on_the_model_plant_a_speed_beyond_ten_times_the_wheels_top_speed_fails() {
        // 10 rad/s wheels of 0.1 m radius, 0.5 m apart: 1 m/s and 4 rad/s at the top.
        let drive = DriveParams {
            mass_kg: 1.0,
            inertia_kgm2: 1.0,
            wheel_radius_m: 0.1,
            track_width_m: 0.5,
            centroid_offset_m: 0.04,
            max_wheel_torque_nm: 1.0,
            max_wheel_speed_radps: 10.0,
            lateral_friction_limit_n: 1.0,
            model: Default::default(),
        };
        let bounds = speed_bounds(&drive, PlantKind::Model, 1.0 / 240.0);
        assert!((bounds.0 - 10.0).abs() < 1e-12 && (bounds.1 - 40.0).abs() < 1e-12);
        assert_eq!(check_robot(&state(0.0, -9.9, 39.9), bounds), None);
        let f = check_robot(&state(0.0, -10.1, 0.0), bounds).unwrap();
        assert_eq!(
            (f.quantity, f.value, f.bound),
            (Quantity::VMps, -10.1, Some(10.0))
        );
        let f = check_robot(&state(0.0, 0.0, 40.1), bounds).unwrap();
        assert_eq!(f.quantity, Quantity::WRadps);
    }
}
