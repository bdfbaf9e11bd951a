//! With the compensator off and no repulsion (gamma = 0), feedback linearisation makes the
//! centroid's error X_e = X_r - X_d obey the impedance `i e'' + b e' + k e = 0` exactly in
//! continuous time: with Table I (i 0.008, b 0.05, k 0.2) wn = 5 rad/s and zeta = 0.625. On
//! the model plant with the law evaluated at 1 kHz the sampled error must follow the closed
//! form, and a fit of the second-order model to it must give back wn and zeta.

mod common;

use common::*;
use proxemic::math::Pose2;

const WN_RADPS: f64 = 5.0;
const ZETA: f64 = 0.625;

/// The free response of `e'' + 2 zeta wn e' + wn^2 e = 0` from `e(0) = e0`, `e'(0) = de0`.
fn damped(t: f64, e0: f64, de0: f64) -> f64 {
    let wd = WN_RADPS * (1.0 - ZETA * ZETA).sqrt();
    let s = ZETA * WN_RADPS;
    (-s * t).exp() * (e0 * (wd * t).cos() + (de0 + s * e0) / wd * (wd * t).sin())
}

fn run(start: Pose2, control_hz: f64) -> Vec<Sample> {
    Setup {
        control_hz,
        dt_s: 1.0 / control_hz,
        duration_s: 6.0,
        robot_start: start,
        impedance: "compensator = false\nrepulsion_gain_n = 0.0",
        ..Default::default()
    }
    .run()
}

/// Largest deviation of the sampled error from the closed form, over both components, m.
fn deviation_m(samples: &[Sample]) -> f64 {
    let e0 = samples[0].x_e_in_world_m;
    // The robot starts at rest, and the person does too in the first observation (the walk
    // starts after t = 0), so X_e'(0) = X_r'(0) - X_d'(0) = -X_h'(0) = 0. The step to 0.8 m/s
    // one tick later reaches the law as a one-tick X_d'' impulse that gives the robot the
    // same velocity step, so X_e' stays continuous and the free response applies.
    let v_h = samples[0].person_vel_in_world_mps;
    let de0 = [-v_h[0], -v_h[1]];
    samples
        .iter()
        .flat_map(|s| {
            (0..2).map(move |j| (s.x_e_in_world_m[j] - damped(s.time_s, e0[j], de0[j])).abs())
        })
        .fold(0.0, f64::max)
}

/// Least-squares fit of `e'' = -c1 e' - c0 e` over both components with central
/// differences; returns `(wn, zeta)` = `(sqrt(c0), c1 / (2 sqrt(c0)))`.
fn fit(samples: &[Sample]) -> (f64, f64) {
    let h = samples[1].time_s - samples[0].time_s;
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    // Skip the first 20 ms: the one-tick X_d'' impulse of the walk's start is not part of
    // the free response and would dominate the second differences.
    let from = samples.iter().position(|s| s.time_s >= 0.02).unwrap();
    for w in samples[from..].windows(3) {
        for j in 0..2 {
            let (a, b, c) = (
                w[0].x_e_in_world_m[j],
                w[1].x_e_in_world_m[j],
                w[2].x_e_in_world_m[j],
            );
            let de = (c - a) / (2.0 * h);
            let dde = (c - 2.0 * b + a) / (h * h);
            // Regress -dde on [de, e].
            s11 += de * de;
            s12 += de * b;
            s22 += b * b;
            r1 += -dde * de;
            r2 += -dde * b;
        }
    }
    let det = s11 * s22 - s12 * s12;
    let c1 = (r1 * s22 - r2 * s12) / det;
    let c0 = (s11 * r2 - s12 * r1) / det;
    (c0.sqrt(), c1 / (2.0 * c0.sqrt()))
}

const STARTS: [Pose2; 3] = [
    Pose2::new(1.5, 3.0, 0.0),
    Pose2::new(1.0, 3.3, 0.4),
    Pose2::new(1.2, 2.6, -0.5),
];

#[test]
fn error_follows_the_closed_form_damped_response_at_1_khz() {
    for start in STARTS {
        let samples = run(start, 1000.0);
        let e0 = samples[0].x_e_in_world_m;
        let scale = e0[0].hypot(e0[1]) + 0.8 / WN_RADPS;
        let dev = deviation_m(&samples);
        println!("{start:?}: max deviation {dev:.2e} m (scale {scale:.3} m)");
        // The law is exact in continuous time; what is left is sampling. Holding u for one
        // period T delays the response by about T/2, and the person's 0.8 m/s step reaches
        // the robot over one period: both give errors of (rate of the error) x T, and the
        // error's rate stays below about 1.5 m/s here. With T = 1 ms the bound is 3 mm, or
        // 0.5% of the initial error scale; measured 1.2 mm.
        assert!(dev < 3.0e-3, "{start:?}: deviation {dev} m");
    }
}

#[test]
fn fitted_natural_frequency_and_damping_match_table_1() {
    for start in STARTS {
        let (wn, zeta) = fit(&run(start, 1000.0));
        println!("{start:?}: wn {wn:.4} rad/s, zeta {zeta:.4}");
        // The sampling error above is 0.2% of the response; the second differences amplify
        // it; measured within 0.15%, allow 1% on both.
        assert!((wn - WN_RADPS).abs() < 0.01 * WN_RADPS, "wn {wn}");
        assert!((zeta - ZETA).abs() < 0.01 * ZETA, "zeta {zeta}");
    }
}

#[test]
fn deviation_shrinks_with_the_control_period() {
    for start in STARTS {
        let d200 = deviation_m(&run(start, 200.0));
        let d1000 = deviation_m(&run(start, 1000.0));
        println!("{start:?}: {d200:.2e} at 200 Hz, {d1000:.2e} at 1 kHz");
        // A first-order sampling error scales with T: 5 times the period, about 5 times
        // the deviation (measured 4.8-5.4). A law with a wrong gain would not converge.
        let ratio = d200 / d1000;
        assert!((3.5..7.0).contains(&ratio), "{start:?}: ratio {ratio}");
    }
}
