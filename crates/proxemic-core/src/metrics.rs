//! Proxemics metrics, computed online after every physics step and the same for every
//! controller. Distances are centre to centre: robot centroid to person centre.

use crate::math::wrap_angle;
use crate::sim::surfaces::Surfaces;
use crate::sim::{Sim, relative_state};
use serde::Serialize;

pub use crate::proxemics::Zone;

pub mod episode;
mod formations;
mod perception;
pub use formations::{FormationIntrusions, FormationWork};
pub use perception::{Perception, PerceptionSample, PerceptionWork};

/// Seconds the robot spent in each of the target's zones.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct ZoneTimes {
    /// Seconds in the intimate zone.
    pub intimate_s: f64,
    /// Seconds in the personal zone.
    pub personal_s: f64,
    /// Seconds in the social zone.
    pub social_s: f64,
    /// Seconds in the public zone.
    pub public_s: f64,
}

impl ZoneTimes {
    fn add(&mut self, zone: Zone, dt_s: f64) {
        match zone {
            Zone::Intimate => self.intimate_s += dt_s,
            Zone::Personal => self.personal_s += dt_s,
            Zone::Social => self.social_s += dt_s,
            Zone::Public => self.public_s += dt_s,
        }
    }
}

/// The smallest distance from the robot to one person.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct MinDistance {
    /// The person's id.
    pub id: String,
    /// Smallest centre-to-centre distance, m.
    pub min_distance_m: f64,
    /// When it happened, s.
    pub at_s: f64,
}

/// The partner kinds `collisions` lists in every run (`robot` is added in worlds with
/// several robots).
pub const COLLISION_KINDS: [&str; 4] = ["wall", "box", "obstacle", "person"];

/// Robot contacts of one kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Collisions {
    /// `wall`, `box`, `obstacle` or `person`.
    pub with: &'static str,
    /// Number of contacts begun.
    pub count: u64,
    /// Seconds in contact.
    pub duration_s: f64,
}

/// Band within which the follower counts as settled: |rho - rho_d| (m).
pub const SETTLED_RHO_M: f64 = 0.05;
/// Band within which the follower counts as settled: |beta| (rad).
pub const SETTLED_BETA_RAD: f64 = 0.05;
/// How long both must hold to count as settled, s.
pub const SETTLED_HOLD_S: f64 = 2.0;

/// How well the robot follows the target (present when the world has one).
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Following {
    /// Desired distance rho_d the metrics use, m.
    pub desired_distance_m: f64,
    /// First time from which |rho - rho_d| < 0.05 m and |beta| < 0.05 rad held for 2 s;
    /// `None` if that never happened.
    pub settling_time_s: Option<f64>,
    /// Whether the run ended inside the band (having settled).
    pub settled_at_end: bool,
    /// RMS of rho - rho_d after settling, m.
    pub rho_error_rms_m: Option<f64>,
    /// Largest |rho - rho_d| after settling, m.
    pub rho_error_max_m: Option<f64>,
    /// RMS of alpha - alpha_d (the bearing off the controller's place: pi, straight behind,
    /// unless it keeps another) after settling, rad.
    pub alpha_error_rms_rad: Option<f64>,
    /// Largest |alpha - alpha_d| after settling, rad.
    pub alpha_error_max_rad: Option<f64>,
    /// RMS of beta after settling, rad.
    pub beta_error_rms_rad: Option<f64>,
    /// Largest |beta| after settling, rad.
    pub beta_error_max_rad: Option<f64>,
    /// Smallest rho over the run, m.
    pub min_rho_m: f64,
    /// Seconds with rho < rho_d (inside the threshold zone).
    pub threshold_zone_s: f64,
    /// Times the robot entered the threshold zone.
    pub threshold_zone_entries: u64,
    /// Times the robot entered the intimate zone (rho < 0.45 m).
    pub intimate_zone_entries: u64,
    /// Seconds in the intimate zone.
    pub intimate_zone_s: f64,
    /// Total |heading change| of the target, rad.
    pub target_heading_change_rad: f64,
    /// Path length of the target, m.
    pub target_path_m: f64,
    /// RMS of rho - rho_d over the whole run, m (the settled one is empty in a crowd, where
    /// the robot seldom holds the band for 2 s).
    pub rho_error_rms_run_m: Option<f64>,
    /// RMS of alpha - alpha_d over the whole run, rad.
    pub alpha_error_rms_run_rad: Option<f64>,
    /// First time |rho - rho_d| < 0.05 m (the settling band, without the hold), s.
    pub first_approach_s: Option<f64>,
    /// RMS of rho - rho_d from the first approach on, m.
    pub rho_error_rms_after_approach_m: Option<f64>,
    /// RMS of alpha - alpha_d from the first approach on, rad.
    pub alpha_error_rms_after_approach_rad: Option<f64>,
    /// Whether the run succeeded: no collision with a person, wall, box or obstacle, and at
    /// the end the target seen (always, without a line-of-sight tracker) and within the
    /// social zone (rho < 3.6 m).
    pub success: bool,
}

