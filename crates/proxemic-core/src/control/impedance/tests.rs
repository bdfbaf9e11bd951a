use super::*;
use crate::control::{PersonObservation, RobotState};
use crate::math::Pose2;

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

#[test]
fn a_inverse_inverts_a() {
    for &theta in &[0.0, 0.3, -1.2, 2.9, PI] {
        let a = a_matrix(theta, 0.04);
        let ai = a_inverse(theta, 0.04);
        for (i, row) in ai.iter().enumerate() {
            for (j, col) in [[a[0][0], a[1][0]], [a[0][1], a[1][1]]].iter().enumerate() {
                let p = row[0] * col[0] + row[1] * col[1];
                let id = if i == j { 1.0 } else { 0.0 };
                assert!(close(p, id, 1e-12), "theta {theta}: ({i},{j}) = {p}");
            }
        }
    }
}

#[test]
fn repulsion_is_bounded_and_vanishes_at_rho_d() {
    assert!(close(repulsion_magnitude_n(0.0, 1.0, 1.0, 4.0), 1.0, 1e-12));
    assert!(close(repulsion_magnitude_n(0.0, 1.0, 0.2, 4.0), 0.2, 1e-12));
    assert!(close(repulsion_magnitude_n(1.0, 1.0, 1.0, 4.0), 0.0, 1e-12));
    assert_eq!(repulsion_magnitude_n(1.3, 1.0, 1.0, 4.0), 0.0);
    // Monotone decreasing inside the zone.
    let mut last = f64::INFINITY;
    for k in 0..=100 {
        let f = repulsion_magnitude_n(k as f64 / 100.0, 1.0, 1.0, 4.0);
        assert!(f <= last && f >= 0.0);
        last = f;
    }
}

#[test]
fn repulsion_points_away_from_the_person() {
    let person = [3.0, 3.0];
    for &(x, y) in &[(2.5, 3.0), (3.0, 3.6), (3.4, 2.7), (2.8, 2.9)] {
        let f = repulsion_force_in_world_n([x, y], person, PI, 0.7);
        let away = [x - person[0], y - person[1]];
        let dot = f[0] * away[0] + f[1] * away[1];
        let cross = f[0] * away[1] - f[1] * away[0];
        assert!(dot > 0.0, "force {f:?} at ({x}, {y})");
        assert!(close(cross, 0.0, 1e-12));
        assert!(close(f[0].hypot(f[1]), 0.7, 1e-12));
    }
    // Coincident: pushed to where the robot should be (behind a person heading 0: towards
    // -x; beside on their left: towards +y).
    let f = repulsion_force_in_world_n(person, person, PI, 1.0);
    assert!(close(f[0], -1.0, 1e-12) && close(f[1], 0.0, 1e-12));
    let f = repulsion_force_in_world_n(person, person, PI / 2.0, 1.0);
    assert!(close(f[0], 0.0, 1e-12) && close(f[1], 1.0, 1e-12));
}

#[test]
fn linearisation_produces_the_asked_acceleration_in_model_2() {
    // X_r'' = E + A (G + H u_d) from (10) must give back u.
    let model = ModelSpec::default();
    let d = 0.04;
    for &(theta, v, w) in &[(0.0, 0.0, 0.0), (0.7, 0.8, -0.4), (-2.0, -0.3, 1.5)] {
        let u = [1.3, -0.6];
        let cmd = linearising_references(u, theta, v, w, &model, d);
        let v_dot = (-model.psi2 * v + cmd.v_ref) / model.psi1;
        let w_dot = (-model.psi4 * w + cmd.w_ref) / model.psi3;
        let e = e_vector(theta, v, w, d);
        let a = mat_vec(a_matrix(theta, d), [v_dot, w_dot]);
        assert!(close(e[0] + a[0], u[0], 1e-9) && close(e[1] + a[1], u[1], 1e-9));
    }
}

#[test]
fn e_is_the_time_derivative_of_a_times_velocity() {
    // d/dt (A u_r) with u_r held = (dA/dtheta) u_r w; compare by central difference.
    let (theta, v, w, d) = (0.9, 0.7, -1.1, 0.04);
    let h = 1e-6;
    let p = mat_vec(a_matrix(theta + w * h, d), [v, w]);
    let m = mat_vec(a_matrix(theta - w * h, d), [v, w]);
    let e = e_vector(theta, v, w, d);
    for j in 0..2 {
        assert!(close((p[j] - m[j]) / (2.0 * h), e[j], 1e-6));
    }
}

