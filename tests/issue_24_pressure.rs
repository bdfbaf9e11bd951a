//! Issue 24: walkers pressed into each other. A crowd member with a Rapier body (near a robot,
//! or a named person) never felt the free walkers, so it walked through one pinned against a
//! wall; these tests hold the contact tolerance of docs/crowd.md ("Contacts") at that
//! boundary and in a pressed crowd across it.

mod common;

use common::*;
use proxemic::bench::crowd_validation as cv;
use proxemic::runner::Runner;
use proxemic::sim::Sim;

/// The most two walkers' discs overlap in `sim`'s people and crowd, m.
fn worst_overlap_m(sim: &Sim) -> f64 {
    let all: Vec<_> = sim.people().iter().chain(sim.crowd()).collect();
    let mut worst = 0.0f64;
    for (i, p) in all.iter().enumerate() {
        for o in &all[i + 1..] {
            let gap = p.motion.pose.distance_to(&o.motion.pose) - p.radius_m - o.radius_m;
            worst = worst.max(-gap);
        }
    }
    worst
}

/// The contact tolerance of docs/crowd.md: how far two walkers close in one step, each at
/// the speed cap (1.3 times the preferred speed) of the fastest preferred speed drawn
/// (1.5 times the mean), m. A contact is resolved by the end of the step after the one in
/// which it is made, so no pair is deeper than one step's closing.
fn contact_tolerance_m(dt_s: f64, mean_speed_mps: f64) -> f64 {
    2.0 * 1.3 * 1.5 * mean_speed_mps * dt_s
}

#[test]
fn a_rapier_bodied_walker_does_not_walk_through_a_free_one_pinned_against_a_wall() {
    // A free walker (the robot is 100 m away) is sent into a thin wall at x = 5 m and stays
    // pinned there; a named crowd-driven person (always a Rapier body) walks into it from
    // behind, towards a point beyond the wall, for 10 s.
    let text = r#"
[run]
duration_s = 10.0
seed = 3

[arena]
walls = [ { from = [5, -5], to = [5, 5] } ]

[[people]]
id = "pusher"
start = { x_m = 2.0, y_m = 0.0 }
motion = "crowd"
desired_speed_mps = 1.34
route = [ { walk_to = { to = [8.0, 0.0] } } ]

[crowd]
model = { desired_speed_sd_mps = 0.0 }

[[crowd.groups]]
id = "pinned"
count = 1
region = { min = [4.0, -0.3], max = [4.7, 0.3] }
goal_region = { min = [7.9, -0.01], max = [8.0, 0.01] }

[robot]
start = { x_m = -100.0, y_m = -100.0 }
footprint = { disc = { radius_m = 0.3 } }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;
    let mut sim = Sim::new(world("pinned.toml", text));
    let dt = sim.world().spec.run.dt_s;
    let tolerance = contact_tolerance_m(dt, 1.34);
    let mut runner = Runner::new(&mut sim);
    let (mut worst, mut pusher_x) = (0.0f64, f64::MIN);
    while runner.step(&mut []).unwrap() {
        let s = runner.sim();
        worst = worst.max(worst_overlap_m(s));
        pusher_x = pusher_x.max(s.people()[0].motion.pose.x_m);
        let pinned = &s.crowd()[0];
        assert!(
            pinned.motion.pose.x_m <= 5.0 - pinned.radius_m + 1e-9,
            "the pinned walker is in the wall at {:?}",
            pinned.motion.pose
        );
    }
    assert!(
        worst <= tolerance,
        "the pusher is {worst:.4} m into the pinned walker (tolerance {tolerance:.4} m); \
         it reached x = {pusher_x:.3} m"
    );
}

#[test]
fn a_pressed_crowd_across_the_rapier_boundary_keeps_within_the_contact_tolerance() {
    // The validation's 150-walker room, pressing into a 1.0 m exit, with a robot standing
    // 7 m past the exit: walkers within its hand-off distance have Rapier bodies, the others
    // walk free, and the boundary runs through the pressed crowd. 60 s covers the press.
    let text = cv::bottleneck_world_with("{}", 1.0, cv::EXIT_WALL_M, 1)
        .replace(
            "start = { x_m = -100.0, y_m = -100.0 }",
            "start = { x_m = 17.0, y_m = 5.0 }",
        )
        .replace(
            &format!("duration_s = {}", cv::ROOM_DURATION_S),
            "duration_s = 60.0",
        );
    let mut sim = Sim::new(world("pressed.toml", &text));
    let dt = sim.world().spec.run.dt_s;
    let tolerance = contact_tolerance_m(dt, 1.34);
    let mut worst = 0.0f64;
    run_to_end(&mut sim, |s| worst = worst.max(worst_overlap_m(s)));
    assert!(
        worst <= tolerance,
        "walkers overlap by {worst:.4} m, beyond the contact tolerance {tolerance:.4} m"
    );
}
