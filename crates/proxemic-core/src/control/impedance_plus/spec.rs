//! `[controller.impedance_plus]`: the improved follower's parameters and their defaults.

use serde::{Deserialize, Serialize};

/// Parameters of the improved follower (`[controller.impedance_plus]`). One set of defaults
/// for every world; see `docs/controllers.md` for the equations each field enters.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ImpedancePlusSpec {
    /// Desired following distance rho_d, centre to centre, m; also the edge of the repulsion.
    pub rho_d_m: f64,
    /// Desired relative bearing alpha_d: the bearing of the desired position seen from the
    /// person, relative to their heading, rad in [-pi, pi] (pi: behind, the paper's; pi/2:
    /// beside them on their left; -pi/2: on their right).
    pub alpha_d_rad: f64,
    /// Impedance inertia i of the compliant reference, kg (Table I: 0.008).
    pub inertia_kg: f64,
    /// Impedance damping b, N s/m (Table I: 0.05).
    pub damping_nspm: f64,
    /// Impedance stiffness k, N/m (Table I: 0.2).
    pub stiffness_npm: f64,
    /// Social repulsion gamma = f(0) of (3), N (1 by default).
    pub repulsion_gain_n: f64,
    /// Exponent n of (3).
    pub repulsion_exponent: f64,
    /// Obstacle force at the obstacle's surface, N.
    pub obstacle_gain_n: f64,
    /// The obstacle force acts when the reference point is closer than this to an obstacle's
    /// surface, m (Table I's d_s is 0.6).
    pub obstacle_range_m: f64,
    /// Angular decay c1 of the sideways (steering) part of the obstacle force, per radian: an
    /// obstacle dead ahead deflects most, one abeam not at all (behavioural dynamics (15)).
    pub obstacle_angle_decay_per_rad: f64,
    /// Gain of the tracker from the reference point's position error to velocity, 1/s.
    pub tracking_gain_per_s: f64,
    /// Turn-rate gain on the heading error to the commanded direction, 1/s.
    pub direction_gain_per_s: f64,
    /// Turn-rate gain on beta (the person's heading) when the commanded speed is small, 1/s
    /// (the role of the compensator's K_w, Table I: 1.5).
    pub heading_gain_per_s: f64,
    /// Commanded speed at which steering along the motion and aligning with the person weigh
    /// equally, m/s.
    pub blend_speed_mps: f64,
    /// The social barrier keeps rho above this, m (the intimate zone ends at 0.45 m).
    pub min_person_distance_m: f64,
    /// Gap kept between the robot's footprint and an obstacle's surface by the barrier, m.
    pub min_obstacle_gap_m: f64,
    /// Decay rate of the barriers: the distance to a bound may shrink at most this times
    /// the distance left, 1/s.
    pub barrier_rate_per_s: f64,
    /// Largest forward speed, m/s.
    pub max_speed_mps: f64,
    /// Largest reverse speed, m/s.
    pub max_reverse_mps: f64,
    /// Largest turn rate, rad/s.
    pub max_turn_rate_radps: f64,
    /// Largest forward acceleration, m/s^2.
    pub max_accel_mps2: f64,
    /// Largest angular acceleration, rad/s^2.
    pub max_angular_accel_radps2: f64,
    /// Largest forward acceleration while the robot falls behind a reference that moves away
    /// ahead of it (start-up, the person speeding up), m/s^2; within the motors' capability
    /// (the shipped robot: 2 x 30 N m / 0.216 m on 40 kg, about 6.9 m/s^2).
    pub catch_up_accel_mps2: f64,
    /// Largest forward acceleration or braking when a barrier asks for more than
    /// `max_accel_mps2` (the person walking at the robot), m/s^2.
    pub max_brake_mps2: f64,
    /// The reference point is kept within this distance of the robot (anti-windup), m.
    pub max_lead_m: f64,
    /// Time constant the velocity references are pushed to, s (model (2) alone: 0.3 s, 1 s).
    pub response_time_s: f64,
}

impl Default for ImpedancePlusSpec {
    fn default() -> Self {
        Self {
            rho_d_m: crate::proxemics::DEFAULT_RHO_D_M,
            alpha_d_rad: crate::control::impedance::ALPHA_D_RAD,
            inertia_kg: 0.008,
            damping_nspm: 0.05,
            stiffness_npm: 0.2,
            repulsion_gain_n: 1.0,
            repulsion_exponent: 4.0,
            obstacle_gain_n: 0.2,
            obstacle_range_m: 1.0,
            obstacle_angle_decay_per_rad: 0.42,
            tracking_gain_per_s: 4.0,
            direction_gain_per_s: 3.0,
            heading_gain_per_s: 1.5,
            blend_speed_mps: 0.15,
            min_person_distance_m: 0.65,
            min_obstacle_gap_m: 0.1,
            barrier_rate_per_s: 2.0,
            max_speed_mps: 1.5,
            max_reverse_mps: 0.8,
            max_turn_rate_radps: 2.5,
            max_accel_mps2: 3.0,
            max_angular_accel_radps2: 6.0,
            catch_up_accel_mps2: 6.5,
            max_brake_mps2: 6.0,
            max_lead_m: 0.5,
            response_time_s: 0.12,
        }
    }
}
