//! The benchmark's per-episode metrics (`proxemic bench suite`, `docs/metrics.md`, "Benchmark
//! metrics"): what [`Metrics`] does not measure (filtered motion, stalls, near misses, time to
//! collision, who approached whom), observed beside it, and [`columns`], the suite's table of
//! one episode built from both. `summary.json` is unchanged: these are the suite's alone.
//!
//! The accumulator ([`EpisodeMetrics::observe`]) takes plain samples ([`StepSample`]), so that
//! tests feed it constructed traces; its [`Observer`](crate::runner::Observer) builds them from
//! the simulation.

use super::Metrics;
use crate::proxemics::{INTIMATE_M, PERSONAL_M, SOCIAL_M};
use crate::sim::Sim;
use std::collections::BTreeMap;

/// Time constant of each of the two first-order low-passes the speed goes through before it is
/// differentiated into acceleration and jerk, s. Two in cascade are a critically damped
/// second-order filter (-3 dB at about 1 Hz): a 50 Hz command step leaves a bounded jerk of
/// at most `dv / tau^2` instead of `dv / dt^2`.
pub const SPEED_FILTER_TAU_S: f64 = 0.1;
/// Below this speed the robot counts as standing, m/s.
pub const STALL_SPEED_MPS: f64 = 0.05;
/// Above this speed the target counts as walking, m/s (a stall is standing while it walks).
pub const TARGET_WALKING_MPS: f64 = 0.2;
/// A near miss: the smallest surface gap to a bystander falls into `[low, high)` m.
pub const NEAR_MISS_BAND_M: [f64; 2] = [0.25, 0.5];

/// One person as the episode metrics see them at a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersonSample<'a> {
    /// The person's id (bystanders are told apart by it).
    pub id: &'a str,
    /// Centre, m.
    pub pos_in_world_m: [f64; 2],
    /// Velocity, m/s.
    pub vel_in_world_mps: [f64; 2],
    /// Body radius, m.
    pub radius_m: f64,
}

/// The state at one physics step, before the step.
#[derive(Debug, Clone, PartialEq)]
pub struct StepSample<'a> {
    /// Step length, s.
    pub dt_s: f64,
    /// The robot's centroid, m.
    pub robot_pos_in_world_m: [f64; 2],
    /// The robot's heading, rad.
    pub robot_heading_rad: f64,
    /// The robot's forward speed, m/s.
    pub robot_v_mps: f64,
    /// The radius of the circle round the robot's footprint, m.
    pub robot_radius_m: f64,
    /// The target, if there is one.
    pub target: Option<PersonSample<'a>>,
    /// Everyone else.
    pub bystanders: Vec<PersonSample<'a>>,
}

/// Min, time-weighted mean and max of a magnitude over an episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Range {
    /// Smallest value.
    pub min: f64,
    /// Time-weighted mean.
    pub mean: f64,
    /// Largest value.
    pub max: f64,
}

#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Acc {
    min: f64,
    max: f64,
    sum: f64,
    weight_s: f64,
}

impl Acc {
    fn add(&mut self, x: f64, dt_s: f64) {
        if self.weight_s == 0.0 {
            (self.min, self.max) = (x, x);
        }
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        self.sum += x * dt_s;
        self.weight_s += dt_s;
    }

    fn range(&self) -> Option<Range> {
        (self.weight_s > 0.0).then(|| Range {
            min: self.min,
            mean: self.sum / self.weight_s,
            max: self.max,
        })
    }
}

/// Bystander intrusions split by who approached (SEAN): entries counted as they happen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Intrusions {
    /// Entries into a bystander's intimate zone (< 0.45 m) the robot made.
    pub intimate_robot: u64,
    /// Entries into a bystander's intimate zone the bystander made.
    pub intimate_person: u64,
    /// Entries into a bystander's personal zone (< 1.2 m) the robot made.
    pub personal_robot: u64,
    /// Entries into a bystander's personal zone the bystander made.
    pub personal_person: u64,
}

