//! Figs. 7-9 of the paper with the paper's follower on the shipped worlds as they are
//! (physics plant, 50 Hz, docs/model.md's |v| <= 1.5 m/s and |w| <= 5 rad/s limits, obstacles
//! sensed by the lidar). Measured numbers are in the comments; docs/paper-findings.md
//! collects them.

mod common;

use common::*;
use proxemic::world::ControllerKind;

fn rms_beta_after(run: &MetricsRun, from_s: f64) -> f64 {
    let late: Vec<&Sample> = run.samples.iter().filter(|s| s.time_s > from_s).collect();
    (late.iter().map(|s| s.beta_rad.powi(2)).sum::<f64>() / late.len() as f64).sqrt()
}

/// Entries into `rho < below_m` over the samples: the metrics' threshold-zone count with a
/// margin, so that chatter of a robot following at rho_d does not count.
fn entries_below(run: &MetricsRun, below_m: f64) -> usize {
    run.samples
        .windows(2)
        .filter(|w| w[0].rho_m >= below_m && w[1].rho_m < below_m)
        .count()
}

/// The paper claims that without the compensator the robot "failed to promptly regulate the
/// heading angle after avoiding the obstacle, resulting in oscillations", and responds more
/// slowly when the person turns. In the sandbox the difference is absent: the position loop
/// turns mu straight back (docs/follower.md), so the heading error is the same with and
/// without it.
#[test]
fn fig7_the_compensator_makes_no_difference_on_the_s_curve() {
    let on = shipped_run("s_curve", ControllerKind::Impedance, |_| {});
    let off = shipped_run("s_curve", ControllerKind::Impedance, |w| {
        w.spec.controller.impedance.as_mut().unwrap().compensator = false;
    });
    let (rms_on, rms_off) = (rms_beta_after(&on, 3.0), rms_beta_after(&off, 3.0));
    let a = on.describe("compensator on");
    let b = off.describe("compensator off");
    println!("{a}\n{b}\nrms beta after 3 s: on {rms_on:.4}, off {rms_off:.4}");
    // The route does turn the person: there is a heading error to correct.
    assert!(rms_off > 0.2, "{b}");
    // Measured: RMS beta 0.2527 (on) vs 0.2538 rad (off), peak |beta| 0.41 both, peak turn
    // rate 1.62 vs 1.65 rad/s. Required: within 2% (RMS, peak) and 5% (turn rate).
    assert!((rms_on - rms_off).abs() < 0.02 * rms_off, "{a}\n{b}");
    assert!(
        (on.max_abs_beta_rad - off.max_abs_beta_rad).abs() < 0.02 * off.max_abs_beta_rad,
        "{a}\n{b}"
    );
    let (w_on, w_off) = (
        on.metrics.motion.peak_turn_rate_radps,
        off.metrics.motion.peak_turn_rate_radps,
    );
    assert!((w_on - w_off).abs() < 0.05 * w_off, "{a}\n{b}");
    // Neither hits an obstacle nor enters the intimate zone (min rho 0.952 m both).
    for r in [&on, &off] {
        assert_eq!(r.collisions(), 0, "{a}\n{b}");
        assert_eq!(r.following().intimate_zone_entries, 0, "{a}\n{b}");
    }
}

/// Fig. 8 (stop and step back): the paper shows the robot entering the threshold zone at
/// t0 and t3-t4 and pushed out before the intimate zone. Measured: no intimate entry, min
/// rho 0.848 m, 38 threshold-zone entries by the metrics' count (the robot follows at rho_d
/// and chatters across it), of which 3 go deeper than 5 cm (the stops and the step back). At 50 Hz with
/// the limits of docs/model.md the heading does not flip (|beta| < 0.01 rad), unlike the 240 Hz
/// unlimited run of tests/fig8_stop_and_step_back.rs.
#[test]
fn fig8_no_intimate_entry_and_threshold_entries_on_the_step_back() {
    let r = shipped_run("stop_and_step_back", ControllerKind::Impedance, |_| {});
    let d = r.describe("stop_and_step_back");
    let deep = entries_below(&r, 0.95);
    println!("{d}, entries below 0.95 m: {deep}");
    let f = r.following();
    assert_eq!(f.intimate_zone_entries, 0, "{d}");
    assert!(f.min_rho_m > 0.45 + 0.3, "{d}");
    assert!(f.threshold_zone_entries >= 1, "{d}");
    assert!((1..=5).contains(&deep), "{d}: {deep}");
    assert!(r.max_abs_beta_rad < 0.01, "{d}");
    assert_eq!(r.collisions(), 0, "{d}");
}

/// Fig. 9 (u-turn with an obstacle): the paper's robot avoids the obstacle and enters the
/// threshold zone "unintentionally" during the 180-degree turn without reaching the intimate
/// zone. Measured: no intimate entry (min rho 0.882 m), 30 threshold-zone entries by the
/// metrics' count (4 deeper than 5 cm), but the robot touches the obstacle twice on the way back (clearance
/// -0.000 m): avoidance as written does not avoid.
#[test]
fn fig9_no_intimate_entry_but_the_obstacle_is_hit() {
    let r = shipped_run("u_turn", ControllerKind::Impedance, |_| {});
    let d = r.describe("u_turn");
    let deep = entries_below(&r, 0.95);
    println!("{d}, entries below 0.95 m: {deep}");
    let f = r.following();
    assert_eq!(f.intimate_zone_entries, 0, "{d}");
    assert!(f.min_rho_m > 0.45 + 0.3, "{d}");
    assert!(f.threshold_zone_entries >= 1, "{d}");
    assert!(deep >= 1, "{d}: {deep}");
    let obstacle = r
        .metrics
        .collisions
        .iter()
        .find(|c| c.with == "obstacle")
        .map_or(0, |c| c.count);
    assert!(obstacle >= 1, "{d}");
}
