//! Each episode metric on a constructed trace with its answer worked out by hand.

use super::*;
use crate::metrics::Collisions;

const DT: f64 = 0.01;

/// A robot at `x` m on the x axis heading +x at `v` m/s (radius 0.35 m), with `bystanders`.
fn step<'a>(
    x: f64,
    v: f64,
    target: Option<PersonSample<'a>>,
    bystanders: Vec<PersonSample<'a>>,
) -> StepSample<'a> {
    StepSample {
        dt_s: DT,
        robot_pos_in_world_m: [x, 0.0],
        robot_heading_rad: 0.0,
        robot_v_mps: v,
        robot_radius_m: 0.35,
        target,
        bystanders,
    }
}

fn person(id: &str, x: f64, y: f64, vx: f64) -> PersonSample<'_> {
    PersonSample {
        id,
        pos_in_world_m: [x, y],
        vel_in_world_mps: [vx, 0.0],
        radius_m: 0.25,
    }
}

#[test]
fn a_constant_speed_has_no_acceleration_or_jerk() {
    let mut m = EpisodeMetrics::new();
    for _ in 0..100 {
        m.observe(&step(0.0, 1.0, None, vec![]));
    }
    let s = m.speed().unwrap();
    assert_eq!((s.min, s.mean, s.max), (1.0, 1.0, 1.0));
    let a = m.acceleration().unwrap();
    assert_eq!((a.min, a.max), (0.0, 0.0));
    assert_eq!(m.jerk().unwrap().max, 0.0);
}

#[test]
fn a_speed_step_gives_the_filters_bounded_jerk() {
    // 10 steps standing, then 1 m/s for 200: the first filtered sample after the step moves by
    // k^2 (k = dt / (tau + dt)), so a = k^2 / dt and, from a = 0, jerk = k^2 / dt^2 = 82.6 m/s^3
    // (the unfiltered command step would be 1 / dt^2 = 10 000 m/s^3).
    let mut m = EpisodeMetrics::new();
    for i in 0..210 {
        m.observe(&step(0.0, if i < 10 { 0.0 } else { 1.0 }, None, vec![]));
    }
    let k = DT / (SPEED_FILTER_TAU_S + DT);
    let jerk = m.jerk().unwrap();
    assert!((jerk.max - k * k / (DT * DT)).abs() < 1e-9, "{jerk:?}");
    assert_eq!(jerk.min, 0.0);
    let speed = m.speed().unwrap();
    assert_eq!((speed.min, speed.max), (0.0, 1.0));
    assert!((speed.mean - 200.0 / 210.0).abs() < 1e-12);
    // The filtered speed rises by 1 m/s in all: the mean |a| over the 209 differenced
    // samples is that rise (less what is still to come) over their 2.09 s.
    let a = m.acceleration().unwrap();
    assert!(a.mean > 0.9 / 2.09 && a.mean <= 1.0 / 2.09 + 1e-12, "{a:?}");
    // The continuous filter's largest acceleration is 1 / (tau e) = 3.68 m/s^2.
    assert!(
        (a.max - 1.0 / (SPEED_FILTER_TAU_S * std::f64::consts::E)).abs() < 0.2,
        "{a:?}"
    );
}

#[test]
fn standing_while_the_target_walks_is_stalled() {
    let mut m = EpisodeMetrics::new();
    // 50 steps standing with the target walking, 30 standing with it standing, 20 moving.
    for i in 0..100 {
        let (v, tv) = match i {
            0..50 => (0.0, 1.0),
            50..80 => (0.0, 0.0),
            _ => (0.8, 1.0),
        };
        m.observe(&step(0.0, v, Some(person("target", 1.0, 0.0, tv)), vec![]));
    }
    assert!((m.stalled_s - 0.5).abs() < 1e-12, "{}", m.stalled_s);
    assert_eq!(m.end_rho_m, Some(1.0));
}

#[test]
fn time_to_collision_of_discs() {
    // Closing at 1 m/s from 2 m apart centre to centre, touching at 0.6 m: 1.4 s.
    let t = time_to_collision_s([0.0, 0.0], [1.0, 0.0], 0.35, [2.0, 0.0], [0.0, 0.0], 0.25);
    assert!((t - 1.4).abs() < 1e-12);
    // Passing 1 m to the side never touches; moving apart never does; overlapping is now.
    let side = time_to_collision_s([0.0, 0.0], [1.0, 0.0], 0.35, [2.0, 1.0], [0.0, 0.0], 0.25);
    assert_eq!(side, f64::INFINITY);
    let apart = time_to_collision_s([0.0, 0.0], [-1.0, 0.0], 0.35, [2.0, 0.0], [0.0, 0.0], 0.25);
    assert_eq!(apart, f64::INFINITY);
    assert_eq!(
        time_to_collision_s([0.0, 0.0], [0.0, 0.0], 0.35, [0.5, 0.0], [0.0, 0.0], 0.25),
        0.0
    );
    // Head on at 1 + 0.5 m/s from 3.6 m: (3.6 - 0.6) / 1.5 = 2 s.
    let head_on = time_to_collision_s([0.0, 0.0], [1.0, 0.0], 0.35, [3.6, 0.0], [-0.5, 0.0], 0.25);
    assert!((head_on - 2.0).abs() < 1e-12);
    // The episode keeps the smallest.
    let mut m = EpisodeMetrics::new();
    m.observe(&step(0.0, 1.0, None, vec![person("b", 2.0, 0.0, 0.0)]));
    m.observe(&step(0.0, 1.0, None, vec![person("b", 3.6, 0.0, -0.5)]));
    assert!((m.min_ttc_s - 1.4).abs() < 1e-12);
}

