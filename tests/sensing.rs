//! Sensing: the lidar finds obstacles and bystanders (not the target) where they are; the
//! tracker reports the target as configured, with velocities from its own samples.

mod common;

use common::*;
use proxemic::sim::Sim;
use proxemic::world::World;

#[test]
fn the_lidar_finds_each_obstacle_in_range_where_it_is() {
    let mut w = World::load("worlds/s_curve.toml").unwrap();
    // Put the robot among the obstacles.
    w.spec.robot.start = proxemic::math::Pose2::new(10.0, 6.5, 0.0);
    let sim = Sim::new(w);
    let obs = sim.observe().obstacles;
    let truth = &sim.world().spec.arena.obstacles;
    for o in truth {
        let range = (o.center[0] - 10.0).hypot(o.center[1] - 6.5);
        if range > 7.5 {
            continue;
        }
        // Noise-free hits lie exactly on the circle, so the fit is exact but for f32 ray
        // casting (~1e-5 m); 2 cm leaves room for a fit from only a few hits.
        let best = obs
            .iter()
            .map(|e| {
                let d = (e.center_in_world_m[0] - o.center[0])
                    .hypot(e.center_in_world_m[1] - o.center[1]);
                (d, e.radius_m)
            })
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("something seen");
        assert!(
            best.0 < 0.02,
            "obstacle at {:?} found {} m off",
            o.center,
            best.0
        );
        assert!(
            (best.1 - o.radius_m).abs() < 0.02,
            "radius {} vs {}",
            best.1,
            o.radius_m
        );
    }
    // The walls show up as points (radius 0), not as huge circles.
    assert!(obs.iter().any(|e| e.radius_m == 0.0));
    assert!(obs.iter().all(|e| e.radius_m <= 0.6));
}

#[test]
fn the_lidar_sees_bystanders_but_not_the_target() {
    let text = r#"
[[people]]
id = "target"
role = "target"
start = { x_m = 3.0, y_m = 0.0 }

[[people]]
id = "other"
start = { x_m = 0.0, y_m = 3.0 }

[robot]
start = { x_m = 0.0, y_m = 0.0 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;
    let sim = Sim::new(world("see.toml", text));
    let obs = sim.observe().obstacles;
    let near = |x: f64, y: f64| {
        obs.iter()
            .any(|e| (e.center_in_world_m[0] - x).hypot(e.center_in_world_m[1] - y) < 0.05)
    };
    assert!(near(0.0, 3.0), "the bystander is missing: {obs:?}");
    assert!(!near(3.0, 0.0), "the target was reported as an obstacle");
    assert_eq!(obs.len(), 1);
}

#[test]
fn an_exact_tracker_reports_the_pose_and_a_finite_difference_velocity() {
    let mut sim = Sim::new(World::load("worlds/straight.toml").unwrap());
    steps(&mut sim, 480);
    sim.tick_if_due();
    let obs = sim.observe().target.unwrap();
    let truth = sim.people()[0].motion;
    assert!(obs.pose.distance_to(&truth.pose) < 1e-12);
    // Walking straight at 0.8 m/s, a one-step difference is exact up to rounding.
    assert!((obs.velocity_in_world_mps[0] - 0.8).abs() < 1e-9);
    assert!(obs.velocity_in_world_mps[1].abs() < 1e-9);
}

#[test]
fn a_noisy_late_tracker_is_repeatable_per_seed() {
    let sample = |seed: u64| {
        let mut w = World::load("worlds/straight.toml").unwrap();
        w.spec.run.seed = seed;
        w.spec.sensing.tracker.rate_hz = Some(20.0);
        w.spec.sensing.tracker.latency_s = 0.1;
        w.spec.sensing.tracker.position_noise_m = 0.02;
        let mut sim = Sim::new(w);
        let mut xs = Vec::new();
        // Nothing arrives during the first 0.1 s of latency.
        run_to_end(&mut sim, |s| {
            if let Some(t) = s.observe().target {
                xs.push(t.pose.x_m)
            } else {
                assert!(s.time_s() < 0.1 + 1e-9, "no sample at {}", s.time_s());
            }
        });
        (xs, sim.people()[0].motion.pose.x_m)
    };
    let (a, truth_end) = sample(1);
    let (b, _) = sample(1);
    let (c, _) = sample(2);
    assert_eq!(a, b);
    assert_ne!(a, c);
    // Late by 0.1 s to 0.15 s at 0.8 m/s, plus noise: behind the truth by about 0.08-0.12 m.
    let lag = truth_end - a.last().unwrap();
    assert!(lag > 0.08 - 0.1 && lag < 0.12 + 0.1, "lag {lag}");
}

#[test]
fn a_lidar_with_a_rate_holds_its_last_scan_between_scans() {
    let mut w = World::load("worlds/s_curve.toml").unwrap();
    w.spec.sensing.lidar.rate_hz = Some(10.0);
    w.spec.robot.start = proxemic::math::Pose2::new(6.0, 4.0, 0.0);
    let mut sim = Sim::new(w);
    // Ticks at 50 Hz, scans at 10 Hz: five ticks share a scan while the robot moves.
    let mut seen = Vec::new();
    for _ in 0..(0.5 / sim.dt_s()).round() as usize {
        if sim.tick_if_due() {
            seen.push((sim.time_s(), sim.observe().obstacles));
        }
        sim.advance();
    }
    let distinct = seen.windows(2).filter(|w| w[0].1 != w[1].1).count();
    assert_eq!(seen.len(), 25);
    assert!((4..=5).contains(&distinct), "{distinct} changes in 0.5 s");
    assert!(seen[0].1 == seen[1].1 && seen[0].1 == seen[4].1);
}
