//! Fig. 6 of the paper: the follower settles behind a person walking straight, from several
//! start poses, and never enters the intimate zone; on the model plant and on the physics plant.

mod common;

use common::*;
use proxemic::math::Pose2;
use proxemic::world::PlantKind;

/// Start poses behind the person at (3, 3) walking +x at 0.8 m/s: on the line, off it to
/// either side, turned towards and away from the line, further back.
const STARTS: [Pose2; 6] = [
    Pose2::new(1.5, 3.0, 0.0),
    Pose2::new(1.0, 2.2, 0.5),
    Pose2::new(1.0, 4.0, -0.8),
    Pose2::new(0.0, 3.0, 0.0),
    Pose2::new(0.5, 2.0, -0.4),
    Pose2::new(2.0, 3.8, 0.3),
];

/// The settling band is |rho - rho_d| < 0.05 m and |beta| < 0.05 rad; it must hold for the
/// rest of the run, at least the last `HOLD_S` seconds, and be reached within `SETTLE_BY_S`.
/// The error dynamics have wn = 5 rad/s, zeta = 0.625 (envelope exp(-3.1 t)): from errors of
/// up to 3 m the position enters 5 cm in about 1.5 s; the heading follows through the zero
/// dynamics (rate v/d). 8 s leaves room for the physics plant's motor limits.
const HOLD_S: f64 = 2.0;
const SETTLE_BY_S: f64 = 8.0;
/// Hall's intimate zone, m, centre to centre.
const INTIMATE_M: f64 = 0.45;

fn check(plant: PlantKind) {
    for start in STARTS {
        let mut spec = shipped_spec("straight_follow");
        spec.plant = plant;
        spec.robot.start = start;
        let samples = run_world(world_from_spec(&spec));
        let end_s = samples.last().unwrap().time_s;
        let settled = settled_for_good_since_s(&samples, 1.0);
        let min_rho = min_rho_m(&samples);
        println!(
            "{plant:?} from {start:?}: settled for good at {settled:?} s, min rho {min_rho:.3} m"
        );
        let t =
            settled.unwrap_or_else(|| panic!("{plant:?} from {start:?}: not settled at the end"));
        assert!(
            t <= SETTLE_BY_S,
            "{plant:?} from {start:?}: settled only at {t} s"
        );
        assert!(end_s - t >= HOLD_S);
        assert!(
            min_rho >= INTIMATE_M,
            "{plant:?} from {start:?}: entered the intimate zone, rho = {min_rho}"
        );
    }
}

#[test]
fn settles_behind_a_straight_walker_on_the_model_plant() {
    check(PlantKind::Model);
}

#[test]
fn settles_behind_a_straight_walker_on_the_physics_plant() {
    check(PlantKind::Physics);
}

#[test]
fn settles_at_the_papers_20_hz_with_actuator_limits_on_both_plants() {
    for plant in [PlantKind::Model, PlantKind::Physics] {
        for start in STARTS {
            let mut spec = shipped_spec("straight_follow_20hz");
            spec.plant = plant;
            spec.robot.start = start;
            let samples = run_world(world_from_spec(&spec));
            let t = settled_for_good_since_s(&samples, 1.0)
                .unwrap_or_else(|| panic!("{plant:?} from {start:?}: not settled"));
            assert!(
                t <= SETTLE_BY_S,
                "{plant:?} from {start:?}: settled at {t} s"
            );
            assert!(min_rho_m(&samples) >= INTIMATE_M);
        }
    }
}