#[test]
fn desired_motion_differentiates_the_desired_position() {
    // A person on a circle: check X_d' and X_d'' against differences of X_d.
    let (r, w, w_dot) = (2.0, 0.5, 0.3);
    let at = |t: f64| {
        let th = w * t + 0.5 * w_dot * t * t;
        let om = w + w_dot * t;
        // Walking along a circle of radius r centred at the origin, heading tangent.
        let pos = [r * th.cos(), r * th.sin()];
        let vel = [-r * om * th.sin(), r * om * th.cos()];
        let acc = [
            -r * w_dot * th.sin() - r * om * om * th.cos(),
            r * w_dot * th.cos() - r * om * om * th.sin(),
        ];
        PersonKinematics {
            pos_in_world_m: pos,
            heading_rad: th + PI / 2.0,
            vel_in_world_mps: vel,
            w_radps: om,
            acc_in_world_mps2: acc,
            w_dot_radps2: w_dot,
        }
    };
    let (t, h) = (1.3, 1e-4);
    let dm = |t| desired_motion(&at(t), 1.0, PI / 2.0);
    let (p, m, c) = (dm(t + h), dm(t - h), dm(t));
    for j in 0..2 {
        let vel = (p.pos_in_world_m[j] - m.pos_in_world_m[j]) / (2.0 * h);
        let acc = (p.vel_in_world_mps[j] - m.vel_in_world_mps[j]) / (2.0 * h);
        assert!(close(vel, c.vel_in_world_mps[j], 1e-6));
        assert!(close(acc, c.acc_in_world_mps2[j], 1e-6));
    }
}

#[test]
fn avoidance_turns_away_and_resets_out_of_range() {
    let spec = ImpedanceSpec::default();
    let mut ctl = Impedance::new(spec.clone(), ModelSpec::default(), 0.04);
    // Obstacle ahead and to the left (zeta > 0): (15) turns right (negative).
    let obstacle = ObstacleEstimate {
        center_in_world_m: [0.5, 0.2],
        radius_m: 0.1,
    };
    let mut obs = Observation {
        time_s: 0.0,
        period_s: 0.01,
        robot: RobotState {
            pose: Pose2::new(0.0, 0.0, 0.0),
            ..Default::default()
        },
        target: Some(PersonObservation {
            pose: Pose2::new(3.0, 0.0, 0.0),
            ..Default::default()
        }),
        obstacles: vec![obstacle],
    };
    let first = ctl.tick(&obs).diagnostics.avoidance_ref.unwrap();
    let second = ctl.tick(&obs).diagnostics.avoidance_ref.unwrap();
    assert!(first < 0.0 && second < first, "{first} then {second}");
    assert!(
        close(second, 2.0 * first, 1e-12),
        "integrates at the control rate"
    );
    obs.obstacles[0].center_in_world_m = [5.0, 5.0];
    assert_eq!(ctl.tick(&obs).diagnostics.avoidance_ref, Some(0.0));
    assert_eq!(ctl.avoidance_states_radps(), &[0.0]);
}

#[test]
fn compensator_acts_only_within_the_threshold() {
    let mut ctl = Impedance::new(ImpedanceSpec::default(), ModelSpec::default(), 0.04);
    let person = PersonObservation {
        pose: Pose2::new(3.0, 3.0, 0.2),
        ..Default::default()
    };
    let behind = [3.0 - 0.2f64.cos(), 3.0 - 0.2f64.sin()];
    let mut obs = Observation {
        period_s: 0.01,
        robot: RobotState {
            pose: Pose2::new(behind[0] + 0.05, behind[1] - 0.05, 0.0),
            ..Default::default()
        },
        target: Some(person),
        ..Default::default()
    };
    let d = ctl.tick(&obs).diagnostics;
    assert_eq!(d.compensator_active, Some(true));
    assert!(close(d.compensator_ref.unwrap(), 1.5 * 0.2, 1e-12));
    let [e_x, e_y] = d.position_error_in_robot_m.unwrap();
    // X_d - X_r in the body frame (heading 0): (-0.05, +0.05).
    assert!(close(e_x, -0.05, 1e-12) && close(e_y, 0.05, 1e-12));
    obs.robot.pose.y_m -= 0.1;
    let d = ctl.tick(&obs).diagnostics;
    assert_eq!(d.compensator_active, Some(false));
    assert_eq!(d.compensator_ref, Some(0.0));
}

