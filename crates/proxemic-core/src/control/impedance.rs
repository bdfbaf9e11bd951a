//! The paper's follower, as `docs/model.md` reads it: the social repulsion (3)-(4), the
//! impedance law (12) with feedback linearisation of model (2), the heading compensator
//! (13)-(14) and the behavioural-dynamics avoidance (15)-(17).
//!
//! Frames: everything is in the world frame except the compensator's error `[e_x, e_y]`,
//! which is in the robot's body frame (x along the heading). `X_r` is the robot's centroid,
//! the point `d` ahead of the axle that model (2) describes.
//!
//! The person's velocity and turning rate are read from the observation; their derivatives
//! (the accelerations that (9) needs) are differences of successive observations, optionally
//! low-pass filtered. Nothing here reads the person's script or the world's obstacle list.

use super::ModelSpec;
use super::{Command, Controller, Diagnostics, Observation, ObstacleEstimate, Output};
use crate::math::wrap_angle;
use std::f64::consts::PI;

mod spec;
pub use spec::ImpedanceSpec;

/// The paper's bearing alpha_d of the desired position seen from the person, relative to
/// their heading: pi puts the robot straight behind (the default of `alpha_d_rad`).
pub const ALPHA_D_RAD: f64 = PI;

/// How long the paper's follower keeps following the tracker's prediction after the person
/// was last seen, s; then it stops (`docs/model.md`, "Losing the person") until they are
/// seen again.
pub const LOST_HOLD_S: f64 = 1.0;

/// The repulsion magnitude f of (3) with erratum 5: bounded, `f(0) = gamma`, `f(rho_d) = 0`,
/// zero outside the threshold zone. Newtons.
pub fn repulsion_magnitude_n(rho_m: f64, rho_d_m: f64, gamma_n: f64, exponent: f64) -> f64 {
    if rho_m > rho_d_m {
        return 0.0;
    }
    let e1 = (-1.0f64).exp();
    gamma_n * ((-(rho_m / rho_d_m).powf(exponent)).exp() - e1) / (1.0 - e1)
}

/// The Cartesian repulsion `F_i = f (X_r - X_h) / rho` in the world frame (erratum 6): it
/// points from the person to the robot. At `rho = 0` the direction is undefined; the force
/// then points to where the robot should be, `desired_bearing_in_world_rad` (alpha_d +
/// theta_h) from the person.
pub fn repulsion_force_in_world_n(
    robot_in_world_m: [f64; 2],
    person_in_world_m: [f64; 2],
    desired_bearing_in_world_rad: f64,
    magnitude_n: f64,
) -> [f64; 2] {
    let dx = robot_in_world_m[0] - person_in_world_m[0];
    let dy = robot_in_world_m[1] - person_in_world_m[1];
    let rho = dx.hypot(dy);
    if rho > 1e-9 {
        [magnitude_n * dx / rho, magnitude_n * dy / rho]
    } else {
        let (s, c) = desired_bearing_in_world_rad.sin_cos();
        [magnitude_n * c, magnitude_n * s]
    }
}

/// The output matrix `A` of (10) at heading `theta_rad`: `X_r' = A [v, w]`.
pub fn a_matrix(theta_rad: f64, d_m: f64) -> [[f64; 2]; 2] {
    let (s, c) = theta_rad.sin_cos();
    [[c, -d_m * s], [s, d_m * c]]
}

/// `A^-1 = [[cos, sin], [-sin/d, cos/d]]` (erratum 9); the lateral row carries the gain 1/d.
pub fn a_inverse(theta_rad: f64, d_m: f64) -> [[f64; 2]; 2] {
    let (s, c) = theta_rad.sin_cos();
    [[c, s], [-s / d_m, c / d_m]]
}

