//! What the robot perceives: a tracker that reports the target person's pose (sampled, late
//! and noisy as configured) with velocities by finite differences of its samples, and a 2D
//! lidar whose hits are clustered into circles and points. The controller never sees the
//! script or the world file's obstacle list.

use crate::control::{ObstacleEstimate, PersonObservation};
use crate::math::{Pose2, wrap_angle};
use crate::world::{LidarSpec, TrackerSpec};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::collections::VecDeque;

/// A standard normal sample (Box-Muller).
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The person tracker: samples the target at its rate, delivers each sample after the latency.
///
/// With `line_of_sight` it samples only the people the sensor of `[robot]` could see
/// (`Tracker::on_step_seen`, which the sim calls), and its samples may be misses: the person it believes is the
/// target (its track) may be hidden, out of range or out of view, or not detected.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Tracker {
    spec: TrackerSpec,
    rng: ChaCha8Rng,
    /// Samples taken but not yet delivered: `(time taken, pose)`.
    in_flight: VecDeque<(f64, Pose2)>,
    /// The two latest delivered samples, newest last.
    delivered: [Option<(f64, Pose2)>; 2],
    next_sample_s: f64,
    /// The line-of-sight tracker's state; `None` without `line_of_sight`.
    sight: Option<SightState>,
}

/// A person the line-of-sight tracker may see, by key: a world-file person's index, or the
/// number of world-file people plus a crowd member's serial.
pub type PersonKey = usize;

/// What a line-of-sight tracker carries between samples, besides its queue.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
struct SightState {
    /// Its own random stream, for detections: the noise stream stays as without it.
    rng: ChaCha8Rng,
    /// Per sample in flight, in the same order: who it detected, `None` for a miss.
    who_in_flight: VecDeque<Option<PersonKey>>,
    /// Who the tracker believes is the target (the target until a detection says otherwise).
    track: Option<PersonKey>,
    /// The two latest detections of the track as taken (before the latency), newest last:
    /// the association predicts from them.
    taken: [Option<(f64, Pose2)>; 2],
    /// Who the delivered samples are of.
    delivered_who: Option<PersonKey>,
    /// Whether the latest delivered sample is a detection.
    visible: bool,
    /// At the latest sample: the visible share of the true target's disc (0 to 1), and
    /// whether the target counted as visible (before detection chance).
    target_fraction: f64,
    target_in_sight: bool,
}

/// What the line-of-sight tracker sees at a sample: the sensor's viewpoint and everyone it
/// may see or be hidden by.
pub(super) struct Scenery<'a> {
    /// The sensor and the static colliders.
    pub(super) view: super::sight::Viewpoint<'a>,
    /// The world file's people.
    pub(super) people: &'a [crate::sim::people::Person],
    /// The crowd members, and their serials in the same order.
    pub(super) crowd: &'a [crate::sim::people::Person],
    pub(super) crowd_serials: &'a [usize],
    /// The other robots' bounding discs.
    pub(super) robots: &'a [super::sight::Disc],
    /// The target's key.
    pub(super) target: PersonKey,
}

impl Scenery<'_> {
    /// The person of `key`, if they are in the world now.
    fn person(&self, key: PersonKey) -> Option<&crate::sim::people::Person> {
        let n = self.people.len();
        if key < n {
            return self.people.get(key);
        }
        let k = self.crowd_serials.iter().position(|&s| s == key - n)?;
        self.crowd.get(k)
    }

    /// Everyone as `(key, person)`.
    fn everyone(&self) -> impl Iterator<Item = (PersonKey, &crate::sim::people::Person)> {
        let n = self.people.len();
        self.people.iter().enumerate().chain(
            self.crowd_serials
                .iter()
                .map(move |s| n + s)
                .zip(self.crowd.iter()),
        )
    }

    /// The visible share of `key`'s disc, everyone else and the other robots hiding it.
    fn fraction(&self, key: PersonKey, person: &crate::sim::people::Person) -> f64 {
        let disc = |p: &crate::sim::people::Person| super::sight::Disc {
            center_in_world_m: p.motion.pose.position(),
            radius_m: p.radius_m,
        };
        let blockers = self
            .everyone()
            .filter(move |(k, _)| *k != key)
            .map(move |(_, p)| disc(p))
            .chain(self.robots.iter().copied());
        self.view.visible_fraction(&disc(person), blockers)
    }
}

