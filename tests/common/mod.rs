//! Helpers shared by the integration tests.
#![allow(dead_code)]

use proxemic::control::RobotState;
use proxemic::sim::Sim;
use proxemic::world::World;

/// A world from TOML text, panicking with the rendered problems if it is invalid.
pub fn world(name: &str, toml: &str) -> World {
    World::from_source(name, toml).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `sim` to its end, calling `each_tick` after every control tick.
pub fn run_to_end(sim: &mut Sim, mut each_tick: impl FnMut(&Sim)) {
    loop {
        if sim.tick_if_due() {
            each_tick(sim);
        }
        if sim.finished() {
            break;
        }
        sim.advance();
    }
}

/// Advances `sim` by `steps` physics steps, ticking the controller when due.
pub fn steps(sim: &mut Sim, steps: u64) {
    for _ in 0..steps {
        sim.tick_if_due();
        sim.advance();
    }
}

/// The robot's state.
pub fn robot(sim: &Sim) -> RobotState {
    sim.robot_state()
}

/// A bare room-free world with the robot at the origin and an open-loop controller.
pub fn open_loop_world(extra_robot: &str, controller: &str, run: &str) -> String {
    format!(
        r#"
[run]
{run}

[robot]
start = {{ x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }}
{extra_robot}

[controller]
kind = "open_loop"
{controller}
"#
    )
}