/// `E = w [-v sin - d w cos, v cos - d w sin]` (erratum 4), m/s^2: the part of `X_r''` that
/// comes from the rotation of `A`.
pub fn e_vector(theta_rad: f64, v_mps: f64, w_radps: f64, d_m: f64) -> [f64; 2] {
    let (s, c) = theta_rad.sin_cos();
    [
        w_radps * (-v_mps * s - d_m * w_radps * c),
        w_radps * (v_mps * c - d_m * w_radps * s),
    ]
}

fn mat_vec(m: [[f64; 2]; 2], x: [f64; 2]) -> [f64; 2] {
    [
        m[0][0] * x[0] + m[0][1] * x[1],
        m[1][0] * x[0] + m[1][1] * x[1],
    ]
}

/// Feedback linearisation (11): the references `u_d = H^-1 (A^-1 (u - E) - G)` that make
/// model (2) produce the Cartesian acceleration `u` of the centroid.
pub fn linearising_references(
    u_mps2: [f64; 2],
    theta_rad: f64,
    v_mps: f64,
    w_radps: f64,
    model: &ModelSpec,
    d_m: f64,
) -> Command {
    let e = e_vector(theta_rad, v_mps, w_radps, d_m);
    // The body accelerations [v', w'] that give X_r'' = u.
    let acc = mat_vec(
        a_inverse(theta_rad, d_m),
        [u_mps2[0] - e[0], u_mps2[1] - e[1]],
    );
    // G = [-v psi2/psi1, -w psi4/psi3], H = diag(1/psi1, 1/psi3).
    let g = [
        -v_mps * model.psi2 / model.psi1,
        -w_radps * model.psi4 / model.psi3,
    ];
    Command {
        v_ref: model.psi1 * (acc[0] - g[0]),
        w_ref: model.psi3 * (acc[1] - g[1]),
    }
}

/// Desired position (6), velocity (erratum 8) and acceleration (9) of the centroid, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DesiredMotion {
    /// `X_d`, m.
    pub pos_in_world_m: [f64; 2],
    /// `X_d'`, m/s.
    pub vel_in_world_mps: [f64; 2],
    /// `X_d''`, m/s^2.
    pub acc_in_world_mps2: [f64; 2],
}

/// The person's motion and its derivatives, as the controller estimates them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PersonKinematics {
    /// `X_h`, m.
    pub pos_in_world_m: [f64; 2],
    /// `theta_h`, rad.
    pub heading_rad: f64,
    /// `X_h'`, m/s.
    pub vel_in_world_mps: [f64; 2],
    /// `theta_h'`, rad/s.
    pub w_radps: f64,
    /// `X_h''`, m/s^2.
    pub acc_in_world_mps2: [f64; 2],
    /// `theta_h''`, rad/s^2.
    pub w_dot_radps2: f64,
}

/// `X_d = X_h + rho_d [cos, sin](alpha_d + theta_h)` and its first two derivatives.
pub fn desired_motion(person: &PersonKinematics, rho_d_m: f64, alpha_d_rad: f64) -> DesiredMotion {
    let phi = alpha_d_rad + person.heading_rad;
    let (s, c) = phi.sin_cos();
    let (w, w_dot) = (person.w_radps, person.w_dot_radps2);
    DesiredMotion {
        pos_in_world_m: [
            person.pos_in_world_m[0] + rho_d_m * c,
            person.pos_in_world_m[1] + rho_d_m * s,
        ],
        vel_in_world_mps: [
            person.vel_in_world_mps[0] - rho_d_m * w * s,
            person.vel_in_world_mps[1] + rho_d_m * w * c,
        ],
        acc_in_world_mps2: [
            person.acc_in_world_mps2[0] - rho_d_m * w * w * c - rho_d_m * w_dot * s,
            person.acc_in_world_mps2[1] - rho_d_m * w * w * s + rho_d_m * w_dot * c,
        ],
    }
}

