//! The artificial-potential-field follower: the robot moves down a field that attracts it to
//! the follow point behind the person and pushes it away from obstacles and from the person.

use super::ModelSpec;
use super::{Command, Controller, Diagnostics, Observation, Output};
use crate::math::wrap_angle;
use serde::{Deserialize, Serialize};

/// The artificial-potential-field follower.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct PotentialFieldSpec {
    /// Distance of the follow point from the person, m.
    pub desired_distance_m: f64,
    /// Bearing of the follow point seen from the person, relative to their heading, rad in
    /// [-pi, pi]: pi (the default) straight behind, pi/2 beside them on their left, -pi/2
    /// on their right.
    pub alpha_d_rad: f64,
    /// Attraction to the follow point, 1/s (velocity per metre of error).
    pub attraction_per_s: f64,
    /// Obstacle repulsion gain, m^3/s.
    pub obstacle_gain: f64,
    /// Obstacles farther than this (from the centroid to their surface) do not repel, m.
    pub obstacle_range_m: f64,
    /// Person repulsion gain, m^3/s.
    pub person_gain: f64,
    /// The person repels inside this distance, m.
    pub person_range_m: f64,
    /// Add the person's velocity to the field.
    pub feedforward: bool,
    /// Turn-rate gain on the heading error to the field direction, 1/s.
    pub heading_gain_per_s: f64,
    /// Largest speed, m/s.
    pub max_speed_mps: f64,
    /// Largest turn rate, rad/s.
    pub max_turn_rate_radps: f64,
    /// Time constant the velocity commands are pushed to, s (model (2) alone: 0.3 s and 1 s).
    pub response_time_s: f64,
    /// Below this field speed the robot turns to face the person instead of the field's
    /// direction, m/s; 0 (the default) turns along the field at any speed. At the follow
    /// point the field is a few mm/s in any direction, so a robot that turns along it can
    /// turn its back on a person who stopped, out of a forward camera's view.
    pub face_person_below_mps: f64,
}

impl Default for PotentialFieldSpec {
    fn default() -> Self {
        Self {
            desired_distance_m: crate::proxemics::DEFAULT_RHO_D_M,
            alpha_d_rad: std::f64::consts::PI,
            attraction_per_s: 1.0,
            obstacle_gain: 0.3,
            obstacle_range_m: 1.0,
            person_gain: 0.3,
            person_range_m: 0.9,
            feedforward: true,
            heading_gain_per_s: 2.5,
            max_speed_mps: 1.5,
            max_turn_rate_radps: 2.0,
            response_time_s: 0.2,
            face_person_below_mps: 0.0,
        }
    }
}

/// An APF follower. The desired velocity is
/// `u = k_att (X_d - X_r) + sum_obs k_obs (1/d - 1/d0) / d^2 n + k_p (1/rho - 1/rho0) / rho^2 n_p`
/// (plus the person's velocity as feedforward), with `X_d` at rho_d from the person at the
/// bearing alpha_d off their heading (straight behind by default),
/// `d` the distance from the centroid to a sensed obstacle's surface and `n` the unit vector
/// away from it. The robot heads along `u`: `v = |u| cos(e)`, `w = k_h e` with `e` the heading
/// error, both clamped; below `face_person_below_mps` of `|u|` it turns to the person's bearing
/// instead (`v` stays `|u| cos(e)`).
#[derive(Debug, Clone)]
pub struct PotentialField {
    spec: PotentialFieldSpec,
    model: ModelSpec,
}

impl PotentialField {
    /// A follower with the given gains, for a robot obeying `model`.
    pub fn new(spec: PotentialFieldSpec, model: ModelSpec) -> Self {
        Self { spec, model }
    }

    /// The field's velocity at the robot, world frame, m/s (before clamping), and the
    /// repulsion part alone.
    pub fn field(&self, obs: &Observation) -> Option<([f64; 2], [f64; 2])> {
        let s = &self.spec;
        let target = obs.target?;
        let r = obs.robot.pose;
        let goal = target.pose.point_at(s.desired_distance_m, s.alpha_d_rad);
        let mut u = [
            s.attraction_per_s * (goal[0] - r.x_m),
            s.attraction_per_s * (goal[1] - r.y_m),
        ];
        if s.feedforward {
            u[0] += target.velocity_in_world_mps[0];
            u[1] += target.velocity_in_world_mps[1];
        }
        let mut repulsion = [0.0, 0.0];
        let mut repel = |from: [f64; 2], surface_m: f64, gain: f64, range_m: f64| {
            let (dx, dy) = (r.x_m - from[0], r.y_m - from[1]);
            let centre = dx.hypot(dy);
            let d = (centre - surface_m).max(0.05);
            if d < range_m && centre > 1e-9 {
                let k = gain * (1.0 / d - 1.0 / range_m) / (d * d);
                repulsion[0] += k * dx / centre;
                repulsion[1] += k * dy / centre;
            }
        };
        for o in &obs.obstacles {
            repel(
                o.center_in_world_m,
                o.radius_m,
                s.obstacle_gain,
                s.obstacle_range_m,
            );
        }
        repel(target.pose.position(), 0.0, s.person_gain, s.person_range_m);
        Some(([u[0] + repulsion[0], u[1] + repulsion[1]], repulsion))
    }
}

impl Controller for PotentialField {
    fn name(&self) -> &'static str {
        "potential_field"
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        Some(super::encode_state(&()))
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), super::StateError> {
        let () = super::decode_state(state)?;
        // A function of the observation alone.
        Ok(())
    }

    fn tick(&mut self, obs: &Observation) -> Output {
        let Some((u, repulsion)) = self.field(obs) else {
            return Output::default();
        };
        let s = &self.spec;
        let r = obs.robot.pose;
        let speed = u[0].hypot(u[1]).min(s.max_speed_mps);
        // Heading error to the field's direction; none where the field vanishes.
        let e = (speed >= 1e-3).then(|| wrap_angle(u[1].atan2(u[0]) - r.theta_rad));
        let v = e.map_or(0.0, |e| speed * e.cos());
        let turn = match obs.target {
            Some(t) if speed < s.face_person_below_mps => r.bearing_of(&t.pose),
            _ => e.unwrap_or(0.0),
        };
        let w = (s.heading_gain_per_s * turn).clamp(-s.max_turn_rate_radps, s.max_turn_rate_radps);
        // The field is a velocity, not a force: it fills no force column.
        let _ = repulsion;
        Output {
            command: Command::tracking(v, w, &obs.robot, &self.model, self.spec.response_time_s),
            diagnostics: Diagnostics::default(),
        }
    }
}
