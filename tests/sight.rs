//! The line-of-sight tracker (issue 26): a person is unseen exactly while the tangent lines
//! of what stands between them and the sensor say so (to one tracker sample), and with
//! `association = "nearest"` a crossing bystander can become the track.

mod common;

use proxemic::control::ImpedanceSpec;
use proxemic::metrics::{Metrics, Perception};
use proxemic::sim::Sim;
use proxemic::world::{Association, ControllerKind, World};

/// The tracker's rate in these worlds, Hz: the tolerance is one sample.
const RATE_HZ: f64 = 20.0;

/// A world with a robot standing at the origin facing +x, a line-of-sight tracker at
/// `RATE_HZ`, `arena` and `people` TOML, and `tracker` extra tracker lines.
fn world(arena: &str, people: &str, tracker: &str, duration_s: f64) -> World {
    let text = format!(
        r#"
[run]
duration_s = {duration_s}
seed = 3

[arena]
{arena}

{people}

[sensing.tracker]
line_of_sight = true
rate_hz = {RATE_HZ}
{tracker}

[sensing.lidar]
enabled = false

[robot]
start = {{ x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }}
footprint = {{ disc = {{ radius_m = 0.3 }} }}

[controller]
kind = "open_loop"
open_loop = {{ v_mps = 0.0 }}
"#
    );
    World::from_source("sight.toml", &text).unwrap_or_else(|e| panic!("{e}"))
}

/// The target walking along x = 6 from y = -3 to y = 3 at 1 m/s (radius 0.25).
const WALKER: &str = r#"
[[people]]
id = "target"
role = "target"
radius_m = 0.25
start = { x_m = 6.0, y_m = -3.0, theta_rad = 1.5707963 }
route = [{ walk_to = { to = [6.0, 3.0], speed_mps = 1.0 } }]
"#;

/// The sample times (s) at which the tracker missed the target, as it ran.
fn misses(world: World) -> Vec<f64> {
    let mut sim = Sim::new(world);
    let mut out = Vec::new();
    while !sim.finished() {
        sim.tick_if_due();
        sim.advance();
        // Without latency, the step on the sample grid shows that sample.
        let t = sim.time_s();
        let on_grid = ((t * RATE_HZ).round() - t * RATE_HZ).abs() < 1e-6;
        if on_grid && !sim.sight().expect("a line-of-sight tracker").visible {
            out.push(t);
        }
    }
    out
}

/// The times within [0, t_end] where `hidden(t)` holds, as one interval found by scanning
/// at 0.1 ms (the geometry's own precision is far finer than a sample).
fn hidden_interval(t_end: f64, hidden: impl Fn(f64) -> bool) -> (f64, f64) {
    let ts: Vec<f64> = (0..=(t_end * 1e4) as u64)
        .map(|k| k as f64 * 1e-4)
        .filter(|&t| hidden(t))
        .collect();
    (ts[0], ts[ts.len() - 1])
}

/// The share of `[b - h, b + h]` hidden by `[lo, hi]`.
fn hidden_share(b: f64, h: f64, lo: f64, hi: f64) -> f64 {
    ((b + h).min(hi) - (b - h).max(lo)).max(0.0) / (2.0 * h)
}

fn assert_unseen_within_one_sample(got: &[f64], want: (f64, f64), what: &str) {
    let sample = 1.0 / RATE_HZ;
    assert!(
        !got.is_empty(),
        "{what}: never unseen, the tangents say {want:?}"
    );
    let (first, last) = (got[0], got[got.len() - 1]);
    assert!(
        (first - want.0).abs() <= sample + 1e-9 && (last - want.1).abs() <= sample + 1e-9,
        "{what}: unseen from {first} to {last} s, the tangents say {want:?}"
    );
    // One interval: every sample between the ends is a miss.
    let n = ((last - first) * RATE_HZ).round() as usize + 1;
    assert_eq!(
        got.len(),
        n,
        "{what}: unseen in more than one interval: {got:?}"
    );
}

#[test]
fn a_person_behind_a_pillar_is_unseen_as_its_tangents_say() {
    let pillar_half = (0.5f64 / 3.0).asin();
    for min_fraction in [0.0, 0.5, 1.0] {
        let w = world(
            "obstacles = [{ center = [3, 0], radius_m = 0.5 }]",
            WALKER,
            &format!("min_visible_fraction = {min_fraction}"),
            6.0,
        );
        let hidden = |t: f64| {
            let y = -3.0 + t;
            let (b, h) = (y.atan2(6.0), (0.25 / 6.0f64.hypot(y)).asin());
            let share = hidden_share(b, h, -pillar_half, pillar_half);
            let visible = 1.0 - share;
            !(visible > 0.0 && visible >= min_fraction)
        };
        let want = hidden_interval(6.0, hidden);
        assert_unseen_within_one_sample(&misses(w), want, &format!("fraction {min_fraction}"));
    }
}