/// The angular acceleration (15) that one obstacle asks for, rad/s^2, and whether it acts
/// (`d_ob <= d_s`). `zeta` is the obstacle's bearing in the robot frame and `d_ob` the distance
/// from the centroid to its surface.
pub fn avoidance_accel_radps2(
    robot_in_world_m: [f64; 2],
    robot_heading_rad: f64,
    obstacle: &ObstacleEstimate,
    spec: &ImpedanceSpec,
) -> Option<f64> {
    let dx = obstacle.center_in_world_m[0] - robot_in_world_m[0];
    let dy = obstacle.center_in_world_m[1] - robot_in_world_m[1];
    let d_ob_m = dx.hypot(dy) - obstacle.radius_m;
    if d_ob_m > spec.safe_distance_m {
        return None;
    }
    let zeta = wrap_angle(dy.atan2(dx) - robot_heading_rad);
    Some(
        -spec.avoidance_gain_per_s2
            * zeta
            * (-spec.avoidance_angle_decay_per_rad * zeta.abs()).exp()
            * (-spec.avoidance_distance_decay_per_m * d_ob_m).exp(),
    )
}

/// What the controller remembers of the previous observation, to difference velocities.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
struct PersonMemory {
    vel_in_world_mps: [f64; 2],
    w_radps: f64,
    acc_in_world_mps2: [f64; 2],
    w_dot_radps2: f64,
}

/// The paper's impedance follower behind the [`Controller`] trait.
#[derive(Debug, Clone)]
pub struct Impedance {
    spec: ImpedanceSpec,
    model: ModelSpec,
    d_m: f64,
    person: Option<PersonMemory>,
    /// `w_ob` of each sensed obstacle, keyed by its index in `Observation::obstacles`.
    w_ob_radps: Vec<f64>,
}

impl Impedance {
    /// From a validated `[controller.impedance]` table, the model (2) the controller assumes
    /// and the centroid offset `d_m`.
    pub fn new(spec: ImpedanceSpec, model: ModelSpec, d_m: f64) -> Self {
        Self {
            spec,
            model,
            d_m,
            person: None,
            w_ob_radps: Vec::new(),
        }
    }

    /// The parameters in use.
    pub fn spec(&self) -> &ImpedanceSpec {
        &self.spec
    }

    /// The avoidance states `w_ob_i`, rad/s, by obstacle index.
    pub fn avoidance_states_radps(&self) -> &[f64] {
        &self.w_ob_radps
    }

    /// Updates the person's acceleration estimates from the newest observed velocities.
    fn person_kinematics(&mut self, obs: &Observation) -> Option<PersonKinematics> {
        let target = obs.target?;
        let vel = target.velocity_in_world_mps;
        let w = target.w_radps;
        let dt = obs.period_s;
        let (acc, w_dot) = match self.person {
            // First sight, or no time passed: nothing to difference yet.
            None => ([0.0, 0.0], 0.0),
            Some(m) if dt <= 0.0 => (m.acc_in_world_mps2, m.w_dot_radps2),
            Some(m) => {
                let raw_acc = [
                    (vel[0] - m.vel_in_world_mps[0]) / dt,
                    (vel[1] - m.vel_in_world_mps[1]) / dt,
                ];
                let raw_w_dot = (w - m.w_radps) / dt;
                // First-order low-pass, discretised exactly for a held input over dt.
                let tau = self.spec.person_accel_filter_s;
                let keep = if tau > 0.0 { (-dt / tau).exp() } else { 0.0 };
                let blend = |old: f64, new: f64| keep * old + (1.0 - keep) * new;
                (
                    [
                        blend(m.acc_in_world_mps2[0], raw_acc[0]),
                        blend(m.acc_in_world_mps2[1], raw_acc[1]),
                    ],
                    blend(m.w_dot_radps2, raw_w_dot),
                )
            }
        };
        self.person = Some(PersonMemory {
            vel_in_world_mps: vel,
            w_radps: w,
            acc_in_world_mps2: acc,
            w_dot_radps2: w_dot,
        });
        Some(PersonKinematics {
            pos_in_world_m: target.pose.position(),
            heading_rad: target.pose.theta_rad,
            vel_in_world_mps: vel,
            w_radps: w,
            acc_in_world_mps2: acc,
            w_dot_radps2: w_dot,
        })
    }

