//! The differential drive: the low-level loop that turns references `(v_d, w_d)` into wheel
//! forces, the motors' torque envelope, and the tyre that holds the axle against sideways slip.
//!
//! The loop asks for the accelerations model (2) promises from the measured velocities,
//! `a_v = (v_d - psi2 v)/psi1`, `a_w = (w_d - psi4 w)/psi3`, and splits them into traction at
//! the two wheels from the dynamics of a robot rolling without slip:
//! `F_l + F_r = m (a_v - d w^2)` and `(F_r - F_l) L/2 = (I + m d^2) a_w + m d v w`. Each wheel's
//! force is then held within its motor's envelope ([`DriveParams::motor_torque_range_nm`]): a
//! current-limited DC motor whose torque falls to zero at the no-load speed and brakes beyond.
//! Last, the tyre ([`DriveParams::wheel_forces`] calls it for both paths) finds the one lateral
//! impulse at the axle that removes the axle's sideways slip at the end of the step, within grip,
//! and never one that does positive work. `docs/model.md` states the equations and the bounds
//! they give. Nothing here sets a velocity.

use crate::control::Command;
use crate::world::{ModelSpec, RobotSpec};

/// A motor's stall torque as a multiple of its peak (current-limited) torque: the torque line
/// `tau_stall (1 - w/w0)` meets the peak at `w0 (1 - 1/20)`, so below 95% of the no-load speed
/// the motor gives its full peak as before, and the brake that holds the top speed is stiff
/// (its time constant is about 2.4 steps of 1/240 s on Table I's robot, see
/// [`DriveParams::brake_slope_nmsprad`]).
pub const STALL_TORQUE_PER_PEAK: f64 = 20.0;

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
    /// No-load speed w0 of each wheel's motor: its torque falls to zero there and brakes
    /// beyond, rad/s.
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