impl Tracker {
    /// A tracker with its own random stream (seeded from the run's seed).
    pub fn new(spec: TrackerSpec, seed: u64) -> Tracker {
        let sight = spec.line_of_sight.then(|| SightState {
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x0073_6967_6874),
            who_in_flight: VecDeque::new(),
            track: None,
            taken: [None, None],
            delivered_who: None,
            visible: false,
            target_fraction: 0.0,
            target_in_sight: false,
        });
        Tracker {
            spec,
            rng: ChaCha8Rng::seed_from_u64(seed ^ 0x0074_7261_636b_6572),
            in_flight: VecDeque::new(),
            delivered: [None, None],
            next_sample_s: 0.0,
            sight,
        }
    }

    /// Whether it is a line-of-sight tracker.
    pub fn line_of_sight(&self) -> bool {
        self.sight.is_some()
    }

    /// Called once per physics step with the true pose at `now_s` (a tracker without
    /// `line_of_sight`; the sim shows a line-of-sight one what its sensor sees instead).
    pub fn on_step(&mut self, now_s: f64, truth: Pose2) {
        if self.sample_due(now_s) {
            let pose = self.noisy(truth);
            self.in_flight.push_back((now_s, pose));
            self.next_sample(now_s);
        }
        self.deliver(now_s);
    }

    fn sample_due(&self, now_s: f64) -> bool {
        now_s + 1e-9 >= self.next_sample_s
    }

    fn next_sample(&mut self, now_s: f64) {
        self.next_sample_s = match self.spec.rate_hz {
            // On the sample grid, so the rate does not drift with the step.
            Some(hz) => ((now_s + 1e-9) * hz).floor() / hz + 1.0 / hz,
            None => now_s,
        };
    }

    /// `truth` with the configured noise drawn.
    fn noisy(&mut self, truth: Pose2) -> Pose2 {
        let mut pose = truth;
        if self.spec.position_noise_m > 0.0 {
            pose.x_m += self.spec.position_noise_m * standard_normal(&mut self.rng);
            pose.y_m += self.spec.position_noise_m * standard_normal(&mut self.rng);
        }
        if self.spec.heading_noise_rad > 0.0 {
            pose.theta_rad = wrap_angle(
                pose.theta_rad + self.spec.heading_noise_rad * standard_normal(&mut self.rng),
            );
        }
        pose
    }

    /// Delivers the samples whose latency has passed at `now_s`.
    fn deliver(&mut self, now_s: f64) {
        while let Some(&(t, pose)) = self.in_flight.front() {
            if t + self.spec.latency_s > now_s + 1e-9 {
                break;
            }
            self.in_flight.pop_front();
            match &mut self.sight {
                None => self.delivered = [self.delivered[1], Some((t, pose))],
                Some(s) => match s.who_in_flight.pop_front().flatten() {
                    Some(who) => {
                        // A new person's samples do not difference with the old one's.
                        let before = if s.delivered_who == Some(who) {
                            self.delivered[1]
                        } else {
                            None
                        };
                        self.delivered = [before, Some((t, pose))];
                        s.delivered_who = Some(who);
                        s.visible = true;
                    }
                    None => s.visible = false,
                },
            }
        }
    }

    /// Called once per physics step at `now_s` by a line-of-sight tracker, with what its
    /// sensor sees: at a sample, the track is detected if visible (and the detection chance
    /// says so); if not, with `association = "nearest"`, the nearest visible person within
    /// `gate_m` of the track's prediction becomes the track.
    pub(super) fn on_step_seen(&mut self, now_s: f64, scenery: &Scenery) {
        if self.sight.is_none() {
            if let Some(p) = scenery.person(scenery.target) {
                self.on_step(now_s, p.motion.pose);
            }
            return;
        }
        if self.sample_due(now_s) {
            let detection = self.detect(now_s, scenery);
            let pose = detection.map(|(_, truth)| self.noisy(truth));
            let s = self.sight.as_mut().expect("a line-of-sight tracker");
            match (detection, pose) {
                (Some((who, _)), Some(pose)) => {
                    if s.track != Some(who) {
                        s.taken = [None, None];
                    }
                    s.track = Some(who);
                    s.taken = [s.taken[1], Some((now_s, pose))];
                    s.who_in_flight.push_back(Some(who));
                    self.in_flight.push_back((now_s, pose));
                }
                _ => {
                    s.who_in_flight.push_back(None);
                    self.in_flight.push_back((now_s, Pose2::default()));
                }
            }
            self.next_sample(now_s);
        }
        self.deliver(now_s);
    }

    /// The chance that a visible person `distance_m` from the sensor is detected.
    fn detection_chance(&self, distance_m: f64) -> f64 {
        let p = self.spec.detection_probability;
        match self.spec.detection_decay_m {
            Some(decay) => p * (-distance_m / decay).exp(),
            None => p,
        }
    }

    /// Who the sample at `now_s` detects, with their true pose.
    fn detect(&mut self, now_s: f64, scenery: &Scenery) -> Option<(PersonKey, Pose2)> {
        let o = scenery.view.origin_in_world_m;
        let min_fraction = self.spec.min_visible_fraction;
        let range = self.spec.range_m.unwrap_or(f64::INFINITY);
        let in_sight = |key: PersonKey, p: &crate::sim::people::Person| -> (f64, bool) {
            let c = p.motion.pose.position();
            if (c[0] - o[0]).hypot(c[1] - o[1]) > range {
                return (0.0, false);
            }
            let f = scenery.fraction(key, p);
            (f, f > 0.0 && f >= min_fraction - 1e-12)
        };
        // The target, always (for drawing and the metrics), whoever the track is.
        let target = scenery.person(scenery.target);
        let (tf, t_in) = target.map_or((0.0, false), |p| in_sight(scenery.target, p));
        let track = {
            let s = self.sight.as_mut().expect("a line-of-sight tracker");
            s.target_fraction = tf;
            s.target_in_sight = t_in;
            s.track.unwrap_or(scenery.target)
        };
        let detected = |tracker: &mut Tracker, p: &crate::sim::people::Person| -> bool {
            let chance = tracker.detection_chance({
                let c = p.motion.pose.position();
                (c[0] - o[0]).hypot(c[1] - o[1])
            });
            if chance >= 1.0 {
                return true;
            }
            let s = tracker.sight.as_mut().expect("a line-of-sight tracker");
            s.rng.random::<f64>() < chance
        };
        if let Some(p) = scenery.person(track) {
            let seen = if track == scenery.target {
                t_in
            } else {
                in_sight(track, p).1
            };
            if seen && detected(self, p) {
                return Some((track, p.motion.pose));
            }
        }
        if self.spec.association != crate::world::Association::Nearest {
            return None;
        }
        let predicted = self.predicted_track(now_s)?;
        let gate = self.spec.gate_m;
        let mut near: Vec<(f64, PersonKey)> = scenery
            .everyone()
            .filter(|(k, _)| *k != track)
            .filter_map(|(k, p)| {
                let c = p.motion.pose.position();
                let d = (c[0] - predicted[0]).hypot(c[1] - predicted[1]);
                (d <= gate).then_some((d, k))
            })
            .collect();
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        for (_, k) in near {
            let p = scenery.person(k).expect("a person of the scenery");
            let seen = if k == scenery.target {
                t_in
            } else {
                in_sight(k, p).1
            };
            if seen && detected(self, p) {
                return Some((k, p.motion.pose));
            }
        }
        None
    }

    /// Where the track is predicted at `now_s`, at constant velocity from its last two
    /// detections as taken; `None` before its first.
    fn predicted_track(&self, now_s: f64) -> Option<[f64; 2]> {
        let s = self.sight.as_ref()?;
        let (t1, p1) = s.taken[1]?;
        Some(match s.taken[0] {
            Some((t0, p0)) if t1 - t0 > 1e-9 => {
                let k = (now_s - t1) / (t1 - t0);
                [
                    p1.x_m + (p1.x_m - p0.x_m) * k,
                    p1.y_m + (p1.y_m - p0.y_m) * k,
                ]
            }
            _ => p1.position(),
        })
    }

    /// The latest delivered sample, with velocity and turn rate from the last two samples.
    /// `None` until the first sample arrives.
    pub fn observation(&self) -> Option<PersonObservation> {
        let (t1, p1) = self.delivered[1]?;
        let (velocity_in_world_mps, w_radps) = match self.delivered[0] {
            Some((t0, p0)) if t1 - t0 > 1e-9 => {
                let dt = t1 - t0;
                (
                    [(p1.x_m - p0.x_m) / dt, (p1.y_m - p0.y_m) / dt],
                    wrap_angle(p1.theta_rad - p0.theta_rad) / dt,
                )
            }
            _ => ([0.0, 0.0], 0.0),
        };
        Some(PersonObservation {
            pose: p1,
            velocity_in_world_mps,
            w_radps,
            visible: true,
            seen_at_s: t1,
            age_s: 0.0,
            tracked_id: self.sight.as_ref().and_then(|s| s.delivered_who),
        })
    }

    /// The observation at `now_s` of the target (key `target`): the latest delivered
    /// sample while it is a detection; after a miss, its prediction at constant velocity to
    /// `now_s`, with `visible = false` and its age. `None` until the first detection arrives.
    pub fn observation_at(&self, now_s: f64, target: PersonKey) -> Option<PersonObservation> {
        let mut obs = self.observation()?;
        let Some(s) = &self.sight else {
            obs.tracked_id = Some(target);
            return Some(obs);
        };
        if !s.visible {
            let age = (now_s - obs.seen_at_s).max(0.0);
            let [vx, vy] = obs.velocity_in_world_mps;
            obs.pose = Pose2::new(
                obs.pose.x_m + vx * age,
                obs.pose.y_m + vy * age,
                wrap_angle(obs.pose.theta_rad + obs.w_radps * age),
            );
            obs.visible = false;
            obs.age_s = age;
        }
        Some(obs)
    }

    /// What a line-of-sight tracker knows now, for drawing and the metrics; `None` without
    /// `line_of_sight`.
    pub fn sight(&self) -> Option<SightReport> {
        let s = self.sight.as_ref()?;
        Some(SightReport {
            visible: s.visible,
            tracked_id: s.delivered_who,
            last_seen: self.delivered[1],
            target_fraction: s.target_fraction,
            target_in_sight: s.target_in_sight,
        })
    }
}

