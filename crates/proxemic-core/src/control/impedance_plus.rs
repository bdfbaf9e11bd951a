//! The project's improved follower (`kind = "impedance_plus"`): the paper's impedance and
//! social repulsion, made to work where the law as written fails (`docs/follower.md`).
//!
//! What changes against `impedance.rs`, and why:
//! - The impedance `i e'' + b e' + k e = F` acts on a **compliant reference point** `X_c`
//!   (admittance form), integrated inside the controller, instead of being imposed on the
//!   centroid by feedback linearisation. The 1/d = 25 lateral gain of `A^-1` is gone, so the
//!   law is stable at 20 Hz and does not turn the heading round when the person steps back.
//! - Obstacles push `X_c` with a **virtual force** (radial plus a sideways part that decays
//!   with the bearing, as in behavioural dynamics (15)), so the position loop follows the
//!   avoidance instead of cancelling it.
//! - The robot tracks `X_c` with a **saturating unicycle tracker** that may reverse without
//!   turning round while the person is in front, and that aligns with the person's heading
//!   (the compensator's job) when there is little to track.
//! - A **social barrier** bounds the approach speed to the person and to obstacles:
//!   `d/dt (rho - rho_min) >= -kappa (rho - rho_min)`, and the references respect |v|, |w| and
//!   acceleration limits.
//!
//! Frames: world frame throughout; `h` is the robot's heading unit vector.

use super::ModelSpec;
use super::impedance::{repulsion_force_in_world_n, repulsion_magnitude_n};
use super::{Command, Controller, Diagnostics, Observation, ObstacleEstimate, Output};
use crate::math::wrap_angle;
use std::f64::consts::FRAC_PI_2;

mod spec;
pub use spec::ImpedancePlusSpec;

/// Largest integration step of the reference point's dynamics, s: the repulsion's stiffness
/// on the 8 g inertia gives about 15 rad/s, so 2 ms keeps semi-implicit Euler accurate.
const REFERENCE_STEP_S: f64 = 0.002;

/// The reference point's spring target moves round the person by at most this angle ahead of
/// the reference, rad, so that the reference orbits the person on the rho_d ring instead of
/// being pulled through them (head-on, u-turn).
const ORBIT_STEP_RAD: f64 = 0.6;

/// Hysteresis of the forward/reverse choice on the person's bearing, rad.
const REVERSE_HYSTERESIS_RAD: f64 = 0.3;

/// A barrier whose direction is this nearly perpendicular to the heading (|cos| below it) is
/// left alone: the forward speed cannot act on it, and dividing by the cosine would ask for
/// unbounded speeds.
const BARRIER_MIN_COS: f64 = 0.2;

/// Obstacles farther than this from the robot's footprint do not enter the barrier, m.
const BARRIER_RANGE_M: f64 = 1.5;

/// The virtual force of one sensed obstacle on a point at `at_in_world_m` that moves along the
/// unit `motion` (world frame), N. Radial part `g (1 - s/range)^2` away from the obstacle
/// (`s` the distance to its surface), plus a sideways part of the same size times
/// `exp(-c1 |zeta|)` perpendicular to the motion, away from the obstacle's side, for obstacles
/// ahead (`|zeta| < pi/2`, zeta the obstacle's bearing from the motion): an obstacle dead
/// ahead deflects the point sideways instead of only stopping it.
pub fn obstacle_force_in_world_n(
    at_in_world_m: [f64; 2],
    motion: [f64; 2],
    obstacle: &ObstacleEstimate,
    spec: &ImpedancePlusSpec,
) -> [f64; 2] {
    let dx = at_in_world_m[0] - obstacle.center_in_world_m[0];
    let dy = at_in_world_m[1] - obstacle.center_in_world_m[1];
    let centre_m = dx.hypot(dy);
    let surface_m = (centre_m - obstacle.radius_m).max(0.0);
    if surface_m >= spec.obstacle_range_m || centre_m < 1e-9 {
        return [0.0, 0.0];
    }
    let mag = spec.obstacle_gain_n * (1.0 - surface_m / spec.obstacle_range_m).powi(2);
    let away = [dx / centre_m, dy / centre_m];
    let mut f = [mag * away[0], mag * away[1]];
    // Bearing of the obstacle from the direction of motion.
    let zeta = wrap_angle((-dy).atan2(-dx) - motion[1].atan2(motion[0]));
    if zeta.abs() < FRAC_PI_2 {
        // Left normal of the motion; an obstacle on the left (zeta > 0) pushes right. Dead
        // ahead (zeta = 0) goes left, a fixed choice so that runs are reproducible.
        let left = [-motion[1], motion[0]];
        let side = if zeta > 0.0 { -1.0 } else { 1.0 };
        let lateral = mag * (-spec.obstacle_angle_decay_per_rad * zeta.abs()).exp();
        f[0] += side * lateral * left[0];
        f[1] += side * lateral * left[1];
    }
    f
}