#[test]
fn limits_bound_the_velocity_at_the_end_of_the_period() {
    let spec = ImpedanceSpec {
        max_speed_mps: Some(1.5),
        max_turn_rate_radps: Some(5.0),
        ..Default::default()
    };
    let model = ModelSpec::default();
    let mut ctl = Impedance::new(spec, model, 0.04);
    // Off the line behind a walking person: the law asks for a large speed and turn.
    let mut robot = crate::plant::ModelPlant::new(Pose2::new(0.0, 1.0, 0.0), model, 0.04);
    let period_s = 0.05;
    let (mut v_peak, mut w_peak) = (0.0f64, 0.0f64);
    for k in 0..40 {
        let obs = Observation {
            time_s: k as f64 * period_s,
            period_s,
            robot: robot.state(),
            target: Some(PersonObservation {
                pose: Pose2::new(5.0 + 0.8 * k as f64 * period_s, 0.0, 0.0),
                velocity_in_world_mps: [0.8, 0.0],
                w_radps: 0.0,
                ..Default::default()
            }),
            ..Default::default()
        };
        let cmd = ctl.tick(&obs).command;
        for _ in 0..50 {
            robot.step(cmd, period_s / 50.0);
            v_peak = v_peak.max(robot.state().v_mps.abs());
            w_peak = w_peak.max(robot.state().w_radps.abs());
        }
    }
    // RK4 at 1 ms reproduces the exponential to ~1e-9; the bound is exact in the model.
    assert!(v_peak <= 1.5 + 1e-6 && v_peak > 1.4, "v peak {v_peak}");
    assert!(w_peak <= 5.0 + 1e-6 && w_peak > 1.0, "w peak {w_peak}");
}

#[test]
fn acceleration_limits_bound_the_initial_rate_of_model_2() {
    let model = ModelSpec::default();
    let ctl = Impedance::new(
        ImpedanceSpec {
            max_accel_mps2: Some(2.0),
            max_angular_accel_radps2: Some(10.0),
            ..Default::default()
        },
        model,
        0.04,
    );
    let (v, w) = (0.5, -1.0);
    for asked in [-10.0, 10.0] {
        let cmd = ctl.limit(
            Command {
                v_ref: asked,
                w_ref: asked,
            },
            v,
            w,
            0.01,
        );
        let v_dot = (cmd.v_ref - model.psi2 * v) / model.psi1;
        let w_dot = (cmd.w_ref - model.psi4 * w) / model.psi3;
        assert!(close(v_dot, 2.0 * asked.signum(), 1e-9), "{v_dot}");
        assert!(close(w_dot, 10.0 * asked.signum(), 1e-9), "{w_dot}");
    }
    // A reference inside the limits passes unchanged.
    let inside = Command {
        v_ref: model.psi2 * v,
        w_ref: model.psi4 * w,
    };
    assert_eq!(ctl.limit(inside, v, w, 0.01), inside);
}

#[test]
fn person_accelerations_come_from_observed_velocities() {
    let observe = |ctl: &mut Impedance, t: f64, vx: f64, w: f64| {
        let obs = Observation {
            time_s: t,
            period_s: 0.01,
            target: Some(PersonObservation {
                pose: Pose2::new(3.0, 3.0, 0.0),
                velocity_in_world_mps: [vx, 0.0],
                w_radps: w,
                ..Default::default()
            }),
            ..Default::default()
        };
        ctl.person_kinematics(&obs).unwrap()
    };
    // Raw differences: a 0.1 m/s and 0.2 rad/s change over 10 ms.
    let mut raw = Impedance::new(ImpedanceSpec::default(), ModelSpec::default(), 0.04);
    assert_eq!(
        observe(&mut raw, 0.0, 0.8, 0.0).acc_in_world_mps2,
        [0.0, 0.0]
    );
    let k = observe(&mut raw, 0.01, 0.9, 0.2);
    assert!(close(k.acc_in_world_mps2[0], 10.0, 1e-9) && close(k.w_dot_radps2, 20.0, 1e-9));
    // Filtered with tau = 0.1 s: the first step passes 1 - exp(-0.1) of it.
    let mut filtered = Impedance::new(
        ImpedanceSpec {
            person_accel_filter_s: 0.1,
            ..Default::default()
        },
        ModelSpec::default(),
        0.04,
    );
    observe(&mut filtered, 0.0, 0.8, 0.0);
    let k = observe(&mut filtered, 0.01, 0.9, 0.2);
    let pass = 1.0 - (-0.1f64).exp();
    assert!(close(k.acc_in_world_mps2[0], 10.0 * pass, 1e-9));
    assert!(close(k.w_dot_radps2, 20.0 * pass, 1e-9));
}
