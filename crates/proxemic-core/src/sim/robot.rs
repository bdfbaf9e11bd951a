//! The differential drive: the low-level loop that turns references `(v_d, w_d)` into wheel
//! forces, and the tyre model that holds the axle against sideways slip.
//!
//! The loop asks for the accelerations model (2) promises from the measured velocities,
//! `a_v = (v_d - psi2 v)/psi1`, `a_w = (w_d - psi4 w)/psi3`, and splits them into traction at the
//! two wheels (`F_l + F_r = m a_v`, `(F_r - F_l) L/2 = I a_w + d f_lat`), each clamped by its
//! motor. The lateral tyre force `f_lat` acts at the axle centre, `d` behind the centroid, so its
//! torque `-d f_lat` is cancelled by the wheels. Nothing here sets a velocity.

use crate::control::Command;
use crate::world::{ModelSpec, RobotSpec};

/// Physical parameters of the drive, from the world's `[robot]` table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveParams {
    /// Mass, kg.
    pub mass_kg: f64,
    /// Moment of inertia about the centroid, kg m^2.
    pub inertia_kgm2: f64,
    /// Wheel radius r, m.
    pub wheel_radius_m: f64,
    /// Track width L, m.
    pub track_width_m: f64,
    /// Centroid offset d ahead of the axle centre, m.
    pub centroid_offset_m: f64,
    /// Peak torque of each motor, N m.
    pub max_wheel_torque_nm: f64,
    /// Wheel speed beyond which a motor gives no torque in that direction, rad/s.
    pub max_wheel_speed_radps: f64,
    /// Largest lateral tyre force at the axle, N.
    pub lateral_friction_limit_n: f64,
    /// The model the loop makes the robot follow.
    pub model: ModelSpec,
}

impl From<&RobotSpec> for DriveParams {
    fn from(r: &RobotSpec) -> Self {
        Self {
            mass_kg: r.mass_kg,
            inertia_kgm2: r.inertia_kgm2,
            wheel_radius_m: r.wheel_radius_m,
            track_width_m: r.track_width_m,
            centroid_offset_m: r.centroid_offset_m,
            max_wheel_torque_nm: r.max_wheel_torque_nm,
            max_wheel_speed_radps: r.max_wheel_speed_radps,
            lateral_friction_limit_n: r.lateral_friction_limit_n,
            model: r.model,
        }
    }
}

/// The body's velocity as the drive sees it, in the robot frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct BodyVelocity {
    /// Forward velocity along the heading, m/s.
    pub v_mps: f64,
    /// Sideways velocity of the centroid (left positive), m/s.
    pub lateral_mps: f64,
    /// Angular velocity, rad/s.
    pub w_radps: f64,
}

/// Forces the drive applies for one physics step, in the robot frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct WheelForces {
    /// Traction at the left wheel's contact point, along the heading, N.
    pub left_n: f64,
    /// Traction at the right wheel's contact point, along the heading, N.
    pub right_n: f64,
    /// Lateral tyre force at the axle centre (left positive), N.
    pub lateral_n: f64,
    /// Whether a motor or the tyres hit a limit this step.
    pub saturated: bool,
}

impl WheelForces {
    /// Left motor torque, N m.
    pub fn left_torque_nm(&self, p: &DriveParams) -> f64 {
        self.left_n * p.wheel_radius_m
    }
    /// Right motor torque, N m.
    pub fn right_torque_nm(&self, p: &DriveParams) -> f64 {
        self.right_n * p.wheel_radius_m
    }
}

impl DriveParams {
    /// Wheel angular speeds `(left, right)` for a body velocity, rad/s.
    pub fn wheel_speeds_radps(&self, vel: &BodyVelocity) -> (f64, f64) {
        let half_track = self.track_width_m / 2.0;
        (
            (vel.v_mps - vel.w_radps * half_track) / self.wheel_radius_m,
            (vel.v_mps + vel.w_radps * half_track) / self.wheel_radius_m,
        )
    }

