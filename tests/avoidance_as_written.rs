//! The behavioural-dynamics avoidance (15)-(17) as written acts on the heading only, and the
//! position loop (12), with its lateral gain 1/d = 25, cancels what it does to the path: the
//! follower still drives into an obstacle on its way, and the avoidance only makes it spin.
//! (`docs/model.md`, "What the law as written does".) The test is the sensor, so that no
//! lidar clustering enters: it hands the controller the obstacle as an `ObstacleEstimate` at
//! every tick, and drives the model plant itself.

use proxemic::control::{Controller, Impedance, Observation, ObstacleEstimate, PersonObservation};
use proxemic::math::Pose2;
use proxemic::plant::ModelPlant;
use proxemic::world::{ImpedanceSpec, ModelSpec};

const OBSTACLE_X_M: f64 = 6.0;
const OBSTACLE_RADIUS_M: f64 = 0.3;

struct Outcome {
    /// Smallest distance from the centroid to the obstacle's surface, m (negative inside).
    min_clearance_m: f64,
    /// Largest turning rate, rad/s.
    max_w_radps: f64,
}

/// The person walks along y = 3 from x = 3 at 0.8 m/s; the robot starts settled 1 m behind.
/// The obstacle sits at x = 6, `offset_m` to the left of the line both walk on.
fn run(avoidance: bool, offset_m: f64) -> Outcome {
    let model = ModelSpec::default();
    let spec = ImpedanceSpec {
        avoidance,
        ..Default::default()
    };
    let mut ctl = Impedance::new(spec, model, 0.04);
    let mut plant = ModelPlant::new(Pose2::new(2.0, 3.0, 0.0), model, 0.04);
    let obstacle = ObstacleEstimate {
        center_in_world_m: [OBSTACLE_X_M, 3.0 + offset_m],
        radius_m: OBSTACLE_RADIUS_M,
    };
    // 240 Hz: fast enough for the law to be stable (see control_rate.rs).
    let period_s = 1.0 / 240.0;
    let substeps = 10;
    let mut out = Outcome {
        min_clearance_m: f64::INFINITY,
        max_w_radps: 0.0,
    };
    for k in 0..(12.0 / period_s) as usize {
        let t = k as f64 * period_s;
        let obs = Observation {
            time_s: t,
            period_s,
            robot: plant.state(),
            target: Some(PersonObservation {
                pose: Pose2::new(3.0 + 0.8 * t, 3.0, 0.0),
                velocity_in_world_mps: [0.8, 0.0],
                w_radps: 0.0,
                ..Default::default()
            }),
            obstacles: vec![obstacle],
        };
        let command = ctl.tick(&obs).command;
        for _ in 0..substeps {
            plant.step(command, period_s / substeps as f64);
            let s = plant.state();
            let c = obstacle.center_in_world_m;
            let clearance = (s.pose.x_m - c[0]).hypot(s.pose.y_m - c[1]) - OBSTACLE_RADIUS_M;
            out.min_clearance_m = out.min_clearance_m.min(clearance);
            out.max_w_radps = out.max_w_radps.max(s.w_radps.abs());
        }
    }
    out
}

#[test]
fn an_obstacle_dead_ahead_is_driven_through_with_or_without_avoidance() {
    // Dead ahead zeta = 0, where (15) asks for no turn at all; the robot's centroid passes
    // over the obstacle's centre (clearance -radius) either way.
    for avoidance in [false, true] {
        let o = run(avoidance, 0.0);
        println!(
            "avoidance {avoidance}: clearance {:.3} m",
            o.min_clearance_m
        );
        assert!(
            o.min_clearance_m < -OBSTACLE_RADIUS_M + 0.01,
            "avoidance {avoidance}: clearance {}",
            o.min_clearance_m
        );
    }
}

#[test]
fn an_obstacle_beside_the_path_is_still_hit_and_avoidance_only_makes_the_robot_spin() {
    // 0.2 m off the line the centroid passes 0.1 m inside the obstacle without avoidance.
    let off = run(false, 0.2);
    let on = run(true, 0.2);
    println!(
        "off: clearance {:.3} m, |w| {:.1}; on: clearance {:.3} m, |w| {:.1}",
        off.min_clearance_m, off.max_w_radps, on.min_clearance_m, on.max_w_radps
    );
    assert!((off.min_clearance_m + 0.1).abs() < 0.01);
    assert!(off.max_w_radps < 1e-6, "straight line, no turn");
    // With avoidance it still enters the obstacle (measured -0.064 m) and gains < 5 cm...
    assert!(on.min_clearance_m < 0.0, "clearance {}", on.min_clearance_m);
    assert!(on.min_clearance_m - off.min_clearance_m < 0.05);
    // ...while the heading it was told to change is turned back at 1/d gain: it spins
    // (measured 36.6 rad/s, about 6 turns per second).
    assert!(on.max_w_radps > 10.0, "|w| {}", on.max_w_radps);
}
