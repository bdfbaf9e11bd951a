//! Scripted people reach the end of each leg at the right time and place, as Rapier bodies;
//! they stand still when their route is done; the robot and people collide and it is counted.

mod common;

use common::*;
use proxemic::sim::Sim;
use std::f64::consts::PI;

const ROUTE: &str = r#"
[[people]]
id = "walker"
start = { x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }
route = [
  { walk_to = { to = [4.0, 0.0], speed_mps = 1.0 } },
  { stop = { duration_s = 2.0 } },
  { turn = { angle_rad = 1.5707963267948966, duration_s = 1.0 } },
  { step_back = { distance_m = 1.0, speed_mps = 0.5 } },
  { arc = { radius_m = 1.0, angle_rad = 1.5707963267948966, speed_mps = 1.0 } },
  { speed_change = { to_mps = 0.0, over_s = 2.0 } },
]
"#;

fn sim() -> Sim {
    let text = format!(
        "{ROUTE}\n[robot]\nstart = {{ x_m = 0.0, y_m = -5.0 }}\n[controller]\nkind = \"open_loop\"\nopen_loop = {{ v_mps = 0.0 }}\n[run]\nduration_s = 16.0\n"
    );
    Sim::new(world("people.toml", &text))
}

#[test]
fn scripted_people_reach_each_leg_end_on_time_and_in_place() {
    // Worked by hand from the route: (end time s, x m, y m, heading rad).
    let arc_end = 9.0 + PI / 2.0;
    let expected = [
        (4.0, 4.0, 0.0, 0.0),
        (6.0, 4.0, 0.0, 0.0),
        (7.0, 4.0, 0.0, PI / 2.0),
        (9.0, 4.0, -1.0, PI / 2.0),
        // Quarter circle to the left of radius 1 round (3, -1).
        (arc_end, 3.0, -1.0 + 1.0, PI),
        // Ramp from 1 m/s to 0 over 2 s covers 1 m along the heading pi.
        (arc_end + 2.0, 2.0, 0.0, PI),
    ];
    let mut sim = sim();
    let dt = sim.dt_s();
    let segments = sim.world().routes[0].segments().to_vec();
    assert_eq!(segments.len(), expected.len());
    for (seg, &(t_end, x, y, theta)) in segments.iter().zip(&expected) {
        assert!(
            (seg.end_s() - t_end).abs() < 1e-9,
            "leg {} ends at {}",
            seg.leg,
            seg.end_s()
        );
        // Step to the physics step nearest the leg end; in between the person moves at most
        // 1 m/s x dt/2, and f32 body positions round at ~1e-6 m.
        let target_step = (t_end / dt).round() as u64;
        let n = target_step - sim.step_index();
        steps(&mut sim, n);
        let body = sim.person_body_pose(0);
        let tol = 1.0 * dt / 2.0 + 1e-5;
        assert!(
            (body.x_m - x).abs() < tol && (body.y_m - y).abs() < tol,
            "leg {} ends at ({}, {}), expected ({x}, {y})",
            seg.leg,
            body.x_m,
            body.y_m
        );
        let heading_err = proxemic::math::wrap_angle(body.theta_rad - theta).abs();
        assert!(
            heading_err < (PI / 2.0) * dt / 2.0 + 1e-5,
            "leg {} heading {}",
            seg.leg,
            body.theta_rad
        );
    }
    // After the route: standing still where it ended.
    let end = sim.person_body_pose(0);
    steps(&mut sim, 240);
    let later = sim.person_body_pose(0);
    assert!(end.distance_to(&later) < 1e-9 && (end.theta_rad - later.theta_rad).abs() < 1e-9);
    assert_eq!(sim.people()[0].motion.speed_mps, 0.0);
}

#[test]
fn a_person_walking_into_the_robot_collides_and_it_is_counted() {
    let text = r#"
[[people]]
id = "walker"
start = { x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }
route = [ { walk_to = { to = [6.0, 0.0], speed_mps = 1.0 } } ]

[robot]
start = { x_m = 3.0, y_m = 0.0, theta_rad = 0.0 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }

[run]
duration_s = 5.0
"#;
    let mut sim = Sim::new(world("bump.toml", text));
    let mut pushed = 0.0f64;
    run_to_end(&mut sim, |s| {
        pushed = pushed.max(s.robot_state().pose.x_m - 3.0)
    });
    assert!(sim.contacts().count("person") >= 1);
    assert!(sim.contacts().duration_s("person") > 0.5);
    // A kinematic person is not stopped by the robot: the robot is shoved along (or aside).
    let r = sim.robot_state().pose;
    assert!(
        pushed > 0.5 || r.y_m.abs() > 0.3,
        "the robot was not moved: {r:?}"
    );
}

