//! Fig. 8 of the paper with the paper's follower: the person walks, stops, walks on, steps
//! back 0.8 m towards the robot, walks on and halts (worlds/stop_and_step_back.toml, switched
//! to `kind = "impedance"` at 240 Hz here). The desired place moves back with the person and
//! the robot reverses: it keeps out of the intimate zone and is settled at the end. Reversing,
//! the heading's zero dynamics are unstable (growth rate v/d = 0.6/0.04 = 15 per second over
//! the 1.33 s step back, a factor of about 5e8): on the physics plant, whose float32 state
//! leaves a residual heading error of order 1e-5 rad, the robot turns round by nearly pi
//! while it backs off, as docs/model.md warns; on the model plant the residual is of
//! order 1e-13 and stays far too small to grow into a flip.

mod common;

use common::*;
use proxemic::math::Pose2;
use proxemic::world::{ControllerKind, PlantKind};

/// Straight behind, and three starts off the line and turned.
const STARTS: [Pose2; 4] = [
    Pose2::new(2.0, 3.0, 0.0),
    Pose2::new(2.0, 3.1, 0.1),
    Pose2::new(1.5, 2.5, -0.4),
    Pose2::new(1.0, 3.5, 0.6),
];

/// The step back: the walk to x = 10 ends at 5 + 3 + 3.75 = 11.75 s, 0.8 m at 0.6 m/s.
const STEP_BACK_S: (f64, f64) = (11.75, 11.75 + 0.8 / 0.6);
/// The person halts at x = 15 at 14.08 + 5.8/0.8 = 21.33 s, for the last 4.67 s.
const HALT_S: f64 = 21.33;

fn run(plant: PlantKind, start: Pose2) -> Vec<Sample> {
    let mut spec = shipped_spec("stop_and_step_back");
    spec.plant = plant;
    spec.robot.start = start;
    spec.controller.kind = ControllerKind::Impedance;
    spec.controller.open_loop = None;
    spec.run.control_hz = 240.0;
    run_world(world_from_spec(&spec))
}

/// Largest |beta| from the step back's start to 1 s after its end, rad.
fn max_beta_around_step_back(samples: &[Sample]) -> f64 {
    samples
        .iter()
        .filter(|s| s.time_s >= STEP_BACK_S.0 && s.time_s <= STEP_BACK_S.1 + 1.0)
        .map(|s| s.beta_rad.abs())
        .fold(0.0, f64::max)
}

fn check_common(plant: PlantKind, start: Pose2, samples: &[Sample]) {
    let min_rho = min_rho_m(samples);
    // Measured 0.96-0.995 m (model) and 0.860 m (physics: the motors lag the step back,
    // which starts at full speed).
    assert!(min_rho >= 0.45, "{plant:?} {start:?}: min rho {min_rho}");
    let t = settled_for_good_since_s(samples, 1.0)
        .unwrap_or_else(|| panic!("{plant:?} {start:?}: not settled at the end"));
    // Settled within a second of the halt at the latest (measured 21.92 s on physics).
    assert!(
        t < HALT_S + 1.0,
        "{plant:?} {start:?}: settled only at {t} s"
    );
}

#[test]
fn on_the_model_plant_it_backs_off_without_turning() {
    for start in STARTS {
        let samples = run(PlantKind::Model, start);
        check_common(PlantKind::Model, start, &samples);
        let beta = max_beta_around_step_back(&samples);
        assert!(beta < 0.01, "{start:?}: |beta| {beta} during the step back");
    }
}

#[test]
fn on_the_physics_plant_it_turns_round_while_backing_off_then_recovers() {
    for start in STARTS {
        let samples = run(PlantKind::Physics, start);
        check_common(PlantKind::Physics, start, &samples);
        let beta = max_beta_around_step_back(&samples);
        println!("{start:?}: max |beta| around the step back {beta:.3} rad");
        if start.y_m == 3.0 && start.theta_rad == 0.0 {
            // Exactly on the line there is no lateral residual to grow (measured 0).
            assert!(beta < 0.01, "{start:?}: |beta| {beta}");
        } else {
            // Measured 2.1-3.1 rad (it grows from a 1e-5 residual, so its size varies with
            // every detail upstream, the tracker's differences included): a turn round.
            assert!(beta > 1.5, "{start:?}: |beta| only {beta}");
        }
    }
}