/// The bounds `[lo, hi]` on the forward speed v that keep a distance `gap_m` to a bound from
/// shrinking faster than `rate_per_s * gap_m`. `away` is the unit vector from the thing kept
/// away to the robot, `heading` the robot's, `other_rate_mps` the rate at which the gap
/// changes by the other side's motion alone (for the person, `-V_h . away`). `None` when the
/// forward speed hardly acts on the gap.
fn barrier_bounds(
    away: [f64; 2],
    heading: [f64; 2],
    gap_m: f64,
    other_rate_mps: f64,
    rate_per_s: f64,
) -> Option<(f64, f64)> {
    // gap' = v (h . away) + other_rate >= -rate gap.
    let c = heading[0] * away[0] + heading[1] * away[1];
    if c.abs() < BARRIER_MIN_COS {
        return None;
    }
    let need = (-rate_per_s * gap_m - other_rate_mps) / c;
    Some(if c > 0.0 {
        (need, f64::INFINITY)
    } else {
        (f64::NEG_INFINITY, need)
    })
}

/// The improved follower behind the [`Controller`] trait.
#[derive(Debug, Clone)]
pub struct ImpedancePlus {
    spec: ImpedancePlusSpec,
    model: ModelSpec,
    d_m: f64,
    robot_radius_m: f64,
    /// The compliant reference point `X_c` and its velocity, world frame; `None` until the
    /// first tick with a person, when it starts at the robot.
    reference: Option<([f64; 2], [f64; 2])>,
    /// Whether the tracker drives backwards (kept between ticks for hysteresis).
    reversing: bool,
    /// The velocities `(v, w)` asked for at the previous tick: the acceleration limits act
    /// on these, not on the measured velocities, which lag the command by the drive's
    /// response time and would cap the acceleration far below the limit.
    last_target: Option<(f64, f64)>,
    /// The spring target's velocity `V_g` at the previous tick, for its feedforward.
    last_goal_velocity: Option<[f64; 2]>,
    /// The search while the person is unseen; `None` while they are seen.
    lost: Option<Search>,
}

/// How far along the tracker's prediction (s after the person was last seen) the improved
/// follower's sweep looks: the prediction runs on at the last velocity, through walls.
pub const LOST_PREDICT_S: f64 = 1.0;
/// Within this distance of its place behind the last-seen point (m), or this long after the
/// loss (s), the improved follower stops going there and sweeps.
pub const SEARCH_ARRIVE_M: f64 = 0.4;
/// See [`SEARCH_ARRIVE_M`].
pub const SEARCH_GO_MAX_S: f64 = 8.0;
/// The sweep: the heading swings this far (rad) either side of the last bearing of the
/// person, with this period (s).
pub const SWEEP_HALF_RAD: f64 = 1.2;
/// See [`SWEEP_HALF_RAD`].
pub const SWEEP_PERIOD_S: f64 = 6.0;