/// A line-of-sight tracker's state as the outputs show it ([`Tracker::sight`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SightReport {
    /// Whether the latest delivered sample is a detection.
    pub visible: bool,
    /// Who the delivered samples are of ([`PersonKey`]); `None` before the first detection.
    pub tracked_id: Option<PersonKey>,
    /// The latest delivered detection: when it was taken (s) and the pose.
    pub last_seen: Option<(f64, Pose2)>,
    /// At the latest sample: the visible share (0 to 1) of the true target's disc.
    pub target_fraction: f64,
    /// At the latest sample: whether the target counted as visible (in range, in view and at
    /// least `min_visible_fraction` unhidden), detected or not.
    pub target_in_sight: bool,
}

/// One lidar sweep.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LidarScan {
    /// Sensor position, world frame, m.
    pub origin_in_world_m: [f64; 2],
    /// Per beam: its direction (world frame, rad) and the hit point, if any, in range.
    pub beams: Vec<(f64, Option<[f64; 2]>)>,
    /// The hits clustered into obstacles.
    pub obstacles: Vec<ObstacleEstimate>,
}

/// A distance limit, with the squared bounds that decide most comparisons with it.
#[derive(Clone, Copy)]
struct Limit {
    limit: f64,
    /// Squared distances below `below` are surely under the limit, above `above` surely
    /// over it (hypot is within an ulp, the squares within a few); between them, and for
    /// limits whose square overflows or underflows, hypot decides.
    below: f64,
    above: f64,
}

