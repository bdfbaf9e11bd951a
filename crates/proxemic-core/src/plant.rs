//! The model plant: the paper's model (2) integrated directly with RK4, no Rapier body dynamics.
//! It is the paper's own simulation and the yardstick the physics plant is checked against.
//!
//! State `[x_r, y_r, theta_r, v, w]` with the centroid `d` ahead of the axle (errata 1 and 2
//! in `docs/model.md`):
//! `x' = v cos(theta) - d w sin(theta)`, `y' = v sin(theta) + d w cos(theta)`, `theta' = w`,
//! `v' = (-psi2 v + v_d)/psi1`, `w' = (-psi4 w + w_d)/psi3`.

use crate::control::{Command, RobotState};
use crate::math::{Pose2, wrap_angle};
use crate::world::ModelSpec;

/// The derivative of model (2) at `state = [x, y, theta, v, w]`.
pub fn model_derivative(
    state: [f64; 5],
    command: Command,
    model: &ModelSpec,
    d_m: f64,
) -> [f64; 5] {
    let [_, _, theta, v, w] = state;
    let (s, c) = theta.sin_cos();
    [
        v * c - d_m * w * s,
        v * s + d_m * w * c,
        w,
        (-model.psi2 * v + command.v_ref) / model.psi1,
        (-model.psi4 * w + command.w_ref) / model.psi3,
    ]
}

/// A robot that obeys model (2) exactly.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct ModelPlant {
    state: [f64; 5],
    model: ModelSpec,
    d_m: f64,
}

impl ModelPlant {
    /// Starts at rest at `pose`, with the model parameters and centroid offset `d_m`.
    pub fn new(pose: Pose2, model: ModelSpec, d_m: f64) -> Self {
        Self {
            state: [pose.x_m, pose.y_m, pose.theta_rad, 0.0, 0.0],
            model,
            d_m,
        }
    }

    /// The current state.
    pub fn state(&self) -> RobotState {
        let [x, y, theta, v, w] = self.state;
        RobotState {
            pose: Pose2::new(x, y, wrap_angle(theta)),
            v_mps: v,
            w_radps: w,
        }
    }

    /// Advances one classical RK4 step of `dt_s` with `command` held.
    pub fn step(&mut self, command: Command, dt_s: f64) {
        let f = |s: [f64; 5]| model_derivative(s, command, &self.model, self.d_m);
        let add = |s: [f64; 5], k: [f64; 5], h: f64| std::array::from_fn(|i| s[i] + h * k[i]);
        let s = self.state;
        let k1 = f(s);
        let k2 = f(add(s, k1, dt_s / 2.0));
        let k3 = f(add(s, k2, dt_s / 2.0));
        let k4 = f(add(s, k3, dt_s));
        self.state = std::array::from_fn(|i| {
            s[i] + dt_s / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        });
        self.state[2] = wrap_angle(self.state[2]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocity_step_response_matches_the_closed_form() {
        // v(t) = (v_d / psi2) (1 - exp(-psi2 t / psi1)); RK4 at 1/240 s is exact to ~1e-9.
        let model = ModelSpec::default();
        let mut plant = ModelPlant::new(Pose2::default(), model, 0.04);
        let cmd = Command {
            v_ref: 0.05,
            w_ref: 0.0,
        };
        let dt = 1.0 / 240.0;
        for _ in 0..240 {
            plant.step(cmd, dt);
        }
        let expect = 0.5 * (1.0 - (-1.0f64 / 0.3).exp());
        assert!((plant.state().v_mps - expect).abs() < 1e-8);
    }
}
