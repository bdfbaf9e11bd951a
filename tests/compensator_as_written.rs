//! The heading compensator (13)-(14) as written adds mu = K_w beta to w_d, and the position
//! loop (12), with its lateral gain 1/d = 25, turns the heading straight back: the robot's
//! heading is set by the zero dynamics of the tracked point, not by mu. Measured on the
//! S-curve of Fig. 7 (worlds/s_curve.toml switched to the follower at 240 Hz, model plant):
//! the compensator is active at every tick after the start, and the heading error is the
//! same with and without it. (In the bends beta is about 0.25 rad RMS because a point 1 m
//! behind a person on a 3 m arc moves in another direction than the person faces.)

mod common;

use common::*;
use proxemic::world::{ControllerKind, PlantKind};

struct Stats {
    rms_beta_rad: f64,
    max_beta_rad: f64,
    active_fraction: f64,
}

fn run(compensator: bool) -> Stats {
    let mut spec = shipped_spec("s_curve");
    spec.plant = PlantKind::Model;
    spec.controller.kind = ControllerKind::Impedance;
    spec.controller.open_loop = None;
    spec.run.control_hz = 240.0;
    impedance_mut(&mut spec).compensator = compensator;
    let samples = run_world(world_from_spec(&spec));
    // The robot starts at its desired place 1 m behind; skip the first 3 s of straight walk.
    let late: Vec<&Sample> = samples.iter().filter(|s| s.time_s > 3.0).collect();
    let n = late.len() as f64;
    Stats {
        rms_beta_rad: (late.iter().map(|s| s.beta_rad.powi(2)).sum::<f64>() / n).sqrt(),
        max_beta_rad: late.iter().map(|s| s.beta_rad.abs()).fold(0.0, f64::max),
        active_fraction: late.iter().filter(|s| s.compensator_active).count() as f64 / n,
    }
}

#[test]
fn the_compensator_acts_but_the_position_loop_cancels_it() {
    let on = run(true);
    let off = run(false);
    println!(
        "on: rms beta {:.4}, max {:.4}, active {:.2}; off: rms beta {:.4}, max {:.4}",
        on.rms_beta_rad, on.max_beta_rad, on.active_fraction, off.rms_beta_rad, off.max_beta_rad
    );
    assert_eq!(on.active_fraction, 1.0);
    assert_eq!(off.active_fraction, 0.0);
    // The route does turn the person: there is a heading error to correct.
    assert!(off.rms_beta_rad > 0.2, "rms beta {}", off.rms_beta_rad);
    // Measured 0.248 vs 0.249 rad RMS and 0.336 vs 0.335 rad peak: within 2%.
    assert!((on.rms_beta_rad - off.rms_beta_rad).abs() < 0.02 * off.rms_beta_rad);
    assert!((on.max_beta_rad - off.max_beta_rad).abs() < 0.02 * off.max_beta_rad);
}
