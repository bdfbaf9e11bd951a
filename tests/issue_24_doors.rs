//! Issue 24: doors that let people through. A lone walker stopped for good before a 1.2 m door
//! in a 0.2 m slab wall (every segment of the slab's outline pushed), the shipped doorway
//! jammed, and 150 walkers clogged a 1.0 m exit. These tests hold the door rule of
//! docs/crowd.md ("Doors"), the doorway's drain and the bottleneck's flow.

mod common;

use common::*;
use proxemic::bench::crowd_validation as cv;
use proxemic::runner::Runner;
use proxemic::sim::Sim;
use proxemic::sim::crowd::door_pass_speed_mps;
use proxemic::world::{SocialForceSpec, WallLaw};

/// A lone walker of `radius_m` at preferred speed `v0_mps` (no spread) heading through a door
/// `width_m` wide centred at y = 5 m in a wall at x = 10 m of `thickness_m`, via the door's
/// centre and a point 1 m beyond it, as issue 24 wrote it. `model` holds the extra fields
/// of `[crowd] model`. Returns whether it got 1 m past the wall within 30 s, and where it was
/// when it did or at the end.
fn lone_walker(width_m: f64, thickness_m: f64, v0_mps: f64, model: &str) -> (bool, f64) {
    let (lo, hi) = (5.0 - width_m / 2.0, 5.0 + width_m / 2.0);
    let text = format!(
        r#"
[run]
duration_s = 30.0
seed = 1

[arena]
walls = [
  {{ from = [10, 0], to = [10, {lo}], thickness_m = {thickness_m} }},
  {{ from = [10, {hi}], to = [10, 10], thickness_m = {thickness_m} }},
]

[crowd]
model = {{ desired_speed_mps = {v0_mps}, desired_speed_sd_mps = 0.0 {model} }}

[[crowd.groups]]
id = "w"
count = 1
region = {{ min = [4.9, 4.9], max = [5.1, 5.1] }}
via = [ [10.0, 5.0], [11.0, 5.0] ]
goal_region = {{ min = [14.0, 4.0], max = [15.0, 6.0] }}

[robot]
start = {{ x_m = -100.0, y_m = -100.0 }}
footprint = {{ disc = {{ radius_m = 0.3 }} }}

[controller]
kind = "open_loop"
open_loop = {{ v_mps = 0.0 }}
"#
    );
    let mut runner = Runner::new(Sim::new(world("lone_door.toml", &text)));
    let past_m = 11.0 + thickness_m / 2.0;
    while runner.step(&mut []).unwrap() {
        let x = runner.sim().crowd()[0].motion.pose.x_m;
        if x > past_m {
            return (true, x);
        }
    }
    (false, runner.sim().crowd()[0].motion.pose.x_m)
}

/// The speeds issue 24 asks a lone walker to pass a door at, m/s.
const SPEEDS_MPS: [f64; 6] = [0.8, 1.0, 1.2, 1.34, 1.4, 1.6];

#[test]
fn a_lone_walker_passes_1_0_and_1_2_m_doors_in_slab_and_thin_walls_from_0_8_to_1_6_mps() {
    // Under the body-surface wall law: the door rule lets everyone from 0.8 m/s through both.
    let params = SocialForceSpec {
        wall_law: WallLaw::BodySurface,
        ..SocialForceSpec::default()
    };
    for width_m in [1.0, 1.2] {
        assert!(door_pass_speed_mps(&params, width_m, 0.25) < SPEEDS_MPS[0]);
        for thickness_m in [0.0, 0.2] {
            for v0 in SPEEDS_MPS {
                let (passed, x) =
                    lone_walker(width_m, thickness_m, v0, r#", wall_law = "body_surface""#);
                assert!(
                    passed,
                    "at {v0} m/s a {width_m} m door in a {thickness_m} m wall held the walker \
                     at x = {x:.3} m"
                );
            }
        }
    }
}

#[test]
fn the_door_rule_says_who_passes_under_hm1995s_wall_law() {
    // HM1995's law as written (50 m/s^2 at a wall, R = 0.2 m, from the centre): the rule puts
    // the 1.0 m door at 1.39 m/s and the 1.2 m door at 0.79 m/s. Walkers clear of the rule's
    // speed by 5% either way pass or stay, in slab walls and thin walls alike; within 5% the
    // momentum a walker brings decides (the rule is for a walker held at rest).
    let params = SocialForceSpec::default();
    for width_m in [1.0, 1.2] {
        let rule = door_pass_speed_mps(&params, width_m, 0.25);
        for thickness_m in [0.0, 0.2] {
            for v0 in SPEEDS_MPS {
                if (v0 / rule - 1.0).abs() < 0.05 {
                    continue;
                }
                let (passed, x) = lone_walker(width_m, thickness_m, v0, "");
                assert_eq!(
                    passed,
                    v0 > rule,
                    "at {v0} m/s, {width_m} m door (rule {rule:.3} m/s), {thickness_m} m \
                     wall: x = {x:.3} m"
                );
            }
        }
    }
}

#[test]
fn the_shipped_doorway_drains_within_its_duration() {
    let spec = shipped_spec("doorway");
    let duration_s = spec.run.duration_s;
    let door_x_m = 12.0 + 0.1;
    let mut sim = Sim::new(world_from_spec(&spec));
    let group = spec.crowd.groups[0].count as usize;
    let mut through = std::collections::BTreeSet::new();
    run_to_end(&mut sim, |s| {
        for p in s.crowd() {
            if p.motion.pose.x_m > door_x_m {
                through.insert(p.id.clone());
            }
        }
    });
    let left: Vec<String> = sim
        .crowd()
        .iter()
        .filter(|p| p.motion.pose.x_m <= door_x_m)
        .map(|p| {
            format!(
                "{} at ({:.2}, {:.2})",
                p.id, p.motion.pose.x_m, p.motion.pose.y_m
            )
        })
        .collect();
    assert!(
        through.len() == group && left.is_empty(),
        "after {duration_s} s, {} of {group} are through; still before the door: {left:?}",
        through.len()
    );
}

#[test]
fn a_room_of_150_drains_through_1_0_and_1_2_m_exits_under_the_body_surface_wall_law() {
    // Everyone leaves within the run (200 s, enough for the lowest empirical flow through a
    // 0.8 m exit). The specific flow is above the empirical range (docs/crowd.md, "Where each
    // model fails"), so it is measured by `bench crowd-validation`, not held here.
    for width_m in [1.0, 1.2] {
        let r = cv::run_bottleneck_with(
            r#"{ wall_law = "body_surface" }"#,
            width_m,
            cv::EXIT_WALL_M,
            1,
        )
        .unwrap();
        assert_eq!(r.passed, r.walkers, "{width_m} m exit: {r:?}");
    }
}
