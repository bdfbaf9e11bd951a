//! The live plots' samples: an observer of the run that keeps the last [`HISTORY_S`] seconds
//! of every robot's errors and speeds.

use super::HISTORY_S;
use proxemic_core::math::wrap_angle;
use proxemic_core::metrics::Zone;
use proxemic_core::runner::{Observer, ObserverError};
use proxemic_core::sim::{Sim, relative_state};
use std::collections::VecDeque;

/// One control tick's sample for the live plots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Simulation time, s.
    pub time_s: f64,
    /// rho - rho_d, m (`None` without a target).
    pub rho_error_m: Option<f64>,
    /// alpha - pi, rad: the bearing error (alpha = pi is straight behind the person).
    pub alpha_error_rad: Option<f64>,
    /// beta, rad (its desired value is 0).
    pub beta_rad: Option<f64>,
    /// Robot forward speed, m/s.
    pub v_mps: f64,
    /// Robot turning rate, rad/s.
    pub w_radps: f64,
    /// The target's zone the robot is in: 0 intimate, 1 personal, 2 social, 3 public.
    pub zone: Option<u8>,
}

/// Live-plot samples of every robot, `[robot]` first, each the last [`HISTORY_S`] seconds.
#[derive(Debug, Default)]
pub(super) struct Plots(pub(super) Vec<VecDeque<Sample>>);

impl Observer for Plots {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        self.0.resize_with(sim.robot_count(), VecDeque::new);
        for (i, history) in self.0.iter_mut().enumerate() {
            let sample = sample_of(sim, i);
            history.push_back(sample);
            while history
                .front()
                .is_some_and(|s| sample.time_s - s.time_s > HISTORY_S)
            {
                history.pop_front();
            }
        }
        Ok(())
    }
}

/// Robot `index`'s plot sample now.
fn sample_of(sim: &Sim, index: usize) -> Sample {
    let robot = sim.robot_state_of(index);
    let rho_d = sim.world().spec.controller_of(index).rho_d_m();
    let rel = sim
        .target_index()
        .map(|t| relative_state(&robot.pose, &sim.people()[t].motion.pose));
    Sample {
        time_s: sim.time_s(),
        rho_error_m: rel.map(|(rho, _, _)| rho - rho_d),
        alpha_error_rad: rel.map(|(_, a, _)| wrap_angle(a - std::f64::consts::PI)),
        beta_rad: rel.map(|(_, _, b)| b),
        v_mps: robot.v_mps,
        w_radps: robot.w_radps,
        zone: rel.map(|(rho, _, _)| match Zone::of_distance(rho) {
            Zone::Intimate => 0,
            Zone::Personal => 1,
            Zone::Social => 2,
            Zone::Public => 3,
        }),
    }
}
