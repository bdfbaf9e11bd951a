//! A robot driven into a wall at its top speed is stopped there by Rapier's CCD, which clamps
//! it onto the wall after a narrow-phase update a few millimetres short of it; the pair's
//! contacts are then recycled (the bodies hardly move) and report no touch. The contact log
//! must still count the wall, and for as long as the robot presses on it.

use proxemic::control::{Command, Controller, ModelSpec, Observation, Output};
use proxemic::experiment::with_controller;
use proxemic::runner::Runner;
use proxemic::sim::{ExternalControllers, Sim};
use proxemic::world::{ControllerKind, PlantKind, World};

/// Asks for a forward speed through `Command::tracking`, as the learning environment's
/// velocity actions and the pid follower do.
struct Ahead {
    speed_mps: f64,
    model: ModelSpec,
}

impl Controller for Ahead {
    fn name(&self) -> &'static str {
        "ahead"
    }
    fn tick(&mut self, obs: &Observation) -> Output {
        Output {
            command: Command::tracking(self.speed_mps, 0.0, &obs.robot, &self.model, 0.2),
            diagnostics: Default::default(),
        }
    }
}

/// `s_curve`'s robot turned to face the wall 1 m behind it (0.65 m from its 0.35 m disc),
/// driven at `speed_mps` for 1 s on the physics plant.
fn drive_at(speed_mps: f64) -> Sim {
    let mut world = World::load("worlds/s_curve.toml").unwrap_or_else(|e| panic!("{e}"));
    world.spec.run.duration_s = 1.0;
    world.spec.robot.start.theta_rad = std::f64::consts::PI;
    assert_eq!(world.spec.plant, PlantKind::Physics);
    let world = with_controller(&world, ControllerKind::External);
    let ahead = Ahead {
        speed_mps,
        model: world.spec.robot.model,
    };
    let controllers: ExternalControllers =
        [("robot".to_string(), Box::new(ahead) as Box<dyn Controller>)].into();
    let mut runner = Runner::new(Sim::with_controllers(world, controllers).unwrap());
    runner.run_to_end(&mut [], None).unwrap();
    runner.into_sim()
}

#[test]
fn a_robot_pressed_on_a_wall_at_top_speed_counts_the_contact_while_it_presses() {
    for speed_mps in [1.2, 1.5] {
        let sim = drive_at(speed_mps);
        let x_m = sim.robot_state().pose.x_m;
        // At the wall (x = 0) with its 0.35 m radius: within a millimetre of touching.
        assert!(
            (x_m - 0.35).abs() < 1e-3,
            "{speed_mps} m/s: the robot ended at x = {x_m} m, not at the wall"
        );
        let log = sim.contacts();
        assert_eq!(log.count("wall"), 1, "{speed_mps} m/s: {log:?}");
        // 0.65 m at no more than the asked speed takes at least 0.65 / speed s, and the
        // tracking reaches it within a few tenths of a second, so the robot is at the wall
        // by 0.65 / speed + 0.3 s at the latest and presses on it to the end of the second.
        let pressing_s = 1.0 - (0.65 / speed_mps + 0.3);
        assert!(
            log.duration_s("wall") >= pressing_s,
            "{speed_mps} m/s: {} s on the wall, at least {pressing_s} s expected",
            log.duration_s("wall")
        );
    }
}
