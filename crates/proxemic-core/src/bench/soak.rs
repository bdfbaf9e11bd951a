//! The soak behind `proxemic bench soak`: a long run of a crowded closed room with two
//! followers and their lidars, checked every simulated second by [`SoakChecks`], with the
//! process's memory sampled along the way. Nothing may be lost (everyone stays in the room,
//! the groups keep their head count, flow walkers leave only where they are meant to) and
//! nothing may be silent (a divergence, a penetration or a memory leak is a failure, not a
//! log line).
//!
//! The world is built in code ([`soak_world`]) rather than shipped in `worlds/`: every shipped
//! world is digested by `tests/digests.rs`, and an hour of it would make that test slow.

use crate::runner::{Observer, ObserverError, RunEnd, Runner};
use crate::sim::Sim;
use crate::sim::surfaces::Surfaces;
use crate::world::{Region, World, WorldError};
use std::collections::BTreeMap;
use std::fmt::{self, Write as _};
use std::time::Instant;

/// Width of the soak's room (x), m.
pub const ROOM_WIDTH_M: f64 = 40.0;
/// Depth of the soak's room (y), m.
pub const ROOM_DEPTH_M: f64 = 30.0;

/// How far a body may overlap a wall or an obstacle before it counts as inside it, m.
///
/// Rapier's `allowed_linear_error` at the scene's length unit of 1 m: the overlap its solver
/// leaves in a resting contact on purpose. The crowd's own step leaves none (its projection
/// ends every walker clear of every solid), so anything deeper is a body passing through,
/// whoever stepped it.
pub const PENETRATION_TOLERANCE_M: f64 = 0.005;

/// How much the peak resident memory may grow between the two samples before it counts as a
/// leak (10%).
pub const MEMORY_GROWTH_LIMIT: f64 = 0.10;

/// How many violations a report keeps in full; the rest are only counted, so that a broken
/// run does not itself grow without bound.
const KEPT_VIOLATIONS: usize = 50;

/// What to soak.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SoakSpec {
    /// Simulated duration, s (3600 for the one-hour soak).
    pub duration_s: f64,
    /// Crowd members at most: four fifths in two groups, one fifth as the cap of two flows.
    pub crowd: u32,
    /// The world's seed.
    pub seed: u64,
    /// Simulated time of the first memory sample, s; the second is at the end.
    pub early_memory_at_s: f64,
}

impl SoakSpec {
    /// A soak of `duration_s` with `crowd` walkers; the first memory sample at 10 minutes, or at
    /// a sixth of a shorter run (the hour's ratio).
    pub fn new(duration_s: f64, crowd: u32, seed: u64) -> SoakSpec {
        SoakSpec {
            duration_s,
            crowd,
            seed,
            early_memory_at_s: (duration_s / 6.0).min(600.0),
        }
    }

    /// Walkers in each of the two groups.
    pub fn group_count(&self) -> u32 {
        self.crowd * 2 / 5
    }

    /// The most walkers of each of the two flows alive at once (at least one).
    pub fn flow_max_alive(&self) -> u32 {
        (self.crowd / 10).max(1)
    }
}

