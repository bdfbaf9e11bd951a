//! People: scripted walkers that follow their route exactly, and keyboard-driven ones.

use super::crowd::Walker;
use crate::math::{Pose2, wrap_angle};
use crate::world::{PersonMotion, Role, Route};

/// Walking and turning wishes for a keyboard-driven person, set between steps by the viewer.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct KeyboardInput {
    /// Forward speed along the heading (negative steps back), m/s.
    pub forward_mps: f64,
    /// Turning rate, rad/s (positive left).
    pub turn_radps: f64,
}

/// How a person's motion is produced.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub enum Driver {
    /// Exactly along a compiled route, then standing still.
    Script(Route),
    /// Integrates the latest keyboard input; stands still with none.
    Keyboard(KeyboardInput),
    /// Pushed by the social force model; Rapier integrates the motion.
    Crowd(Walker),
}

/// One person in the simulation (the rapier body lives in the scene).
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Person {
    /// The id from the world file.
    pub id: String,
    /// Target or bystander.
    pub role: Role,
    /// Body radius, m.
    pub radius_m: f64,
    /// What moves them.
    pub driver: Driver,
    /// Motion at the current simulation time.
    pub motion: PersonMotion,
}

impl Person {
    /// The person's motion one step of `dt_s` after `now_s`, for people who are moved
    /// kinematically (a crowd member's comes from physics, so it is returned unchanged).
    pub fn motion_at(&self, now_s: f64, dt_s: f64) -> PersonMotion {
        match &self.driver {
            Driver::Crowd(_) => self.motion,
            Driver::Script(route) => route.sample(now_s + dt_s),
            Driver::Keyboard(input) => {
                let p = self.motion.pose;
                // Exact integration of a constant-curvature step.
                let theta_mid = p.theta_rad + 0.5 * input.turn_radps * dt_s;
                let dist = input.forward_mps * dt_s;
                let theta = wrap_angle(p.theta_rad + input.turn_radps * dt_s);
                PersonMotion {
                    pose: Pose2::new(
                        p.x_m + dist * theta_mid.cos(),
                        p.y_m + dist * theta_mid.sin(),
                        theta,
                    ),
                    velocity_mps: [
                        input.forward_mps * theta.cos(),
                        input.forward_mps * theta.sin(),
                    ],
                    w_radps: input.turn_radps,
                    speed_mps: input.forward_mps,
                }
            }
        }
    }
}