/// Forces the drive applies for one physics step, in the robot frame at the step's start.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct WheelForces {
    /// Traction at the left wheel's contact point, along the heading, N.
    pub left_n: f64,
    /// Traction at the right wheel's contact point, along the heading, N.
    pub right_n: f64,
    /// Lateral tyre force at the axle (left positive), N.
    pub lateral_n: f64,
    /// Angle from the body's left axis at the step's start to the lateral force's direction,
    /// counter-clockwise, rad: half the turn predicted over the step, so that the force acts
    /// along the axle's mid-step left axis.
    #[serde(default)]
    pub lateral_turn_rad: f64,
    /// Whether a motor or the tyres hit a limit this step.
    pub saturated: bool,
    /// Whether the tyres were at their grip this step: the axle slides sideways.
    #[serde(default)]
    pub slipping: bool,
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

    /// The wheels' top forward speed `r w0`: both wheels at their no-load speed, m/s.
    pub fn top_speed_mps(&self) -> f64 {
        self.wheel_radius_m * self.max_wheel_speed_radps
    }

    /// The wheels' top turn rate `2 r w0 / L`: the wheels at their no-load speed in opposite
    /// directions, rad/s.
    pub fn top_turn_rate_radps(&self) -> f64 {
        2.0 * self.top_speed_mps() / self.track_width_m
    }

    /// The slope of each motor's torque line, `tau_stall / w0` in N m per rad/s, as stepped
    /// with `dt_s`: the motor's own slope ([`STALL_TORQUE_PER_PEAK`] times the peak torque over
    /// `w0`), unless one explicit step of `dt_s` would overshoot with it. The brake is a
    /// damper on the wheel speeds; the body turns it into two decoupled modes, forward with
    /// rate `c 2/(m r^2)` and turning with rate `c L^2/(2 I r^2)` (with the tyre slipping, the
    /// worst case, `I` alone resists). An explicit Euler step of a damper of rate `lambda` is
    /// monotone while `lambda dt <= 1`, so the slope is capped at `1/(dt lambda_max)`: the
    /// brake then reaches the no-load speed in one step at most, and never rings.
    pub fn brake_slope_nmsprad(&self, dt_s: f64) -> f64 {
        let r2 = self.wheel_radius_m * self.wheel_radius_m;
        let forward_rate = 2.0 / (self.mass_kg * r2);
        let turn_rate = self.track_width_m * self.track_width_m / (2.0 * self.inertia_kgm2 * r2);
        let motor = STALL_TORQUE_PER_PEAK * self.max_wheel_torque_nm / self.max_wheel_speed_radps;
        motor.min(1.0 / (dt_s * forward_rate.max(turn_rate)))
    }

    /// How far past [`Self::top_speed_mps`] and [`Self::top_turn_rate_radps`] the drive's own
    /// dynamics can carry the body with steps of `dt_s`, `(m/s, rad/s)`; `docs/model.md`
    /// derives it. The motors alone hold both exactly: the envelope gives
    /// `tau_l + tau_r <= 2 c (w0 - s)` for the wheels' mean speed `s`, and the same for half
    /// their difference, and a monotone explicit step of such a brake never crosses `w0`. What
    /// can push past is the centroid offset `d`: along the heading the centroid's circling
    /// gives `d w^2`, and the tyre's force `|f| <= F_max`, acting `d` behind the centroid,
    /// gives the turn at most `d F_max / I`. Against the brake, of time constant
    /// `m r^2 / (2 c)` forward and `2 I r^2 / (c L^2)` in the turn, each settles at that
    /// acceleration times the time constant: `dw = 2 d F_max r^2 / (c L^2)` and
    /// `dv = d (w_top + dw)^2 m r^2 / (2 c)`. Both vanish with `d`.
    pub fn overshoot_bounds(&self, dt_s: f64) -> (f64, f64) {
        let c = self.brake_slope_nmsprad(dt_s);
        let r2 = self.wheel_radius_m * self.wheel_radius_m;
        let d = self.centroid_offset_m;
        let l2 = self.track_width_m * self.track_width_m;
        let dw = 2.0 * d * self.lateral_friction_limit_n * r2 / (c * l2);
        let w = self.top_turn_rate_radps() + dw;
        let dv = d * w * w * self.mass_kg * r2 / (2.0 * c);
        (dv, dw)
    }

    /// The torques `(lowest, highest)` a motor can give at wheel speed `wheel_radps`, N m: a
    /// current-limited DC motor, `max(-tau_peak, -c (w0 + w)) <= tau <= min(tau_peak, c (w0 - w))`
    /// with `c` = [`Self::brake_slope_nmsprad`]. The torque falls linearly to zero at the
    /// no-load speed `w0` and reverses beyond it (back-EMF). The lines are the supply voltage's
    /// own limits, which no driver can pass; the current limit only caps the torque the driver
    /// asks for. So past `w0 (1 + tau_peak / tau_stall)`, where the line lies beyond the
    /// current limit, the motor is a generator whose current flows back through the bridge's
    /// diodes whatever the driver does, and it brakes harder than its peak, on the line.
    pub fn motor_torque_range_nm(&self, wheel_radps: f64, dt_s: f64) -> (f64, f64) {
        let peak = self.max_wheel_torque_nm;
        let c = self.brake_slope_nmsprad(dt_s);
        let w0 = self.max_wheel_speed_radps;
        let highest = peak.min(c * (w0 - wheel_radps));
        let lowest = (-peak).max(-c * (w0 + wheel_radps));
        if highest >= lowest {
            (lowest, highest)
        } else if wheel_radps > 0.0 {
            (highest, highest)
        } else {
            (lowest, lowest)
        }
    }

    /// The forces that realise model (2)'s accelerations for one step of `dt_s`, within limits.
    pub fn wheel_forces(&self, vel: &BodyVelocity, command: Command, dt_s: f64) -> WheelForces {
        let m = &self.model;
        let a_v = (command.v_ref - m.psi2 * vel.v_mps) / m.psi1;
        let a_w = (command.w_ref - m.psi4 * vel.w_radps) / m.psi3;
        let d = self.centroid_offset_m;
        let mass = self.mass_kg;
        // Rolling without slip the centroid, d ahead of the axle, moves sideways at d w and
        // circles the axle: along the heading m (v' - d w^2) = F_l + F_r. The tyre's force that
        // keeps it rolling, m (d w' + v w), acts d behind the centroid; its torque adds the
        // centroid's m d^2 to the inertia and a term m d v w, which the wheels supply.
        let sum_n = mass * (a_v - d * vel.w_radps * vel.w_radps);
        let diff_n = 2.0
            * ((self.inertia_kgm2 + mass * d * d) * a_w + mass * d * vel.v_mps * vel.w_radps)
            / self.track_width_m;
        let r = self.wheel_radius_m;
        self.through_motors_and_tyre(
            vel,
            (sum_n - diff_n) / 2.0 * r,
            (sum_n + diff_n) / 2.0 * r,
            dt_s,
        )
    }

    /// Forces for motor torques given directly (bypassing the low-level loop), still held
    /// within the motors' envelope and sideways by the tyres.
    pub fn forces_for_torques(
        &self,
        vel: &BodyVelocity,
        left_nm: f64,
        right_nm: f64,
        dt_s: f64,
    ) -> WheelForces {
        self.through_motors_and_tyre(vel, left_nm, right_nm, dt_s)
    }

    /// The wheel torques asked for, through the motors' envelope, then the tyre's answer to
    /// the traction that results.
    fn through_motors_and_tyre(
        &self,
        vel: &BodyVelocity,
        left_nm: f64,
        right_nm: f64,
        dt_s: f64,
    ) -> WheelForces {
        let (wl, wr) = self.wheel_speeds_radps(vel);
        let (left_nm_out, left_sat) = self.motor(left_nm, wl, dt_s);
        let (right_nm_out, right_sat) = self.motor(right_nm, wr, dt_s);
        let r = self.wheel_radius_m;
        let (left_n, right_n) = (left_nm_out / r, right_nm_out / r);
        let tyre = self.tyre(vel, left_n, right_n, dt_s);
        WheelForces {
            left_n,
            right_n,
            lateral_n: tyre.force_n,
            lateral_turn_rad: tyre.turn_rad,
            saturated: tyre.slipping || left_sat || right_sat,
            slipping: tyre.slipping,
        }
    }

    /// The lateral tyre force for a step of `dt_s` in which the wheels push with `left_n` and
    /// `right_n`: a velocity-level friction constraint at the axle, as a physics engine solves
    /// contact friction. It predicts the velocities at the step's end under the traction
    /// alone (semi-implicit Euler, as Rapier steps), turned by the step's rotation into the
    /// frame the body will have then, and takes the axle's sideways slip there. The impulse
    /// `J` that removes it acts along the axle's mid-step left axis, at the axle, so it also
    /// turns the body by `-d J / I`: the axle point's lateral effective mass is
    /// `1 / (cos(phi)/m + d^2/I)`, with `phi` the half-step turn between the two axes.
    ///
    /// `J` is then held where it cannot do positive work: the kinetic energy it adds to the
    /// velocities the traction leaves is `J s + J^2 k / 2`, with `s` the axle's slip along the
    /// impulse and `k = 1/m + d^2/I`, which is at most zero for `J` between 0 and `-2 s / k`.
    /// So `J` opposes that slip and at most reflects it (a pure turn of the velocity with the
    /// frame is such a reflection, and keeps the energy exactly). Last, `|J| <= F_max dt` is
    /// the grip.
    fn tyre(&self, vel: &BodyVelocity, left_n: f64, right_n: f64, dt_s: f64) -> Tyre {
        let m = self.mass_kg;
        let i = self.inertia_kgm2;
        let d = self.centroid_offset_m;
        let v_end = vel.v_mps + dt_s * (left_n + right_n) / m;
        let w_end = vel.w_radps + dt_s * (right_n - left_n) * self.track_width_m / (2.0 * i);
        let u = vel.lateral_mps;
        // Rapier integrates the heading in substeps while w ramps from w to w_end: the turn is
        // close to the mean rate times the step.
        let turn_rad = 0.5 * dt_s * (vel.w_radps + w_end);
        let phi = 0.5 * turn_rad;
        let slip_at = |angle: f64| -v_end * angle.sin() + u * angle.cos() - d * w_end;
        let slip_end_mps = slip_at(turn_rad);
        let slip_mid_mps = slip_at(phi);
        let wanted = -slip_end_mps / (phi.cos() / m + d * d / i);
        let k = 1.0 / m + d * d / i;
        let reflect = -2.0 * slip_mid_mps / k;
        let workless = within(wanted, reflect.min(0.0), reflect.max(0.0));
        let grip = self.lateral_friction_limit_n * dt_s;
        let impulse = within(workless, -grip, grip);
        Tyre {
            force_n: impulse / dt_s,
            turn_rad: phi,
            slipping: impulse != workless,
        }
    }

    /// One motor: the torque asked for, held within its envelope at `wheel_radps`; and
    /// whether the envelope cut it.
    fn motor(&self, torque_nm: f64, wheel_radps: f64, dt_s: f64) -> (f64, bool) {
        let (lowest, highest) = self.motor_torque_range_nm(wheel_radps, dt_s);
        let tau = within(torque_nm, lowest, highest);
        (tau, tau != torque_nm)
    }
}

