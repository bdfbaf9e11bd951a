//! The metrics measure what they say, on motions whose answers are known in closed form.

mod common;

use common::*;
use proxemic::metrics::Metrics;
use proxemic::sim::Sim;

fn run(text: &str) -> Metrics {
    run_with_metrics(&mut Sim::new(world("metrics.toml", text)), 1.0)
}

#[test]
fn a_person_passing_close_by_enters_the_zones_once_for_the_chord_time() {
    // Walking at 1 m/s along y = 0.3 past a robot at the origin: the closest approach is
    // 0.3 m, and a zone of radius R is crossed along a chord of 2 sqrt(R^2 - 0.3^2).
    let text = r#"
plant = "model"
[run]
duration_s = 9.0
[[people]]
id = "p"
role = "target"
start = { x_m = 4.0, y_m = 0.3, theta_rad = 3.141592653589793 }
route = [ { walk_to = { to = [-4.0, 0.3], speed_mps = 1.0 } } ]
[robot]
start = { x_m = 0.0, y_m = 0.0 }
[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;
    let m = run(text);
    let f = m.following.as_ref().unwrap();
    let dt = 1.0 / 240.0;
    assert!(
        (f.min_rho_m - 0.3).abs() < 1.0 * dt,
        "min rho {}",
        f.min_rho_m
    );
    assert_eq!(f.intimate_zone_entries, 1);
    assert_eq!(f.threshold_zone_entries, 1);
    let chord = |r: f64| 2.0 * (r * r - 0.09f64).sqrt();
    assert!(
        (f.intimate_zone_s - chord(0.45)).abs() < 2.0 * dt,
        "{}",
        f.intimate_zone_s
    );
    assert!(
        (f.threshold_zone_s - chord(1.0)).abs() < 2.0 * dt,
        "{}",
        f.threshold_zone_s
    );
    // Zone times add up to the run, and the robot never moved.
    let z = m.target_zone_time;
    assert!((z.intimate_s + z.personal_s + z.social_s + z.public_s - 9.0).abs() < 1e-6);
    assert!(m.motion.path_m < 1e-9 && m.motion.peak_speed_mps < 1e-9);
    assert!((f.target_path_m - 8.0).abs() < 1e-6);
}

#[test]
fn settling_time_matches_the_first_order_lag_of_the_model() {
    // Robot and person both head +x at 0.8 m/s, the robot from rest on the model plant: the
    // gap grows from 0.76 m by v tau (1 - exp(-t / tau)) towards 1.0 m, with tau = 0.3 s.
    // |rho - 1| < 0.05 from t = tau ln(0.24 / 0.05), and it holds from then on.
    let text = r#"
plant = "model"
[run]
duration_s = 10.0
[[people]]
id = "p"
role = "target"
start = { x_m = 0.76, y_m = 0.0 }
route = [ { walk_to = { to = [20.0, 0.0], speed_mps = 0.8 } } ]
[robot]
start = { x_m = 0.0, y_m = 0.0 }
[controller]
kind = "open_loop"
open_loop = { v_mps = 0.8 }
"#;
    let m = run(text);
    let f = m.following.as_ref().unwrap();
    let expect = 0.3 * (0.24f64 / 0.05).ln();
    let t = f.settling_time_s.expect("settles");
    // Sampled every physics step and ticked at 50 Hz: within one control period.
    assert!(
        (t - expect).abs() < 0.02 + 1.0 / 240.0,
        "settled at {t}, expected {expect}"
    );
    assert!(f.settled_at_end);
    assert!(f.rho_error_max_m.unwrap() < 0.05);
    assert!(f.beta_error_max_rad.unwrap() < 1e-9);
    // From rest to 0.8 m/s with tau = 0.3 s: peak dv/dt = 0.8 / 0.3 at the start (measured
    // over a 20 ms tick it is a little less).
    let a0 = 0.8 / 0.3;
    assert!(m.motion.peak_acceleration_mps2 < a0 && m.motion.peak_acceleration_mps2 > 0.9 * a0);
    assert!((m.motion.peak_speed_mps - 0.8).abs() < 1e-3);
}

#[test]
fn bystanders_passing_by_are_met_and_intruded_on_for_their_chord_times() {
    // Two bystanders walk at 1 m/s past a robot standing at the origin, at 0.3 m and at
    // 0.8 m; a third passes 5 m away (never within the social zone). The target stands far
    // off. A zone of radius R is crossed along a chord of 2 sqrt(R^2 - b^2).
    let text = r#"
plant = "model"
[run]
duration_s = 9.0
[[people]]
id = "target"
role = "target"
start = { x_m = 0.0, y_m = -20.0 }
[[people]]
id = "near"
start = { x_m = 4.0, y_m = 0.3, theta_rad = 3.141592653589793 }
route = [ { walk_to = { to = [-4.0, 0.3], speed_mps = 1.0 } } ]
[[people]]
id = "mid"
start = { x_m = -4.0, y_m = 0.8 }
route = [ { walk_to = { to = [4.0, 0.8], speed_mps = 1.0 } } ]
[[people]]
id = "far"
start = { x_m = -4.0, y_m = 5.0 }
route = [ { walk_to = { to = [4.0, 5.0], speed_mps = 1.0 } } ]
[robot]
start = { x_m = 0.0, y_m = 0.0 }
[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;
    let m = run(text);
    let b = &m.bystanders;
    let dt = 1.0 / 240.0;
    let chord = |r: f64, off: f64| 2.0 * (r * r - off * off).sqrt();
    assert_eq!(b.met, 2, "{b:?}");
    assert!((b.closest_m - 0.3).abs() < dt, "{b:?}");
    assert!((b.mean_closest_m.unwrap() - 0.55).abs() < dt, "{b:?}");
    assert_eq!((b.intimate_intruded, b.personal_intruded), (1, 2), "{b:?}");
    // Only `near` enters an intimate zone; both cross personal zones, `near` round its
    // intimate core.
    assert!((b.intimate_s - chord(0.45, 0.3)).abs() < 2.0 * dt, "{b:?}");
    let personal = chord(1.2, 0.3) - chord(0.45, 0.3) + chord(1.2, 0.8);
    assert!((b.personal_s - personal).abs() < 4.0 * dt, "{b:?}");
    // The target is 20 m away all run: the whole-run error is 19 m, and it never approaches.
    let f = m.following.as_ref().unwrap();
    assert!((f.rho_error_rms_run_m.unwrap() - 19.0).abs() < 1e-9);
    assert_eq!(f.first_approach_s, None);
    assert_eq!(f.rho_error_rms_after_approach_m, None);
    assert_eq!(f.rho_error_rms_m, None, "never settled");
}

#[test]
fn a_robot_driving_through_a_pairs_o_space_intrudes_for_the_chord_over_its_speed() {
    // Open loop at 0.5 m/s on the model plant along y = 0: v follows a first-order lag of
    // tau = psi1 / psi2 = 0.3 s, so x(t) = 0.5 (t - tau) once the lag has died out (after a
    // second or so). The pair stands face to face across the path at x = 5, 2.4 m apart:
    // an o-space of radius 1.2 - 0.25 = 0.95 m round (5, 0). The robot's body (0.35 m)
    // overlaps it while |x - 5| < 1.30 m: from x = 3.70 m (t = 7.70 s) for 2.60 m, 5.20 s,
    // with its centre through the middle (clearance -1.30 m). A second pair, round (5, 4)
    // (o-space 0.75 m), is never reached: its clearance is 4 - 0.35 - 0.75 = 2.90 m.
    let text = r#"
plant = "model"
[run]
duration_s = 20.0
[[people]]
id = "ana"
start = { x_m = 5.0, y_m = -1.2, theta_rad = 1.5707963267948966 }
[[people]]
id = "ben"
start = { x_m = 5.0, y_m = 1.2, theta_rad = -1.5707963267948966 }
[[people]]
id = "cai"
start = { x_m = 5.0, y_m = 3.0, theta_rad = 1.5707963267948966 }
[[people]]
id = "dee"
start = { x_m = 5.0, y_m = 5.0, theta_rad = -1.5707963267948966 }
[[formations]]
id = "across"
members = ["ana", "ben"]
[[formations]]
id = "aside"
members = ["cai", "dee"]
[robot]
start = { x_m = 0.0, y_m = 0.0 }
footprint = { disc = { radius_m = 0.35 } }
[controller]
kind = "open_loop"
open_loop = { v_mps = 0.5 }
"#;
    let m = run(text);
    let dt = 1.0 / 240.0;
    let [across, aside] = &m.formations[..] else {
        panic!("two formations: {:?}", m.formations)
    };
    assert_eq!((across.id.as_str(), aside.id.as_str()), ("across", "aside"));
    assert!((across.o_space_radius_m - 0.95).abs() < 1e-12);
    assert_eq!(across.entries, 1);
    assert!(
        (across.intrusion_s - 5.2).abs() < 2.0 * dt,
        "{}",
        across.intrusion_s
    );
    let first = across.first_entry_s.unwrap();
    assert!((first - 7.7).abs() < 2.0 * dt, "{first}");
    // The closest sample lies within half a step's travel (0.5 m/s / 240 / 2) of x = 5.
    assert!(
        (across.min_clearance_m + 1.30).abs() < 1e-3,
        "{}",
        across.min_clearance_m
    );
    assert_eq!(
        (aside.entries, aside.intrusion_s, aside.first_entry_s),
        (0, 0.0, None)
    );
    assert!(
        (aside.min_clearance_m - 2.90).abs() < 1e-3,
        "{}",
        aside.min_clearance_m
    );

    // summary.json has the block only in worlds with formations, and `sweep` names its
    // columns by the formation's id.
    let json = serde_json::to_value(&m).unwrap();
    assert!(json["formations"].is_array());
    let plain = run(r#"
[run]
duration_s = 1.0
[robot]
start = { x_m = 0.0, y_m = 0.0 }
[controller]
kind = "open_loop"
open_loop = { v_mps = 0.5 }
"#);
    assert!(
        serde_json::to_value(&plain)
            .unwrap()
            .get("formations")
            .is_none()
    );
    let names = proxemic::experiment::metric_names(&world("metrics.toml", text).spec);
    for n in [
        "formations.across.intrusion_s",
        "formations.across.entries",
        "formations.aside.min_clearance_m",
        "formations.aside.first_entry_s",
    ] {
        assert!(names.iter().any(|x| x == n), "{n} in {names:?}");
    }
}
