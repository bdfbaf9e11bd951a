//! The improved follower (`impedance_plus`) against the paper's (`impedance`) with one set of
//! defaults. The comparison runs the worlds as shipped (physics plant, 50 Hz, lidar-sensed
//! obstacles; the faithful follower with docs/model.md's |v| <= 1.5 m/s, |w| <= 5 rad/s limits)
//! with only the controller kind changed.

mod common;

use common::*;
use proxemic::world::{ControllerKind, PlantKind};

#[test]
fn plus_beats_the_faithful_follower_on_s_curve_and_u_turn() {
    for world in ["s_curve", "u_turn"] {
        let faithful = shipped_run(world, ControllerKind::Impedance, |_| {});
        let plus = shipped_run(world, ControllerKind::ImpedancePlus, |_| {});
        let rms = |r: &MetricsRun| rho_error_rms_m(&r.samples, 1.0);
        let a = format!(
            "{}, rho rms {:.3} m",
            faithful.describe(&format!("{world} impedance")),
            rms(&faithful)
        );
        let b = format!(
            "{}, rho rms {:.3} m",
            plus.describe(&format!("{world} impedance_plus")),
            rms(&plus)
        );
        println!("{a}\n{b}");
        let (ff, pf) = (faithful.following(), plus.following());
        assert!(plus.all_finite, "{b}");
        // Measured (faithful / plus): collisions 0 / 0 on s_curve, 2 / 0 on u_turn (the
        // faithful robot drives into the obstacle on the way back).
        assert_eq!(plus.collisions(), 0, "{b}");
        assert!(plus.collisions() <= faithful.collisions(), "{a}\n{b}");
        // Intimate entries 0 / 0 on both; threshold entries (crossings of rho_d) 21 / 10 and
        // 30 / 8.
        assert_eq!(pf.intimate_zone_entries, 0, "{b}");
        assert!(
            pf.intimate_zone_entries <= ff.intimate_zone_entries,
            "{a}\n{b}"
        );
        assert!(
            2 * pf.threshold_zone_entries < ff.threshold_zone_entries,
            "{a}\n{b}"
        );
        // Peak jerk 333 / 74 and 884 / 74 m/s^3 (plus: the start-up's catch-up acceleration
        // through the drive's lag); required: at least 4 times less.
        assert!(
            4.0 * plus.metrics.motion.peak_jerk_mps3 < faithful.metrics.motion.peak_jerk_mps3,
            "{a}\n{b}"
        );
        // Obstacle clearance 0.079 / 0.248 m and -0.000 / 0.208 m: the virtual force keeps
        // the robot off the obstacles by more than 0.1 m.
        assert!(plus.metrics.motion.min_obstacle_clearance_m > 0.1, "{b}");
        assert!(
            plus.metrics.motion.min_obstacle_clearance_m
                > faithful.metrics.motion.min_obstacle_clearance_m,
            "{a}\n{b}"
        );
        // Settling (band 0.05 m / 0.05 rad for 2 s): both robots start in place 1 m behind a
        // person who starts at 0.8 m/s at once. Measured 0.46 / 0.42 s on both worlds: the
        // reference moves with its target (velocity feedforward) and the catch-up allowance
        // (6.5 m/s^2) brings the lag to about 0.1 m, which the tracker (4 /s) closes. The
        // faithful law imposes the step directly (jerk 333 m/s^3). Required: plus earlier.
        let (tf, tp) = (ff.settling_time_s, pf.settling_time_s);
        assert!(tp.is_some_and(|p| tf.is_none_or(|f| p < f)), "{a}\n{b}");
        assert!(pf.settled_at_end, "{b}");
        // Min rho 0.952 / 0.864 and 0.882 / 0.732 m: plus comes closer (the barrier allows
        // down to 0.65 m) but never near the intimate zone.
        assert!(pf.min_rho_m > 0.65 - 0.05, "{b}");
    }
}