    /// Integrates (15) for every sensed obstacle over one control period (erratum 11) and
    /// returns the sum of the `w_ob_i`.
    fn avoidance_radps(&mut self, obs: &Observation) -> f64 {
        let pos = obs.robot.pose.position();
        let theta = obs.robot.pose.theta_rad;
        self.w_ob_radps.resize(obs.obstacles.len(), 0.0);
        for (w_ob, obstacle) in self.w_ob_radps.iter_mut().zip(&obs.obstacles) {
            match avoidance_accel_radps2(pos, theta, obstacle, &self.spec) {
                Some(acc) => *w_ob += acc * obs.period_s,
                // Reset once out of range, or the bias would stay for ever.
                None => *w_ob = 0.0,
            }
        }
        self.w_ob_radps.iter().sum()
    }

    /// Clamps the references so that the velocities model (2) predicts over the next control
    /// period stay within the optional limits. Under a held reference the velocity moves
    /// monotonically from `v` towards `v_d/psi2`, so bounding its value at the end of the
    /// period bounds it throughout: `v(T) = v_ss + (v - v_ss) a`, `a = exp(-psi2 T/psi1)`.
    /// An acceleration limit bounds the initial rate `(v_d - psi2 v)/psi1`. Speed wins where
    /// the two disagree.
    fn limit(&self, command: Command, v_mps: f64, w_radps: f64, period_s: f64) -> Command {
        let m = &self.model;
        // max/min rather than f64::clamp, which panics on NaN bounds: a diverged state must
        // show in the trace, not abort the run.
        let clamp = |x: f64, lo: f64, hi: f64| x.max(lo).min(hi);
        let mut v_ref = command.v_ref;
        let mut w_ref = command.w_ref;
        if let Some(a) = self.spec.max_accel_mps2 {
            v_ref = clamp(
                v_ref,
                m.psi2 * v_mps - m.psi1 * a,
                m.psi2 * v_mps + m.psi1 * a,
            );
        }
        if let Some(a) = self.spec.max_angular_accel_radps2 {
            w_ref = clamp(
                w_ref,
                m.psi4 * w_radps - m.psi3 * a,
                m.psi4 * w_radps + m.psi3 * a,
            );
        }
        // The references whose response ends the period at +-limit, from velocity `now`.
        let bounds = |now: f64, limit: f64, gain: f64, lag: f64| {
            let a = (-gain * period_s.max(0.0) / lag).exp();
            let now = now.max(-limit).min(limit);
            if a >= 1.0 {
                // No time passes: only the steady state can be bounded.
                return (-gain * limit, gain * limit);
            }
            (
                gain * (-limit - now * a) / (1.0 - a),
                gain * (limit - now * a) / (1.0 - a),
            )
        };
        if let Some(v_max) = self.spec.max_speed_mps {
            let (lo, hi) = bounds(v_mps, v_max, m.psi2, m.psi1);
            v_ref = clamp(v_ref, lo, hi);
        }
        if let Some(w_max) = self.spec.max_turn_rate_radps {
            let (lo, hi) = bounds(w_radps, w_max, m.psi4, m.psi3);
            w_ref = clamp(w_ref, lo, hi);
        }
        Command { v_ref, w_ref }
    }
}