/// The running episode metrics of one robot.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpisodeMetrics {
    /// |v| over the episode, m/s.
    speed: Acc,
    /// |dv_f/dt| of the filtered speed, m/s^2.
    accel: Acc,
    /// |d^2v_f/dt^2| of the filtered speed, m/s^3.
    jerk: Acc,
    /// The two filter stages, and the previous filtered speed and acceleration.
    filter: Option<[f64; 2]>,
    last_accel_mps2: Option<f64>,
    /// Seconds standing while the target walks.
    pub stalled_s: f64,
    /// Entries of the smallest bystander gap into the near-miss band from above it.
    pub near_misses: u64,
    /// Seconds with the smallest bystander gap in the near-miss band.
    pub near_miss_s: f64,
    near: bool,
    /// Smallest constant-velocity time to collision with anyone, s (infinite if never).
    pub min_ttc_s: f64,
    /// Bystander intrusions by who approached.
    pub intrusions: Intrusions,
    /// The zone each bystander inside the robot's personal zone is in (true: intimate).
    inside: BTreeMap<String, bool>,
    /// Distance to the target at the end, m.
    pub end_rho_m: Option<f64>,
    steps: u64,
}

impl EpisodeMetrics {
    /// Metrics before the first sample.
    pub fn new() -> EpisodeMetrics {
        EpisodeMetrics {
            min_ttc_s: f64::INFINITY,
            ..EpisodeMetrics::default()
        }
    }

    /// |v| (raw), m/s.
    pub fn speed(&self) -> Option<Range> {
        self.speed.range()
    }

    /// |a| of the filtered speed, m/s^2.
    pub fn acceleration(&self) -> Option<Range> {
        self.accel.range()
    }

    /// |jerk| of the filtered speed, m/s^3.
    pub fn jerk(&self) -> Option<Range> {
        self.jerk.range()
    }

