//! A person walks straight at the robot (worlds/head_on.toml, model plant, 240 Hz). The
//! impedance spring pulls the robot towards its desired place behind the person, through
//! them; only the bounded repulsion (3) holds it off. Along the line the static balance is
//! `f(rho) = k (rho + rho_d)`: at rho = 0 the spring pulls with k rho_d = 0.2 N, so for
//! gamma <= 0.2 N no balance exists in front and the robot is run through, while the
//! default gamma = 1 N balances at about 0.85 m and the robot is pushed ahead.

mod common;

use common::*;
use proxemic::control::impedance::repulsion_magnitude_n;
use std::f64::consts::PI;

const INTIMATE_M: f64 = 0.45;

fn run(gamma_n: f64, heading_rad: f64) -> Vec<Sample> {
    let mut spec = shipped_spec("head_on");
    spec.robot.start.theta_rad = heading_rad;
    impedance_mut(&mut spec).repulsion_gain_n = gamma_n;
    run_world(world_from_spec(&spec))
}

/// The distance in front of the person where the repulsion balances the spring, by bisection
/// on `f(rho) - k (rho + rho_d)`, which falls from gamma - k rho_d at 0 to -2 k rho_d at rho_d.
fn balance_m(gamma_n: f64) -> f64 {
    let (k, rho_d) = (0.2, 1.0);
    let g = |rho: f64| repulsion_magnitude_n(rho, rho_d, gamma_n, 4.0) - k * (rho + rho_d);
    let (mut lo, mut hi) = (0.0, rho_d);
    assert!(g(lo) > 0.0, "no balance in front for gamma {gamma_n}");
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if g(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    lo
}

#[test]
fn with_the_default_gamma_the_robot_is_pushed_ahead_out_of_the_intimate_zone() {
    // Facing away (it drives ahead of the person) and facing the person (it must reverse).
    for heading in [0.0, PI] {
        let samples = run(1.0, heading);
        let min_rho = min_rho_m(&samples);
        println!("heading {heading}: min rho {min_rho:.3} m");
        assert!(
            min_rho >= INTIMATE_M,
            "heading {heading}: min rho {min_rho}"
        );
    }
    // Facing away, it is held in front at the static balance once the person walks at a
    // steady pace (X_e' = 0 there, so damping drops out). The person stops at t = 10 s;
    // sample at 9 s, 9 s after the start: the transient has decayed (measured within 1 mm).
    let samples = run(1.0, 0.0);
    let at_9s = samples.iter().find(|s| s.time_s >= 9.0).unwrap();
    let expect = balance_m(1.0);
    assert!((expect - 0.845).abs() < 0.01, "balance {expect}");
    assert!(
        at_9s.alpha_rad.abs() < 0.01,
        "still in front: alpha {}",
        at_9s.alpha_rad
    );
    assert!(
        (at_9s.rho_m - expect).abs() < 0.01,
        "rho {} vs balance {expect}",
        at_9s.rho_m
    );
}

#[test]
fn with_a_small_gamma_the_robot_is_run_through() {
    for gamma in [0.2, 0.1] {
        for heading in [0.0, PI] {
            let samples = run(gamma, heading);
            let min_rho = min_rho_m(&samples);
            let end = samples.last().unwrap();
            println!(
                "gamma {gamma} heading {heading}: min rho {min_rho:.3} m, ends at alpha {:.2}",
                end.alpha_rad
            );
            assert!(min_rho < INTIMATE_M, "gamma {gamma}: min rho {min_rho}");
            // Through the person and out behind them, where it was pulled to.
            assert!(
                end.alpha_rad.abs() > PI - 0.05,
                "gamma {gamma}: alpha {}",
                end.alpha_rad
            );
        }
    }
}

#[test]
fn the_bounded_repulsion_does_not_stop_a_charge_from_far_in_front() {
    // A limit of the law as written: started 3 m in front of the walking person, the robot
    // is pulled at them by a 4 m spring error and arrives faster than the 1 N repulsion can
    // brake (the impedance inertia is 8 g); it enters the intimate zone (measured 0.38 m)
    // before it is pushed back out.
    let mut spec = shipped_spec("head_on");
    spec.robot.start.x_m = 6.0;
    spec.robot.start.theta_rad = PI;
    let samples = run_world(world_from_spec(&spec));
    let min_rho = min_rho_m(&samples);
    println!("from 3 m: min rho {min_rho:.3} m");
    assert!(min_rho < INTIMATE_M, "min rho {min_rho}");
    let end = samples.last().unwrap();
    assert!(end.rho_m > INTIMATE_M);
}
