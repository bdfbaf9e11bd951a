//! The PID distance-and-bearing follower, the common industrial baseline: one PID drives the
//! distance to the person to rho_d, another turns the robot to face them.

use super::ModelSpec;
use super::{Command, Controller, Diagnostics, Observation, Output};
use crate::math::wrap_angle;
use serde::{Deserialize, Serialize};

/// The PID distance-and-bearing follower. Outputs are target velocities, turned into model
/// (2)'s references like `open_loop`'s.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PidSpec {
    /// Desired distance to the person, m.
    pub desired_distance_m: f64,
    /// Proportional gain on the distance error, 1/s.
    pub kp_distance: f64,
    /// Integral gain on the distance error, 1/s^2.
    pub ki_distance: f64,
    /// Derivative gain on the distance error (dimensionless).
    pub kd_distance: f64,
    /// Proportional gain on the bearing to the person, 1/s.
    pub kp_bearing: f64,
    /// Integral gain on the bearing, 1/s^2.
    pub ki_bearing: f64,
    /// Derivative gain on the bearing (dimensionless).
    pub kd_bearing: f64,
    /// Add the person's velocity along the robot's heading to v.
    pub feedforward: bool,
    /// Largest forward speed, m/s.
    pub max_speed_mps: f64,
    /// Largest reverse speed, m/s.
    pub max_reverse_mps: f64,
    /// Largest turn rate, rad/s.
    pub max_turn_rate_radps: f64,
    /// Bound on each integrator's contribution (anti-windup), in m/s or rad/s.
    pub integral_limit: f64,
    /// Time constant the velocity commands are pushed to, s (model (2) alone: 0.3 s and 1 s).
    pub response_time_s: f64,
}

impl Default for PidSpec {
    fn default() -> Self {
        Self {
            desired_distance_m: crate::proxemics::DEFAULT_RHO_D_M,
            kp_distance: 1.0,
            ki_distance: 0.1,
            kd_distance: 0.1,
            kp_bearing: 2.0,
            ki_bearing: 0.0,
            kd_bearing: 0.1,
            feedforward: true,
            max_speed_mps: 1.5,
            max_reverse_mps: 0.5,
            max_turn_rate_radps: 2.0,
            integral_limit: 0.5,
            response_time_s: 0.2,
        }
    }
}

/// A PID follower: `v = cos(phi) PID(rho - rho_d) (+ the person's speed along the heading)`,
/// `w = PID(phi)` with `phi` the bearing of the person from the robot's heading. The factor
/// `cos(phi)` keeps it from driving on while the person is off to one side, and makes it back
/// away forwards when the person is close behind.
#[derive(Debug, Clone)]
pub struct Pid {
    spec: PidSpec,
    model: ModelSpec,
    /// Integrals of the distance and bearing errors, and the errors at the last tick.
    integral: [f64; 2],
    last_error: Option<[f64; 2]>,
}

impl Pid {
    /// A follower with the given gains, for a robot obeying `model`.
    pub fn new(spec: PidSpec, model: ModelSpec) -> Self {
        Self {
            spec,
            model,
            integral: [0.0; 2],
            last_error: None,
        }
    }
}

impl Controller for Pid {
    fn name(&self) -> &'static str {
        "pid"
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        Some(super::encode_state(&(&self.integral, &self.last_error)))
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), super::StateError> {
        let (integral, last_error) = super::decode_state(state)?;
        self.integral = integral;
        self.last_error = last_error;
        Ok(())
    }

    fn tick(&mut self, obs: &Observation) -> Output {
        let Some(target) = obs.target else {
            // Nobody to follow: stop, and forget the past.
            self.integral = [0.0; 2];
            self.last_error = None;
            return Output::default();
        };
        let s = &self.spec;
        let robot = obs.robot.pose;
        let (dx, dy) = (target.pose.x_m - robot.x_m, target.pose.y_m - robot.y_m);
        let error = [
            dx.hypot(dy) - s.desired_distance_m,
            robot.bearing_of(&target.pose),
        ];
        let dt = obs.period_s.max(1e-6);
        let ki = [s.ki_distance, s.ki_bearing];
        for k in 0..2 {
            self.integral[k] += error[k] * dt;
            // Anti-windup: the integral term alone never exceeds the limit.
            if ki[k] > 0.0 {
                let bound = s.integral_limit / ki[k];
                self.integral[k] = self.integral[k].clamp(-bound, bound);
            }
        }
        let rate = self.last_error.map_or([0.0; 2], |last| {
            [
                (error[0] - last[0]) / dt,
                wrap_angle(error[1] - last[1]) / dt,
            ]
        });
        self.last_error = Some(error);
        let heading = robot.heading_in_world();
        let along = if s.feedforward {
            target.velocity_in_world_mps[0] * heading[0]
                + target.velocity_in_world_mps[1] * heading[1]
        } else {
            0.0
        };
        let push =
            s.kp_distance * error[0] + s.ki_distance * self.integral[0] + s.kd_distance * rate[0];
        let v = (error[1].cos() * push + along).clamp(-s.max_reverse_mps, s.max_speed_mps);
        let w =
            (s.kp_bearing * error[1] + s.ki_bearing * self.integral[1] + s.kd_bearing * rate[1])
                .clamp(-s.max_turn_rate_radps, s.max_turn_rate_radps);
        Output {
            command: Command::tracking(v, w, &obs.robot, &self.model, self.spec.response_time_s),
            diagnostics: Diagnostics::default(),
        }
    }
}