/// The improved follower's search for an unseen person: go to where they were last seen,
/// then turn towards the bearing of the prediction and sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Search {
    /// Where the robot goes, world frame, m.
    pub goal_in_world_m: [f64; 2],
    /// When the person was lost (the first unseen tick), s.
    pub since_s: f64,
    /// When the sweep began, s; `None` while going to the goal.
    pub sweep_from_s: Option<f64>,
    /// While going: the way the person went (the heading of the goal's standing person);
    /// sweeping: the bearing of the prediction from the robot when the sweep began. World
    /// frame, rad.
    pub bearing_rad: f64,
}

/// What one tick computed, for diagnostics and tests.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlusState {
    /// The reference point `X_c`, world frame, m.
    pub reference_in_world_m: [f64; 2],
    /// The velocity the tracker asks of the centroid, world frame, m/s.
    pub velocity_command_in_world_mps: [f64; 2],
    /// The social repulsion on the reference point, N.
    pub repulsion_force_in_world_n: [f64; 2],
    /// The sum of the obstacle forces on the reference point, N.
    pub obstacle_force_in_world_n: [f64; 2],
    /// Whether the robot drives backwards.
    pub reversing: bool,
}

impl ImpedancePlus {
    /// From a validated `[controller.impedance_plus]` table, the model (2) the references are
    /// shaped for, the centroid offset `d_m` and the radius of the robot's footprint.
    pub fn new(spec: ImpedancePlusSpec, model: ModelSpec, d_m: f64, robot_radius_m: f64) -> Self {
        Self {
            spec,
            model,
            d_m,
            robot_radius_m,
            reference: None,
            reversing: false,
            last_target: None,
            last_goal_velocity: None,
            lost: None,
        }
    }

    /// The search under way, if the person is unseen.
    pub fn search(&self) -> Option<&Search> {
        self.lost.as_ref()
    }