/// The robot's distances to the bystanders: every person but the target, crowd members
/// included, summarised over the crowd.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Bystanders {
    /// Bystanders that came within the social zone of the robot (< 3.6 m).
    pub met: u64,
    /// Smallest distance to any bystander over the run, m (infinite with none).
    pub closest_m: f64,
    /// Mean over the bystanders met of each one's smallest distance, m.
    pub mean_closest_m: Option<f64>,
    /// Bystanders the robot came within 0.45 m of (their intimate zone).
    pub intimate_intruded: u64,
    /// Bystanders the robot came within 1.2 m of (their personal zone).
    pub personal_intruded: u64,
    /// Seconds of bystander-time in the intimate zone: each bystander's seconds, summed.
    pub intimate_s: f64,
    /// Seconds of bystander-time in the personal zone (0.45-1.2 m), summed.
    pub personal_s: f64,
}

/// How the robot moved.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct Motion {
    /// Largest |v|, m/s.
    pub peak_speed_mps: f64,
    /// Largest |w|, rad/s.
    pub peak_turn_rate_radps: f64,
    /// Largest |dv/dt| between control ticks, m/s^2.
    pub peak_acceleration_mps2: f64,
    /// Largest |dw/dt| between control ticks, rad/s^2.
    pub peak_angular_acceleration_radps2: f64,
    /// Largest |d^2v/dt^2| between control ticks, m/s^3.
    pub peak_jerk_mps3: f64,
    /// Total |heading change|, rad.
    pub heading_change_rad: f64,
    /// Path length of the centroid, m.
    pub path_m: f64,
    /// Smallest gap between the robot's footprint (its bounding circle) and a wall, box or
    /// obstacle surface, m; negative when overlapping.
    pub min_obstacle_clearance_m: f64,
}

/// Running metrics of a run.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct Metrics {
    /// Per person, in world-file order.
    pub min_distance: Vec<MinDistance>,
    /// Time in each of the target's zones (all zero without a target).
    pub target_zone_time: ZoneTimes,
    /// Following quality (absent without a target).
    pub following: Option<Following>,
    /// The robot's distances to everyone but the target.
    pub bystanders: Bystanders,
    /// The robot's motion.
    pub motion: Motion,
    /// Robot contacts per partner kind.
    pub collisions: Vec<Collisions>,
    /// Simulated time covered, s.
    pub covered_s: f64,
    /// Losing and finding the target: only for `[robot]` with a line-of-sight tracker, and
    /// only then in `summary.json` (other worlds' summaries stay as they were).
    #[serde(default)]
    pub perception: Option<Perception>,
    /// The robot against each formation's o-space, in file order: only in worlds with
    /// `[[formations]]`, and only then in `summary.json`.
    #[serde(default)]
    pub formations: Vec<FormationIntrusions>,
    #[serde(skip)]
    work: Work,
}

