//! `Runner::control_period` (one step of a learning environment) cuts the run at another
//! place but runs the same states: the ticks it runs and the physics steps it takes are those
//! of `Runner::step`, and taking the tick's lidar scan ahead of the tick changes nothing.

use proxemic::control::RobotState;
use proxemic::runner::{OnStep, OnTick, Runner};
use proxemic::sim::Sim;
use proxemic::world::World;

/// Per tick: time, the robot's state and the command held; and the number of physics steps.
type Record = (Vec<(f64, RobotState, [f64; 2])>, u64);

fn world() -> World {
    let mut w = World::load("worlds/crowd_follow.toml").unwrap_or_else(|e| panic!("{e}"));
    w.spec.run.duration_s = 2.0;
    w
}

fn record(by_period: bool) -> Record {
    let mut ticks = Vec::new();
    let mut steps = 0u64;
    let mut runner = Runner::new(Sim::new(world()));
    {
        let mut on_tick = OnTick(|sim: &Sim| {
            let c = sim.output().command;
            ticks.push((sim.time_s(), sim.robot_state(), [c.v_ref, c.w_ref]));
        });
        let mut on_step = OnStep(|_: &Sim| steps += 1);
        loop {
            let more = if by_period {
                let more = runner
                    .control_period(&mut [&mut on_tick, &mut on_step])
                    .unwrap();
                // What the environment does between periods, to read the observation.
                runner.sim_mut().scan_for_tick();
                more
            } else {
                runner.step(&mut [&mut on_tick, &mut on_step]).unwrap()
            };
            if !more {
                break;
            }
        }
    }
    (ticks, steps)
}

#[test]
fn control_periods_run_the_ticks_and_steps_of_a_stepped_run() {
    let (stepped, stepped_steps) = record(false);
    let (periods, period_steps) = record(true);
    // 50 Hz over 2 s: ticks at 0, 0.02, ..., 2.0; the periods leave the tick at the end.
    assert_eq!(stepped.len(), 101);
    assert_eq!(periods.len(), 100);
    assert_eq!(&stepped[..100], &periods[..]);
    assert_eq!(stepped_steps, period_steps);
    assert_eq!(stepped_steps, 480);
}