/// `x` clamped to `[lo, hi]`; NaN where a bound is NaN (a state that left physics), so that
/// the divergence check reports it instead of `f64::clamp` panicking.
fn within(x: f64, lo: f64, hi: f64) -> f64 {
    if lo <= hi { x.clamp(lo, hi) } else { f64::NAN }
}

/// The tyre's answer for one step.
struct Tyre {
    /// Lateral force, N.
    force_n: f64,
    /// Its direction's angle from the body's left axis at the step's start, rad.
    turn_rad: f64,
    /// Whether grip cut it.
    slipping: bool,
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

    #[test]
    fn the_motor_torque_falls_to_zero_at_the_no_load_speed_and_brakes_beyond() {
        let p = params();
        let dt = 1.0 / 240.0;
        let (peak, w0) = (p.max_wheel_torque_nm, p.max_wheel_speed_radps);
        assert_eq!(p.motor_torque_range_nm(0.0, dt), (-peak, peak));
        // Table I's robot at 240 Hz keeps the motor's own slope: tau_stall = 20 tau_peak.
        let c = p.brake_slope_nmsprad(dt);
        assert!((c - STALL_TORQUE_PER_PEAK * peak / w0).abs() < 1e-12);
        // Full peak up to the knee at w0 (1 - 1/20), then the line down to 0 at w0.
        let knee = w0 * (1.0 - 1.0 / STALL_TORQUE_PER_PEAK);
        assert!((p.motor_torque_range_nm(knee, dt).1 - peak).abs() < 1e-9);
        assert!(p.motor_torque_range_nm(w0, dt).1.abs() < 1e-12);
        let (lo, hi) = p.motor_torque_range_nm(1.01 * w0, dt);
        assert!(hi < 0.0 && lo == -peak, "({lo}, {hi})");
        assert!((hi + c * 0.01 * w0).abs() < 1e-9);
        // Far beyond, the back-EMF line passes the current limit and the brake follows it.
        let brake = -c * 2.0 * w0;
        assert_eq!(p.motor_torque_range_nm(3.0 * w0, dt), (brake, brake));
        assert_eq!(p.motor_torque_range_nm(-3.0 * w0, dt), (-brake, -brake));
        // And the mirror image backwards.
        let (lo, hi) = p.motor_torque_range_nm(-1.01 * w0, dt);
        assert!(lo > 0.0 && hi == peak);
    }

