//! `plant` and `[run]`: which plant integrates the motion, and the time step, control rate,
//! duration and seed.

use super::limits::{self, DURATION_WHY, MAX_DT_S, MAX_DURATION_S, MIN_CONTROL_HZ, MIN_DT_S};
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
    if run.dt_s.is_finite() && run.dt_s > MAX_DT_S {
        c.fail(
            "run.dt_s",
            format!("a time step of {} s is too coarse for contacts", run.dt_s),
            "use 0.05 s or less; the default is 1/240 s",
        );
    }
    if run.dt_s > 0.0 && run.dt_s < MIN_DT_S {
        c.fail(
            "run.dt_s",
            format!("a time step of {} s is too fine to run", run.dt_s),
            "use 0.00001 s (10 us) or more: finer steps take more than 100 000 physics steps \
             per simulated second; the default is 1/240 s",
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
    if run.control_hz > 0.0 && run.control_hz < MIN_CONTROL_HZ {
        c.fail(
            "run.control_hz",
            format!("a control rate of {} Hz is too slow", run.control_hz),
            "use 1 Hz or more: a person walks more than a metre between slower ticks; \
             the default is 50 Hz",
        );
    }
    c.positive("run.duration_s", run.duration_s, "the duration");
    c.at_most(
        "run.duration_s",
        run.duration_s,
        MAX_DURATION_S,
        "the duration",
        DURATION_WHY,
    );
}

/// Why a duration (from the file or `--duration`) cannot be run, if it cannot.
pub fn duration_problem(duration_s: f64) -> Option<String> {
    if !(duration_s.is_finite() && duration_s > 0.0) {
        Some(format!(
            "the duration must be a positive number, got {duration_s}"
        ))
    } else if duration_s > limits::MAX_DURATION_S {
        Some(format!(
            "the duration must be at most {} s, got {duration_s}: {DURATION_WHY}",
            limits::MAX_DURATION_S
        ))
    } else {
        None
    }
}