    /// One tick of the search for an unseen person (`target` is the tracker's prediction):
    /// the law itself follows a person standing where the person was last seen, facing the
    /// way they went, so the robot comes to `rho_d` behind that point (round corners, as the
    /// obstacle forces steer it); there, or after `SEARCH_GO_MAX_S`, it turns to the bearing
    /// of the prediction and sweeps.
    fn search_step(&mut self, obs: &Observation, target: &super::PersonObservation) -> Command {
        let s = self.spec;
        let robot = obs.robot;
        let x_r = robot.pose.position();
        let theta = robot.pose.theta_rad;
        // Where the person was last seen: the prediction taken back by its age. It was in
        // sight from near here, so the way there is likely free.
        let [vx, vy] = target.velocity_in_world_mps;
        let seen_at = [
            target.pose.x_m - vx * target.age_s,
            target.pose.y_m - vy * target.age_s,
        ];
        let went = if vx.hypot(vy) > 0.1 {
            vy.atan2(vx)
        } else {
            target.pose.theta_rad
        };
        let lost = *self.lost.get_or_insert(Search {
            goal_in_world_m: seen_at,
            since_s: obs.time_s,
            sweep_from_s: None,
            bearing_rad: went,
        });
        if lost.sweep_from_s.is_none() {
            let place = lost.bearing_rad + s.alpha_d_rad;
            let x_d = [
                lost.goal_in_world_m[0] + s.rho_d_m * place.cos(),
                lost.goal_in_world_m[1] + s.rho_d_m * place.sin(),
            ];
            let arrived = (x_d[0] - x_r[0]).hypot(x_d[1] - x_r[1]) < SEARCH_ARRIVE_M;
            if !arrived && obs.time_s - lost.since_s <= SEARCH_GO_MAX_S {
                let mut standing = obs.clone();
                standing.target = Some(super::PersonObservation {
                    pose: crate::math::Pose2::new(
                        lost.goal_in_world_m[0],
                        lost.goal_in_world_m[1],
                        lost.bearing_rad,
                    ),
                    ..Default::default()
                });
                if let Some((command, _, _)) = self.step(&standing) {
                    return command;
                }
            }
            // The sweep centres on the bearing of the prediction (the way they went), taken
            // at most LOST_PREDICT_S on: the prediction runs on through walls.
            let ahead = target.age_s.min(LOST_PREDICT_S);
            let p = [seen_at[0] + vx * ahead, seen_at[1] + vy * ahead];
            let (dx, dy) = (p[0] - x_r[0], p[1] - x_r[1]);
            let search = self.lost.as_mut().expect("a search under way");
            search.sweep_from_s = Some(obs.time_s);
            search.bearing_rad = if dx.hypot(dy) > 1e-6 {
                dy.atan2(dx)
            } else {
                theta
            };
        }
        let lost = *self.lost.as_ref().expect("a search under way");
        let from = lost.sweep_from_s.expect("sweeping");
        let phase = 2.0 * std::f64::consts::PI * (obs.time_s - from) / SWEEP_PERIOD_S;
        let want = lost.bearing_rad + SWEEP_HALF_RAD * phase.sin();
        let (v, w) = (0.0f64, s.direction_gain_per_s * wrap_angle(want - theta));
        // The actuator limits of the law, from the previous targets.
        let t = obs.period_s.max(1e-3);
        let (v0, w0) = self.last_target.unwrap_or((robot.v_mps, robot.w_radps));
        let v = v
            .max(v0 - s.max_brake_mps2.max(s.max_accel_mps2) * t)
            .min(v0 + s.max_accel_mps2 * t);
        let w = w
            .max(w0 - s.max_angular_accel_radps2 * t)
            .min(w0 + s.max_angular_accel_radps2 * t)
            .max(-s.max_turn_rate_radps)
            .min(s.max_turn_rate_radps);
        self.last_target = Some((v, w));
        Command::tracking(v, w, &robot, &self.model, s.response_time_s)
    }

    /// The parameters in use.
    pub fn spec(&self) -> &ImpedancePlusSpec {
        &self.spec
    }

    /// The forces on a reference point at `x_c` moving along `motion`: the social repulsion
    /// (with its magnitude) and the sum of the obstacle forces, N.
    fn forces(
        &self,
        x_c: [f64; 2],
        motion: [f64; 2],
        person_m: [f64; 2],
        person_heading_rad: f64,
        obstacles: &[ObstacleEstimate],
    ) -> (f64, [f64; 2], [f64; 2]) {
        let s = &self.spec;
        let rho = (x_c[0] - person_m[0]).hypot(x_c[1] - person_m[1]);
        let f = repulsion_magnitude_n(rho, s.rho_d_m, s.repulsion_gain_n, s.repulsion_exponent);
        let f_i = repulsion_force_in_world_n(x_c, person_m, person_heading_rad + s.alpha_d_rad, f);
        let mut f_ob = [0.0, 0.0];
        for o in obstacles {
            let g = obstacle_force_in_world_n(x_c, motion, o, s);
            f_ob[0] += g[0];
            f_ob[1] += g[1];
        }
        (f, f_i, f_ob)
    }