    /// The forces that realise model (2)'s accelerations for one step of `dt_s`, within limits.
    pub fn wheel_forces(&self, vel: &BodyVelocity, command: Command, dt_s: f64) -> WheelForces {
        let m = &self.model;
        let a_v = (command.v_ref - m.psi2 * vel.v_mps) / m.psi1;
        let a_w = (command.w_ref - m.psi4 * vel.w_radps) / m.psi3;
        let d = self.centroid_offset_m;
        let (lateral_n, lateral_saturated) = self.lateral_force(vel, a_w, dt_s);
        // The centroid, d ahead of the axle, circles it as the body turns: its acceleration
        // along the heading is v' - d w^2, so that much less force gives model (2)'s v'.
        let sum_n = self.mass_kg * (a_v - d * vel.w_radps * vel.w_radps);
        let diff_n = 2.0 * (self.inertia_kgm2 * a_w + d * lateral_n) / self.track_width_m;
        let (wl, wr) = self.wheel_speeds_radps(vel);
        let (left_n, left_sat) = self.motor((sum_n - diff_n) / 2.0, wl);
        let (right_n, right_sat) = self.motor((sum_n + diff_n) / 2.0, wr);
        WheelForces {
            left_n,
            right_n,
            lateral_n,
            saturated: lateral_saturated || left_sat || right_sat,
        }
    }

    /// Forces for motor torques given directly (bypassing the low-level loop), still clamped
    /// by the motors and held sideways by the tyres.
    pub fn forces_for_torques(
        &self,
        vel: &BodyVelocity,
        left_nm: f64,
        right_nm: f64,
        dt_s: f64,
    ) -> WheelForces {
        let (wl, wr) = self.wheel_speeds_radps(vel);
        let (left_n, left_sat) = self.motor(left_nm / self.wheel_radius_m, wl);
        let (right_n, right_sat) = self.motor(right_nm / self.wheel_radius_m, wr);
        // The tyre force's own torque is left out of this estimate; the slip feedback of the
        // next step absorbs it.
        let a_w = (right_n - left_n) * self.track_width_m / (2.0 * self.inertia_kgm2);
        let (lateral_n, lateral_saturated) = self.lateral_force(vel, a_w, dt_s);
        WheelForces {
            left_n,
            right_n,
            lateral_n,
            saturated: lateral_saturated || left_sat || right_sat,
        }
    }

    /// Lateral tyre force at the axle: the centripetal m v w', the centroid's m d a_w, and
    /// whatever cancels the axle's sideways slip within the step; clamped by grip.
    fn lateral_force(&self, vel: &BodyVelocity, a_w: f64, dt_s: f64) -> (f64, bool) {
        let d = self.centroid_offset_m;
        let w_next = vel.w_radps + a_w * dt_s;
        let axle_slip_mps = vel.lateral_mps - d * vel.w_radps;
        let wanted =
            self.mass_kg * (vel.v_mps * w_next + d * a_w) - self.mass_kg * axle_slip_mps / dt_s;
        let limit = self.lateral_friction_limit_n;
        let force = wanted.clamp(-limit, limit);
        (force, force != wanted)
    }

    /// One motor: clamped to its peak torque, and no push beyond its top speed.
    fn motor(&self, force_n: f64, wheel_radps: f64) -> (f64, bool) {
        let max_n = self.max_wheel_torque_nm / self.wheel_radius_m;
        let mut f = force_n.clamp(-max_n, max_n);
        if wheel_radps.abs() >= self.max_wheel_speed_radps && f * wheel_radps > 0.0 {
            f = 0.0;
        }
        (f, f != force_n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn params() -> DriveParams {
        DriveParams::from(&toml::from_str::<RobotSpec>("start = { x_m = 0, y_m = 0 }").unwrap())
    }

    #[test]
    fn equal_references_give_equal_wheel_forces() {
        let p = params();
        let f = p.wheel_forces(
            &BodyVelocity::default(),
            Command {
                v_ref: 0.05,
                w_ref: 0.0,
            },
            1.0 / 240.0,
        );
        assert!((f.left_n - f.right_n).abs() < 1e-12);
        // m a_v = 40 * 0.05 / 0.03.
        assert!((f.left_n + f.right_n - 40.0 * 0.05 / 0.03).abs() < 1e-9);
    }

    #[test]
    fn motors_clamp_at_their_torque_limit() {
        let p = params();
        let f = p.wheel_forces(
            &BodyVelocity::default(),
            Command {
                v_ref: 10.0,
                w_ref: 0.0,
            },
            1.0 / 240.0,
        );
        assert!(f.saturated);
        assert!((f.left_torque_nm(&p) - p.max_wheel_torque_nm).abs() < 1e-9);
        assert!((f.right_torque_nm(&p) - p.max_wheel_torque_nm).abs() < 1e-9);
    }
}