#[test]
fn a_person_walking_past_a_wall_corner_is_unseen_as_its_tangent_says() {
    // A wall from (3, 0) up: the person disappears behind its end as they walk up.
    for min_fraction in [0.0, 0.5, 1.0] {
        let w = world(
            "walls = [{ from = [3, 0], to = [3, 8] }]",
            WALKER,
            &format!("min_visible_fraction = {min_fraction}"),
            6.0,
        );
        let hidden = |t: f64| {
            let y = -3.0 + t;
            let (b, h) = (y.atan2(6.0), (0.25 / 6.0f64.hypot(y)).asin());
            let visible = 1.0 - hidden_share(b, h, 0.0, 8.0f64.atan2(3.0));
            !(visible > 0.0 && visible >= min_fraction)
        };
        let want = hidden_interval(6.0, hidden);
        assert_unseen_within_one_sample(&misses(w), want, &format!("fraction {min_fraction}"));
    }
}

#[test]
fn a_crossing_person_hides_the_target_as_their_tangents_say() {
    let people = r#"
[[people]]
id = "target"
role = "target"
radius_m = 0.25
start = { x_m = 6.0, y_m = 0.0, theta_rad = 0.0 }

[[people]]
id = "crosser"
radius_m = 0.3
start = { x_m = 3.0, y_m = -2.0, theta_rad = 1.5707963 }
route = [{ walk_to = { to = [3.0, 2.0], speed_mps = 1.0 } }]
"#;
    let w = world("", people, "min_visible_fraction = 0.5", 4.0);
    let hidden = |t: f64| {
        let y = -2.0 + t;
        let (b, h) = (y.atan2(3.0), (0.3 / 3.0f64.hypot(y)).asin());
        let th = (0.25f64 / 6.0).asin();
        1.0 - hidden_share(0.0, th, b - h, b + h) < 0.5
    };
    let want = hidden_interval(4.0, hidden);
    assert_unseen_within_one_sample(&misses(w), want, "crossing");
}

/// The target walks up along x = 6 while a bystander walks down along x = 5 and hides them.
const CROSSING: &str = r#"
[[people]]
id = "target"
role = "target"
radius_m = 0.25
start = { x_m = 6.0, y_m = -2.0, theta_rad = 1.5707963 }
route = [{ walk_to = { to = [6.0, 2.0], speed_mps = 1.0 } }]

[[people]]
id = "other"
radius_m = 0.3
start = { x_m = 5.0, y_m = 2.0, theta_rad = -1.5707963 }
route = [{ walk_to = { to = [5.0, -2.0], speed_mps = 1.0 } }]
"#;

/// Who the tracker tracked at each sample, by person id.
fn tracked(world: World) -> Vec<String> {
    let mut sim = Sim::new(world);
    let mut out = Vec::new();
    while !sim.finished() {
        sim.tick_if_due();
        sim.advance();
        let s = sim.sight().unwrap();
        if let Some(k) = s.tracked_id {
            out.push(sim.person_id_of_key(k).unwrap().to_string());
        }
    }
    out
}

#[test]
fn nearest_association_follows_the_crossing_bystander_and_identity_does_not() {
    let nearest = tracked(world(
        "",
        CROSSING,
        "association = \"nearest\"\ngate_m = 1.5",
        4.0,
    ));
    assert_eq!(nearest[0], "target");
    assert!(
        nearest.iter().any(|id| id == "other"),
        "nearest never took the bystander"
    );
    assert_eq!(
        nearest.last().unwrap(),
        "other",
        "and keeps them once the target is hidden"
    );
    let identity = tracked(world("", CROSSING, "association = \"identity\"", 4.0));
    assert!(identity.iter().all(|id| id == "target"), "{identity:?}");
}