/// The soak's world: a closed 40 m x 30 m room with three round obstacles and two boxes; two
/// groups of walkers with random goals over the whole room; two flows crossing it east and
/// west; a target walking laps around the obstacles; `[robot]` following with
/// `impedance_plus` and `robot_2` with the paper's `impedance` (with its limits), each with a
/// lidar at 10 Hz.
///
/// dt 0.01 s and 50 Hz control, as `bench crowd`: the crowd model's step, and a soak of an
/// hour fits in minutes of wall time.
pub fn soak_world(spec: &SoakSpec) -> Result<World, WorldError> {
    let (w, d) = (ROOM_WIDTH_M, ROOM_DEPTH_M);
    let group = spec.group_count();
    let flow_max = spec.flow_max_alive();
    // Laps of the 28 m x 22 m loop (100 m, about 75 s at the target's pace) to outlast the run.
    let laps = (spec.duration_s / 60.0).ceil() as usize + 1;
    let lap = "{ walk_to = { to = [34.0, 4.0] } }, { walk_to = { to = [34.0, 26.0] } }, \
               { walk_to = { to = [6.0, 26.0] } }, { walk_to = { to = [6.0, 4.0] } }";
    let route = vec![lap; laps].join(",\n  ");
    let text = format!(
        r#"
name = "soak"
description = "A closed room: two groups, two flows, a target on laps, two followers."

[run]
dt_s = 0.01
control_hz = 50.0
duration_s = {duration}
seed = {seed}

[arena]
walls = [
  {{ from = [0, 0], to = [{w}, 0] }}, {{ from = [{w}, 0], to = [{w}, {d}] }},
  {{ from = [{w}, {d}], to = [0, {d}] }}, {{ from = [0, {d}], to = [0, 0] }},
]
obstacles = [
  {{ center = [12.0, 15.0], radius_m = 1.0 }},
  {{ center = [28.0, 21.0], radius_m = 1.5 }},
  {{ center = [20.0, 23.0], radius_m = 0.8 }},
]
boxes = [
  {{ center = [20.0, 9.0], half_extents_m = [3.0, 0.4] }},
  {{ center = [10.0, 22.0], half_extents_m = [0.5, 2.5], angle_rad = 0.5 }},
]

[[crowd.groups]]
id = "group_west"
count = {group}
region = {{ min = [0.5, 0.5], max = [19.5, 29.5] }}
goal_region = {{ min = [0.5, 0.5], max = [39.5, 29.5] }}

[[crowd.groups]]
id = "group_east"
count = {group}
region = {{ min = [20.5, 0.5], max = [39.5, 29.5] }}
goal_region = {{ min = [0.5, 0.5], max = [39.5, 29.5] }}

[[crowd.flows]]
id = "flow_east"
from = {{ min = [0.5, 12.0], max = [2.5, 18.0] }}
to = {{ min = [37.5, 12.0], max = [39.5, 18.0] }}
rate_per_s = 1.0
max_alive = {flow_max}

[[crowd.flows]]
id = "flow_west"
from = {{ min = [37.5, 12.0], max = [39.5, 18.0] }}
to = {{ min = [0.5, 12.0], max = [2.5, 18.0] }}
rate_per_s = 1.0
max_alive = {flow_max}

[[people]]
id = "target"
role = "target"
start = {{ x_m = 6.0, y_m = 4.0, theta_rad = 0.0 }}
motion = "crowd"
route = [
  {route},
]

[sensing.lidar]
rate_hz = 10.0

[robot]
start = {{ x_m = 4.0, y_m = 4.0, theta_rad = 0.0 }}
footprint = {{ disc = {{ radius_m = 0.35 }} }}

[controller]
kind = "impedance_plus"

[[robots]]
id = "robot_2"
start = {{ x_m = 3.0, y_m = 5.5, theta_rad = 0.0 }}

[robots.controller]
kind = "impedance"

[robots.controller.impedance]
max_speed_mps = 1.5
max_turn_rate_radps = 5.0
"#,
        duration = spec.duration_s,
        seed = spec.seed,
    );
    World::from_source("soak.toml", &text)
}

/// Who broke a rule.
#[derive(Debug, Clone, PartialEq)]
pub enum ViolationKind {
    /// A body overlaps a wall, box or obstacle by more than [`PENETRATION_TOLERANCE_M`].
    Penetration {
        /// How far, m.
        depth_m: f64,
    },
    /// A body's centre is outside the closed room.
    OutsideRoom {
        /// Where, m.
        position_m: [f64; 2],
    },
    /// A group has more or fewer members in the room than it started with.
    HeadCount {
        /// The group's id.
        group: String,
        /// Its `count`.
        expected: usize,
        /// Members found.
        found: usize,
    },
    /// A flow has more walkers alive than its `max_alive`.
    FlowOverfull {
        /// The flow's id.
        flow: String,
        /// Its `max_alive`.
        max_alive: usize,
        /// Walkers found.
        found: usize,
    },
    /// A flow walker vanished away from the flow's destination.
    FlowLost {
        /// Where they were last seen, m.
        last_seen_m: [f64; 2],
        /// Their distance from the destination region then, m.
        from_destination_m: f64,
    },
    /// The run's state left physics (the runner's divergence check stopped it).
    Diverged {
        /// The runner's account of it.
        what: String,
    },
}

