//! Open-loop targets: constant or scheduled velocities turned into the references of model (2).

use super::ModelSpec;
use super::{Command, Controller, Observation, Output};
use serde::{Deserialize, Serialize};

/// Target velocities for `open_loop`: either constant (`v_mps`, `w_radps`) or a schedule.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OpenLoopSpec {
    /// Constant forward velocity target, metres per second.
    #[serde(default)]
    pub v_mps: Option<f64>,
    /// Constant angular velocity target, radians per second.
    #[serde(default)]
    pub w_radps: Option<f64>,
    /// Piecewise-constant targets, each held from `at_s` until the next.
    #[serde(default)]
    pub schedule: Vec<Setpoint>,
}

/// One entry of an open-loop schedule.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Setpoint {
    /// Time from which the targets hold, seconds.
    pub at_s: f64,
    /// Forward velocity target, metres per second.
    #[serde(default)]
    pub v_mps: f64,
    /// Angular velocity target, radians per second.
    #[serde(default)]
    pub w_radps: f64,
}

/// Drives the robot at target velocities, ignoring everyone: a tool to exercise the drive.
///
/// A target velocity `v` becomes the reference `v_d = psi2 v`, the input that model (2) turns
/// into the steady state `v`; likewise `w_d = psi4 w`.
#[derive(Debug, Clone)]
pub struct OpenLoop {
    schedule: Vec<(f64, f64, f64)>,
    model: ModelSpec,
}

impl OpenLoop {
    /// From a validated `[controller.open_loop]` table and the robot's model parameters.
    pub fn new(spec: OpenLoopSpec, model: ModelSpec) -> Self {
        let schedule = if spec.schedule.is_empty() {
            vec![(0.0, spec.v_mps.unwrap_or(0.0), spec.w_radps.unwrap_or(0.0))]
        } else {
            spec.schedule
                .iter()
                .map(|s| (s.at_s, s.v_mps, s.w_radps))
                .collect()
        };
        Self { schedule, model }
    }

    /// The target `(v_mps, w_radps)` in force at `time_s` (zero before the first entry).
    pub fn targets_at(&self, time_s: f64) -> (f64, f64) {
        let idx = self
            .schedule
            .partition_point(|&(at, _, _)| at <= time_s + 1e-12);
        match idx {
            0 => (0.0, 0.0),
            i => (self.schedule[i - 1].1, self.schedule[i - 1].2),
        }
    }
}

impl Controller for OpenLoop {
    fn name(&self) -> &'static str {
        "open_loop"
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        Some(super::encode_state(&()))
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), super::StateError> {
        let () = super::decode_state(state)?;
        // The schedule is the world's; nothing changes between ticks.
        Ok(())
    }

    fn tick(&mut self, observation: &Observation) -> Output {
        let (v_mps, w_radps) = self.targets_at(observation.time_s);
        Output {
            command: Command::for_velocities(v_mps, w_radps, &self.model),
            diagnostics: Default::default(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_holds_each_entry_until_the_next() {
        let ol = OpenLoop::new(
            OpenLoopSpec {
                schedule: vec![
                    Setpoint {
                        at_s: 1.0,
                        v_mps: 0.5,
                        w_radps: 0.0,
                    },
                    Setpoint {
                        at_s: 3.0,
                        v_mps: 0.0,
                        w_radps: 1.0,
                    },
                ],
                ..Default::default()
            },
            ModelSpec::default(),
        );
        assert_eq!(ol.targets_at(0.5), (0.0, 0.0));
        assert_eq!(ol.targets_at(1.0), (0.5, 0.0));
        assert_eq!(ol.targets_at(2.9), (0.5, 0.0));
        assert_eq!(ol.targets_at(10.0), (0.0, 1.0));
    }
}