    #[test]
    fn a_coarse_step_caps_the_brake_where_one_explicit_step_would_overshoot() {
        let p = params();
        let dt = 0.05;
        let c = p.brake_slope_nmsprad(dt);
        let r2 = p.wheel_radius_m * p.wheel_radius_m;
        let turn = p.track_width_m.powi(2) / (2.0 * p.inertia_kgm2 * r2);
        let forward = 2.0 / (p.mass_kg * r2);
        assert!(c < STALL_TORQUE_PER_PEAK * p.max_wheel_torque_nm / p.max_wheel_speed_radps);
        assert!((c * dt * turn.max(forward) - 1.0).abs() < 1e-12);
    }

    /// Kinetic energy after one step in which the drive's forces act on the body as
    /// `sim/drive.rs` applies them (traction along the heading at the wheels, the tyre along
    /// the mid-step left axis with its torque `-d f`), from `vel` at heading 0.
    fn energy_after(
        p: &DriveParams,
        vel: &BodyVelocity,
        f: &WheelForces,
        dt: f64,
        tyre: bool,
    ) -> f64 {
        let lat = if tyre { f.lateral_n } else { 0.0 };
        let (s, c) = f.lateral_turn_rad.sin_cos();
        let vx = vel.v_mps + dt * (f.left_n + f.right_n - lat * s) / p.mass_kg;
        let vy = vel.lateral_mps + dt * lat * c / p.mass_kg;
        let torque = (f.right_n - f.left_n) * p.track_width_m / 2.0 - p.centroid_offset_m * lat;
        let w = vel.w_radps + dt * torque / p.inertia_kgm2;
        0.5 * p.mass_kg * (vx * vx + vy * vy) + 0.5 * p.inertia_kgm2 * w * w
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(2000))]
        /// The tyre opposes slip and never adds energy: over any velocity (sliding, spinning,
        /// reversing), any torques and any grip, the energy after the step with the tyre is at
        /// most the energy the traction alone leaves.
        #[test]
        fn the_tyre_never_does_positive_work(
            v in -5.0..5.0f64, u in -5.0..5.0f64, w in -30.0..30.0f64,
            left in -60.0..60.0f64, right in -60.0..60.0f64,
            grip in 1.0..2000.0f64, d in 0.0..0.2f64, dt in 1e-4..0.05f64,
        ) {
            let mut p = params();
            p.lateral_friction_limit_n = grip;
            p.centroid_offset_m = d;
            let vel = BodyVelocity { v_mps: v, lateral_mps: u, w_radps: w };
            let f = p.forces_for_torques(&vel, left, right, dt);
            proptest::prop_assert!(f.lateral_n.abs() <= grip * (1.0 + 1e-12));
            let with = energy_after(&p, &vel, &f, dt, true);
            let without = energy_after(&p, &vel, &f, dt, false);
            proptest::prop_assert!(with <= without * (1.0 + 1e-12) + 1e-12, "{with} > {without}");
        }
    }

    #[test]
    fn a_rolling_turn_keeps_its_energy_and_its_axle_on_the_heading() {
        // Free wheels, d = 0: the tyre only turns the velocity with the heading, a reflection
        // about the mid-step axis, which keeps |V| exactly and leaves no slip in the new frame.
        let mut p = params();
        p.centroid_offset_m = 0.0;
        let dt = 1.0 / 240.0;
        // Wheel speeds (1 -+ 3 L/2)/r, below the motors' knee: zero torque is zero force.
        let vel = BodyVelocity {
            v_mps: 1.0,
            lateral_mps: 0.0,
            w_radps: 3.0,
        };
        let f = p.forces_for_torques(&vel, 0.0, 0.0, dt);
        assert_eq!((f.left_n, f.right_n), (0.0, 0.0));
        let before = 0.5 * p.mass_kg * 1.0 + 0.5 * p.inertia_kgm2 * 9.0;
        let after = energy_after(&p, &vel, &f, dt, true);
        assert!(
            (after - before).abs() < 1e-12 * before,
            "{after} vs {before}"
        );
        // The centripetal force m v w, to the step's second order.
        assert!((f.lateral_n - p.mass_kg * 3.0).abs() < 1e-3 * p.mass_kg * 3.0);
        // No slip left in the frame the body has at the step's end.
        let (s, c) = f.lateral_turn_rad.sin_cos();
        let (vx, vy) = (
            1.0 - dt * f.lateral_n * s / p.mass_kg,
            dt * f.lateral_n * c / p.mass_kg,
        );
        let turn = 2.0 * f.lateral_turn_rad;
        let slip = -vx * turn.sin() + vy * turn.cos();
        assert!(slip.abs() < 1e-12, "slip {slip}");
    }
}