/// One broken rule at one check.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation {
    /// Simulated time of the check, s.
    pub at_s: f64,
    /// The body's id (a person's, a robot's), or the group's or flow's.
    pub id: String,
    /// What was wrong.
    pub kind: ViolationKind,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "t = {:.0} s, {}: ", self.at_s, self.id)?;
        match &self.kind {
            ViolationKind::Penetration { depth_m } => {
                write!(f, "{:.1} mm inside a wall or obstacle", depth_m * 1e3)
            }
            ViolationKind::OutsideRoom { position_m: p } => {
                write!(f, "outside the room at ({:.2}, {:.2}) m", p[0], p[1])
            }
            ViolationKind::HeadCount {
                expected, found, ..
            } => write!(f, "{found} members in the room, {expected} expected"),
            ViolationKind::FlowOverfull {
                max_alive, found, ..
            } => write!(f, "{found} walkers alive, max_alive {max_alive}"),
            ViolationKind::FlowLost {
                last_seen_m: p,
                from_destination_m,
            } => write!(
                f,
                "vanished at ({:.2}, {:.2}) m, {from_destination_m:.2} m from its destination",
                p[0], p[1]
            ),
            ViolationKind::Diverged { what } => write!(f, "{what}"),
        }
    }
}

/// The observer that checks the soak's rules every `every_s` of simulated time (at the first
/// control tick at or after each multiple).
pub struct SoakChecks {
    every_s: f64,
    next_check_s: f64,
    surfaces: Surfaces,
    room: Region,
    /// Group id prefix (`<id>_`) and count.
    groups: Vec<(String, usize)>,
    /// Flow id prefix, `max_alive`, destination region.
    flows: Vec<(String, usize, Region)>,
    /// How far a walker can get in one check interval, m: a vanished flow walker must have
    /// been at most this (and the goal tolerance) from the destination.
    reach_m: f64,
    /// Flow walkers seen at the last check: id to position.
    flow_seen: BTreeMap<String, [f64; 2]>,
    /// Checks done.
    pub checks: u64,
    /// The deepest overlap of any body with a wall or obstacle seen at a check, m, with its
    /// id (violation or not).
    pub max_penetration_m: (f64, String),
    /// The closest any body came to a wall or obstacle at a check (gap between its edge and
    /// the surface; negative when overlapping), m, with its id: how near the rule was tested.
    pub min_clearance_m: (f64, String),
    /// The first violations, in order.
    pub violations: Vec<Violation>,
    /// All violations, kept or not.
    pub violation_count: u64,
}

impl SoakChecks {
    /// Checks for `world`, every `every_s` seconds of simulated time.
    pub fn new(world: &World, every_s: f64) -> SoakChecks {
        let spec = &world.spec;
        let crowd = &spec.crowd;
        let model = &crowd.model;
        SoakChecks {
            every_s,
            next_check_s: 0.0,
            surfaces: Surfaces::from_arena(&spec.arena),
            room: Region {
                min: [0.0, 0.0],
                max: [ROOM_WIDTH_M, ROOM_DEPTH_M],
            },
            groups: crowd
                .groups
                .iter()
                .map(|g| (format!("{}_", g.id), g.count as usize))
                .collect(),
            flows: crowd
                .flows
                .iter()
                .map(|f| (format!("{}_", f.id), f.max_alive as usize, f.to))
                .collect(),
            // The fastest a walker may go: 1.5x the mean preferred speed (the draw's clamp)
            // times the model's speed cap.
            reach_m: every_s * 1.5 * model.desired_speed_mps * model.max_speed_factor
                + model.goal_tolerance_m,
            flow_seen: BTreeMap::new(),
            checks: 0,
            max_penetration_m: (0.0, String::new()),
            min_clearance_m: (f64::INFINITY, String::new()),
            violations: Vec::new(),
            violation_count: 0,
        }
    }