#[test]
fn intrusions_are_split_by_who_approached() {
    let mut m = EpisodeMetrics::new();
    // The robot drives at a standing bystander at the origin: it enters the personal zone
    // (1.2 m) and then the intimate one (0.45 m); both are the robot's.
    for x in [-2.0, -1.0, -0.4, -1.0, -2.0] {
        m.observe(&step(x, 1.0, None, vec![person("b", 0.0, 0.0, 0.0)]));
    }
    // A walker comes at the standing robot: into the personal zone, out, and in again.
    for bx in [3.0, 1.1, 2.0, 1.0] {
        m.observe(&step(0.0, 0.0, None, vec![person("w", bx, 0.0, -1.0)]));
    }
    assert_eq!(
        m.intrusions,
        Intrusions {
            intimate_robot: 1,
            intimate_person: 0,
            personal_robot: 1,
            personal_person: 2,
        }
    );
}

#[test]
fn near_misses_count_entries_into_the_band() {
    // Gaps (centre distance less 0.35 + 0.25 m) of 1.0, 0.4, 0.3, 0.1, 0.4, 0.6, 0.45 m: the
    // band [0.25, 0.5) is entered from above twice (0.1 is closer still, and coming back out
    // to 0.4 is the same encounter); four samples lie in it.
    let mut m = EpisodeMetrics::new();
    for gap in [1.0, 0.4, 0.3, 0.1, 0.4, 0.6, 0.45] {
        m.observe(&step(
            0.0,
            0.0,
            None,
            vec![person("b", 0.0, 0.6 + gap, 0.0)],
        ));
    }
    assert_eq!(m.near_misses, 2);
    assert!((m.near_miss_s - 4.0 * DT).abs() < 1e-12);
}

/// Metrics of a run with a target, `covered_s` long, with `person` contacts; its
/// `following.success` is what `Metrics::finish` gives such a run ending 2 m from the target
/// (no contact: success), which the suite's `success` column reports.
fn base(person_contacts: u64) -> Metrics {
    let mut b = Metrics::empty(&["target".to_string()], true, 1.0);
    b.covered_s = 10.0;
    b.target_zone_time.personal_s = 6.0;
    b.target_zone_time.social_s = 4.0;
    b.motion.path_m = 8.0;
    b.motion.heading_change_rad = 3.0;
    let f = b.following.as_mut().unwrap();
    f.target_heading_change_rad = 1.0;
    f.min_rho_m = 0.9;
    f.rho_error_rms_run_m = Some(0.2);
    f.success = person_contacts == 0;
    b.bystanders.closest_m = 0.7;
    b.collisions = vec![
        Collisions {
            with: "wall",
            count: 0,
            duration_s: 0.0,
        },
        Collisions {
            with: "box",
            count: 0,
            duration_s: 0.0,
        },
        Collisions {
            with: "obstacle",
            count: 0,
            duration_s: 0.0,
        },
        Collisions {
            with: "person",
            count: person_contacts,
            duration_s: 0.0,
        },
    ];
    b
}

fn value(cols: &[(&'static str, Option<f64>)], name: &str) -> Option<f64> {
    cols.iter().find(|(n, _)| *n == name).unwrap().1
}

#[test]
fn the_columns_combine_both_metrics() {
    let mut e = EpisodeMetrics::new();
    e.end_rho_m = Some(2.0);
    let cols = columns(&base(0), &e);
    assert_eq!(value(&cols, "success"), Some(1.0));
    assert_eq!(value(&cols, "timeout"), Some(0.0));
    assert_eq!(value(&cols, "personal_share"), Some(0.6));
    assert_eq!(value(&cols, "social_share"), Some(0.4));
    // (3 - 1) rad of turning beyond the target's over 8 m.
    assert_eq!(value(&cols, "path_irregularity_radpm"), Some(0.25));
    // The closest of the target (0.9 m) and the bystanders (0.7 m).
    assert_eq!(value(&cols, "min_person_distance_m"), Some(0.7));
    assert_eq!(value(&cols, "min_ttc_s"), None);
    assert_eq!(value(&cols, "rho_error_rms_m"), Some(0.2));
    // A person contact fails it; so does ending 3.6 m or more from the target.
    assert_eq!(value(&columns(&base(1), &e), "success"), Some(0.0));
    assert_eq!(
        value(&columns(&base(1), &e), "collisions_person"),
        Some(1.0)
    );
    // Ending 3.6 m or more from the target is a timeout, and no success (which
    // `Metrics::finish` decides: tests/sight.rs runs it).
    e.end_rho_m = Some(3.6);
    let mut lost_base = base(0);
    lost_base.following.as_mut().unwrap().success = false;
    let lost = columns(&lost_base, &e);
    assert_eq!(
        (value(&lost, "success"), value(&lost, "timeout")),
        (Some(0.0), Some(1.0))
    );
    // Without a target there is no success.
    let mut alone = base(0);
    alone.following = None;
    assert_eq!(value(&columns(&alone, &e), "success"), Some(0.0));
}
