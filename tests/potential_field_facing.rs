//! The potential-field follower at its follow point: once the person stops, the field there is
//! a few mm/s in no particular direction, and a robot that turns along it turns its back on
//! the person (out of a forward camera's 120-degree view: follow-v2's behind scenarios lost
//! the person this way in every episode). With `face_person_below_mps` it turns to the person
//! instead while the field is that weak.

use proxemic::math::wrap_angle;
use proxemic::runner::{OnTick, Runner};
use proxemic::sim::Sim;
use proxemic::world::World;

/// The person walks 6 m east at 1 m/s and stops for 6 s; the robot starts 1.5 m behind.
fn world(face_person_below_mps: f64) -> World {
    let text = format!(
        r#"
name = "stop_in_front"
[run]
dt_s = 0.01
duration_s = 12.0
[arena]
walls = [
  {{ from = [0, 0], to = [20, 0] }}, {{ from = [20, 0], to = [20, 12] }},
  {{ from = [20, 12], to = [0, 12] }}, {{ from = [0, 12], to = [0, 0] }},
]
[[people]]
id = "target"
role = "target"
start = {{ x_m = 4.0, y_m = 6.0, theta_rad = 0.0 }}
route = [
  {{ walk_to = {{ to = [10.0, 6.0], speed_mps = 1.0 }} }},
  {{ stop = {{ duration_s = 6.0 }} }},
]
[robot]
start = {{ x_m = 2.5, y_m = 6.0, theta_rad = 0.0 }}
footprint = {{ disc = {{ radius_m = 0.35 }} }}
[controller]
kind = "potential_field"
[controller.potential_field]
desired_distance_m = 1.5
face_person_below_mps = {face_person_below_mps}
"#
    );
    World::from_source("stop_in_front.toml", &text).unwrap_or_else(|e| panic!("{e:?}"))
}

/// The largest |bearing of the person off the robot's heading| over the ticks after the
/// person stopped (t >= 6 s), rad.
fn worst_bearing_after_the_stop_rad(world: World) -> f64 {
    let mut sim = Sim::new(world);
    let target = sim.target_index().expect("a target");
    let mut worst = 0.0_f64;
    Runner::new(&mut sim)
        .run_to_end(
            &mut [&mut OnTick(|sim: &Sim| {
                if sim.time_s() < 6.0 {
                    return;
                }
                let r = sim.robot_state().pose;
                let p = sim.people()[target].motion.pose;
                let bearing = wrap_angle((p.y_m - r.y_m).atan2(p.x_m - r.x_m) - r.theta_rad);
                worst = worst.max(bearing.abs());
            })],
            None,
        )
        .unwrap();
    worst
}

#[test]
fn facing_the_person_below_a_field_speed_keeps_a_stopped_person_in_view() {
    let half_view_rad = 2.0944 / 2.0;
    // By default (0) the robot turns along the weak field, well past the camera's half-view.
    let along_field = worst_bearing_after_the_stop_rad(world(0.0));
    assert!(
        along_field > std::f64::consts::FRAC_PI_2,
        "the default turned only {along_field} rad from the person"
    );
    let facing = worst_bearing_after_the_stop_rad(world(0.1));
    assert!(
        facing < half_view_rad,
        "facing the person below 0.1 m/s still turned {facing} rad from them"
    );
}

#[test]
fn a_negative_face_person_speed_is_refused_at_its_place() {
    let text = std::fs::read_to_string("worlds/straight_follow.toml").unwrap()
        + "\n[controller.potential_field]\nface_person_below_mps = -0.1\n";
    let text = text.replace("kind = \"impedance\"", "kind = \"potential_field\"");
    let err = World::from_source("w.toml", &text).expect_err("a negative speed is refused");
    let report = format!("{err:?}");
    assert!(report.contains("face_person_below_mps"), "{report}");
}