    /// Whether no rule was broken.
    pub fn passed(&self) -> bool {
        self.violation_count == 0
    }

    /// Records a violation (in full while fewer than 50 are kept; the rest are counted).
    pub fn record(&mut self, v: Violation) {
        self.violation_count += 1;
        if self.violations.len() < KEPT_VIOLATIONS {
            self.violations.push(v);
        }
    }

    /// Runs every check on the state now.
    pub fn check(&mut self, sim: &Sim) {
        self.checks += 1;
        let at_s = sim.time_s();
        let mut found = Vec::new();
        // Bodies: people (target included), crowd members, robots (their disc footprint is
        // centred on the centroid, the pose the state reports).
        let robot_r = sim.world().spec.robot.footprint.bounding_radius_m();
        let bodies = sim
            .people()
            .iter()
            .chain(sim.crowd())
            .map(|p| (p.id.as_str(), p.motion.pose.position(), p.radius_m))
            .chain((0..sim.robot_count()).map(|i| {
                (
                    sim.robot_id(i),
                    sim.robot_state_of(i).pose.position(),
                    robot_r,
                )
            }));
        for (id, p, r) in bodies {
            if !self.room.contains(p) {
                found.push(Violation {
                    at_s,
                    id: id.to_string(),
                    kind: ViolationKind::OutsideRoom { position_m: p },
                });
                continue;
            }
            // Solids within a metre of the body's edge, for the clearance too; the distance is
            // signed, so a body whose centre is inside a solid counts all of its depth.
            let mut nearest_m = f64::INFINITY;
            self.surfaces
                .for_each_near(p, r + 1.0, |d, _| nearest_m = nearest_m.min(d));
            let depth_m = (r - nearest_m).max(0.0);
            if nearest_m - r < self.min_clearance_m.0 {
                self.min_clearance_m = (nearest_m - r, id.to_string());
            }
            if depth_m > self.max_penetration_m.0 {
                self.max_penetration_m = (depth_m, id.to_string());
            }
            if depth_m > PENETRATION_TOLERANCE_M {
                found.push(Violation {
                    at_s,
                    id: id.to_string(),
                    kind: ViolationKind::Penetration { depth_m },
                });
            }
        }
        // Head counts: a closed room keeps every group member (only flows come and go).
        for (prefix, expected) in &self.groups {
            let n = sim
                .crowd()
                .iter()
                .filter(|p| p.id.starts_with(prefix))
                .count();
            if n != *expected {
                found.push(Violation {
                    at_s,
                    id: prefix.trim_end_matches('_').to_string(),
                    kind: ViolationKind::HeadCount {
                        group: prefix.trim_end_matches('_').to_string(),
                        expected: *expected,
                        found: n,
                    },
                });
            }
        }
        // Flows: never more than max_alive, and a walker leaves only near its destination.
        let mut seen = BTreeMap::new();
        for (prefix, max_alive, _) in &self.flows {
            let mut n = 0;
            for p in sim.crowd().iter().filter(|p| p.id.starts_with(prefix)) {
                n += 1;
                seen.insert(p.id.clone(), p.motion.pose.position());
            }
            if n > *max_alive {
                found.push(Violation {
                    at_s,
                    id: prefix.trim_end_matches('_').to_string(),
                    kind: ViolationKind::FlowOverfull {
                        flow: prefix.trim_end_matches('_').to_string(),
                        max_alive: *max_alive,
                        found: n,
                    },
                });
            }
        }
        for (id, last) in &self.flow_seen {
            if seen.contains_key(id) {
                continue;
            }
            let Some((_, _, to)) = self
                .flows
                .iter()
                .find(|(prefix, ..)| id.starts_with(prefix))
            else {
                continue;
            };
            let from_destination_m = distance_to_region(*last, to);
            if from_destination_m > self.reach_m {
                found.push(Violation {
                    at_s,
                    id: id.clone(),
                    kind: ViolationKind::FlowLost {
                        last_seen_m: *last,
                        from_destination_m,
                    },
                });
            }
        }
        self.flow_seen = seen;
        // Finite states are the runner's own check: it stops the run, and the soak reports it.
        for v in found {
            self.record(v);
        }
    }
}