    /// One tick of the law, with its intermediate state.
    pub fn step(&mut self, obs: &Observation) -> Option<(Command, PlusState, f64)> {
        let target = obs.target?;
        let s = self.spec;
        let robot = obs.robot;
        let theta = robot.pose.theta_rad;
        let heading = [theta.cos(), theta.sin()];
        let x_r = robot.pose.position();
        // X_r' = A [v, w] (erratum 1's sign).
        let x_r_dot = [
            robot.v_mps * heading[0] - self.d_m * robot.w_radps * heading[1],
            robot.v_mps * heading[1] + self.d_m * robot.w_radps * heading[0],
        ];
        let x_h = target.pose.position();
        let theta_h = target.pose.theta_rad;
        let v_h = target.velocity_in_world_mps;
        let w_h = target.w_radps;

        // Desired point (6) and its velocity (erratum 8).
        let phi_d = s.alpha_d_rad + theta_h;
        let x_d = [
            x_h[0] + s.rho_d_m * phi_d.cos(),
            x_h[1] + s.rho_d_m * phi_d.sin(),
        ];
        let x_d_dot = [
            v_h[0] - s.rho_d_m * w_h * phi_d.sin(),
            v_h[1] + s.rho_d_m * w_h * phi_d.cos(),
        ];

        let fresh = self.reference.is_none();
        let (mut x_c, mut v_c) = self.reference.unwrap_or((x_r, x_r_dot));

        // The spring's target: X_d, or, when X_d lies far round the person from X_c, a point
        // on the rho_d ring ORBIT_STEP_RAD round from X_c towards it, moving with the person.
        let a_c = (x_c[1] - x_h[1]).atan2(x_c[0] - x_h[0]);
        let delta = wrap_angle(phi_d - a_c);
        let (x_g, v_g) = if delta.abs() > ORBIT_STEP_RAD {
            let a = a_c + ORBIT_STEP_RAD * delta.signum();
            (
                [x_h[0] + s.rho_d_m * a.cos(), x_h[1] + s.rho_d_m * a.sin()],
                v_h,
            )
        } else {
            (x_d, x_d_dot)
        };
        // Feedforward of the target's velocity: a new reference moves with its target, and a
        // change of V_g moves X_c' with it (the impulse of X_g'' integrated), so the impedance
        // acts on the error X_c - X_g alone. Through the damping only, X_c' would lag a
        // velocity step by the step response of i, b, k (0.08 m at 0.8 m/s).
        match self.last_goal_velocity {
            Some(prev) if !fresh => {
                v_c[0] += v_g[0] - prev[0];
                v_c[1] += v_g[1] - prev[1];
            }
            _ => v_c = v_g,
        }
        self.last_goal_velocity = Some(v_g);

        // The direction the reference moves in, for the sideways part of obstacle forces.
        let motion = {
            let (mx, my) = if v_g[0].hypot(v_g[1]) > 0.05 {
                (v_g[0], v_g[1])
            } else {
                (heading[0], heading[1])
            };
            let n = mx.hypot(my);
            [mx / n, my / n]
        };

        // Impedance of the reference point: i (X_c'' ) + b (X_c' - V_g) + k (X_c - X_g) = F.
        // X_g'' enters as the feedforward above (a change of V_g per tick), not as a
        // differenced acceleration inside the loop, which would add one-tick impulses.
        let period = obs.period_s.max(0.0);
        let n = (period / REFERENCE_STEP_S).ceil().max(1.0) as usize;
        let h = period / n as f64;
        let mut last = (0.0, [0.0; 2], [0.0; 2]);
        for _ in 0..n {
            last = self.forces(x_c, motion, x_h, theta_h, &obs.obstacles);
            let (_, f_i, f_ob) = last;
            for j in 0..2 {
                let acc = (f_i[j] + f_ob[j]
                    - s.damping_nspm * (v_c[j] - v_g[j])
                    - s.stiffness_npm * (x_c[j] - x_g[j]))
                    / s.inertia_kg;
                v_c[j] += acc * h;
                x_c[j] += v_c[j] * h;
            }
        }
        // Anti-windup: keep the reference within max_lead of the robot, and no faster than
        // the robot may drive.
        let lead = [x_c[0] - x_r[0], x_c[1] - x_r[1]];
        let lead_m = lead[0].hypot(lead[1]);
        if lead_m > s.max_lead_m {
            let k = s.max_lead_m / lead_m;
            x_c = [x_r[0] + lead[0] * k, x_r[1] + lead[1] * k];
        }
        let v_c_mps = v_c[0].hypot(v_c[1]);
        if v_c_mps > s.max_speed_mps {
            let k = s.max_speed_mps / v_c_mps;
            v_c = [v_c[0] * k, v_c[1] * k];
        }
        if !(x_c.iter().chain(&v_c).all(|x| x.is_finite())) {
            // A non-finite input (a diverged tracker) must not poison the state for ever.
            x_c = x_r;
            v_c = x_r_dot;
        }
        self.reference = Some((x_c, v_c));

        // Tracker: V = X_c' + k_p (X_c - X_r).
        let vel = [
            v_c[0] + s.tracking_gain_per_s * (x_c[0] - x_r[0]),
            v_c[1] + s.tracking_gain_per_s * (x_c[1] - x_r[1]),
        ];
        let speed = vel[0].hypot(vel[1]);

        // Reverse (without turning round) only while the person is in front: that is backing
        // away from them. With the person behind, turn round and drive forwards.
        let bearing_person = wrap_angle((x_h[1] - x_r[1]).atan2(x_h[0] - x_r[0]) - theta);
        let along = vel[0] * heading[0] + vel[1] * heading[1];
        if self.reversing {
            if along > 0.0 || bearing_person.abs() > FRAC_PI_2 + REVERSE_HYSTERESIS_RAD {
                self.reversing = false;
            }
        } else if along < 0.0 && bearing_person.abs() < FRAC_PI_2 - REVERSE_HYSTERESIS_RAD {
            self.reversing = true;
        }
        let dir_err = if speed > 1e-9 {
            let e = wrap_angle(vel[1].atan2(vel[0]) - theta);
            if self.reversing {
                wrap_angle(e - std::f64::consts::PI)
            } else {
                e
            }
        } else {
            0.0
        };
        let mut v = if self.reversing {
            along.min(0.0)
        } else {
            along.max(0.0)
        };
        // Steer along the motion when there is motion, align with the person when not.
        let blend = speed / (speed + s.blend_speed_mps);
        let beta = wrap_angle(theta_h - theta);
        let mut w =
            blend * s.direction_gain_per_s * dir_err + (1.0 - blend) * s.heading_gain_per_s * beta;

        // Barriers on the forward speed: obstacles, then the person, whose bound wins where
        // the two conflict.
        let limits = (-s.max_reverse_mps, s.max_speed_mps);
        let within = |(lo, hi): (f64, f64), b: Option<(f64, f64)>| match b {
            Some((l, u)) => (lo.max(l.min(limits.1)), hi.min(u.max(limits.0))),
            None => (lo, hi),
        };
        let mut bounds = limits;
        for o in &obs.obstacles {
            let dx = x_r[0] - o.center_in_world_m[0];
            let dy = x_r[1] - o.center_in_world_m[1];
            let c = dx.hypot(dy);
            let gap = c - o.radius_m - self.robot_radius_m - s.min_obstacle_gap_m;
            if c > 1e-9 && gap < BARRIER_RANGE_M {
                let b = barrier_bounds([dx / c, dy / c], heading, gap, 0.0, s.barrier_rate_per_s);
                bounds = within(bounds, b);
            }
        }
        let (px, py) = (x_r[0] - x_h[0], x_r[1] - x_h[1]);
        let rho = px.hypot(py);
        if rho > 1e-9 {
            let away = [px / rho, py / rho];
            // The person's own motion changes rho at -V_h . away.
            let person_rate = -(v_h[0] * away[0] + v_h[1] * away[1]);
            let b = barrier_bounds(
                away,
                heading,
                rho - s.min_person_distance_m,
                person_rate,
                s.barrier_rate_per_s,
            );
            let both = within(bounds, b);
            bounds = if both.0 <= both.1 {
                both
            } else {
                within(limits, b)
            };
        }
        let (lo, hi) = bounds;
        v = v.max(lo).min(hi);

        // Actuator limits: acceleration over the period from the previous targets, then speed
        // and turn rate. max/min, not clamp: a NaN must not panic.
        let t = period.max(1e-3);
        let (v0, w0) = self.last_target.unwrap_or((robot.v_mps, robot.w_radps));
        // A barrier that the comfortable acceleration cannot meet may brake harder.
        let down = if hi < v0 - s.max_accel_mps2 * t {
            s.max_brake_mps2.max(s.max_accel_mps2)
        } else {
            s.max_accel_mps2
        };
        // While the robot falls behind (the reference ahead moves faster than the robot:
        // start-up, the person speeding up) it may accelerate harder: the comfort limit alone
        // lags v^2 / (2 a_max). Once the gap closes, the comfort limit applies again.
        let lead_along = (x_c[0] - x_r[0]) * heading[0] + (x_c[1] - x_r[1]) * heading[1];
        let moving_away = v_c[0] * heading[0] + v_c[1] * heading[1] > robot.v_mps;
        let catch_up = !self.reversing && lead_along > 0.0 && moving_away;
        let comfort_up = if catch_up {
            s.catch_up_accel_mps2.max(s.max_accel_mps2)
        } else {
            s.max_accel_mps2
        };
        let up = if lo > v0 + comfort_up * t {
            s.max_brake_mps2.max(comfort_up)
        } else {
            comfort_up
        };
        v = v
            .max(v0 - down * t)
            .min(v0 + up * t)
            .max(-s.max_reverse_mps)
            .min(s.max_speed_mps);
        w = w
            .max(w0 - s.max_angular_accel_radps2 * t)
            .min(w0 + s.max_angular_accel_radps2 * t)
            .max(-s.max_turn_rate_radps)
            .min(s.max_turn_rate_radps);
        self.last_target = if v.is_finite() && w.is_finite() {
            Some((v, w))
        } else {
            None
        };

        let command = Command::tracking(v, w, &robot, &self.model, s.response_time_s);
        let (f, f_i, f_ob) = last;
        Some((
            command,
            PlusState {
                reference_in_world_m: x_c,
                velocity_command_in_world_mps: vel,
                repulsion_force_in_world_n: f_i,
                obstacle_force_in_world_n: f_ob,
                reversing: self.reversing,
            },
            f,
        ))
    }
}