/// At the paper's 20 Hz on the model plant, where the law as written diverges without limits
/// (docs/follower.md), the plus follower with its defaults stays finite, within its limits and
/// out of the intimate zone on every shipped follower world.
#[test]
fn plus_is_stable_at_20_hz_without_extra_limits() {
    for world in ["straight", "s_curve", "u_turn", "stop_and_step_back"] {
        for plant in [PlantKind::Model, PlantKind::Physics] {
            let r = shipped_run(world, ControllerKind::ImpedancePlus, |w| {
                w.spec.run.control_hz = 20.0;
                w.spec.plant = plant;
            });
            let d = r.describe(&format!("{world} {plant:?} 20 Hz"));
            println!("{d}");
            assert!(r.all_finite, "{d}");
            let m = &r.metrics.motion;
            // Defaults |v| <= 1.5 m/s, |w| <= 2.5 rad/s; margin for the drive's overshoot.
            assert!(m.peak_speed_mps < 1.5 + 0.05, "{d}");
            assert!(m.peak_turn_rate_radps < 2.5 + 0.1, "{d}");
            assert_eq!(r.following().intimate_zone_entries, 0, "{d}");
            assert_eq!(r.collisions(), 0, "{d}");
        }
    }
}

/// Fig. 8's step back (worlds/stop_and_step_back.toml, physics plant): the faithful robot
/// turns round by nearly pi while backing off (docs/follower.md); the plus robot reverses
/// without turning and keeps out of the intimate zone (measured: min rho 0.730 m, |beta|
/// 0.00 rad, 4 threshold entries). The person's velocity jumps from +0.8 to -0.6 m/s; with
/// only the 3 m/s^2 comfort limit the robot touched them, hence the barrier's 6 m/s^2 brake.
#[test]
fn plus_backs_off_on_the_step_back_without_turning_round() {
    let r = shipped_run("stop_and_step_back", ControllerKind::ImpedancePlus, |_| {});
    let d = r.describe("stop_and_step_back impedance_plus");
    println!("{d}");
    assert_eq!(r.following().intimate_zone_entries, 0, "{d}");
    assert_eq!(r.collisions(), 0, "{d}");
    // The person never turns, so beta is the robot's own heading change; a flip would show
    // as |beta| near pi.
    assert!(r.max_abs_beta_rad < 0.1, "{d}");
    // The robot does reverse during the step back (11.75-13.08 s).
    let min_v = r
        .samples
        .iter()
        .filter(|s| (11.75..13.5).contains(&s.time_s))
        .map(|s| s.v_mps)
        .fold(f64::INFINITY, f64::min);
    assert!(min_v < -0.2, "{d}: min v {min_v}");
}

/// Head-on (worlds/head_on.toml, model plant, 240 Hz): the faithful robot is held in front of
/// the person by the repulsion and never gets behind (settling None; min rho 0.842 m). The
/// plus reference orbits the person on the rho_d ring, so the robot goes round them and
/// settles behind. Measured: settled at 4.75 s and at the end, min rho 0.754 m, no intimate
/// entry. Required: settled within 6 s, min rho above the 0.65 m barrier less 0.05 m.
#[test]
fn plus_goes_round_a_person_walking_at_it() {
    let faithful = shipped_run("head_on", ControllerKind::Impedance, |_| {});
    let plus = shipped_run("head_on", ControllerKind::ImpedancePlus, |_| {});
    let a = faithful.describe("head_on impedance");
    let b = plus.describe("head_on impedance_plus");
    println!("{a}\n{b}");
    assert_eq!(faithful.following().settling_time_s, None, "{a}");
    let f = plus.following();
    assert!(f.settling_time_s.is_some_and(|t| t < 6.0), "{b}");
    assert!(f.settled_at_end, "{b}");
    assert_eq!(f.intimate_zone_entries, 0, "{b}");
    assert!(f.min_rho_m > 0.6, "{b}");
    assert_eq!(plus.collisions(), 0, "{b}");
}