    /// Folds in one step.
    pub fn observe(&mut self, s: &StepSample<'_>) {
        let dt = s.dt_s;
        self.steps += 1;
        let v = s.robot_v_mps;
        self.speed.add(v.abs(), dt);
        // Backward-Euler discretisation of 1 / (tau s + 1), twice.
        let k = dt / (SPEED_FILTER_TAU_S + dt);
        let [y1, y2] = self.filter.unwrap_or([v, v]);
        let y1n = y1 + k * (v - y1);
        let y2n = y2 + k * (y1n - y2);
        if self.filter.is_some() {
            let a = (y2n - y2) / dt;
            self.accel.add(a.abs(), dt);
            if let Some(a0) = self.last_accel_mps2 {
                self.jerk.add(((a - a0) / dt).abs(), dt);
            }
            self.last_accel_mps2 = Some(a);
        }
        self.filter = Some([y1n, y2n]);

        let robot_vel = [v * s.robot_heading_rad.cos(), v * s.robot_heading_rad.sin()];
        if let Some(t) = &s.target {
            let speed = t.vel_in_world_mps[0].hypot(t.vel_in_world_mps[1]);
            if v.abs() < STALL_SPEED_MPS && speed > TARGET_WALKING_MPS {
                self.stalled_s += dt;
            }
            self.end_rho_m = Some(distance(s.robot_pos_in_world_m, t.pos_in_world_m));
        }
        let everyone = s.target.iter().chain(&s.bystanders);
        for p in everyone {
            let ttc = time_to_collision_s(
                s.robot_pos_in_world_m,
                robot_vel,
                s.robot_radius_m,
                p.pos_in_world_m,
                p.vel_in_world_mps,
                p.radius_m,
            );
            self.min_ttc_s = self.min_ttc_s.min(ttc);
        }
        let mut min_gap = f64::INFINITY;
        for p in &s.bystanders {
            let d = distance(s.robot_pos_in_world_m, p.pos_in_world_m);
            min_gap = min_gap.min(d - s.robot_radius_m - p.radius_m);
            let was = self.inside.get(p.id).copied();
            if d >= PERSONAL_M {
                if was.is_some() {
                    self.inside.remove(p.id);
                }
                continue;
            }
            let intimate = d < INTIMATE_M;
            // Who closed the gap: the larger closing speed along the line between them.
            let u = [
                (p.pos_in_world_m[0] - s.robot_pos_in_world_m[0]) / d.max(1e-9),
                (p.pos_in_world_m[1] - s.robot_pos_in_world_m[1]) / d.max(1e-9),
            ];
            let robot_closing = robot_vel[0] * u[0] + robot_vel[1] * u[1];
            let person_closing = -(p.vel_in_world_mps[0] * u[0] + p.vel_in_world_mps[1] * u[1]);
            let by_robot = robot_closing >= person_closing;
            let n = &mut self.intrusions;
            if was.is_none() {
                *if by_robot {
                    &mut n.personal_robot
                } else {
                    &mut n.personal_person
                } += 1;
            }
            if intimate && was != Some(true) {
                *if by_robot {
                    &mut n.intimate_robot
                } else {
                    &mut n.intimate_person
                } += 1;
            }
            match self.inside.get_mut(p.id) {
                Some(z) => *z = intimate,
                None => {
                    self.inside.insert(p.id.to_string(), intimate);
                }
            }
        }
        let [low, high] = NEAR_MISS_BAND_M;
        let in_band = (low..high).contains(&min_gap);
        if in_band {
            self.near_miss_s += dt;
            if !self.near {
                self.near_misses += 1;
            }
        }
        self.near = min_gap < high;
    }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// When two discs moving at constant velocities first touch, s from now: 0 if they already
/// overlap, infinite if they never will.
pub fn time_to_collision_s(
    a_pos_m: [f64; 2],
    a_vel_mps: [f64; 2],
    a_radius_m: f64,
    b_pos_m: [f64; 2],
    b_vel_mps: [f64; 2],
    b_radius_m: f64,
) -> f64 {
    let r = [b_pos_m[0] - a_pos_m[0], b_pos_m[1] - a_pos_m[1]];
    let w = [b_vel_mps[0] - a_vel_mps[0], b_vel_mps[1] - a_vel_mps[1]];
    let reach = a_radius_m + b_radius_m;
    let c = r[0] * r[0] + r[1] * r[1] - reach * reach;
    if c <= 0.0 {
        return 0.0;
    }
    let a = w[0] * w[0] + w[1] * w[1];
    let b = 2.0 * (r[0] * w[0] + r[1] * w[1]);
    let disc = b * b - 4.0 * a * c;
    if a < 1e-12 || b >= 0.0 || disc < 0.0 {
        return f64::INFINITY;
    }
    (-b - disc.sqrt()) / (2.0 * a)
}

/// The episode metrics observe every physics step of `[robot]` and the target's distance at
/// the end.
impl crate::runner::Observer for EpisodeMetrics {
    fn on_step(&mut self, sim: &Sim) -> Result<(), crate::runner::ObserverError> {
        let robot = sim.robot_state_of(0);
        let target = sim.target_index();
        fn sample(p: &crate::sim::people::Person) -> PersonSample<'_> {
            PersonSample {
                id: p.id.as_str(),
                pos_in_world_m: p.motion.pose.position(),
                vel_in_world_mps: p.motion.velocity_mps,
                radius_m: p.radius_m,
            }
        }
        let people = sim.people();
        let bystanders = people
            .iter()
            .enumerate()
            .filter(|&(i, _)| Some(i) != target)
            .map(|(_, p)| p)
            .chain(sim.crowd())
            .map(sample)
            .collect();
        let s = StepSample {
            dt_s: sim.dt_s(),
            robot_pos_in_world_m: robot.pose.position(),
            robot_heading_rad: robot.pose.theta_rad,
            robot_v_mps: robot.v_mps,
            robot_radius_m: sim.world().spec.robot.footprint.bounding_radius_m(),
            target: target.map(|t| sample(&people[t])),
            bystanders,
        };
        self.observe(&s);
        Ok(())
    }

    fn on_end(&mut self, sim: &Sim) -> Result<(), crate::runner::ObserverError> {
        if let Some(t) = sim.target_index() {
            let robot = sim.robot_state_of(0).pose.position();
            self.end_rho_m = Some(distance(robot, sim.people()[t].motion.pose.position()));
        }
        Ok(())
    }
}

/// Whether an episode succeeded: the summary's `following.success` (no contact with a wall,
/// box, obstacle or person, and at the end the target within the social zone, 3.6 m, and seen
/// by a line-of-sight tracker); false without a target.
pub fn success(base: &Metrics) -> bool {
    base.following.as_ref().is_some_and(|f| f.success)
}

/// The target is not within the social zone at the end (or there is none): the robot lost it
/// by the time the episode ran out.
fn timed_out(episode: &EpisodeMetrics) -> bool {
    episode.end_rho_m.is_none_or(|rho| rho >= SOCIAL_M)
}