impl Serialize for Metrics {
    /// Every field in order; `perception` (when absent) and `formations` (when empty) left
    /// out of human-readable forms (JSON), always present in binary ones (postcard
    /// checkpoints read them by position).
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let binary = !s.is_human_readable();
        let with_perception = self.perception.is_some() || binary;
        let with_formations = !self.formations.is_empty() || binary;
        let mut st = s.serialize_struct(
            "Metrics",
            7 + with_perception as usize + with_formations as usize,
        )?;
        st.serialize_field("min_distance", &self.min_distance)?;
        st.serialize_field("target_zone_time", &self.target_zone_time)?;
        st.serialize_field("following", &self.following)?;
        st.serialize_field("bystanders", &self.bystanders)?;
        st.serialize_field("motion", &self.motion)?;
        st.serialize_field("collisions", &self.collisions)?;
        st.serialize_field("covered_s", &self.covered_s)?;
        if with_perception {
            st.serialize_field("perception", &self.perception)?;
        } else {
            st.skip_field("perception")?;
        }
        if with_formations {
            st.serialize_field("formations", &self.formations)?;
        } else {
            st.skip_field("formations")?;
        }
        st.end()
    }
}

/// Running state that is not itself a metric.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
struct Work {
    /// Which robot is measured.
    robot: usize,
    surfaces: Surfaces,
    footprint_m: f64,
    /// The bearing alpha_d of the place the controller keeps (pi: behind), rad.
    alpha_d_rad: f64,
    in_band_since: Option<f64>,
    /// Squared errors and maxima since settling: (n, rho, alpha, beta sums; maxima).
    sums: [f64; 4],
    maxima: [f64; 3],
    /// Error samples since the current in-band run started (folded in once it holds 2 s).
    pending: Vec<[f64; 3]>,
    last_robot: Option<(crate::math::Pose2, f64)>,
    last_target: Option<crate::math::Pose2>,
    in_threshold: bool,
    in_intimate: bool,
    /// (time, v, w, a) at the previous tick.
    last_tick: Option<(f64, f64, f64, Option<f64>)>,
    /// Squared errors over the run and from the first approach: (n, rho, alpha) each.
    run_sums: [f64; 3],
    approach_sums: [f64; 3],
    /// Each bystander met (by id): the smallest distance so far, in sorted order.
    met: std::collections::BTreeMap<String, f64>,
    /// The perception fold, with a line-of-sight tracker on `[robot]`.
    perception: Option<PerceptionWork>,
    /// Each formation's fold, in file order.
    formations: Vec<FormationWork>,
}

impl Metrics {
    /// Empty metrics of `[robot]` for the people of `sim`; `desired_distance_m` is rho_d of
    /// the follower (1 m, the paper's, for controllers that have none).
    pub fn new(sim: &Sim, desired_distance_m: f64) -> Metrics {
        Metrics::for_robot(sim, 0, desired_distance_m)
    }

    /// Empty metrics of every robot of `sim`, `[robot]` first, each against its own
    /// controller's rho_d.
    pub fn for_every_robot(sim: &Sim) -> Vec<Metrics> {
        (0..sim.robot_count())
            .map(|i| {
                let c = sim.world().spec.controller_of(i);
                Metrics::for_robot(sim, i, c.rho_d_m())
            })
            .collect()
    }

    /// The running state of `metrics` (one per robot), for a checkpoint: the metrics so far
    /// and what they are computed from, every float bit for bit.
    pub fn save_states(metrics: &[Metrics]) -> Vec<u8> {
        let states: Vec<(&Metrics, &Work)> = metrics.iter().map(|m| (m, &m.work)).collect();
        postcard::to_allocvec(&states).expect("serialising to memory cannot fail")
    }