#[test]
fn the_observation_carries_the_prediction_while_unseen() {
    let w = world(
        "obstacles = [{ center = [3, 0], radius_m = 0.5 }]",
        WALKER,
        "",
        3.0,
    );
    let mut sim = Sim::new(w);
    let mut checked = 0;
    while !sim.finished() {
        sim.tick_if_due();
        sim.advance();
        let Some(obs) = sim.observe().target else {
            panic!("the target is seen at t = 0");
        };
        let truth = sim.people()[0].motion.pose;
        if !obs.visible {
            // Constant velocity (1 m/s along +y) from the last sample: the prediction is
            // where the person is, and its age grows from the last sample on.
            assert!(
                (obs.pose.y_m - truth.y_m).abs() < 1e-6,
                "{obs:?} vs {truth:?}"
            );
            assert!((obs.age_s - (sim.time_s() - obs.seen_at_s)).abs() < 1e-12);
            assert!(obs.age_s > 0.0);
            checked += 1;
        } else {
            assert_eq!(obs.age_s, 0.0);
            assert!(sim.time_s() - obs.seen_at_s < 1.0 / RATE_HZ + 1e-9);
        }
        assert_eq!(obs.tracked_id, Some(0));
    }
    assert!(
        checked > 10,
        "the pillar hid the person for only {checked} steps"
    );
}

#[test]
fn no_detection_chance_means_no_observation() {
    let w = world("", WALKER, "detection_probability = 0.0", 1.0);
    let mut sim = Sim::new(w);
    while !sim.finished() {
        sim.tick_if_due();
        sim.advance();
        assert!(sim.observe().target.is_none());
    }
}

/// The shipped world `name`, run to its end: its metrics and the robot's final x, m.
fn shipped(name: &str, edit: impl FnOnce(&mut World)) -> (Metrics, f64) {
    let mut w = World::load(format!("worlds/{name}.toml")).unwrap();
    edit(&mut w);
    let rho_d = w.spec.controller.rho_d_m();
    let mut sim = Sim::new(w);
    let m = common::run_with_metrics(&mut sim, rho_d);
    (m, sim.robot_state().pose.x_m)
}

fn perception(m: &Metrics) -> &Perception {
    m.perception.as_ref().expect("a perception block")
}

#[test]
fn the_improved_follower_finds_the_person_round_the_corner_and_the_papers_stops_short() {
    let (plus, _) = shipped("corner_follow", |_| {});
    let p = perception(&plus);
    assert!(p.losses >= 1, "the corner never hid the target: {p:?}");
    assert!(p.reacquire_mean_s.is_some() && !p.lost_at_end, "{p:?}");
    let f = plus.following.as_ref().unwrap();
    assert!(f.success, "{f:?}");

    // The paper's follower (at the same speed limit) follows the prediction for a second,
    // then stops. It stops in the first leg (x < 9.2 m), from where the inner wall x = 9.2
    // hides all of the second leg but its first metre: the person, by then far up it, is
    // never seen again.
    let (paper, x_end) = shipped("corner_follow", |w| {
        let c = &mut w.spec.controller;
        c.kind = ControllerKind::Impedance;
        c.impedance_plus = None;
        c.impedance = Some(ImpedanceSpec {
            max_speed_mps: Some(0.9),
            max_turn_rate_radps: Some(5.0),
            ..Default::default()
        });
    });
    let p = perception(&paper);
    assert!(p.losses >= 1 && p.lost_at_end, "{p:?}");
    assert_eq!(p.reacquire_mean_s, None, "{p:?}");
    assert!(
        x_end < 9.2,
        "the paper's follower reached the second leg: x = {x_end}"
    );
    assert!(!paper.following.as_ref().unwrap().success);
}

#[test]
fn crossers_are_taken_for_the_target_only_by_nearest_association() {
    let (nearest, _) = shipped("crowd_occlusion", |_| {});
    let p = perception(&nearest);
    assert!(p.wrong_person_s > 0.0, "{p:?}");
    let (identity, _) = shipped("crowd_occlusion", |w| {
        w.spec.sensing.tracker.association = Association::Identity;
    });
    let p = perception(&identity);
    assert_eq!(p.wrong_person_s, 0.0, "{p:?}");
    assert!(p.losses >= 1, "no crosser hid the target: {p:?}");
}

#[test]
fn the_pillar_hides_the_person_for_a_while_and_the_improved_follower_finds_them() {
    let (m, _) = shipped("pillar_pass", |_| {});
    let p = perception(&m);
    assert!(p.losses >= 1 && p.longest_loss_s > 0.5, "{p:?}");
    assert!(p.reacquire_mean_s.is_some() && !p.lost_at_end, "{p:?}");
    assert!(
        p.visible_fraction > 0.5 && p.visible_fraction < 1.0,
        "{p:?}"
    );
}
