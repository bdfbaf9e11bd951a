//! `[controller.impedance]`: the paper follower's parameters and their defaults (Table I).

use serde::{Deserialize, Serialize};

/// Parameters of the paper's impedance follower (`[controller.impedance]`). Every field
/// defaults to Table I of the paper (or, where the paper gives none, to the reading in
/// `docs/model.md`), with every part switched on and no actuator limits: the faithful mode.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ImpedanceSpec {
    /// Desired following distance rho_d, centre to centre, metres; also the radius of the
    /// threshold zone where the repulsion acts (Table I: 1.00).
    #[serde(default = "default_rho_d_m")]
    pub rho_d_m: f64,
    /// Desired relative bearing alpha_d of (6): the bearing of the desired position seen from
    /// the person, relative to their heading, radians in [-pi, pi]. The paper's pi keeps the
    /// robot straight behind; pi/2 keeps it beside the person on their left, -pi/2 on their
    /// right (the heading compensator still aligns it with the person's heading).
    #[serde(default = "default_alpha_d_rad")]
    pub alpha_d_rad: f64,
    /// Impedance inertia i of `i e'' + b e' + k e = F_i`, kilograms (Table I: 0.008).
    #[serde(default = "default_inertia_kg")]
    pub inertia_kg: f64,
    /// Impedance damping b, newton seconds per metre (Table I: 0.05).
    #[serde(default = "default_damping_nspm")]
    pub damping_nspm: f64,
    /// Impedance stiffness k, newtons per metre (Table I: 0.2).
    #[serde(default = "default_stiffness_npm")]
    pub stiffness_npm: f64,
    /// Whether the social repulsion F_i of (3)-(4) acts.
    #[serde(default = "default_true")]
    pub repulsion: bool,
    /// Repulsion at contact gamma = f(0), newtons (the paper gives none; 1 by default, `docs/model.md`).
    #[serde(default = "default_repulsion_gain_n")]
    pub repulsion_gain_n: f64,
    /// Exponent n of (3) (the paper gives none; 4 by default, `docs/model.md`).
    #[serde(default = "default_repulsion_exponent")]
    pub repulsion_exponent: f64,
    /// Whether the heading compensator (13)-(14) acts.
    #[serde(default = "default_true")]
    pub compensator: bool,
    /// Compensator gain K_w, per second: mu = K_w beta is added to w_d (Table I: 1.50).
    #[serde(default = "default_heading_gain_per_s")]
    pub heading_gain_per_s: f64,
    /// Threshold delta `[e_x, e_y]` on the body-frame position error below which the
    /// compensator acts, metres (Table I: [0.1, 0.1]).
    #[serde(default = "default_compensator_threshold_m")]
    pub compensator_threshold_m: [f64; 2],
    /// Whether the behavioural-dynamics avoidance (15)-(17) acts on sensed obstacles.
    #[serde(default = "default_true")]
    pub avoidance: bool,
    /// Safe distance d_s from the centroid to an obstacle's surface inside which (15) acts,
    /// metres (Table I: 0.60).
    #[serde(default = "default_safe_distance_m")]
    pub safe_distance_m: f64,
    /// Avoidance gain k0 of (15), radians per second squared per radian (Table I: 60).
    #[serde(default = "default_avoidance_gain_per_s2")]
    pub avoidance_gain_per_s2: f64,
    /// Angular decay c1 of (15), per radian (Table I: 0.42).
    #[serde(default = "default_avoidance_angle_decay_per_rad")]
    pub avoidance_angle_decay_per_rad: f64,
    /// Distance decay c2 of (15), per metre (Table I: 0.10).
    #[serde(default = "default_avoidance_distance_decay_per_m")]
    pub avoidance_distance_decay_per_m: f64,
    /// Time constant of the low-pass filter on the person's accelerations, which the law
    /// takes by differencing successive observed velocities, seconds; 0 uses the raw
    /// differences (exact for noise-free piecewise-linear velocities).
    #[serde(default)]
    pub person_accel_filter_s: f64,
    /// Optional limit on the forward speed |v| the commands may ask for, metres per second
    /// (off in the faithful mode).
    #[serde(default)]
    pub max_speed_mps: Option<f64>,
    /// Optional limit on the turning rate |w| the commands may ask for, radians per second.
    #[serde(default)]
    pub max_turn_rate_radps: Option<f64>,
    /// Optional limit on the forward acceleration |v'| the commands may ask for, m/s^2.
    #[serde(default)]
    pub max_accel_mps2: Option<f64>,
    /// Optional limit on the angular acceleration |w'| the commands may ask for, rad/s^2.
    #[serde(default)]
    pub max_angular_accel_radps2: Option<f64>,
}

fn default_true() -> bool {
    true
}
fn default_rho_d_m() -> f64 {
    crate::proxemics::DEFAULT_RHO_D_M
}
fn default_alpha_d_rad() -> f64 {
    super::ALPHA_D_RAD
}
fn default_inertia_kg() -> f64 {
    0.008
}
fn default_damping_nspm() -> f64 {
    0.05
}
fn default_stiffness_npm() -> f64 {
    0.2
}
fn default_repulsion_gain_n() -> f64 {
    1.0
}
fn default_repulsion_exponent() -> f64 {
    4.0
}
fn default_heading_gain_per_s() -> f64 {
    1.5
}
fn default_compensator_threshold_m() -> [f64; 2] {
    [0.1, 0.1]
}
fn default_safe_distance_m() -> f64 {
    crate::proxemics::DEFAULT_SAFE_RANGE_M
}
fn default_avoidance_gain_per_s2() -> f64 {
    60.0
}
fn default_avoidance_angle_decay_per_rad() -> f64 {
    0.42
}
fn default_avoidance_distance_decay_per_m() -> f64 {
    0.10
}

impl Default for ImpedanceSpec {
    fn default() -> Self {
        Self {
            rho_d_m: default_rho_d_m(),
            alpha_d_rad: default_alpha_d_rad(),
            inertia_kg: default_inertia_kg(),
            damping_nspm: default_damping_nspm(),
            stiffness_npm: default_stiffness_npm(),
            repulsion: true,
            repulsion_gain_n: default_repulsion_gain_n(),
            repulsion_exponent: default_repulsion_exponent(),
            compensator: true,
            heading_gain_per_s: default_heading_gain_per_s(),
            compensator_threshold_m: default_compensator_threshold_m(),
            avoidance: true,
            safe_distance_m: default_safe_distance_m(),
            avoidance_gain_per_s2: default_avoidance_gain_per_s2(),
            avoidance_angle_decay_per_rad: default_avoidance_angle_decay_per_rad(),
            avoidance_distance_decay_per_m: default_avoidance_distance_decay_per_m(),
            person_accel_filter_s: 0.0,
            max_speed_mps: None,
            max_turn_rate_radps: None,
            max_accel_mps2: None,
            max_angular_accel_radps2: None,
        }
    }
}