    /// The metrics [`Metrics::save_states`] saved, or what is wrong with the bytes (text:
    /// its one caller, a checkpoint, reports it as the `why` of its `Damaged` error, and
    /// postcard's message is all there is to say).
    pub fn restore_states(bytes: &[u8]) -> Result<Vec<Metrics>, String> {
        let states: Vec<(Metrics, Work)> =
            postcard::from_bytes(bytes).map_err(|e| e.to_string())?;
        Ok(states
            .into_iter()
            .map(|(mut m, work)| {
                m.work = work;
                m
            })
            .collect())
    }

    /// Empty metrics of robot `index` of `sim` (0 is `[robot]`).
    pub fn for_robot(sim: &Sim, index: usize, desired_distance_m: f64) -> Metrics {
        let spec = &sim.world().spec;
        let ids: Vec<String> = sim.people().iter().map(|p| p.id.clone()).collect();
        let sight = index == 0 && sim.target_index().is_some() && sim.sight().is_some();
        let o_spaces = spec.o_spaces();
        let mut m = Metrics::empty(&ids, sim.target_index().is_some(), desired_distance_m)
            .with_perception(sight)
            .with_formations(&o_spaces);
        m.work = Work {
            robot: index,
            surfaces: Surfaces::from_arena(&spec.arena),
            footprint_m: spec.robot.footprint.bounding_radius_m(),
            alpha_d_rad: spec.controller_of(index).alpha_d_rad(),
            perception: sight.then(PerceptionWork::default),
            formations: o_spaces.iter().map(FormationWork::new).collect(),
            ..Work::default()
        };
        m
    }

    /// These metrics with an empty `formations` entry for each of `o_spaces` (a world's
    /// [`crate::world::WorldSpec::o_spaces`]).
    pub fn with_formations(mut self, o_spaces: &[crate::world::OSpace]) -> Metrics {
        self.formations = o_spaces
            .iter()
            .map(|o| FormationWork::new(o).metrics().clone())
            .collect();
        self
    }

    /// These metrics with an empty `perception` block when `on` (the line-of-sight tracker
    /// follows a target for this robot), without one otherwise.
    pub fn with_perception(mut self, on: bool) -> Metrics {
        self.perception = on.then(|| PerceptionWork::default().metrics(0.0));
        self
    }

    /// Metrics before the first step for the people `person_ids` (with `Following` when
    /// there is a target): the layout every run's metrics have, which lessons check their
    /// metric names against before anything runs.
    pub fn empty(person_ids: &[String], has_target: bool, desired_distance_m: f64) -> Metrics {
        Metrics {
            min_distance: person_ids
                .iter()
                .map(|id| MinDistance {
                    id: id.clone(),
                    min_distance_m: f64::INFINITY,
                    at_s: 0.0,
                })
                .collect(),
            target_zone_time: ZoneTimes::default(),
            following: has_target.then_some(Following {
                desired_distance_m,
                settling_time_s: None,
                settled_at_end: false,
                rho_error_rms_m: None,
                rho_error_max_m: None,
                alpha_error_rms_rad: None,
                alpha_error_max_rad: None,
                beta_error_rms_rad: None,
                beta_error_max_rad: None,
                min_rho_m: f64::INFINITY,
                threshold_zone_s: 0.0,
                threshold_zone_entries: 0,
                intimate_zone_entries: 0,
                intimate_zone_s: 0.0,
                target_heading_change_rad: 0.0,
                target_path_m: 0.0,
                rho_error_rms_run_m: None,
                alpha_error_rms_run_rad: None,
                first_approach_s: None,
                rho_error_rms_after_approach_m: None,
                alpha_error_rms_after_approach_rad: None,
                success: false,
            }),
            bystanders: Bystanders {
                met: 0,
                closest_m: f64::INFINITY,
                mean_closest_m: None,
                intimate_intruded: 0,
                personal_intruded: 0,
                intimate_s: 0.0,
                personal_s: 0.0,
            },
            motion: Motion {
                peak_speed_mps: 0.0,
                peak_turn_rate_radps: 0.0,
                peak_acceleration_mps2: 0.0,
                peak_angular_acceleration_radps2: 0.0,
                peak_jerk_mps3: 0.0,
                heading_change_rad: 0.0,
                path_m: 0.0,
                min_obstacle_clearance_m: f64::INFINITY,
            },
            collisions: Vec::new(),
            covered_s: 0.0,
            perception: None,
            formations: Vec::new(),
            work: Work::default(),
        }
    }

