//! Issue 23, "the drive outruns its wheels": with constant references from an external
//! controller, a robot whose wheels allow 8.23 rad/s turned at 12.4 rad/s, and one whose wheels
//! allow 2.16 m/s moved at 7 m/s. The lateral tyre force was a feedforward of the commanded
//! acceleration that did positive work, and the motors had no back-EMF. These tests hold the
//! drive to its wheels under any references, with and without a wall, and check that the tyre
//! never adds energy.

mod common;

use common::world;
use proptest::prelude::*;
use proxemic::control::{Command, Controller, Observation, Output};
use proxemic::sim::robot::DriveParams;
use proxemic::sim::{ExternalControllers, Sim};
use proxemic::world::{ControllerKind, World};

/// An external controller that sends the references of a schedule: `(from_s, v_ref, w_ref)`,
/// each held until the next, or ramped towards it when `ramp` is set.
#[derive(Debug, Clone)]
struct Schedule {
    legs: Vec<(f64, f64, f64)>,
    ramp: bool,
}

impl Schedule {
    fn constant(v_ref: f64, w_ref: f64) -> Self {
        Schedule {
            legs: vec![(0.0, v_ref, w_ref)],
            ramp: false,
        }
    }

    fn at(&self, t: f64) -> (f64, f64) {
        let k = self.legs.iter().rposition(|l| l.0 <= t).unwrap_or(0);
        let (t0, v0, w0) = self.legs[k];
        match self.legs.get(k + 1) {
            Some(&(t1, v1, w1)) if self.ramp => {
                let a = (t - t0) / (t1 - t0);
                (v0 + a * (v1 - v0), w0 + a * (w1 - w0))
            }
            _ => (v0, w0),
        }
    }
}

impl Controller for Schedule {
    fn name(&self) -> &'static str {
        "schedule"
    }
    fn tick(&mut self, obs: &Observation) -> Output {
        let (v_ref, w_ref) = self.at(obs.time_s);
        Output {
            command: Command { v_ref, w_ref },
            ..Output::default()
        }
    }
}

/// The largest speed and turn rate the drive may show, `(m/s, rad/s)`: the wheels' top values
/// plus the overshoot bound of `docs/model.md` ([`DriveParams::overshoot_bounds`]), and the
/// f32 rounding of Rapier's state (relative 1e-5 is a hundred times f32's epsilon).
fn limits(drive: &DriveParams, dt_s: f64) -> (f64, f64) {
    let (dv, dw) = drive.overshoot_bounds(dt_s);
    (
        (drive.top_speed_mps() + dv) * (1.0 + 1e-5),
        (drive.top_turn_rate_radps() + dw) * (1.0 + 1e-5),
    )
}

/// Peaks over a run: from the trace's state, and from differences of the pose.
#[derive(Debug, Default, Clone, Copy)]
struct Peaks {
    v_mps: f64,
    w_radps: f64,
    /// The centroid's speed from its positions, m/s.
    speed_from_positions_mps: f64,
    /// The turn rate from the heading, rad/s.
    w_from_heading_radps: f64,
    /// The largest coordinate the robot reached, m.
    max_coordinate_m: f64,
}

impl Peaks {
    /// How far the rates from pose differences may read high from rounding alone: Rapier keeps
    /// poses in f32, so each of the two poses is off by up to a half ulp of its largest
    /// coordinate (pi for the heading), and the difference is divided by the step.
    fn pose_rounding(&self, dt_s: f64) -> (f64, f64) {
        let eps = f64::from(f32::EPSILON);
        (
            2.0 * self.max_coordinate_m * eps / dt_s,
            2.0 * std::f64::consts::PI * eps / dt_s,
        )
    }
}

/// Steps `sim` for `duration_s`, calling `each` after every step, and returns the peaks.
fn run(sim: &mut Sim, duration_s: f64, mut each: impl FnMut(&Sim)) -> Peaks {
    let dt = sim.dt_s();
    let mut peaks = Peaks::default();
    let mut last = sim.robot_state().pose;
    for _ in 0..(duration_s / dt).round() as u64 {
        sim.tick_if_due();
        sim.advance();
        let s = sim.robot_state();
        let p = s.pose;
        peaks.v_mps = peaks.v_mps.max(s.v_mps.abs());
        peaks.w_radps = peaks.w_radps.max(s.w_radps.abs());
        let speed = (p.x_m - last.x_m).hypot(p.y_m - last.y_m) / dt;
        let turn = proxemic::math::wrap_angle(p.theta_rad - last.theta_rad).abs() / dt;
        peaks.speed_from_positions_mps = peaks.speed_from_positions_mps.max(speed);
        peaks.w_from_heading_radps = peaks.w_from_heading_radps.max(turn);
        peaks.max_coordinate_m = peaks.max_coordinate_m.max(p.x_m.abs()).max(p.y_m.abs());
        last = p;
        each(sim);
    }
    peaks
}