/// Distance from `p` to the nearest point of `r` (0 inside), m.
fn distance_to_region(p: [f64; 2], r: &Region) -> f64 {
    let dx = (r.min[0] - p[0]).max(p[0] - r.max[0]).max(0.0);
    let dy = (r.min[1] - p[1]).max(p[1] - r.max[1]).max(0.0);
    dx.hypot(dy)
}

impl Observer for SoakChecks {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        // Within a nanosecond counts as there: the clock is a sum of steps.
        if sim.time_s() >= self.next_check_s - 1e-9 {
            self.check(sim);
            self.next_check_s += self.every_s;
        }
        Ok(())
    }
}

/// The memory of this process, from `/proc/self/status` (Linux).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemorySample {
    /// Simulated time of the sample, s.
    pub at_s: f64,
    /// Peak resident set so far (`VmHWM`), MiB.
    pub peak_rss_mib: f64,
    /// Resident set now (`VmRSS`), MiB.
    pub rss_mib: f64,
}

/// `VmHWM` and `VmRSS` of this process, MiB; `None` where `/proc` is not there.
pub fn memory_now_mib() -> Option<(f64, f64)> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let field = |name: &str| -> Option<f64> {
        let line = status.lines().find(|l| l.starts_with(name))?;
        let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
        Some(kib / 1024.0)
    };
    Some((field("VmHWM:")?, field("VmRSS:")?))
}

/// Whether memory stayed flat from `early` to `late`: the peak grew by at most
/// [`MEMORY_GROWTH_LIMIT`].
pub fn memory_flat(early: &MemorySample, late: &MemorySample) -> bool {
    late.peak_rss_mib <= early.peak_rss_mib * (1.0 + MEMORY_GROWTH_LIMIT)
}

/// What a soak found.
#[derive(Debug, Clone)]
pub struct SoakReport {
    /// What was soaked.
    pub spec: SoakSpec,
    /// How the run ended.
    pub end: RunEnd,
    /// Simulated time reached, s.
    pub sim_s: f64,
    /// Wall time of the run (building the world excluded), s.
    pub wall_s: f64,
    /// Crowd members at the end.
    pub crowd_at_end: usize,
    /// Checks done.
    pub checks: u64,
    /// The deepest overlap seen at a check, m, and whose.
    pub max_penetration_m: (f64, String),
    /// The closest approach to a wall or obstacle seen at a check, m, and whose.
    pub min_clearance_m: (f64, String),
    /// The first violations (a divergence included).
    pub violations: Vec<Violation>,
    /// All violations.
    pub violation_count: u64,
    /// Memory at the early sample and at the end (absent without `/proc`).
    pub memory: Option<(MemorySample, MemorySample)>,
}

impl SoakReport {
    /// Simulated seconds per wall second.
    pub fn real_time_factor(&self) -> f64 {
        self.sim_s / self.wall_s
    }

    /// Whether the memory stayed flat (`None` when it could not be measured).
    pub fn memory_flat(&self) -> Option<bool> {
        self.memory.as_ref().map(|(e, l)| memory_flat(e, l))
    }

    /// Whether the soak passed: the run completed, no rule was broken, memory stayed flat.
    pub fn passed(&self) -> bool {
        self.end == RunEnd::Completed
            && self.violation_count == 0
            && self.memory_flat() != Some(false)
    }
}

