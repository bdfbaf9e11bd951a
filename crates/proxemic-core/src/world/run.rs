//! `plant` and `[run]`: which plant integrates the motion, and the time step, control rate,
//! duration and seed.

use super::validate::Checker;
use serde::{Deserialize, Serialize};

/// Which plant moves the robot.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    /// A Rapier rigid body pushed by wheel forces (the default).
    #[default]
    Physics,
    /// The paper's model (2) integrated directly with RK4.
    Model,
}

impl PlantKind {
    /// The name used in world files and summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            PlantKind::Physics => "physics",
            PlantKind::Model => "model",
        }
    }
}

/// Physics time step, control rate, duration and seed.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Physics time step, seconds.
    #[serde(default = "default_dt_s")]
    pub dt_s: f64,
    /// Control loop rate, hertz. Ticks fall on the nearest physics step when the control
    /// period is not a whole number of steps.
    #[serde(default = "default_control_hz")]
    pub control_hz: f64,
    /// Simulated duration, seconds.
    #[serde(default = "default_duration_s")]
    pub duration_s: f64,
    /// Seed of every random stream in the run.
    #[serde(default)]
    pub seed: u64,
}

fn default_dt_s() -> f64 {
    1.0 / 240.0
}
fn default_control_hz() -> f64 {
    50.0
}
fn default_duration_s() -> f64 {
    30.0
}

impl Default for RunSpec {
    fn default() -> Self {
        Self {
            dt_s: default_dt_s(),
            control_hz: default_control_hz(),
            duration_s: default_duration_s(),
            seed: 0,
        }
    }
}

/// Checks `[run]`.
pub(super) fn check(c: &mut Checker, run: &RunSpec) {
    c.positive("run.dt_s", run.dt_s, "the physics time step");
    if run.dt_s.is_finite() && run.dt_s > 0.05 {
        c.fail(
            "run.dt_s",
            format!("a time step of {} s is too coarse for contacts", run.dt_s),
            "use 0.05 s or less; the default is 1/240 s",
        );
    }
    c.positive("run.control_hz", run.control_hz, "the control rate");
    if run.control_hz > 0.0 && run.dt_s > 0.0 && 1.0 / run.control_hz < run.dt_s * (1.0 - 1e-9) {
        c.fail(
            "run.control_hz",
            format!(
                "the control period 1/{} s is shorter than the physics step {} s",
                run.control_hz, run.dt_s
            ),
            format!("use at most {:.0} Hz, or a smaller dt_s", 1.0 / run.dt_s),
        );
    }
    c.positive("run.duration_s", run.duration_s, "the duration");
}