/// The suite's metrics of one episode, in their fixed order, from the summary's metrics
/// `base` and `episode` (`None`: undefined, e.g. no bystander came near for a time to
/// collision). `docs/metrics.md` defines each. The perception metrics (visibility ratio,
/// losses, time to re-acquire) are those of the summary's `perception` block, `None` without
/// a line-of-sight tracker.
pub fn columns(base: &Metrics, episode: &EpisodeMetrics) -> Vec<(&'static str, Option<f64>)> {
    let count = |kinds: &[&str]| {
        base.collisions
            .iter()
            .filter(|c| kinds.contains(&c.with))
            .map(|c| c.count)
            .sum::<u64>() as f64
    };
    let finite = |x: f64| x.is_finite().then_some(x);
    let covered = base.covered_s;
    let share = |s: f64| (covered > 0.0).then(|| s / covered);
    let z = &base.target_zone_time;
    let f = base.following.as_ref();
    let mo = &base.motion;
    let p = base.perception.as_ref();
    let min_person = f
        .map_or(f64::INFINITY, |f| f.min_rho_m)
        .min(base.bystanders.closest_m);
    let irregularity = (mo.path_m > 0.0).then(|| {
        let target_turn = f.map_or(0.0, |f| f.target_heading_change_rad);
        (mo.heading_change_rad - target_turn).max(0.0) / mo.path_m
    });
    let n = &episode.intrusions;
    let (speed, accel, jerk) = (episode.speed(), episode.acceleration(), episode.jerk());
    vec![
        ("success", Some(success(base) as u8 as f64)),
        ("collisions_wall", Some(count(&["wall", "box", "obstacle"]))),
        ("collisions_person", Some(count(&["person"]))),
        ("collisions_robot", Some(count(&["robot"]))),
        ("timeout", Some(timed_out(episode) as u8 as f64)),
        ("stalled_s", Some(episode.stalled_s)),
        ("path_m", Some(mo.path_m)),
        ("intimate_share", share(z.intimate_s)),
        ("personal_share", share(z.personal_s)),
        ("social_share", share(z.social_s)),
        ("public_share", share(z.public_s)),
        ("intimate_intrusions_robot", Some(n.intimate_robot as f64)),
        ("intimate_intrusions_person", Some(n.intimate_person as f64)),
        ("personal_intrusions_robot", Some(n.personal_robot as f64)),
        ("personal_intrusions_person", Some(n.personal_person as f64)),
        ("min_person_distance_m", finite(min_person)),
        ("near_misses", Some(episode.near_misses as f64)),
        ("near_miss_s", Some(episode.near_miss_s)),
        ("min_ttc_s", finite(episode.min_ttc_s)),
        ("speed_min_mps", speed.map(|r| r.min)),
        ("speed_mean_mps", speed.map(|r| r.mean)),
        ("speed_max_mps", speed.map(|r| r.max)),
        ("accel_min_mps2", accel.map(|r| r.min)),
        ("accel_mean_mps2", accel.map(|r| r.mean)),
        ("accel_max_mps2", accel.map(|r| r.max)),
        ("jerk_min_mps3", jerk.map(|r| r.min)),
        ("jerk_mean_mps3", jerk.map(|r| r.mean)),
        ("jerk_max_mps3", jerk.map(|r| r.max)),
        ("path_irregularity_radpm", irregularity),
        ("rho_error_rms_m", f.and_then(|f| f.rho_error_rms_run_m)),
        (
            "heading_error_rms_rad",
            f.and_then(|f| f.alpha_error_rms_run_rad),
        ),
        ("visible_fraction", p.map(|p| p.visible_fraction)),
        ("losses", p.map(|p| p.losses as f64)),
        ("longest_loss_s", p.map(|p| p.longest_loss_s)),
        ("reacquire_mean_s", p.and_then(|p| p.reacquire_mean_s)),
        ("wrong_person_s", p.map(|p| p.wrong_person_s)),
        ("simulated_s", Some(covered)),
    ]
}

/// The names [`columns`] gives, in its order.
pub fn names() -> Vec<&'static str> {
    columns(&Metrics::empty(&[], true, 1.0), &EpisodeMetrics::new())
        .into_iter()
        .map(|(k, _)| k)
        .collect()
}

#[cfg(test)]
mod tests;