impl fmt::Display for SoakReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::new();
        let _ = writeln!(
            s,
            "soak: {:.0} s simulated of {:.0} s in {:.1} s wall ({:.1}x real time), {} checks, \
             outcome {}",
            self.sim_s,
            self.spec.duration_s,
            self.wall_s,
            self.real_time_factor(),
            self.checks,
            self.end.outcome().as_str()
        );
        let _ = writeln!(
            s,
            "  crowd at the end: {} (groups {} + {}, flows up to {} + {}); deepest overlap with \
             a wall or obstacle {:.1} mm ({}; tolerance {:.0} mm); closest edge {:.1} mm \
             ({})",
            self.crowd_at_end,
            self.spec.group_count(),
            self.spec.group_count(),
            self.spec.flow_max_alive(),
            self.spec.flow_max_alive(),
            self.max_penetration_m.0 * 1e3,
            if self.max_penetration_m.1.is_empty() {
                "nobody"
            } else {
                &self.max_penetration_m.1
            },
            PENETRATION_TOLERANCE_M * 1e3,
            self.min_clearance_m.0 * 1e3,
            self.min_clearance_m.1,
        );
        match &self.memory {
            Some((e, l)) => {
                let _ = writeln!(
                    s,
                    "  memory: peak RSS {:.1} MiB at t = {:.0} s, {:.1} MiB at t = {:.0} s \
                     ({:+.1}%, limit {:+.0}%); RSS now {:.1} -> {:.1} MiB: {}",
                    e.peak_rss_mib,
                    e.at_s,
                    l.peak_rss_mib,
                    l.at_s,
                    100.0 * (l.peak_rss_mib / e.peak_rss_mib - 1.0),
                    100.0 * MEMORY_GROWTH_LIMIT,
                    e.rss_mib,
                    l.rss_mib,
                    if memory_flat(e, l) { "flat" } else { "GREW" }
                );
            }
            None => s.push_str("  memory: not measured (no /proc/self/status)\n"),
        }
        let _ = write!(s, "  violations: {}", self.violation_count);
        for v in &self.violations {
            let _ = write!(s, "\n    {v}");
        }
        if self.violation_count > self.violations.len() as u64 {
            let _ = write!(
                s,
                "\n    ... and {} more",
                self.violation_count - self.violations.len() as u64
            );
        }
        f.write_str(&s)
    }
}