    /// Samples the state before a physics step.
    pub fn observe_step(&mut self, sim: &Sim) {
        let dt = sim.dt_s();
        let now = sim.time_s();
        let robot_state = sim.robot_state_of(self.work.robot);
        let robot = robot_state.pose;
        for (m, p) in self.min_distance.iter_mut().zip(sim.people()) {
            let d = robot.distance_to(&p.motion.pose);
            if d < m.min_distance_m {
                m.min_distance_m = d;
                m.at_s = now;
            }
        }
        self.observe_bystanders(sim, &robot, dt);
        let w = &mut self.work;
        let mo = &mut self.motion;
        mo.peak_speed_mps = mo.peak_speed_mps.max(robot_state.v_mps.abs());
        mo.peak_turn_rate_radps = mo.peak_turn_rate_radps.max(robot_state.w_radps.abs());
        if let Some(p) = w.perception.as_mut()
            && let Some(sight) = sim.sight()
        {
            p.observe(PerceptionSample {
                time_s: now,
                dt_s: dt,
                visible: sight.visible,
                tracking_target: sight.tracked_id.map(|k| Some(k) == sim.target_index()),
                robot_step_m: w
                    .last_robot
                    .map_or(0.0, |(last, _)| robot.distance_to(&last)),
            });
        }
        if let Some((last, _)) = w.last_robot {
            mo.path_m += robot.distance_to(&last);
            mo.heading_change_rad += wrap_angle(robot.theta_rad - last.theta_rad).abs();
        }
        w.last_robot = Some((robot, now));
        let clearance = w.surfaces.nearest_distance(robot.position()) - w.footprint_m;
        mo.min_obstacle_clearance_m = mo.min_obstacle_clearance_m.min(clearance);
        for f in &mut w.formations {
            f.observe(now, dt, robot.position(), w.footprint_m);
        }

        if let (Some(t), Some(f)) = (sim.target_index(), self.following.as_mut()) {
            let target = sim.people()[t].motion.pose;
            let (rho, alpha, beta) = relative_state(&robot, &target);
            self.target_zone_time.add(Zone::of_distance(rho), dt);
            if let Some(last) = w.last_target {
                f.target_path_m += target.distance_to(&last);
                f.target_heading_change_rad += wrap_angle(target.theta_rad - last.theta_rad).abs();
            }
            w.last_target = Some(target);
            f.min_rho_m = f.min_rho_m.min(rho);
            let inside = rho < f.desired_distance_m;
            f.threshold_zone_entries += (inside && !w.in_threshold) as u64;
            f.threshold_zone_s += if inside { dt } else { 0.0 };
            w.in_threshold = inside;
            let intimate = rho < Zone::INTIMATE_M;
            f.intimate_zone_entries += (intimate && !w.in_intimate) as u64;
            f.intimate_zone_s += if intimate { dt } else { 0.0 };
            w.in_intimate = intimate;

            let errors = [
                rho - f.desired_distance_m,
                wrap_angle(alpha - w.alpha_d_rad),
                beta,
            ];
            let near = errors[0].abs() < SETTLED_RHO_M;
            if near && f.first_approach_s.is_none() {
                f.first_approach_s = Some(now);
            }
            for (sums, on) in [
                (&mut w.run_sums, true),
                (&mut w.approach_sums, f.first_approach_s.is_some()),
            ] {
                if on {
                    sums[0] += 1.0;
                    sums[1] += errors[0] * errors[0];
                    sums[2] += errors[1] * errors[1];
                }
            }
            let in_band = near && errors[2].abs() < SETTLED_BETA_RAD;
            if f.settling_time_s.is_none() {
                // Until settled, keep only the samples of the current in-band run.
                match (in_band, w.in_band_since) {
                    (true, None) => {
                        w.in_band_since = Some(now);
                        w.pending.clear();
                    }
                    (false, _) => w.in_band_since = None,
                    _ => {}
                }
                if in_band {
                    w.pending.push(errors);
                }
                if let Some(since) = w.in_band_since
                    && now - since >= SETTLED_HOLD_S - 1e-9
                {
                    f.settling_time_s = Some(since);
                    for e in std::mem::take(&mut w.pending) {
                        fold(w, e);
                    }
                }
            } else {
                fold(w, errors);
            }
            f.settled_at_end = f.settling_time_s.is_some() && in_band;
        }
        self.covered_s += dt;
    }