impl Controller for Impedance {
    fn name(&self) -> &'static str {
        "impedance"
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        Some(super::encode_state(&(&self.person, &self.w_ob_radps)))
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), super::StateError> {
        let (person, w_ob_radps) = super::decode_state(state)?;
        self.person = person;
        self.w_ob_radps = w_ob_radps;
        Ok(())
    }

    fn tick(&mut self, obs: &Observation) -> Output {
        // The paper assumes continuous tracking; unseen (a line-of-sight tracker), this
        // reading follows the tracker's prediction for LOST_HOLD_S, then stops.
        if obs
            .target
            .is_some_and(|t| !t.visible && t.age_s > LOST_HOLD_S)
        {
            return Output::default();
        }
        let Some(person) = self.person_kinematics(obs) else {
            // No one to follow: stop (v_d = w_d = 0 lets model (2) decay to rest).
            return Output::default();
        };
        let spec = &self.spec;
        let robot = obs.robot;
        let theta = robot.pose.theta_rad;
        let x_r = robot.pose.position();
        let desired = desired_motion(&person, spec.rho_d_m, spec.alpha_d_rad);

        // X_e = X_r - X_d and its rate, with X_r' = A [v, w] from odometry.
        let x_r_dot = mat_vec(a_matrix(theta, self.d_m), [robot.v_mps, robot.w_radps]);
        let x_e = [
            x_r[0] - desired.pos_in_world_m[0],
            x_r[1] - desired.pos_in_world_m[1],
        ];
        let x_e_dot = [
            x_r_dot[0] - desired.vel_in_world_mps[0],
            x_r_dot[1] - desired.vel_in_world_mps[1],
        ];

        // Social repulsion (3)-(4).
        let rho = (x_r[0] - person.pos_in_world_m[0]).hypot(x_r[1] - person.pos_in_world_m[1]);
        let f_n = if spec.repulsion {
            repulsion_magnitude_n(
                rho,
                spec.rho_d_m,
                spec.repulsion_gain_n,
                spec.repulsion_exponent,
            )
        } else {
            0.0
        };
        let f_i = repulsion_force_in_world_n(
            x_r,
            person.pos_in_world_m,
            person.heading_rad + spec.alpha_d_rad,
            f_n,
        );

        // Impedance law: u = I^-1 (F_i - B X_e' - K X_e) + X_d''.
        let u: [f64; 2] = std::array::from_fn(|j| {
            (f_i[j] - spec.damping_nspm * x_e_dot[j] - spec.stiffness_npm * x_e[j])
                / spec.inertia_kg
                + desired.acc_in_world_mps2[j]
        });
        let u_d =
            linearising_references(u, theta, robot.v_mps, robot.w_radps, &self.model, self.d_m);

        // Heading compensator (13)-(14), on the body-frame error R(theta)^T (X_d - X_r).
        let (s, c) = theta.sin_cos();
        let e_x = -(c * x_e[0] + s * x_e[1]);
        let e_y = -(-s * x_e[0] + c * x_e[1]);
        let [dx, dy] = spec.compensator_threshold_m;
        let active = spec.compensator && e_x.abs() <= dx && e_y.abs() <= dy;
        let beta = wrap_angle(person.heading_rad - theta);
        let mu = if active {
            spec.heading_gain_per_s * beta
        } else {
            0.0
        };

        // Behavioural-dynamics avoidance (15)-(17).
        let w_ob = if spec.avoidance {
            self.avoidance_radps(obs)
        } else {
            self.w_ob_radps.clear();
            0.0
        };

        let command = self.limit(
            Command {
                v_ref: u_d.v_ref,
                w_ref: u_d.w_ref + mu + w_ob,
            },
            robot.v_mps,
            robot.w_radps,
            obs.period_s,
        );
        Output {
            command,
            diagnostics: Diagnostics {
                interaction_force_n: Some(f_i),
                repulsion_n: Some(f_n),
                compensator_ref: Some(mu),
                compensator_active: Some(active),
                position_error_in_robot_m: Some([e_x, e_y]),
                cartesian_command_mps2: Some(u),
                avoidance_ref: Some(w_ob),
            },
        }
    }
}

#[cfg(test)]
mod tests;