#[test]
fn a_keyboard_person_walks_with_the_input_and_stands_without_it() {
    let text = r#"
[[people]]
id = "kb"
start = { x_m = 1.0, y_m = 1.0, theta_rad = 0.0 }
motion = "keyboard"

[robot]
start = { x_m = -3.0, y_m = -3.0 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;
    let mut sim = Sim::new(world("kb.toml", text));
    steps(&mut sim, 240);
    assert_eq!(sim.person_body_pose(0).position(), [1.0, 1.0]);
    // Walk 1 m/s while turning at pi/2 rad/s for 1 s: a quarter circle of radius 2/pi.
    sim.set_keyboard_input(
        0,
        proxemic::sim::people::KeyboardInput {
            forward_mps: 1.0,
            turn_radps: PI / 2.0,
        },
    );
    steps(&mut sim, 240);
    let p = sim.person_body_pose(0);
    let r = 2.0 / PI;
    assert!(
        (p.x_m - (1.0 + r)).abs() < 1e-4 && (p.y_m - (1.0 + r)).abs() < 1e-4,
        "{p:?}"
    );
    assert!((p.theta_rad - PI / 2.0).abs() < 1e-4);
}

#[test]
fn a_keyboard_person_stops_at_a_wall_slides_along_it_and_does_not_enter_the_robot() {
    let text = r#"
[arena]
walls = [{ from = [3, -5], to = [3, 5] }]

[[people]]
id = "kb"
radius_m = 0.25
start = { x_m = 1.0, y_m = 0.0, theta_rad = 0.7853981633974483 }
motion = "keyboard"

[robot]
start = { x_m = -2.0, y_m = 0.0, theta_rad = 3.141592653589793 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;
    let mut sim = Sim::new(world("kb_wall.toml", text));
    // 45 degrees into the wall at 1.4 m/s for 4 s: about 4 m along each axis if nothing
    // stood in the way.
    walk_straight(&mut sim, 1.4, 4.0);
    let p = sim.person_body_pose(0);
    // At the wall, less the disc's radius and the controller's 1 mm skin, never beyond.
    assert!(p.x_m <= 3.0 - 0.25 + 1e-6, "through the wall: {p:?}");
    assert!(
        p.x_m > 3.0 - 0.25 - 0.01,
        "stopped short of the wall: {p:?}"
    );
    // Sliding: the along-wall part of the walk goes on (1.4 cos 45 = 0.99 m/s, for the
    // 2.6 s after reaching the wall), so it is far above where it met the wall (y = 1.75).
    assert!(p.y_m > 3.5, "did not slide along the wall: {p:?}");

    // Turned round towards the robot, standing 3 m away: it stops at the robot's side.
    let mut sim = Sim::new(world(
        "kb_robot.toml",
        &text.replace("0.7853981633974483", "3.141592653589793"),
    ));
    walk_straight(&mut sim, 1.0, 5.0);
    let p = sim.person_body_pose(0);
    let r = sim.robot_state().pose;
    let reach = 0.25 + sim.world().spec.robot.footprint.bounding_radius_m();
    let gap = (p.x_m - r.x_m).hypot(p.y_m - r.y_m);
    // The default footprint is a 0.3 m disc: the two discs touch, less the 1 mm skin and a
    // few mm the robot (dynamic, pushed by nothing) may have been nudged.
    assert!(p.x_m > r.x_m, "walked through the robot: {p:?} vs {r:?}");
    assert!(
        (gap - reach).abs() < 0.01,
        "not at the robot's side: gap {gap} m, discs touch at {reach} m"
    );
}

/// Holds the keys that walk keyboard person 0 straight on at `speed_mps` for `t_s` (240 Hz).
fn walk_straight(sim: &mut Sim, speed_mps: f64, t_s: f64) {
    sim.set_keyboard_input(
        0,
        proxemic::sim::people::KeyboardInput {
            forward_mps: speed_mps,
            turn_radps: 0.0,
        },
    );
    steps(sim, (t_s * 240.0).round() as u64);
}