    /// Distances from the robot at `robot` to every bystander (the world's people but the
    /// target, and the crowd), before a step of `dt` s. Only bystanders within the social
    /// zone are looked up by id, so a large crowd costs one distance each.
    fn observe_bystanders(&mut self, sim: &Sim, robot: &crate::math::Pose2, dt: f64) {
        let target = sim.target_index();
        let b = &mut self.bystanders;
        let met = &mut self.work.met;
        let people = sim
            .people()
            .iter()
            .enumerate()
            .filter(|&(i, _)| Some(i) != target);
        for p in people.map(|(_, p)| p).chain(sim.crowd()) {
            let d = robot.distance_to(&p.motion.pose);
            b.closest_m = b.closest_m.min(d);
            match Zone::of_distance(d) {
                Zone::Intimate => b.intimate_s += dt,
                Zone::Personal => b.personal_s += dt,
                Zone::Social | Zone::Public => {}
            }
            if d >= Zone::SOCIAL_M {
                continue;
            }
            match met.get_mut(p.id.as_str()) {
                Some(closest) => *closest = closest.min(d),
                None => {
                    met.insert(p.id.clone(), d);
                }
            }
        }
    }

    /// Samples velocities at a control tick, for accelerations and jerk as a user would
    /// compute them from the trace.
    pub fn observe_tick(&mut self, sim: &Sim) {
        let s = sim.robot_state_of(self.work.robot);
        let now = sim.time_s();
        let w = &mut self.work;
        if let Some((t0, v0, w0, a0)) = w.last_tick {
            let dt = now - t0;
            if dt > 1e-9 {
                let a = (s.v_mps - v0) / dt;
                let alpha = (s.w_radps - w0) / dt;
                let mo = &mut self.motion;
                mo.peak_acceleration_mps2 = mo.peak_acceleration_mps2.max(a.abs());
                mo.peak_angular_acceleration_radps2 =
                    mo.peak_angular_acceleration_radps2.max(alpha.abs());
                if let Some(a0) = a0 {
                    mo.peak_jerk_mps3 = mo.peak_jerk_mps3.max(((a - a0) / dt).abs());
                }
                w.last_tick = Some((now, s.v_mps, s.w_radps, Some(a)));
                return;
            }
        }
        w.last_tick = Some((now, s.v_mps, s.w_radps, None));
    }

