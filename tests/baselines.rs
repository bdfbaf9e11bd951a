//! The baseline followers (PID, potential field) follow a person walking a straight line on
//! both plants, from several start poses, without entering the intimate zone or touching
//! anyone. The potential field, which aims at a point behind the person, settles there (the
//! metrics' 0.05 m / 0.05 rad band held for 2 s). A distance-and-bearing PID has no notion of
//! "behind": from an offset start it closes the lateral gap only along a pursuit curve, so it
//! is only required to end near rho_d and nearly aligned.

mod common;

use proxemic::math::Pose2;
use proxemic::metrics::Metrics;
use proxemic::sim::{Sim, relative_state};
use proxemic::world::{ControllerKind, PlantKind, World};

fn follow(kind: ControllerKind, plant: PlantKind, start: Pose2) -> (Metrics, (f64, f64, f64)) {
    let mut w = World::load("worlds/straight.toml").unwrap();
    w.spec.controller.kind = kind;
    w.spec.plant = plant;
    w.spec.robot.start = start;
    let mut sim = Sim::new(w);
    let m = common::run_with_metrics(&mut sim, 1.0);
    let end = relative_state(&sim.robot_state().pose, &sim.people()[0].motion.pose);
    (m, end)
}

#[test]
fn baselines_follow_a_person_walking_straight() {
    let starts = [
        Pose2::new(1.5, 3.0, 0.0),
        Pose2::new(1.0, 4.2, -0.6),
        Pose2::new(0.8, 2.0, 0.8),
    ];
    for kind in [ControllerKind::Pid, ControllerKind::PotentialField] {
        for plant in [PlantKind::Model, PlantKind::Physics] {
            for start in starts {
                let (m, (rho, _, beta)) = follow(kind, plant, start);
                let f = m.following.as_ref().unwrap();
                let label = format!("{kind:?} on {plant:?} from {start:?}: {f:?}");
                assert_eq!(f.intimate_zone_entries, 0, "{label}");
                assert_eq!(
                    m.collisions.iter().map(|c| c.count).sum::<u64>(),
                    0,
                    "{label}"
                );
                match kind {
                    ControllerKind::PotentialField => {
                        assert!(f.settling_time_s.is_some() && f.settled_at_end, "{label}")
                    }
                    _ => assert!(
                        (rho - 1.0).abs() < 0.1 && beta.abs() < 0.2,
                        "{label}: rho {rho}, beta {beta}"
                    ),
                }
            }
        }
    }
}