impl Limit {
    fn new(limit: f64) -> Limit {
        let (below, above) = if limit > 1e-100 && limit < 1e100 {
            let l2 = limit * limit;
            (l2 * (1.0 - 1e-9), l2 * (1.0 + 1e-9))
        } else {
            (f64::NEG_INFINITY, f64::INFINITY)
        };
        Limit {
            limit,
            below,
            above,
        }
    }

    /// A value that compares with the limit as the distance from `a` to `b` (`hypot`)
    /// does: 0 or infinity where the squared distance decides, `hypot` itself near the
    /// limit. Clustering compares every hit with its neighbour, and `hypot` is slow.
    #[inline]
    fn distance(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
        let d2 = dx * dx + dy * dy;
        if d2 < self.below {
            0.0
        } else if d2 > self.above {
            f64::INFINITY
        } else {
            dx.hypot(dy)
        }
    }
}

/// [`Limit::distance`] for a limit used once.
#[cfg(test)]
fn distance_against(a: [f64; 2], b: [f64; 2], limit: f64) -> f64 {
    Limit::new(limit).distance(a, b)
}

/// Groups consecutive hits into clusters: circles for compact ones, points along long ones.
pub fn cluster(
    spec: &LidarSpec,
    origin: [f64; 2],
    beams: &[(f64, Option<[f64; 2]>)],
) -> Vec<ObstacleEstimate> {
    let gap = Limit::new(spec.cluster_gap_m);
    let near = |a: [f64; 2], b: [f64; 2]| gap.distance(a, b) <= gap.limit;
    // Every hit in beam order, and each cluster as the range of its hits there: no vector
    // per cluster.
    let mut points: Vec<[f64; 2]> = Vec::with_capacity(beams.len());
    // Room for the clusters and obstacles of a cluttered scan, so they rarely grow.
    let mut clusters: Vec<(usize, usize)> = Vec::with_capacity(32);
    let mut start = 0;
    for (_, hit) in beams {
        match hit {
            Some(p) if points.len() == start || near(points[points.len() - 1], *p) => {
                points.push(*p)
            }
            Some(p) => {
                clusters.push((start, points.len()));
                start = points.len();
                points.push(*p);
            }
            None if points.len() > start => {
                clusters.push((start, points.len()));
                start = points.len();
            }
            None => {}
        }
    }
    if points.len() > start {
        clusters.push((start, points.len()));
    }
    // All round, the first and last beams are neighbours too.
    let full_circle = spec.fov_rad >= 2.0 * std::f64::consts::PI - 1e-9;
    if full_circle && clusters.len() > 1 {
        let joins = {
            let (first, last) = (clusters[0], clusters[clusters.len() - 1]);
            beams.first().is_some_and(|b| b.1.is_some())
                && beams.last().is_some_and(|b| b.1.is_some())
                && near(points[first.0], points[last.1 - 1])
        };
        if joins {
            // The last cluster's hits go before the first's: every range moves up by as many.
            let (last_start, last_end) = clusters.pop().expect("two or more");
            let moved = last_end - last_start;
            points.rotate_right(moved);
            for c in clusters.iter_mut().skip(1) {
                *c = (c.0 + moved, c.1 + moved);
            }
            clusters[0].1 += moved;
        }
    }
    let max_d = spec.max_circle_diameter_m;
    let (diameter, spacing, tiny) = (Limit::new(max_d), Limit::new(max_d / 2.0), Limit::new(1e-6));
    let mut out = Vec::with_capacity(64);
    for (from, to) in clusters {
        let points = &points[from..to];
        let end = points[points.len() - 1];
        if diameter.distance(points[0], end) <= max_d {
            out.push(fit_circle(origin, points, max_d / 2.0));
        } else {
            // A wall or a long body: points spaced half the largest circle apart.
            let mut last: Option<[f64; 2]> = None;
            for p in points {
                if last.is_none_or(|q| spacing.distance(q, *p) >= spacing.limit) {
                    out.push(ObstacleEstimate {
                        center_in_world_m: *p,
                        radius_m: 0.0,
                    });
                    last = Some(*p);
                }
            }
            if last.is_some_and(|q| tiny.distance(q, end) > tiny.limit) {
                out.push(ObstacleEstimate {
                    center_in_world_m: end,
                    radius_m: 0.0,
                });
            }
        }
    }
    out
}