    /// Copies the contact log and folds the error statistics at the end of a run.
    pub fn finish(&mut self, sim: &Sim) {
        let log = sim.contacts_of(self.work.robot);
        // Robots meet each other only in worlds with several.
        let robots = (sim.robot_count() > 1).then_some("robot");
        self.collisions = COLLISION_KINDS
            .into_iter()
            .chain(robots)
            .map(|with| Collisions {
                with,
                count: log.count(with),
                duration_s: log.duration_s(with),
            })
            .collect();
        let w = &self.work;
        let b = &mut self.bystanders;
        b.met = w.met.len() as u64;
        b.mean_closest_m =
            (!w.met.is_empty()).then(|| w.met.values().sum::<f64>() / w.met.len() as f64);
        b.intimate_intruded = w.met.values().filter(|&&d| d < Zone::INTIMATE_M).count() as u64;
        b.personal_intruded = w.met.values().filter(|&&d| d < Zone::PERSONAL_M).count() as u64;
        self.perception = w.perception.as_ref().map(|p| p.metrics(sim.time_s()));
        self.formations = w.formations.iter().map(|f| f.metrics().clone()).collect();
        if let (Some(f), Some(t)) = (self.following.as_mut(), sim.target_index()) {
            let robot = sim.robot_state_of(w.robot).pose;
            let (rho, _, _) = relative_state(&robot, &sim.people()[t].motion.pose);
            let touched = self
                .collisions
                .iter()
                .any(|c| c.with != "robot" && c.count > 0);
            let seen = w.perception.as_ref().is_none_or(PerceptionWork::seen_now);
            f.success = !touched && seen && rho < Zone::SOCIAL_M;
        }
        if let Some(f) = self.following.as_mut() {
            let rms = |s: &[f64; 3], k: usize| (s[0] > 0.0).then(|| (s[k] / s[0]).sqrt());
            f.rho_error_rms_run_m = rms(&w.run_sums, 1);
            f.alpha_error_rms_run_rad = rms(&w.run_sums, 2);
            f.rho_error_rms_after_approach_m = rms(&w.approach_sums, 1);
            f.alpha_error_rms_after_approach_rad = rms(&w.approach_sums, 2);
        }
        if let Some(f) = self.following.as_mut()
            && f.settling_time_s.is_some()
            && w.sums[0] > 0.0
        {
            let n = w.sums[0];
            f.rho_error_rms_m = Some((w.sums[1] / n).sqrt());
            f.alpha_error_rms_rad = Some((w.sums[2] / n).sqrt());
            f.beta_error_rms_rad = Some((w.sums[3] / n).sqrt());
            f.rho_error_max_m = Some(w.maxima[0]);
            f.alpha_error_max_rad = Some(w.maxima[1]);
            f.beta_error_max_rad = Some(w.maxima[2]);
        }
    }
}

fn fold(w: &mut Work, e: [f64; 3]) {
    w.sums[0] += 1.0;
    for (k, err) in e.iter().enumerate() {
        w.sums[k + 1] += err * err;
        w.maxima[k] = w.maxima[k].max(err.abs());
    }
}

/// Metrics measure every physics step and every tick, and are finished at the end.
impl crate::runner::Observer for Metrics {
    fn on_step(&mut self, sim: &Sim) -> Result<(), crate::runner::ObserverError> {
        self.observe_step(sim);
        Ok(())
    }
    fn on_tick(&mut self, sim: &Sim) -> Result<(), crate::runner::ObserverError> {
        self.observe_tick(sim);
        Ok(())
    }
    fn on_end(&mut self, sim: &Sim) -> Result<(), crate::runner::ObserverError> {
        self.finish(sim);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zone_boundaries_belong_to_the_outer_zone() {
        assert_eq!(Zone::of_distance(0.0), Zone::Intimate);
        assert_eq!(Zone::of_distance(0.449), Zone::Intimate);
        assert_eq!(Zone::of_distance(0.45), Zone::Personal);
        assert_eq!(Zone::of_distance(1.2), Zone::Social);
        assert_eq!(Zone::of_distance(3.6), Zone::Public);
    }
}

/// [`Collisions`] as a checkpoint stores it, with an owned partner kind.
#[derive(serde::Deserialize)]
struct StoredCollisions {
    with: String,
    count: u64,
    duration_s: f64,
}

impl<'de> serde::Deserialize<'de> for Collisions {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let c = StoredCollisions::deserialize(d)?;
        // Back to the `&'static str` the contact log names kinds by.
        let with = ["wall", "box", "obstacle", "person", "robot"]
            .into_iter()
            .find(|k| *k == c.with)
            .ok_or_else(|| {
                serde::de::Error::custom(format!("unknown contact partner kind {:?}", c.with))
            })?;
        Ok(Collisions {
            with,
            count: c.count,
            duration_s: c.duration_s,
        })
    }
}
