use super::*;
use crate::control::{PersonObservation, RobotState};
use crate::math::Pose2;

#[test]
fn an_obstacle_ahead_pushes_back_and_to_the_side() {
    let spec = ImpedancePlusSpec::default();
    let ob = ObstacleEstimate {
        center_in_world_m: [1.0, 0.0],
        radius_m: 0.3,
    };
    // Dead ahead: back (-x) and, by the fixed choice, left (+y).
    let f = obstacle_force_in_world_n([0.0, 0.0], [1.0, 0.0], &ob, &spec);
    assert!(f[0] < 0.0 && f[1] > 0.0, "{f:?}");
    // The point 0.1 m right of the line, so the obstacle is ahead on its left: pushed
    // right; and the mirror image.
    let f = obstacle_force_in_world_n([0.0, -0.1], [1.0, 0.0], &ob, &spec);
    assert!(f[1] < 0.0, "{f:?}");
    let f = obstacle_force_in_world_n([0.0, 0.1], [1.0, 0.0], &ob, &spec);
    assert!(f[1] > 0.0, "{f:?}");
    // Out of range: nothing.
    let f = obstacle_force_in_world_n([-1.5, 0.0], [1.0, 0.0], &ob, &spec);
    assert_eq!(f, [0.0, 0.0]);
}

#[test]
fn the_barrier_makes_the_robot_back_off_from_a_person_walking_at_it() {
    // Robot at the origin facing +x, person 0.8 m ahead walking at it at 0.6 m/s:
    // away = -x, h . away = -1, the person's own rate -V_h . away = -0.6 m/s.
    let (lo, hi) = barrier_bounds([-1.0, 0.0], [1.0, 0.0], 0.8 - 0.65, -0.6, 2.0).unwrap();
    assert_eq!(lo, f64::NEG_INFINITY);
    // v <= rate * gap + rate_person = 0.3 - 0.6 = -0.3 m/s: it must reverse.
    assert!((hi - -0.3).abs() < 1e-12, "{hi}");
    // Abeam: the forward speed cannot act, no bound.
    assert!(barrier_bounds([0.0, 1.0], [1.0, 0.0], 0.1, 0.0, 2.0).is_none());
}

#[test]
fn it_reverses_without_turning_when_the_person_steps_back() {
    let mut c = ImpedancePlus::new(
        ImpedancePlusSpec::default(),
        ModelSpec::default(),
        0.04,
        0.35,
    );
    let obs = Observation {
        time_s: 0.0,
        period_s: 0.05,
        robot: RobotState {
            pose: Pose2::new(0.0, 0.0, 0.0),
            v_mps: 0.0,
            w_radps: 0.0,
        },
        target: Some(PersonObservation {
            pose: Pose2::new(0.8, 0.0, 0.0),
            velocity_in_world_mps: [-0.6, 0.0],
            w_radps: 0.0,
            ..Default::default()
        }),
        obstacles: Vec::new(),
    };
    let mut last = None;
    for _ in 0..5 {
        last = c.step(&obs);
    }
    let (command, state, _) = last.unwrap();
    assert!(state.reversing);
    assert!(command.v_ref < 0.0, "{command:?}");
    assert!(command.w_ref.abs() < 1e-9, "{command:?}");
}