/// A circle through the visible side of an obstacle: an algebraic (Kasa) least-squares fit
/// when it is plausible (centre beyond the hits, radius at most `max_radius_m`), else the
/// chord's half length pushed away from the sensor.
fn fit_circle(origin: [f64; 2], points: &[[f64; 2]], max_radius_m: f64) -> ObstacleEstimate {
    let n = points.len() as f64;
    let mean = points
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    if points.len() >= 3 {
        // Solve for centre (a, b) in centred coordinates: minimise sum (u^2 + v^2 - 2au - 2bv - c)^2.
        let (mut suu, mut svv, mut suv, mut suuu, mut svvv, mut suvv, mut svuu) =
            (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
        for p in points {
            let (u, v) = (p[0] - mean[0], p[1] - mean[1]);
            suu += u * u;
            svv += v * v;
            suv += u * v;
            suuu += u * u * u;
            svvv += v * v * v;
            suvv += u * v * v;
            svuu += v * u * u;
        }
        let det = suu * svv - suv * suv;
        if det.abs() > 1e-12 {
            let r1 = 0.5 * (suuu + suvv);
            let r2 = 0.5 * (svvv + svuu);
            let a = (r1 * svv - r2 * suv) / det;
            let b = (r2 * suu - r1 * suv) / det;
            let radius = (a * a + b * b + (suu + svv) / n).sqrt();
            let centre = [mean[0] + a, mean[1] + b];
            let behind = (centre[0] - origin[0]).hypot(centre[1] - origin[1])
                > (mean[0] - origin[0]).hypot(mean[1] - origin[1]);
            if behind && radius.is_finite() && radius <= max_radius_m {
                return ObstacleEstimate {
                    center_in_world_m: centre,
                    radius_m: radius,
                };
            }
        }
    }
    let extent = (points[0][0] - points[points.len() - 1][0])
        .hypot(points[0][1] - points[points.len() - 1][1]);
    let radius = extent / 2.0;
    let away = [mean[0] - origin[0], mean[1] - origin[1]];
    let len = away[0].hypot(away[1]).max(1e-9);
    ObstacleEstimate {
        center_in_world_m: [
            mean[0] + radius * away[0] / len,
            mean[1] + radius * away[1] / len,
        ],
        radius_m: radius,
    }
}

/// The bearings from `origin` (world frame) that can meet a shape inside `aabb`: a cone
/// given by the unit vector of its axis and the cosine of its half-angle, a little wider
/// than the box so that float rounding of the beams never drops a hit. A beam of unit
/// direction `u` is in the cone when `u . axis >= cos_half`. `None` when the origin is
/// (nearly) inside the box, where every bearing can meet it.
pub fn bearing_cone(
    origin: [f64; 2],
    aabb: &parry2d::bounding_volume::Aabb,
) -> Option<([f64; 2], f64)> {
    const PAD_M: f64 = 1e-3;
    const PAD_RAD: f64 = 1e-4;
    let (x0, y0) = (aabb.mins.x as f64 - PAD_M, aabb.mins.y as f64 - PAD_M);
    let (x1, y1) = (aabb.maxs.x as f64 + PAD_M, aabb.maxs.y as f64 + PAD_M);
    let [ox, oy] = origin;
    if ox >= x0 && ox <= x1 && oy >= y0 && oy <= y1 {
        return None;
    }
    // Seen from outside, a box spans less than pi, and the bearing of its centre lies inside.
    let centre = ((y0 + y1) / 2.0 - oy).atan2((x0 + x1) / 2.0 - ox);
    let half = [(x0, y0), (x1, y0), (x0, y1), (x1, y1)]
        .iter()
        .map(|&(x, y)| crate::math::wrap_angle((y - oy).atan2(x - ox) - centre).abs())
        .fold(0.0, f64::max);
    Some(([centre.cos(), centre.sin()], (half + PAD_RAD).cos()))
}

/// A random stream for the lidar noise of one tick, independent of everything else.
pub fn lidar_rng(seed: u64, tick: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(seed ^ 0x006c_6964_6172 ^ tick.wrapping_mul(0x9e37_79b9_7f4a_7c15))
}

#[cfg(test)]
#[path = "sensing_tests.rs"]
mod tests;
