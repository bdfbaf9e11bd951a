//! The differential drive acts only through wheel forces: straight and spinning motion from
//! motor torques, the first-order response model (2) promises, motor limits, and walls.

mod common;

use common::*;
use proxemic::sim::Sim;
use proxemic::world::PlantKind;

const DT: f64 = 1.0 / 240.0;

fn sim_with(extra_robot: &str, controller: &str, run: &str) -> Sim {
    Sim::new(world(
        "drive.toml",
        &open_loop_world(extra_robot, controller, run),
    ))
}

#[test]
fn equal_wheel_torques_drive_straight() {
    let mut sim = sim_with("", "open_loop = { v_mps = 0.0 }", "duration_s = 5.0");
    sim.set_motor_torque_override(Some((2.0, 2.0)));
    steps(&mut sim, 480);
    let s = robot(&sim);
    // Two equal forces on a symmetric axle give no torque: the heading and the line hold up to
    // f32 rounding (about 1e-7 per step).
    assert!(
        s.pose.theta_rad.abs() < 1e-5,
        "heading drifted to {}",
        s.pose.theta_rad
    );
    assert!(s.pose.y_m.abs() < 1e-5, "sideways drift {}", s.pose.y_m);
    assert!(s.w_radps.abs() < 1e-5);
    // 2 x 2 N m / 0.216 m on 40 kg for 2 s: v = a t, x = a t^2 / 2 (semi-implicit Euler adds
    // a t h / 2 to x).
    let a = 2.0 * 2.0 / 0.216 / 40.0;
    assert!(
        (s.v_mps - a * 2.0).abs() < 1e-3 * a * 2.0,
        "v = {}",
        s.v_mps
    );
    let x = 0.5 * a * 2.0 * 2.0;
    assert!(
        (s.pose.x_m - x).abs() < a * 2.0 * DT,
        "x = {} vs {x}",
        s.pose.x_m
    );
}

/// Opposite torques are a pure couple (F_r - F_l) L/2: the robot spins in place, the tyres
/// pinning the axle. With the centroid d = 0.5 mm ahead of the axle, the only motion left is
/// its creep at v = integral of d w^2 dt (see the next test), a few millimetres here.
#[test]
fn opposite_wheel_torques_turn_in_place() {
    let d = 0.0005;
    let mut sim = sim_with(
        &format!("centroid_offset_m = {d}"),
        "open_loop = { v_mps = 0.0 }",
        "duration_s = 5.0",
    );
    sim.set_motor_torque_override(Some((-2.0, 2.0)));
    let (mut v_creep, mut x_creep) = (0.0, 0.0);
    for _ in 0..480 {
        let w = robot(&sim).w_radps;
        v_creep += d * w * w * DT;
        x_creep += v_creep * DT;
        steps(&mut sim, 1);
    }
    let s = robot(&sim);
    let couple = 2.0 * 2.0 / 0.216 * 0.525 / 2.0;
    let expect_w = couple * 2.0 / (1.8 + 40.0 * d * d);
    assert!(
        (s.w_radps - expect_w).abs() < 0.01 * expect_w,
        "w = {} vs {expect_w}",
        s.w_radps
    );
    assert!(
        s.v_mps.abs() < 1.1 * v_creep,
        "forward speed {} vs creep {v_creep}",
        s.v_mps
    );
    let drift = s.pose.x_m.hypot(s.pose.y_m);
    assert!(
        drift < 2.0 * (x_creep + d),
        "the robot wandered {drift} m while spinning"
    );
}

/// With the mass centre d ahead of the axle, opposite torques spin the robot and fling the
/// centroid outwards: nothing pulls it round its circle, so along the heading m (v' - d w^2) = 0
/// and the robot creeps forward at v = integral of d w^2 dt. A real torque-driven robot does
/// this too; the low-level loop cancels it when it drives by references.
#[test]
fn opposite_torques_with_an_offset_centroid_creep_forward_at_d_w_squared() {
    let mut sim = sim_with("", "open_loop = { v_mps = 0.0 }", "duration_s = 5.0");
    sim.set_motor_torque_override(Some((-2.0, 2.0)));
    let mut v_expected = 0.0;
    for _ in 0..240 {
        let w = robot(&sim).w_radps;
        v_expected += 0.04 * w * w * DT;
        steps(&mut sim, 1);
    }
    let v = robot(&sim).v_mps;
    assert!(v > 0.0);
    assert!(
        (v - v_expected).abs() < 0.05 * v_expected,
        "v = {v}, d w^2 gives {v_expected}"
    );
}