impl Controller for ImpedancePlus {
    fn name(&self) -> &'static str {
        "impedance_plus"
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        Some(super::encode_state(&(
            &self.reference,
            self.reversing,
            &self.last_target,
            &self.last_goal_velocity,
            &self.lost,
        )))
    }

    fn restore_state(&mut self, state: &[u8]) -> Result<(), super::StateError> {
        let (reference, reversing, last_target, last_goal_velocity, lost) =
            super::decode_state(state)?;
        self.reference = reference;
        self.reversing = reversing;
        self.last_target = last_target;
        self.last_goal_velocity = last_goal_velocity;
        self.lost = lost;
        Ok(())
    }

    fn tick(&mut self, obs: &Observation) -> Output {
        if let Some(target) = obs.target {
            if !target.visible {
                let command = self.search_step(obs, &target);
                return Output {
                    command,
                    diagnostics: Diagnostics::default(),
                };
            }
            if self.lost.take().is_some() {
                // Found again: the law starts afresh from where the robot is.
                self.reference = None;
                self.last_goal_velocity = None;
            }
        }
        let Some((command, state, f_n)) = self.step(obs) else {
            // No one to follow: stop, and start the reference afresh when someone appears.
            self.reference = None;
            self.last_target = None;
            self.last_goal_velocity = None;
            return Output::default();
        };
        Output {
            command,
            diagnostics: Diagnostics {
                interaction_force_n: Some(state.repulsion_force_in_world_n),
                repulsion_n: Some(f_n),
                ..Diagnostics::default()
            },
        }
    }
}

#[cfg(test)]
mod tests;
