//! The control rate matters: sampled at the paper's 20 Hz with zero-order hold and no limits,
//! the law (12) diverges whenever the start has a lateral or heading error (its lateral gain
//! 1/d = 25 turns one sample's delay into a growing error); with |v| <= 1.5 m/s and
//! |w| <= 5 rad/s, or evaluated at 200 Hz, every start settles. Model plant, so the only
//! difference between the runs is the sampling and the limits. On the physics plant the
//! motors are limits of their own (torque, and 2.16 m/s top speed): there the unlimited law
//! settles at 20 Hz too.

mod common;

use common::*;
use proxemic::math::Pose2;
use proxemic::runner::RunEnd;
use proxemic::world::PlantKind;

/// A 3 x 3 x 3 grid of starts behind the person at (3, 3) walking +x at 0.8 m/s.
fn starts() -> Vec<Pose2> {
    let mut v = Vec::new();
    for x in [0.0, 1.0, 1.8] {
        for y in [2.2, 3.0, 3.8] {
            for theta in [-0.6, 0.0, 0.6] {
                v.push(Pose2::new(x, y, theta));
            }
        }
    }
    v
}

enum Outcome {
    /// Settled for good, at this time.
    Settled(f64),
    /// The run diverged: the runner stopped it when the state left any physical range (a
    /// speed or turn rate beyond 10x what the wheels can do on the model plant, or a non-finite
    /// value).
    BlewUp,
    /// Neither.
    Other,
}

fn run(start: Pose2, control_hz: f64, limits: bool) -> Outcome {
    run_on(PlantKind::Model, start, control_hz, limits)
}

fn run_on(plant: PlantKind, start: Pose2, control_hz: f64, limits: bool) -> Outcome {
    let mut spec = shipped_spec("straight_follow");
    spec.plant = plant;
    spec.robot.start = start;
    spec.run.control_hz = control_hz;
    if plant == PlantKind::Model {
        // 1 ms plant steps, so 20 Hz and 200 Hz ticks fall exactly on steps.
        spec.run.dt_s = 0.001;
    }
    spec.run.duration_s = 12.0;
    if limits {
        let imp = impedance_mut(&mut spec);
        imp.max_speed_mps = Some(1.5);
        imp.max_turn_rate_radps = Some(5.0);
    }
    let (samples, end) = run_world_to_end(world_from_spec(&spec));
    // On the model plant the bound (21.6 m/s, 82 rad/s) is far beyond anything the law asks for
    // when it works (about 6 m/s and 31 rad/s here).
    if let RunEnd::Diverged(d) = end {
        assert!(d.at_s < 12.0 && d.id == "robot", "{d}");
        return Outcome::BlewUp;
    }
    assert!(
        samples
            .iter()
            .all(|s| s.rho_m.is_finite() && s.v_mps.is_finite())
    );
    match settled_for_good_since_s(&samples, 1.0) {
        Some(t) if t <= 8.0 => Outcome::Settled(t),
        _ => Outcome::Other,
    }
}

#[test]
fn at_20_hz_without_limits_every_start_off_the_line_blows_up() {
    let (mut blown_off_line, mut settled_on_line) = (0, 0);
    for start in starts() {
        let on_line = start.y_m == 3.0 && start.theta_rad == 0.0;
        match (run(start, 20.0, false), on_line) {
            (Outcome::BlewUp, false) => blown_off_line += 1,
            // A start on the line, facing along it, has no lateral error to amplify; only the
            // tracker's start-up transient (the first sample has no velocity, the second one
            // has the person's full 0.8 m/s) excites it, and from 3 m behind that is enough.
            (Outcome::BlewUp, true) => {}
            (Outcome::Settled(_), true) => settled_on_line += 1,
            (Outcome::Settled(_), false) => panic!("{start:?}: off the line, yet it settled"),
            (Outcome::Other, _) => panic!("{start:?}: neither settled nor blew up"),
        }
    }
    assert_eq!(
        blown_off_line, 24,
        "all 24 starts off the line or turned blow up"
    );
    assert!(
        settled_on_line >= 2,
        "only {settled_on_line} of 3 starts on the line settled"
    );
}

#[test]
fn at_20_hz_with_speed_and_turn_limits_every_start_settles() {
    for start in starts() {
        match run(start, 20.0, true) {
            Outcome::Settled(_) => {}
            _ => panic!("{start:?}: did not settle at 20 Hz with limits"),
        }
    }
}

#[test]
fn at_200_hz_without_limits_every_start_settles() {
    for start in starts() {
        match run(start, 200.0, false) {
            // Unlimited, the error dynamics (wn 5 rad/s) settle within 1.5 s.
            Outcome::Settled(t) => assert!(t < 2.0, "{start:?}: settled only at {t} s"),
            _ => panic!("{start:?}: did not settle at 200 Hz"),
        }
    }
}

#[test]
fn on_the_physics_plant_the_motor_limits_keep_the_unlimited_law_stable_at_20_hz() {
    // The wheel loop saturates (30 N m per motor, 10 rad/s wheel speed) where the model plant
    // would follow the law's several m/s: the saturation does what the explicit limits do.
    for start in starts() {
        match run_on(PlantKind::Physics, start, 20.0, false) {
            Outcome::Settled(_) => {}
            _ => panic!("{start:?}: did not settle on the physics plant at 20 Hz"),
        }
    }
}