/// Why a soak could not run (a soak that runs and fails returns a [`SoakReport`] that says
/// so).
#[derive(Debug, thiserror::Error)]
pub enum SoakError {
    /// The soak's world was refused (a crowd too big for the room, a bad duration).
    #[error("the soak's world is invalid")]
    World(#[from] WorldError),
    /// An observer failed.
    #[error("an observer failed during the soak: {0}")]
    Observer(ObserverError),
}

/// Runs the soak `spec` with its checks every simulated second; `progress` is called every
/// `progress_every_s` of simulated time with the time reached and the wall time so far.
pub fn run_soak(
    spec: &SoakSpec,
    progress_every_s: f64,
    mut progress: impl FnMut(f64, f64),
) -> Result<SoakReport, SoakError> {
    let world = soak_world(spec)?;
    let mut checks = SoakChecks::new(&world, 1.0);
    let mut runner = Runner::new(Sim::new(world));
    let started = Instant::now();
    let mut early = None;
    let mut next_progress_s = progress_every_s;
    let early_at_s = spec.early_memory_at_s.min(spec.duration_s);
    while !runner.finished() {
        // Stop at the memory sample and at each progress line.
        let stop_s = if early.is_none() {
            early_at_s.min(next_progress_s)
        } else {
            next_progress_s
        };
        runner
            .run_until(stop_s, &mut [&mut checks])
            .map_err(SoakError::Observer)?;
        let t = runner.sim().time_s();
        if early.is_none() && t >= early_at_s - 1e-9 {
            early = memory_now_mib().map(|(peak, now)| MemorySample {
                at_s: t,
                peak_rss_mib: peak,
                rss_mib: now,
            });
        }
        if t >= next_progress_s - 1e-9 {
            progress(t, started.elapsed().as_secs_f64());
            next_progress_s += progress_every_s;
        }
    }
    let wall_s = started.elapsed().as_secs_f64();
    let end = match runner.divergence() {
        Some(d) => RunEnd::Diverged(d.clone()),
        None => RunEnd::Completed,
    };
    runner
        .finish(&mut [&mut checks])
        .map_err(SoakError::Observer)?;
    let sim = runner.sim();
    // The last second may end between checks: check the final state too.
    if end == RunEnd::Completed {
        checks.check(sim);
    }
    if let Some(d) = runner.divergence() {
        checks.record(Violation {
            at_s: d.at_s,
            id: d.id.clone(),
            kind: ViolationKind::Diverged {
                what: d.to_string(),
            },
        });
    }
    let late = memory_now_mib().map(|(peak, now)| MemorySample {
        at_s: sim.time_s(),
        peak_rss_mib: peak,
        rss_mib: now,
    });
    Ok(SoakReport {
        spec: *spec,
        end,
        sim_s: sim.time_s(),
        wall_s,
        crowd_at_end: sim.crowd().len(),
        checks: checks.checks,
        max_penetration_m: checks.max_penetration_m.clone(),
        min_clearance_m: checks.min_clearance_m.clone(),
        violations: checks.violations.clone(),
        violation_count: checks.violation_count,
        memory: early.zip(late),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tolerance_is_the_allowed_linear_error_of_the_scene() {
        let world = soak_world(&SoakSpec::new(1.0, 10, 1)).unwrap();
        let sim = Sim::new(world);
        let allowed = sim.physics_allowed_linear_error_m();
        assert!(
            (PENETRATION_TOLERANCE_M - allowed).abs() < 1e-9,
            "{allowed}"
        );
    }

    fn sample(at_s: f64, peak_rss_mib: f64) -> MemorySample {
        MemorySample {
            at_s,
            peak_rss_mib,
            rss_mib: peak_rss_mib,
        }
    }

    #[test]
    fn memory_is_flat_within_ten_percent() {
        assert!(memory_flat(&sample(600.0, 100.0), &sample(3600.0, 110.0)));
        assert!(!memory_flat(&sample(600.0, 100.0), &sample(3600.0, 110.5)));
    }

    #[test]
    fn a_divergence_or_a_leak_fails_the_soak() {
        let spec = SoakSpec::new(60.0, 10, 1);
        let clean = SoakReport {
            spec,
            end: RunEnd::Completed,
            sim_s: 60.0,
            wall_s: 1.0,
            crowd_at_end: 10,
            checks: 61,
            max_penetration_m: (0.0, String::new()),
            min_clearance_m: (0.1, "robot".into()),
            violations: Vec::new(),
            violation_count: 0,
            memory: Some((sample(10.0, 10.0), sample(60.0, 10.5))),
        };
        assert!(clean.passed());
        let diverged = SoakReport {
            end: RunEnd::Diverged(crate::runner::Divergence {
                at_s: 30.0,
                step: 3000,
                agent: crate::runner::divergence::AgentKind::Robot,
                id: "robot".into(),
                quantity: crate::runner::divergence::Quantity::XM,
                value: f64::NAN,
                bound: None,
                hint: String::new(),
            }),
            ..clean.clone()
        };
        assert!(!diverged.passed());
        let leaking = SoakReport {
            memory: Some((sample(10.0, 10.0), sample(60.0, 11.5))),
            ..clean
        };
        assert!(!leaking.passed());
        assert!(leaking.to_string().contains("GREW"), "{leaking}");
    }

    #[test]
    fn distance_to_a_region_is_zero_inside() {
        let r = Region {
            min: [0.0, 0.0],
            max: [2.0, 1.0],
        };
        assert_eq!(distance_to_region([1.0, 0.5], &r), 0.0);
        assert!((distance_to_region([5.0, 5.0], &r) - 5.0).abs() < 1e-12);
    }
}