/// v and w follow references with model (2)'s first-order response. The loop is one explicit
/// Euler step of that response per physics step, so v_n = V (1 - (1 - h/tau)^n); its largest
/// gap to V (1 - exp(-t/tau)) is V h / (2 tau e) at t = tau. We allow twice that.
#[test]
fn velocities_follow_the_first_order_response_of_model_2() {
    let (v_target, w_target) = (0.8, 0.5);
    let mut sim = sim_with(
        "",
        &format!("open_loop = {{ v_mps = {v_target}, w_radps = {w_target} }}"),
        "duration_s = 5.0",
    );
    let (tau_v, tau_w) = (0.03 / 0.10, 0.10 / 0.10);
    let e = std::f64::consts::E;
    let tol_v = 2.0 * v_target * DT / (2.0 * tau_v * e) + 1e-4;
    let tol_w = 2.0 * w_target * DT / (2.0 * tau_w * e) + 1e-4;
    let mut worst = (0.0f64, 0.0f64);
    for _ in 0..(4.0 / DT) as usize {
        sim.tick_if_due();
        let t = sim.time_s();
        let s = robot(&sim);
        let v_model = v_target * (1.0 - (-t / tau_v).exp());
        let w_model = w_target * (1.0 - (-t / tau_w).exp());
        worst.0 = worst.0.max((s.v_mps - v_model).abs());
        worst.1 = worst.1.max((s.w_radps - w_model).abs());
        sim.advance();
    }
    assert!(
        worst.0 < tol_v,
        "v off the model by {} (tolerance {tol_v})",
        worst.0
    );
    assert!(
        worst.1 < tol_w,
        "w off the model by {} (tolerance {tol_w})",
        worst.1
    );
}

#[test]
fn motor_torque_limits_hold() {
    // Asking for the top speed at once wants far more than 30 N m per wheel.
    let mut sim = sim_with(
        "max_wheel_torque_nm = 12.0",
        "open_loop = { v_mps = 2.0, w_radps = 1.0 }",
        "duration_s = 3.0",
    );
    let mut saturated = 0;
    for _ in 0..720 {
        sim.tick_if_due();
        sim.advance();
        let f = sim.wheel_forces().expect("physics plant");
        let d = sim.drive();
        assert!(f.left_torque_nm(d).abs() <= 12.0 + 1e-9);
        assert!(f.right_torque_nm(d).abs() <= 12.0 + 1e-9);
        saturated += f.saturated as u32;
    }
    assert!(saturated > 0, "the test never reached the limit");
    // With both wheels at 12 N m the body cannot beat a = 2 x 12 / 0.216 / 40 m/s^2.
    let a_max = 2.0 * 12.0 / 0.216 / 40.0;
    let mut sim = sim_with(
        "max_wheel_torque_nm = 12.0",
        "open_loop = { v_mps = 2.0 }",
        "duration_s = 1.0",
    );
    steps(&mut sim, 24);
    assert!(robot(&sim).v_mps <= a_max * 24.0 * DT * (1.0 + 1e-4));
}

fn wall_world(extra_robot: &str, v_mps: f64, run: &str) -> String {
    format!(
        r#"
[run]
{run}

[arena]
walls = [ {{ from = [3.0, -5.0], to = [3.0, 5.0] }} ]

[robot]
start = {{ x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }}
footprint = {{ disc = {{ radius_m = 0.3 }} }}
{extra_robot}

[controller]
kind = "open_loop"
open_loop = {{ v_mps = {v_mps} }}
"#
    )
}

#[test]
fn the_robot_stops_at_a_wall_at_top_speed() {
    // 2.1 m/s is just under the default 10 rad/s x 0.216 m top speed.
    let mut sim = Sim::new(world("wall.toml", &wall_world("", 2.1, "duration_s = 4.0")));
    let mut x_max = f64::MIN;
    run_to_end(&mut sim, |s| x_max = x_max.max(s.robot_state().pose.x_m));
    // The disc's front may sink into the wall by Rapier's allowed penetration (millimetres).
    assert!(
        x_max + 0.3 < 3.0 + 0.01,
        "front reached x = {}",
        x_max + 0.3
    );
    assert!(
        x_max + 0.3 > 3.0 - 0.01,
        "the robot never reached the wall: {}",
        x_max + 0.3
    );
    assert!(sim.contacts().count("wall") >= 1);
}

/// At 20 m/s and dt = 0.05 s the robot moves 1 m per step, more than its 0.6 m width, so a
/// purely discrete check could let it pass the thin wall between two steps. (Measured: Rapier's
/// speculative contacts already stop it without CCD, up to 3 m per step; the robot has CCD on
/// regardless, so this guards the combination, not CCD alone.)
#[test]
fn the_robot_does_not_tunnel_through_a_thin_wall_at_a_metre_per_step() {
    let robot = "max_wheel_speed_radps = 100.0\nmax_wheel_torque_nm = 400.0\nlateral_friction_limit_n = 4000.0";
    let text = wall_world(
        robot,
        20.0,
        "dt_s = 0.05\ncontrol_hz = 20.0\nduration_s = 6.0",
    );
    let text = text.replace(
        "[3.0, -5.0], to = [3.0, 5.0]",
        "[40.0, -5.0], to = [40.0, 5.0]",
    );
    let mut sim = Sim::new(world("ccd.toml", &text));
    let mut v_max = 0.0f64;
    let mut x_max = f64::MIN;
    run_to_end(&mut sim, |s| {
        v_max = v_max.max(s.robot_state().v_mps);
        x_max = x_max.max(s.robot_state().pose.x_m);
    });
    assert!(v_max * 0.05 > 0.6, "not fast enough to tunnel: {v_max} m/s");
    assert!(
        x_max < 40.0,
        "the robot passed through the wall to x = {x_max}"
    );
    assert_eq!(sim.world().spec.plant, PlantKind::Physics);
}
