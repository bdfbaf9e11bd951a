//! A follower written outside the sandbox, run on a shipped world's robot.
//!
//! The controller is a Rust port of the `pid` baseline (PID on distance and bearing), written
//! against the public `Controller` trait only. Its world marks the robot `kind = "external"`
//! (done here in code, as a world file would say it), and the run gets the controller through
//! `RunOptions::controllers`. Its trace is byte-identical to `kind = "pid"`'s, which
//! `tests/custom_controller.rs` checks.
//!
//! ```sh
//! cargo run --release --example custom_controller -- worlds/straight_follow.toml out/custom
//! ```

use proxemic::control::{
    Command, Controller, Diagnostics, ModelSpec, Observation, Output, StateError, decode_state,
    encode_state,
};
use proxemic::experiment::with_controller;
use proxemic::math::wrap_angle;
use proxemic::record::{RunOptions, run_headless};
use proxemic::world::{ControllerKind, World};

/// The follower's gains and limits (the same defaults as the built-in `pid`).
#[derive(Debug, Clone, Copy)]
pub struct Gains {
    /// Desired distance to the person, m.
    pub desired_distance_m: f64,
    /// Proportional, integral and derivative gains on the distance error.
    pub distance_pid: [f64; 3],
    /// Proportional, integral and derivative gains on the bearing.
    pub bearing_pid: [f64; 3],
    /// Add the person's velocity along the robot's heading to v.
    pub feedforward: bool,
    /// Largest forward and reverse speeds, m/s.
    pub max_speed_mps: f64,
    /// Largest reverse speed, m/s.
    pub max_reverse_mps: f64,
    /// Largest turn rate, rad/s.
    pub max_turn_rate_radps: f64,
    /// Bound on each integrator's contribution (anti-windup), m/s or rad/s.
    pub integral_limit: f64,
    /// Time constant the velocity commands are pushed to, s.
    pub response_time_s: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Self {
            desired_distance_m: 1.0,
            distance_pid: [1.0, 0.1, 0.1],
            bearing_pid: [2.0, 0.0, 0.1],
            feedforward: true,
            max_speed_mps: 1.5,
            max_reverse_mps: 0.5,
            max_turn_rate_radps: 2.0,
            integral_limit: 0.5,
            response_time_s: 0.2,
        }
    }
}

/// PID on distance and bearing to the target person.
pub struct PortedPid {
    gains: Gains,
    model: ModelSpec,
    integral: [f64; 2],
    last_error: Option<[f64; 2]>,
}

impl PortedPid {
    /// A follower with `gains` for a robot obeying `model` (the world's `[robot.model]`).
    pub fn new(gains: Gains, model: ModelSpec) -> Self {
        Self {
            gains,
            model,
            integral: [0.0; 2],
            last_error: None,
        }
    }
}

impl Controller for PortedPid {
    fn name(&self) -> &'static str {
        "ported_pid"
    }

    // What the follower carries between ticks, so a run with `--checkpoint-every` can be
    // resumed; a controller without these two refuses to be checkpointed.
    fn save_state(&self) -> Option<Vec<u8>> {
        Some(encode_state(&(self.integral, self.last_error)))
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), StateError> {
        (self.integral, self.last_error) = decode_state(state)?;
        Ok(())
    }

    fn tick(&mut self, obs: &Observation) -> Output {
        let Some(target) = obs.target else {
            self.integral = [0.0; 2];
            self.last_error = None;
            return Output::default();
        };
        let g = &self.gains;
        let robot = obs.robot.pose;
        let (dx, dy) = (target.pose.x_m - robot.x_m, target.pose.y_m - robot.y_m);
        let error = [
            dx.hypot(dy) - g.desired_distance_m,
            wrap_angle(dy.atan2(dx) - robot.theta_rad),
        ];
        let dt = obs.period_s.max(1e-6);
        let ki = [g.distance_pid[1], g.bearing_pid[1]];
        for k in 0..2 {
            self.integral[k] += error[k] * dt;
            if ki[k] > 0.0 {
                let bound = g.integral_limit / ki[k];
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
        let along = if g.feedforward {
            target.velocity_in_world_mps[0] * heading[0]
                + target.velocity_in_world_mps[1] * heading[1]
        } else {
            0.0
        };
        let [kp, ki, kd] = g.distance_pid;
        let push = kp * error[0] + ki * self.integral[0] + kd * rate[0];
        let v = (error[1].cos() * push + along).clamp(-g.max_reverse_mps, g.max_speed_mps);
        let [kp, ki, kd] = g.bearing_pid;
        let w = (kp * error[1] + ki * self.integral[1] + kd * rate[1])
            .clamp(-g.max_turn_rate_radps, g.max_turn_rate_radps);
        Output {
            command: Command::tracking(v, w, &obs.robot, &self.model, g.response_time_s),
            diagnostics: Diagnostics::default(),
        }
    }
}

/// `world` with `[robot]`'s controller handed to the program.
pub fn external(world: &World) -> World {
    with_controller(world, ControllerKind::External)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let world_path = args
        .next()
        .unwrap_or_else(|| "worlds/straight_follow.toml".into());
    let out = args
        .next()
        .unwrap_or_else(|| "out/custom_controller".into());
    let world = external(&World::load(&world_path)?);
    let controller = PortedPid::new(Gains::default(), world.spec.robot.model);
    let options = RunOptions {
        controllers: [(
            "robot".to_string(),
            Box::new(controller) as Box<dyn Controller>,
        )]
        .into(),
        ..RunOptions::default()
    };
    let report = run_headless(world, out.as_ref(), options)?;
    let m = &report.summary.metrics;
    println!(
        "{world_path} with ported_pid: {} trace rows in {}, time in the intimate zone {:.2} s",
        report.summary.trace_rows,
        report.trace.display(),
        m.target_zone_time.intimate_s
    );
    Ok(())
}