/// The centroid circles the axle at `d w` besides moving with the axle, so its speed from
/// positions may reach `hypot(v, d w)` at the limits.
fn centroid_speed_limit(drive: &DriveParams, limits: (f64, f64)) -> f64 {
    limits.0.hypot(drive.centroid_offset_m * limits.1)
}

fn external_sim(world: World, controller: Schedule) -> Sim {
    let mut world = world;
    world.spec.controller.kind = ControllerKind::External;
    let external: ExternalControllers = [(
        "robot".to_string(),
        Box::new(controller) as Box<dyn Controller>,
    )]
    .into();
    Sim::with_controllers(world, external).unwrap()
}

/// The issue's table: constant references on `worlds/straight.toml` (30 N m, 10 rad/s,
/// r 0.216 m, L 0.525 m), each for 6 s, against the wheel limits.
#[test]
fn the_issues_table_stays_within_the_wheel_limits() {
    let rows = [
        (0.0, 0.5),
        (0.0, 1.0),
        (0.0, 2.0),
        (0.0, 10.0),
        (0.0, 100.0),
        (1000.0, 1000.0),
        (1e9, 1e9),
    ];
    let mut report = Vec::new();
    let mut broken = Vec::new();
    for (v_ref, w_ref) in rows {
        let world =
            World::load(concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/straight.toml")).unwrap();
        let mut sim = external_sim(world, Schedule::constant(v_ref, w_ref));
        let drive = *sim.drive();
        let lim = limits(&drive, sim.dt_s());
        let p = run(&mut sim, 6.0, |_| {});
        let line = format!(
            "({v_ref:e}, {w_ref:e}): peak w {:.3} (heading {:.3}) rad/s, peak v {:.3} m/s, \
             speed from positions {:.3} m/s; limits {:.3} rad/s, {:.3} m/s",
            p.w_radps, p.w_from_heading_radps, p.v_mps, p.speed_from_positions_mps, lim.1, lim.0
        );
        let (pos_tol, heading_tol) = p.pose_rounding(sim.dt_s());
        if p.w_radps > lim.1
            || p.w_from_heading_radps > lim.1 + heading_tol
            || p.v_mps > lim.0
            || p.speed_from_positions_mps > centroid_speed_limit(&drive, lim) + pos_tol
        {
            broken.push(line.clone());
        }
        report.push(line);
    }
    println!("{}", report.join("\n"));
    assert!(
        broken.is_empty(),
        "beyond the wheels:\n{}",
        broken.join("\n")
    );
}

/// A robot for the property test: hardware drawn within plausible ranges (the world file
/// accepts any positive values; these span a toy robot to a wheelchair-sized one).
#[derive(Debug, Clone)]
struct Robot {
    mass_kg: f64,
    body_radius_m: f64,
    wheel_radius_m: f64,
    track_width_m: f64,
    centroid_offset_m: f64,
    max_wheel_torque_nm: f64,
    max_wheel_speed_radps: f64,
    grip: f64,
    dt_s: f64,
}

fn robot() -> impl Strategy<Value = Robot> {
    (
        (5.0..150.0f64, 0.15..0.6f64, 0.03..0.3f64, 0.2..1.0f64),
        (0.0..0.9f64, 0.5..80.0f64, 2.0..40.0f64, 0.05..1.2f64),
        prop_oneof![Just(1.0 / 240.0), Just(1.0 / 1000.0), Just(1.0 / 60.0)],
    )
        .prop_map(
            |((mass_kg, body_radius_m, wheel_radius_m, track), (d, torque, speed, grip), dt)| {
                Robot {
                    mass_kg,
                    body_radius_m,
                    wheel_radius_m,
                    // The wheels sit inside the body.
                    track_width_m: track * 2.0 * body_radius_m,
                    // d from 0 to 0.3 of the radius, kept inside the footprint.
                    centroid_offset_m: 1e-3 + d * 0.3 * body_radius_m,
                    max_wheel_torque_nm: torque,
                    max_wheel_speed_radps: speed,
                    // Grip from 0.05 to 1.2 g.
                    grip: grip * 9.81 * mass_kg,
                    dt_s: dt,
                }
            },
        )
}

/// A reference sequence: legs of 0.05-1 s with steps, ramps, saturating and absurd values,
/// and sign flips.
fn references() -> impl Strategy<Value = Schedule> {
    let value = prop_oneof![
        -2.0..2.0f64,
        -20.0..20.0f64,
        Just(1e3),
        Just(-1e3),
        Just(1e9),
        Just(-1e9),
        Just(0.0),
    ];
    (
        proptest::collection::vec((0.05..1.0f64, value.clone(), value), 2..6),
        any::<bool>(),
    )
        .prop_map(|(legs, ramp)| {
            let mut t = 0.0;
            let legs = legs
                .into_iter()
                .map(|(len, v, w)| {
                    let leg = (t, v, w);
                    t += len;
                    leg
                })
                .collect();
            Schedule { legs, ramp }
        })
}

fn robot_world(r: &Robot, wall: Option<f64>, duration_s: f64) -> World {
    let walls = match wall {
        Some(x) => format!("[arena]\nwalls = [ {{ from = [{x}, -20.0], to = [{x}, 20.0] }} ]\n"),
        None => String::new(),
    };
    let inertia = 0.5 * r.mass_kg * r.body_radius_m * r.body_radius_m;
    world(
        "limits.toml",
        &format!(
            r#"
[run]
dt_s = {dt}
duration_s = {duration_s}
control_hz = 50.0
{walls}
[robot]
start = {{ x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }}
footprint = {{ disc = {{ radius_m = {radius} }} }}
mass_kg = {mass}
inertia_kgm2 = {inertia}
wheel_radius_m = {wr}
track_width_m = {track}
centroid_offset_m = {d}
max_wheel_torque_nm = {torque}
max_wheel_speed_radps = {speed}
lateral_friction_limit_n = {grip}

[controller]
kind = "external"
"#,
            dt = r.dt_s,
            radius = r.body_radius_m,
            mass = r.mass_kg,
            wr = r.wheel_radius_m,
            track = r.track_width_m,
            d = r.centroid_offset_m,
            torque = r.max_wheel_torque_nm,
            speed = r.max_wheel_speed_radps,
            grip = r.grip,
        ),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any references, any robot within the ranges above, free or with a wall 0.5-3 m ahead:
    /// speed and turn rate stay within the wheels' limits and the stated overshoot.
    #[test]
    fn no_reference_sequence_takes_the_robot_past_its_wheels(
        r in robot(),
        refs in references(),
        wall in proptest::option::of(0.5..3.0f64),
    ) {
        let duration_s = refs.legs.last().unwrap().0 + 0.5;
        let wall_x = wall.map(|gap| gap + r.body_radius_m);
        let mut sim = external_sim(robot_world(&r, wall_x, duration_s), refs);
        let drive = *sim.drive();
        let lim = limits(&drive, r.dt_s);
        // The turn-rate bound holds always (it needs only |f_lat| <= F_max). The speed bound
        // holds while the tyre holds: sliding, the body keeps sideways speed that the wheels
        // never limit (a drift), so v and the path are checked on runs that never slid.
        let v_lim = centroid_speed_limit(&drive, lim);
        let (mut first_bad, mut slid) = (None, false);
        let p = run(&mut sim, duration_s, |sim| {
            let s = sim.robot_state();
            slid |= sim.wheel_forces().is_some_and(|f| f.slipping);
            let too_fast = !slid && s.v_mps.abs() > lim.0;
            if first_bad.is_none() && (too_fast || s.w_radps.abs() > lim.1) {
                first_bad = Some((sim.time_s(), s.v_mps, s.w_radps));
            }
        });
        prop_assert!(
            first_bad.is_none(),
            "{first_bad:?} beyond {lim:?} ({p:?}, top {} m/s, {} rad/s)",
            drive.top_speed_mps(),
            drive.top_turn_rate_radps()
        );
        // From the poses too: the turn over each step, and the centroid's path.
        let (pos_tol, heading_tol) = p.pose_rounding(r.dt_s);
        prop_assert!(p.w_from_heading_radps <= lim.1 + heading_tol, "{p:?} beyond {lim:?}");
        prop_assert!(
            slid || p.speed_from_positions_mps <= v_lim + pos_tol,
            "{p:?} beyond {v_lim}"
        );
    }
}

/// Drives the robot of `worlds/straight.toml`'s hardware with low grip (0.1 g) to top speed,
/// then spins it at full opposite torques so that it slides, then turns the motors off: from
/// then on, away from walls, nothing may add kinetic energy.
#[test]
fn with_the_motors_off_a_sliding_spinning_robot_never_gains_energy() {
    let grip_n = 0.1 * 9.81 * 40.0;
    let mut sim = Sim::new(world(
        "slide.toml",
        &common::open_loop_world(
            &format!("lateral_friction_limit_n = {grip_n}"),
            "open_loop = { v_mps = 0.0 }",
            "duration_s = 20.0",
        ),
    ));
    let energy = |sim: &Sim| {
        let v = sim.robot_body_velocity_of(0);
        let d = sim.drive();
        0.5 * d.mass_kg * (v.v_mps.powi(2) + v.lateral_mps.powi(2))
            + 0.5 * d.inertia_kgm2 * v.w_radps.powi(2)
    };
    sim.set_motor_torque_override(Some((30.0, 30.0)));
    run(&mut sim, 1.0, |_| {});
    sim.set_motor_torque_override(Some((-30.0, 30.0)));
    run(&mut sim, 0.3, |_| {});
    let v = sim.robot_body_velocity_of(0);
    let d = *sim.drive();
    let slip = v.lateral_mps - d.centroid_offset_m * v.w_radps;
    assert!(slip.abs() > 0.1, "not sliding: axle slip {slip} m/s");
    assert!(v.w_radps.abs() > 1.0, "not spinning: {} rad/s", v.w_radps);
    sim.set_motor_torque_override(Some((0.0, 0.0)));
    let mut last = energy(&sim);
    let start = last;
    let mut worst_rise = 0.0f64;
    run(&mut sim, 3.0, |sim| {
        let e = energy(sim);
        worst_rise = worst_rise.max((e - last) / start);
        last = e;
    });
    assert!(
        sim.contacts().count("wall") == 0,
        "the robot touched something"
    );
    // Rapier's state is f32 (epsilon 1.2e-7): storing the velocities rounds the energy by a
    // few epsilons relative, no more.
    assert!(
        worst_rise < 1e-6,
        "a step raised the energy by {worst_rise} of the start"
    );
    assert!(
        last < start,
        "the sliding never dissipated: {last} vs {start}"
    );
}

/// Full torque into a wall for 10 s: the robot never moves faster than its top speed, does
/// not bounce back faster than it came, and sinks into the wall by no more than Rapier's
/// allowed linear error (5 mm) plus the soft contact's yield.
#[test]
fn pushing_a_wall_at_full_torque_for_10_s_gives_no_spike_and_no_penetration() {
    let (radius, wall_x) = (0.3, 2.0);
    let text = format!(
        r#"
[run]
duration_s = 12.0

[arena]
walls = [ {{ from = [{wall_x}, -5.0], to = [{wall_x}, 5.0] }} ]

[robot]
start = {{ x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }}
footprint = {{ disc = {{ radius_m = {radius} }} }}

[controller]
kind = "open_loop"
open_loop = {{ v_mps = 0.0 }}
"#
    );
    let mut sim = Sim::new(world("push.toml", &text));
    sim.set_motor_torque_override(Some((30.0, 30.0)));
    let drive = *sim.drive();
    let lim = limits(&drive, sim.dt_s());
    let mut deepest = 0.0f64;
    let mut first_contact_s = None;
    let mut speed_at_contact = 0.0;
    let mut fastest_back = 0.0f64;
    let p = run(&mut sim, 12.0, |sim| {
        let s = sim.robot_state();
        let depth = s.pose.x_m + radius - wall_x;
        if depth > -0.01 && first_contact_s.is_none() {
            first_contact_s = Some(sim.time_s());
            speed_at_contact = s.v_mps;
        }
        deepest = deepest.max(depth);
        fastest_back = fastest_back.max(-s.v_mps);
    });
    let t0 = first_contact_s.expect("the robot reached the wall");
    assert!(
        t0 < 2.0,
        "reached the wall only at {t0} s: not 10 s of pushing"
    );
    assert!(
        p.v_mps <= lim.0,
        "speed spike {} m/s beyond {} m/s",
        p.v_mps,
        lim.0
    );
    assert!(
        p.speed_from_positions_mps
            <= centroid_speed_limit(&drive, lim) + p.pose_rounding(sim.dt_s()).0,
        "speed from positions {} m/s",
        p.speed_from_positions_mps
    );
    assert!(
        fastest_back <= speed_at_contact,
        "bounced back at {fastest_back} m/s after arriving at {speed_at_contact} m/s"
    );
    // Rapier's allowed linear error, 5 mm at length unit 1 m.
    let allowed_m = 0.005;
    assert!(
        deepest <= allowed_m,
        "the robot sank {deepest} m into the wall"
    );
}
