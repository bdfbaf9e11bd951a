//! A recorded run simulated again, to draw it afterwards (`proxemic render RUN_DIR`, and
//! `RunResult.snapshot`/`animation` in the Python package): from its world and seed, runs are
//! deterministic, so built-in controllers give the recorded run bit for bit, and each external
//! robot (a Python controller, say) is driven by the commands its trace recorded (`v_ref`,
//! `w_ref` at every control tick).
//!
//! A trace holds its numbers to 6 decimals, so an external robot's replay can drift from its
//! recording by the rounding's effect: every tick's robot pose is compared with the recorded
//! one, and [`Replay::drift`] reports the largest difference ([`DRIFT_WARNING_M`] is where it
//! is worth a warning).

use crate::control::{Command, Controller, Observation, Output};
use crate::runner::{Observer, ObserverError, Runner};
use crate::sim::{ExternalControllers, Sim, SimError};
use crate::world::World;

/// A distance between a replayed and a recorded robot pose past which the replay is worth a
/// warning, m (the trace's rounding alone stays far below it).
pub const DRIFT_WARNING_M: f64 = 0.01;

/// The trace columns a replay reads, in the order [`RecordedTick::from_row`] takes them.
pub const REPLAY_COLUMNS: [&str; 5] = ["time_s", "robot_x_m", "robot_y_m", "v_ref", "w_ref"];

/// One recorded control tick of a robot: when, where it was, and the command it held.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecordedTick {
    /// Simulation time of the tick, s.
    pub time_s: f64,
    /// The robot's position at the tick, world frame, m.
    pub robot_in_world_m: [f64; 2],
    /// The command the robot's controller gave at the tick.
    pub command: Command,
}

impl RecordedTick {
    /// A tick from the values of [`REPLAY_COLUMNS`], in that order.
    pub fn from_row(row: [f64; 5]) -> RecordedTick {
        RecordedTick {
            time_s: row[0],
            robot_in_world_m: [row[1], row[2]],
            command: Command {
                v_ref: row[3],
                w_ref: row[4],
            },
        }
    }

    /// The ticks of `rows` (each the values of [`REPLAY_COLUMNS`]) up to the first with a
    /// non-finite value: a diverged run's last row, after which nothing can be replayed.
    pub fn from_rows(rows: impl IntoIterator<Item = [f64; 5]>) -> Vec<RecordedTick> {
        rows.into_iter()
            .take_while(|r| r.iter().all(|x| x.is_finite()))
            .map(RecordedTick::from_row)
            .collect()
    }
}

/// What [`Replay::new`]'s pictures call an external robot's controller (their legend's
/// "robot (replay)").
pub const REPLAY_CONTROLLER_NAME: &str = "replay";

/// An external robot's controller in the replay: the command its trace holds for each tick.
struct Replayed {
    name: &'static str,
    ticks: Vec<RecordedTick>,
    next: usize,
}

impl Controller for Replayed {
    fn name(&self) -> &'static str {
        self.name
    }

    fn tick(&mut self, obs: &Observation) -> Output {
        // Past the recording (it ended early), the robot stops.
        let command = match self.ticks.get(self.next) {
            Some(r) if (r.time_s - obs.time_s).abs() < 1e-5 => r.command,
            _ => Command::default(),
        };
        self.next += 1;
        Output {
            command,
            diagnostics: Default::default(),
        }
    }
}

/// How far the replayed robots came from their recorded positions.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Drift {
    /// Control ticks replayed.
    pub ticks: usize,
    /// The largest distance between a robot's replayed and recorded position at a tick, m.
    pub worst_m: f64,
    /// When it was largest, s.
    pub worst_at_s: f64,
}

/// Compares each robot's pose at every tick with its recorded one.
struct DriftCheck {
    recorded: Vec<Vec<RecordedTick>>,
    drift: Drift,
}

impl Observer for DriftCheck {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        let d = &mut self.drift;
        for (i, ticks) in self.recorded.iter().enumerate() {
            if let Some(r) = ticks.get(d.ticks) {
                let p = sim.robot_state_of(i).pose;
                let m = (p.x_m - r.robot_in_world_m[0]).hypot(p.y_m - r.robot_in_world_m[1]);
                if m > d.worst_m {
                    d.worst_m = m;
                    d.worst_at_s = sim.time_s();
                }
            }
        }
        d.ticks += 1;
        Ok(())
    }
}

/// A recorded run simulated again: its world (with the run's seed, plant and duration) and
/// every robot's recorded ticks, `[robot]` first, then `[[robots]]` in order.
pub struct Replay {
    runner: Runner,
    check: DriftCheck,
}

impl Replay {
    /// The run at t = 0: the world's external robots are driven by their recorded commands
    /// (a robot with no recording stops), the others by their own controllers.
    pub fn new(world: World, recorded: Vec<Vec<RecordedTick>>) -> Result<Replay, SimError> {
        Replay::with_controller_name(world, recorded, REPLAY_CONTROLLER_NAME)
    }

    /// [`Replay::new`], the external robots' replayed controllers named `name` (what the
    /// legend shows beside each robot's id): a run driven from Python is drawn as its run
    /// was, "robot (python)".
    pub fn with_controller_name(
        world: World,
        recorded: Vec<Vec<RecordedTick>>,
        name: &'static str,
    ) -> Result<Replay, SimError> {
        let mut external = ExternalControllers::new();
        for id in world.spec.external_robots() {
            let i = (0..world.spec.robot_count())
                .find(|&i| world.spec.robot_id(i) == id)
                .expect("an external robot is a robot");
            let ticks = recorded.get(i).cloned().unwrap_or_default();
            external.insert(
                id.to_string(),
                Box::new(Replayed {
                    name,
                    ticks,
                    next: 0,
                }),
            );
        }
        let sim = Sim::with_controllers(world, external)?;
        Ok(Replay {
            runner: Runner::new(sim),
            check: DriftCheck {
                recorded,
                drift: Drift::default(),
            },
        })
    }

    /// Steps to the first physics step at or after `t_s` (or the run's end), with
    /// `observers` watching beside the drift check.
    pub fn run_until(
        &mut self,
        t_s: f64,
        observers: &mut [&mut dyn Observer],
    ) -> Result<(), ObserverError> {
        let mut all: Vec<&mut dyn Observer> = Vec::with_capacity(observers.len() + 1);
        all.push(&mut self.check);
        for o in observers.iter_mut() {
            all.push(&mut **o);
        }
        self.runner.run_until(t_s, &mut all)
    }

    /// The simulation now.
    pub fn sim(&self) -> &Sim {
        self.runner.sim()
    }

    /// How far the robots have come from their recorded positions so far.
    pub fn drift(&self) -> Drift {
        self.check.drift
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_read_up_to_the_first_non_finite_one() {
        let rows = [
            [0.0, 1.0, 2.0, 0.1, -0.1],
            [0.02, 1.5, 2.0, 0.2, 0.0],
            [0.04, f64::NAN, 2.0, 0.2, 0.0],
            [0.06, 1.6, 2.0, 0.2, 0.0],
        ];
        let ticks = RecordedTick::from_rows(rows);
        assert_eq!(ticks.len(), 2);
        assert_eq!(ticks[1].time_s, 0.02);
        assert_eq!(ticks[1].robot_in_world_m, [1.5, 2.0]);
        assert_eq!(
            ticks[0].command,
            Command {
                v_ref: 0.1,
                w_ref: -0.1
            }
        );
    }
}
