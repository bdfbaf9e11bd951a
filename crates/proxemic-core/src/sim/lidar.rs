//! Every robot's lidar: sweeps cast from its centroid against what its collision groups let
//! it see, each beam only against the colliders whose bearing cone holds it, and the scans
//! taken at the lidar's own rate. The static colliders (walls, boxes, obstacles) never move,
//! so they are gathered once per world into a [`StaticIndex`]; only the moving bodies
//! (people, robots) are looked up in Rapier's BVH at each scan. The sensor model
//! (clustering, noise) is in [`super::sensing`].

use super::Sim;
use super::sensing::{self, LidarScan};
use crate::math::wrap_angle;
use crate::scene;
use crate::world::LidarSpec;
use parry2d::bounding_volume::{Aabb, BoundingVolume};
use parry2d::shape::{Ball, Cuboid, Segment};
use rapier2d::prelude::*;

/// The bearing cone of a shape seen from the sensor ([`sensing::bearing_cone`]; `None` for
/// every bearing).
type Cone = Option<([f64; 2], f64)>;

/// The colliders on no body or on a fixed one, gathered when the sim is built: they never
/// move, so their shapes, poses and boxes are read once instead of at every scan. A
/// [`Sim::restore`] builds its sim afresh from the same world, so nothing here is saved.
#[derive(Default)]
pub(super) struct StaticIndex {
    shapes: Vec<StaticShape>,
}

/// One static collider, with what its ray casts need precomputed.
struct StaticShape {
    handle: ColliderHandle,
    parent: Option<RigidBodyHandle>,
    groups: InteractionGroups,
    pose: Pose,
    aabb: Aabb,
    kind: StaticKind,
}

/// The shapes the scene builds, each cast with parry's own ray cast for its type (so the
/// ranges are the ones the query pipeline gives); anything else through its trait object.
enum StaticKind {
    /// A wall of no thickness, with the direction and unit normal its ray cast computes
    /// at every call in parry (the same floats, computed once).
    Segment {
        segment: Segment,
        direction: Vector,
        normal: Vector,
        /// Its ends in the world frame.
        ends: [[f64; 2]; 2],
    },
    Ball(Ball),
    Cuboid(Cuboid),
    Other(SharedShape),
}

impl StaticIndex {
    /// The static colliders of `physics` now.
    pub(super) fn of(physics: &PhysicsWorld) -> StaticIndex {
        let shapes = physics
            .colliders
            .iter()
            .filter(|(_, co)| {
                co.is_enabled()
                    && co
                        .parent()
                        .and_then(|b| physics.bodies.get(b))
                        .is_none_or(|b| b.is_fixed())
            })
            .map(|(handle, co)| {
                let shape = co.shape();
                let kind = if let Some(segment) = shape.as_segment() {
                    let end = |p: Vector| {
                        let p = co.position().transform_point(p);
                        [p.x as f64, p.y as f64]
                    };
                    StaticKind::Segment {
                        segment: *segment,
                        direction: segment.scaled_direction(),
                        normal: segment.normal().unwrap_or(Vector::ZERO),
                        ends: [end(segment.a), end(segment.b)],
                    }
                } else if let Some(ball) = shape.as_ball() {
                    StaticKind::Ball(*ball)
                } else if let Some(cuboid) = shape.as_cuboid() {
                    StaticKind::Cuboid(*cuboid)
                } else {
                    StaticKind::Other(co.shared_shape().clone())
                };
                StaticShape {
                    handle,
                    parent: co.parent(),
                    groups: co.collision_groups(),
                    pose: *co.position(),
                    aabb: co.compute_aabb(),
                    kind,
                }
            })
            .collect();
        StaticIndex { shapes }
    }
}

impl StaticShape {
    /// Whether `filter` lets the lidar see this collider, as the query pipeline decides it
    /// for a static one (its flags are the default ones).
    fn passes(&self, filter: &QueryFilter) -> bool {
        filter.exclude_collider != Some(self.handle)
            && (filter.exclude_rigid_body.is_none() || filter.exclude_rigid_body != self.parent)
            && filter.groups.is_none_or(|g| self.groups.test(g))
    }

    /// The time of impact of `ray` (world frame) within `max_toi`, as
    /// `collider.shape().cast_ray(collider.position(), ray, max_toi, true)` gives it.
    #[inline]
    fn cast(&self, ray: &Ray, max_toi: f32) -> Option<f32> {
        match &self.kind {
            StaticKind::Segment {
                segment,
                direction,
                normal,
                ..
            } => cast_segment(
                segment,
                *direction,
                *normal,
                &ray.inverse_transform_by(&self.pose),
                max_toi,
            ),
            StaticKind::Ball(b) => b.cast_ray(&self.pose, ray, max_toi, true),
            StaticKind::Cuboid(c) => c.cast_ray(&self.pose, ray, max_toi, true),
            StaticKind::Other(s) => s.cast_ray(&self.pose, ray, max_toi, true),
        }
    }
}

/// parry's ray cast on a segment (`Segment::cast_local_ray`, solid), step for step with its
/// floats, but with the segment's direction and normal computed once: the normal costs a
/// square root and a division at every call in parry, and a scan makes hundreds of calls.
/// The rare parallel case goes to parry itself.
#[inline]
fn cast_segment(
    segment: &Segment,
    direction: Vector,
    normal: Vector,
    ray: &Ray,
    max_toi: f32,
) -> Option<f32> {
    let (s, t, parallel) = parry2d::query::details::closest_points_line_line_parameters_eps(
        ray.origin,
        ray.dir,
        segment.a,
        direction,
        parry2d::math::DEFAULT_EPSILON,
    );
    if parallel {
        return segment.cast_local_ray(ray, max_toi, true);
    }
    if s >= 0.0 && s <= max_toi && (0.0..=1.0).contains(&t) {
        // parry reports no hit when the dot product is zero (a segment of no length) or NaN.
        let dot = normal.dot(ray.dir);
        (dot.abs() > 0.0).then_some(s)
    } else {
        None
    }
}

/// The beams of a sweep: their bearings and rays, and the nearest time of impact so far.
struct Sweep {
    /// The bearing of beam 0 and the step between beams, rad.
    first: f64,
    step: f64,
    /// Per beam: `(sin, cos)` of its bearing.
    sin_cos: Vec<(f64, f64)>,
    rays: Vec<Ray>,
    best: Vec<f32>,
}

/// Which beams of a sweep may meet a shape.
#[derive(Clone, Copy)]
enum Bearings {
    /// Every beam.
    All,
    /// The beams in a bearing cone ([`sensing::bearing_cone`]), each put to its test.
    Cone { axis: [f64; 2], cos_half: f64 },
    /// The beams within `half` of the bearing `centre` (rad, world frame), a margin for
    /// rounding included: no test per beam.
    Arc { centre: f64, half: f64 },
}

impl From<Cone> for Bearings {
    fn from(cone: Cone) -> Bearings {
        match cone {
            Some((axis, cos_half)) => Bearings::Cone { axis, cos_half },
            None => Bearings::All,
        }
    }
}

/// Less than this far from a static shape (m), every beam is cast at it: the arcs below
/// are padded by an angle that grows as the distance shrinks.
const NEAR_M: f64 = 0.05;

/// The bearings from `o` that can meet the segment from `a` to `b` (world frame): the arc
/// between its ends' bearings (less than half a turn, the origin being off the segment),
/// wider on each side than the float rounding of the ray cast could ever need (a
/// millimetre and a hundred-thousandth of the distances, seen from the nearer end, and
/// 1e-4 rad).
fn segment_bearings(o: [f64; 2], [a, b]: [[f64; 2]; 2]) -> Bearings {
    let (da, db) = ([a[0] - o[0], a[1] - o[1]], [b[0] - o[0], b[1] - o[1]]);
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    let t = if len2 > 0.0 {
        (-(da[0] * ab[0] + da[1] * ab[1]) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let off = (da[0] + t * ab[0]).hypot(da[1] + t * ab[1]);
    if off.is_nan() || off < NEAR_M {
        return Bearings::All;
    }
    let (ra, rb) = (da[0].hypot(da[1]), db[0].hypot(db[1]));
    let (ta, tb) = (da[1].atan2(da[0]), db[1].atan2(db[0]));
    let diff = wrap_angle(tb - ta);
    let pad_m = 1e-3 + 1e-5 * (ra + rb);
    Bearings::Arc {
        centre: ta + diff / 2.0,
        half: diff.abs() / 2.0 + 1e-4 + pad_m / ra.min(rb),
    }
}

/// The bearings from `o` that can meet a disc of `radius` at `centre`, padded as a
/// segment's are.
fn disc_bearings(o: [f64; 2], centre: [f64; 2], radius: f64) -> Bearings {
    let d = (centre[0] - o[0]).hypot(centre[1] - o[1]);
    if d.is_nan() || d < radius + NEAR_M {
        return Bearings::All;
    }
    let pad_m = 1e-3 + 1e-5 * d;
    Bearings::Arc {
        centre: (centre[1] - o[1]).atan2(centre[0] - o[0]),
        half: ((radius + pad_m) / d).min(1.0).asin() + 1e-4,
    }
}

/// A segment's constants for [`Sweep::cast_segment_over`], as `cast_segment` takes them.
struct SegmentCast<'a> {
    segment: &'a Segment,
    direction: Vector,
    normal: Vector,
    pose: &'a Pose,
}

impl Sweep {
    /// The ranges of beam indices that `bearings` may hold (at most two), and the cone whose
    /// test each must then pass, if any: the beams left out cannot meet the shape.
    fn beam_ranges(&self, bearings: Bearings) -> ([Option<(usize, usize)>; 2], Cone) {
        let n = self.rays.len();
        let all = ([Some((0, n - 1)), None], None);
        let (centre, half, cone) = match bearings {
            Bearings::All => return all,
            // The cone's bearings, a beam and a microradian wider on each side than the
            // rounding of acos and atan2 could ever need: its test decides.
            Bearings::Cone { axis, cos_half } => (
                axis[1].atan2(axis[0]),
                cos_half.clamp(-1.0, 1.0).acos() + 1e-6 + self.step,
                Some((axis, cos_half)),
            ),
            Bearings::Arc { centre, half } => (centre, half + 1e-6, None),
        };
        if half >= std::f64::consts::PI {
            return (all.0, cone);
        }
        let centre = wrap_angle(centre - self.first);
        // Beam bearings run from `first` over less than 2 pi: the bearings may hold beams at
        // their centre's bearing and one turn on.
        let range = |c: f64| {
            let lo = ((c - half) / self.step).floor();
            let hi = ((c + half) / self.step).ceil();
            (hi >= 0.0 && lo <= (n - 1) as f64)
                .then(|| (lo.max(0.0) as usize, (hi as usize).min(n - 1)))
        };
        (
            [range(centre), range(centre + 2.0 * std::f64::consts::PI)],
            cone,
        )
    }

    /// Casts the beams that `bearings` may hold against one shape with `cast`, keeping the
    /// nearest hit per beam (the minimum does not depend on the order the shapes are tried).
    fn cast_over(&mut self, bearings: Bearings, mut cast: impl FnMut(&Ray, f32) -> Option<f32>) {
        if self.rays.is_empty() {
            return;
        }
        let (ranges, cone) = self.beam_ranges(bearings);
        for (lo, hi) in ranges.into_iter().flatten() {
            for k in lo..=hi {
                if let Some((axis, cos_half)) = cone {
                    let (sin, cos) = self.sin_cos[k];
                    if cos * axis[0] + sin * axis[1] < cos_half {
                        continue;
                    }
                }
                let best = self.best[k];
                if let Some(toi) = cast(&self.rays[k], best)
                    && toi < best
                {
                    self.best[k] = toi;
                }
            }
        }
    }

    /// [`Sweep::cast_over`] for a static segment, each beam's cast being `cast_segment`'s
    /// floats without its branches: every beam of a range goes through the same arithmetic
    /// (so the loop runs without mispredictions, several beams in flight), and the few
    /// whose lines are nearly parallel to the segment, where parry's own test decides, are
    /// cast by parry afterwards.
    fn cast_segment_over(&mut self, bearings: Bearings, seg: SegmentCast) {
        const EPS: f32 = parry2d::math::DEFAULT_EPSILON;
        let e = seg.direction.length_squared();
        if self.rays.is_empty() || e.is_nan() || e <= EPS {
            let pose = seg.pose;
            return self.cast_over(bearings, |ray, best| {
                seg.segment.cast_ray(pose, ray, best, true)
            });
        }
        let (ranges, cone) = self.beam_ranges(bearings);
        if cone.is_some() {
            let pose = seg.pose;
            return self.cast_over(bearings, |ray, best| {
                seg.segment.cast_ray(pose, ray, best, true)
            });
        }
        // What `ray.inverse_transform_by(pose)` and the closest points of the two lines
        // compute, the parts shared by every beam (they have one origin) once.
        let rotation = seg.pose.rotation.inverse();
        let r = seg.pose.inverse_transform_point(self.rays[0].origin) - seg.segment.a;
        let f = seg.direction.dot(r);
        for (lo, hi) in ranges.into_iter().flatten() {
            let mut unsure = false;
            for (ray, best) in self.rays[lo..=hi].iter().zip(&mut self.best[lo..=hi]) {
                let d = rotation * ray.dir;
                let a = d.length_squared();
                let c = d.dot(r);
                let b = d.dot(seg.direction);
                let ae = a * e;
                let bb = b * b;
                let denom = ae - bb;
                // parry calls the lines parallel when `denom <= EPS` or `ae` and `bb` are
                // within 4 ulps; a relative 1e-5 apart they are not.
                let sure = (a > EPS) & (denom > EPS) & (denom > 1e-5 * ae);
                let s = (b * f - c * e) / denom;
                let t = (b * s + f) / e;
                let dot = seg.normal.dot(d);
                let hit = (s >= 0.0) & (s < *best) & (0.0..=1.0).contains(&t) & (dot.abs() > 0.0);
                unsure |= !sure;
                *best = if sure & hit { s } else { *best };
            }
            if unsure {
                for k in lo..=hi {
                    let d = rotation * self.rays[k].dir;
                    let (a, b) = (d.length_squared(), d.dot(seg.direction));
                    let denom = a * e - b * b;
                    if !((a > EPS) & (denom > EPS) & (denom > 1e-5 * (a * e))) {
                        let best = self.best[k];
                        if let Some(toi) = seg.segment.cast_ray(seg.pose, &self.rays[k], best, true)
                            && toi < best
                        {
                            self.best[k] = toi;
                        }
                    }
                }
            }
        }
    }
}

impl Sim {
    /// A lidar sweep from the centroid of `[robot]` now; see [`Sim::lidar_scan_for`].
    pub fn lidar_scan(&self) -> Option<LidarScan> {
        self.lidar_scan_for(0)
    }

    /// A lidar sweep from robot `index`'s centroid now, with its hits clustered; `None` when
    /// the robots have no lidar. Noise is drawn per control tick and robot, so a sweep is
    /// repeatable. Ghosts and the robots they pass through do not see each other.
    pub fn lidar_scan_for(&self, index: usize) -> Option<LidarScan> {
        let spec = &self.world.spec.sensing.lidar;
        if !spec.enabled {
            return None;
        }
        let pose = self.robot_state_of(index).pose;
        let origin = [pose.x_m, pose.y_m];
        let mut filter = QueryFilter::default()
            .exclude_collider(self.scene.robot_colliders[index])
            .groups(scene::robot_groups(&self.world.spec, index));
        if let (true, Some(t)) = (spec.ignore_target, self.target) {
            filter = filter.exclude_rigid_body(self.scene.person_bodies[t]);
        }
        let seed = lidar_seed(self.world.spec.run.seed, index);
        let mut rng = sensing::lidar_rng(seed, self.ticks);
        let n = spec.beams as usize;
        let (first, step) = beam_layout(spec, pose.theta_rad);
        let o = Vector::new(origin[0] as f32, origin[1] as f32);
        let max_toi = spec.range_m as f32;
        let sin_cos = self.beam_table.directions(first);
        let mut sweep = Sweep {
            first,
            step,
            rays: sin_cos
                .iter()
                .map(|&(sin, cos)| Ray::new(o, Vector::new(cos as f32, sin as f32)))
                .collect(),
            sin_cos,
            best: vec![max_toi; n],
        };
        // Every shape within range that the filter lets through, each with the bearings its
        // bounding box covers: a beam is cast only against the shapes in its direction, with
        // the same shape ray casts (and so the same ranges) as the query pipeline's BVH
        // descent. The box of the reach is a millimetre wider than the BVH's test needs, so
        // the static shapes are the ones it would find or more (those cannot be hit).
        let reach = Aabb::new(o - Vector::splat(max_toi), o + Vector::splat(max_toi));
        let padded = reach.loosened(1e-3);
        let from = [o.x as f64, o.y as f64];
        for shape in &self.scene_statics().shapes {
            if shape.passes(&filter) && shape.aabb.intersects(&padded) {
                let bearings = match &shape.kind {
                    StaticKind::Segment { ends, .. } => segment_bearings(from, *ends),
                    StaticKind::Ball(ball) => disc_bearings(
                        from,
                        [
                            shape.pose.translation.x as f64,
                            shape.pose.translation.y as f64,
                        ],
                        ball.radius as f64,
                    ),
                    _ => sensing::bearing_cone(origin, &shape.aabb).into(),
                };
                match &shape.kind {
                    StaticKind::Segment {
                        segment,
                        direction,
                        normal,
                        ..
                    } => sweep.cast_segment_over(
                        bearings,
                        SegmentCast {
                            segment,
                            direction: *direction,
                            normal: *normal,
                            pose: &shape.pose,
                        },
                    ),
                    _ => sweep.cast_over(bearings, |ray, best| shape.cast(ray, best)),
                }
            }
        }
        // The moving bodies, from the BVH: the static ones were cast above.
        let moving = QueryFilter {
            flags: filter.flags | QueryFilterFlags::EXCLUDE_FIXED,
            ..filter
        };
        let query = self.scene.physics.query_pipeline_with_filter(moving);
        for (_, co) in query.intersect_aabb_conservative(reach) {
            sweep.cast_over(
                sensing::bearing_cone(origin, &co.compute_aabb()).into(),
                |ray, best| co.shape().cast_ray(co.position(), ray, best, true),
            );
        }
        let beams = sweep
            .sin_cos
            .iter()
            .zip(&sweep.best)
            .enumerate()
            .map(|(k, (&(sin, cos), &best))| {
                let angle = first + k as f64 * step;
                let hit =
                    (best < max_toi).then(|| noisy_hit(spec, origin, (sin, cos), best, &mut rng));
                (wrap_angle(angle), hit)
            })
            .collect::<Vec<_>>();
        let obstacles = sensing::cluster(spec, origin, &beams);
        Some(LidarScan {
            origin_in_world_m: origin,
            beams,
            obstacles,
        })
    }

    /// The static colliders every lidar casts against.
    fn scene_statics(&self) -> &StaticIndex {
        &self.statics
    }

    /// Takes a fresh scan for every robot when one is due at the lidar's rate; without a
    /// rate there is nothing to hold, as every observation sweeps afresh.
    pub(super) fn scan_if_due(&mut self) {
        if let Some(rate) = self.world.spec.sensing.lidar.rate_hz
            && self.time_s() + 1e-9 >= self.next_scan_s
        {
            for i in 0..self.robots.len() {
                self.robots[i].scan = self.lidar_scan_for(i);
            }
            self.next_scan_s += 1.0 / rate;
        }
    }
}

/// Where a beam of bearing `(sin, cos)` that hit at `best` metres reports its hit: the range
/// with the sensor's Gaussian noise (one draw from `rng` when there is noise), never negative.
fn noisy_hit(
    spec: &LidarSpec,
    origin: [f64; 2],
    (sin, cos): (f64, f64),
    best: f32,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> [f64; 2] {
    let noise = if spec.noise_m > 0.0 {
        spec.noise_m * sensing::standard_normal(rng)
    } else {
        0.0
    };
    let range = (best as f64 + noise).max(0.0);
    [origin[0] + range * cos, origin[1] + range * sin]
}

/// The `(sin, cos)` of each beam's offset `k step` from the first beam, which depend on the
/// lidar alone: a scan turns them by its first bearing with the angle-sum formulas, one
/// `sin_cos` a scan instead of one a beam (the libm call was a sixth of a headless run).
#[derive(Debug, Clone, Default)]
pub(super) struct BeamTable {
    offsets: Vec<(f64, f64)>,
}

impl BeamTable {
    /// The table of `spec`'s beams.
    pub(super) fn of(spec: &LidarSpec) -> BeamTable {
        let (_, step) = beam_layout(spec, 0.0);
        BeamTable {
            offsets: (0..spec.beams as usize)
                .map(|k| (k as f64 * step).sin_cos())
                .collect(),
        }
    }

    /// Each beam's `(sin, cos)` when the first beam's bearing is `first_rad`.
    pub(super) fn directions(&self, first_rad: f64) -> Vec<(f64, f64)> {
        let (sf, cf) = first_rad.sin_cos();
        self.offsets
            .iter()
            .map(|&(sa, ca)| (sf * ca + cf * sa, cf * ca - sf * sa))
            .collect()
    }
}

/// The bearing of the first beam and the step between beams, rad, for a robot heading
/// `theta_rad`: a full circle spreads `beams` evenly (the last one short of the first), a
/// narrower field of view puts its first and last beams on its edges.
fn beam_layout(spec: &LidarSpec, theta_rad: f64) -> (f64, f64) {
    let n = spec.beams as usize;
    if spec.fov_rad >= 2.0 * std::f64::consts::PI - 1e-9 {
        (theta_rad - std::f64::consts::PI, spec.fov_rad / n as f64)
    } else {
        (
            theta_rad - spec.fov_rad / 2.0,
            spec.fov_rad / (n.max(2) - 1) as f64,
        )
    }
}

/// The seed of robot `index`'s lidar noise: robot 0 keeps the stream of a one-robot world,
/// the others get streams of their own.
fn lidar_seed(run_seed: u64, index: usize) -> u64 {
    run_seed ^ (index as u64).wrapping_mul(0xd1b5_4a32_d192_ed03)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::World;

    /// A cluttered room: thin and thick walls, rotated boxes, obstacles, people, and a second
    /// robot, so beams meet every kind of shape from many bearings.
    const CLUTTER: &str = r#"
[run]
duration_s = 3.0

[arena]
walls = [
  { from = [0, 0], to = [12, 0] },
  { from = [12, 0], to = [12, 8], thickness_m = 0.3 },
  { from = [12, 8], to = [0, 8] },
  { from = [0, 8], to = [0, 0], thickness_m = 0.2 },
  { from = [4, 2], to = [7, 5] },
]
boxes = [
  { center = [9, 2], half_extents_m = [0.6, 0.3], angle_rad = 0.7 },
  { center = [2.5, 6], half_extents_m = [0.2, 1.0], angle_rad = -0.3 },
]
obstacles = [
  { center = [3, 3], radius_m = 0.3 },
  { center = [8, 6], radius_m = 0.5 },
  { center = [10.5, 4.5], radius_m = 0.2 },
]

[[people]]
id = "walker"
start = { x_m = 6.0, y_m = 6.5 }
route = [{ walk_to = { to = [1.0, 6.5], speed_mps = 1.0 } }]

[sensing.lidar]
beams = 720
ignore_target = false

[robot]
start = { x_m = 5.0, y_m = 1.5, theta_rad = 0.4 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.6, w_radps = 0.5 }

[[robots]]
id = "other"
start = { x_m = 7.0, y_m = 1.0, theta_rad = 2.0 }

[robots.controller]
kind = "open_loop"
open_loop = { v_mps = 0.4, w_radps = -0.3 }
"#;

    /// The ranges of a scan cast the plain way: one query-pipeline ray per beam.
    fn reference_ranges(sim: &Sim, index: usize) -> Vec<Option<f32>> {
        let spec = &sim.world.spec.sensing.lidar;
        let pose = sim.robot_state_of(index).pose;
        let filter = QueryFilter::default()
            .exclude_collider(sim.scene.robot_colliders[index])
            .groups(scene::robot_groups(&sim.world.spec, index));
        let query = sim.scene.physics.query_pipeline_with_filter(filter);
        let n = spec.beams as usize;
        let (first, _) = beam_layout(spec, pose.theta_rad);
        let directions = sim.beam_table.directions(first);
        (0..n)
            .map(|k| {
                let (sin, cos) = directions[k];
                let ray = Ray::new(
                    Vector::new(pose.x_m as f32, pose.y_m as f32),
                    Vector::new(cos as f32, sin as f32),
                );
                query
                    .cast_ray(&ray, spec.range_m as f32, true)
                    .map(|(_, toi)| toi)
            })
            .collect()
    }

    /// A sweep cast the way it was before the static index: beam by beam, each against
    /// every collider the BVH finds within range whose bearing cone holds the beam.
    fn beam_by_beam_scan(sim: &Sim, index: usize) -> LidarScan {
        let spec = &sim.world.spec.sensing.lidar;
        let pose = sim.robot_state_of(index).pose;
        let origin = [pose.x_m, pose.y_m];
        let mut filter = QueryFilter::default()
            .exclude_collider(sim.scene.robot_colliders[index])
            .groups(scene::robot_groups(&sim.world.spec, index));
        if let (true, Some(t)) = (spec.ignore_target, sim.target) {
            filter = filter.exclude_rigid_body(sim.scene.person_bodies[t]);
        }
        let query = sim.scene.physics.query_pipeline_with_filter(filter);
        let seed = lidar_seed(sim.world.spec.run.seed, index);
        let mut rng = sensing::lidar_rng(seed, sim.ticks);
        let n = spec.beams as usize;
        let (first, step) = beam_layout(spec, pose.theta_rad);
        let o = Vector::new(origin[0] as f32, origin[1] as f32);
        let max_toi = spec.range_m as f32;
        let reach = Aabb::new(o - Vector::splat(max_toi), o + Vector::splat(max_toi));
        let candidates: Vec<(&Collider, Cone)> = query
            .intersect_aabb_conservative(reach)
            .map(|(_, co)| (co, sensing::bearing_cone(origin, &co.compute_aabb())))
            .collect();
        let directions = sim.beam_table.directions(first);
        let beams = (0..n)
            .map(|k| {
                let angle = first + k as f64 * step;
                let (sin, cos) = directions[k];
                let ray = Ray::new(o, Vector::new(cos as f32, sin as f32));
                let mut best = max_toi;
                for (co, bearings) in &candidates {
                    if let Some((axis, cos_half)) = bearings
                        && cos * axis[0] + sin * axis[1] < *cos_half
                    {
                        continue;
                    }
                    if let Some(toi) = co.shape().cast_ray(co.position(), &ray, best, true)
                        && toi < best
                    {
                        best = toi;
                    }
                }
                let hit =
                    (best < max_toi).then(|| noisy_hit(spec, origin, (sin, cos), best, &mut rng));
                (wrap_angle(angle), hit)
            })
            .collect::<Vec<_>>();
        let obstacles = sensing::cluster(spec, origin, &beams);
        LidarScan {
            origin_in_world_m: origin,
            beams,
            obstacles,
        }
    }

    /// Asserts that every scan of `sim` over its first `seconds` equals, bit for bit, the
    /// beam-by-beam scan.
    fn scans_equal_beam_by_beam(mut sim: Sim, seconds: f64) -> usize {
        let mut scans = 0;
        while !sim.finished() && sim.time_s() < seconds {
            if sim.world.spec.sensing.lidar.enabled {
                for i in 0..sim.robot_count() {
                    let (got, expect) =
                        (sim.lidar_scan_for(i).unwrap(), beam_by_beam_scan(&sim, i));
                    let bits = |s: &LidarScan| {
                        s.beams
                            .iter()
                            .map(|(a, h)| (a.to_bits(), h.map(|p| p.map(f64::to_bits))))
                            .collect::<Vec<_>>()
                    };
                    assert_eq!(bits(&got), bits(&expect), "robot {i} at t {}", sim.time_s());
                    assert_eq!(got, expect);
                    scans += 1;
                }
            }
            for _ in 0..12 {
                sim.tick_if_due();
                sim.advance();
            }
        }
        scans
    }

    #[test]
    fn indexed_scans_equal_beam_by_beam_scans_bit_for_bit() {
        let world = World::from_source("clutter.toml", CLUTTER).unwrap_or_else(|e| panic!("{e}"));
        assert!(scans_equal_beam_by_beam(Sim::new(world), f64::INFINITY) > 100);
        // Fields of view short of a full turn (wide and narrow), with noise.
        for (fov, beams) in [(4.0, 301), (1.0, 64), (6.2, 1000)] {
            let source = CLUTTER.replace(
                "beams = 720",
                &format!("beams = {beams}\nfov_rad = {fov}\nnoise_m = 0.01"),
            );
            let world =
                World::from_source("clutter.toml", &source).unwrap_or_else(|e| panic!("{e}"));
            assert!(scans_equal_beam_by_beam(Sim::new(world), f64::INFINITY) > 100);
        }
        // Robots driving along walls and past obstacles, beams grazing them.
        for (start, turn) in [
            ("{ x_m = 1.0, y_m = 0.36, theta_rad = 0.0 }", "0.0"),
            ("{ x_m = 11.6, y_m = 1.0, theta_rad = 1.5708 }", "0.0"),
            ("{ x_m = 2.4, y_m = 3.0, theta_rad = 0.0 }", "0.2"),
        ] {
            let source = CLUTTER
                .replace("{ x_m = 5.0, y_m = 1.5, theta_rad = 0.4 }", start)
                .replace(
                    "v_mps = 0.6, w_radps = 0.5",
                    &format!("v_mps = 0.6, w_radps = {turn}"),
                );
            let world =
                World::from_source("clutter.toml", &source).unwrap_or_else(|e| panic!("{e}"));
            assert!(scans_equal_beam_by_beam(Sim::new(world), f64::INFINITY) > 100);
        }
        // Every shipped world, for its first seconds (a crowd's for fewer: it is slow here).
        let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../worlds");
        let mut paths: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        paths.sort();
        assert!(paths.len() >= 10);
        for path in paths {
            let world = World::load(&path).unwrap_or_else(|e| panic!("{e}"));
            let seconds = if world.spec.crowd.groups.is_empty() && world.spec.crowd.flows.is_empty()
            {
                6.0
            } else {
                1.0
            };
            scans_equal_beam_by_beam(Sim::new(world), seconds);
        }
    }

    /// Whether `bearings` hold the beam of bearing `angle`.
    fn holds(bearings: Bearings, angle: f64) -> bool {
        match bearings {
            Bearings::All => true,
            Bearings::Cone { axis, cos_half } => {
                angle.cos() * axis[0] + angle.sin() * axis[1] >= cos_half
            }
            Bearings::Arc { centre, half } => wrap_angle(angle - centre).abs() <= half,
        }
    }

    /// Every ray that parry finds hitting a segment or a disc, near its ends and edges
    /// above all, has a bearing inside the arc the sweep casts it over.
    #[test]
    fn the_arcs_hold_every_ray_that_hits() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut hits = 0;
        for case in 0..20_000 {
            let o = [
                rng.random_range(-30.0..30.0f32),
                rng.random_range(-30.0..30.0f32),
            ];
            let p = |rng: &mut rand_chacha::ChaCha8Rng| {
                let d: f32 = [0.2, 1.0, 5.0, 40.0][rng.random_range(0..4)];
                Vector::new(
                    o[0] + rng.random_range(-d..d),
                    o[1] + rng.random_range(-d..d),
                )
            };
            let (a, b) = (p(&mut rng), p(&mut rng));
            let from = [o[0] as f64, o[1] as f64];
            let origin = Vector::new(o[0], o[1]);
            let (shape, bearings, edges): (SharedShape, Bearings, [Vector; 2]) = if case % 2 == 0 {
                let ends = [[a.x as f64, a.y as f64], [b.x as f64, b.y as f64]];
                (
                    SharedShape::segment(a, b),
                    segment_bearings(from, ends),
                    [a, b],
                )
            } else {
                let r = rng.random_range(0.05..2.0f32);
                let c = [a.x as f64, a.y as f64];
                // The tangent points, where rays graze the disc.
                let d = a - origin;
                let tangent = (r / d.length()).min(1.0).asin();
                let rot = |t: f32| {
                    origin
                        + Vector::new(d.x * t.cos() - d.y * t.sin(), d.x * t.sin() + d.y * t.cos())
                };
                (
                    SharedShape::ball(r),
                    disc_bearings(from, c, r as f64),
                    [rot(tangent), rot(-tangent)],
                )
            };
            let pose = if case % 2 == 0 {
                Pose::IDENTITY
            } else {
                Pose::from_translation(a)
            };
            for k in 0..64 {
                let angle = if k < 16 {
                    rng.random_range(-4.0..4.0)
                } else {
                    let e = edges[k % 2] - origin;
                    let off = [1e-7, 1e-6, 1e-5, 1e-4, 1e-3][k % 5] * [1.0, -1.0][(k / 5) % 2];
                    (e.y as f64).atan2(e.x as f64) + off
                };
                let ray = Ray::new(origin, Vector::new(angle.cos() as f32, angle.sin() as f32));
                if shape.cast_ray(&pose, &ray, 1000.0, true).is_some() {
                    hits += 1;
                    assert!(holds(bearings, angle), "case {case}: {angle} outside");
                }
            }
        }
        assert!(hits > 100_000, "{hits}");
    }

    /// The segment cast with its direction and normal precomputed gives parry's own time of
    /// impact, bit for bit, over rays in every direction (parallel and collinear ones too)
    /// and segments of every length, the empty one included.
    #[test]
    fn the_segment_cast_is_parrys_bit_for_bit() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut hits = 0;
        let coord = |rng: &mut rand_chacha::ChaCha8Rng| -> f32 {
            // Often on a small lattice, so collinear and parallel cases occur.
            if rng.random::<f64>() < 0.3 {
                rng.random_range(-3i32..=3) as f32
            } else {
                rng.random_range(-5.0f32..5.0)
            }
        };
        for _ in 0..200_000 {
            let a = Vector::new(coord(&mut rng), coord(&mut rng));
            let b = if rng.random::<f64>() < 0.02 {
                a
            } else {
                Vector::new(coord(&mut rng), coord(&mut rng))
            };
            let segment = Segment::new(a, b);
            let origin = Vector::new(coord(&mut rng), coord(&mut rng));
            let dir = if rng.random::<f64>() < 0.2 {
                // Along the segment, or along an axis.
                let d = [b - a, Vector::X, Vector::Y, -(b - a)][rng.random_range(0..4)];
                d.try_normalize().unwrap_or(Vector::X)
            } else {
                let angle: f64 = rng.random_range(-4.0..4.0);
                Vector::new(angle.cos() as f32, angle.sin() as f32)
            };
            let ray = Ray::new(origin, dir);
            let max_toi = [3.0f32, 8.0, 1000.0][rng.random_range(0..3)];
            let expect = segment.cast_local_ray(&ray, max_toi, true);
            let got = cast_segment(
                &segment,
                segment.scaled_direction(),
                segment.normal().unwrap_or(Vector::ZERO),
                &ray,
                max_toi,
            );
            assert_eq!(
                got.map(f32::to_bits),
                expect.map(f32::to_bits),
                "{segment:?} {ray:?} {max_toi}"
            );
            // The sweep's branch-free cast over a range of beams, posed or not.
            let pose =
                [Pose::IDENTITY, Pose::new(Vector::new(0.5, -1.0), 0.3)][rng.random_range(0..2)];
            let mut sweep = Sweep {
                first: 0.0,
                step: 1.0,
                sin_cos: vec![(0.0, 1.0)],
                rays: vec![ray],
                best: vec![max_toi],
            };
            let seg = SegmentCast {
                segment: &segment,
                direction: segment.scaled_direction(),
                normal: segment.normal().unwrap_or(Vector::ZERO),
                pose: &pose,
            };
            sweep.cast_segment_over(Bearings::All, seg);
            let expect = segment
                .cast_ray(&pose, &ray, max_toi, true)
                .filter(|&t| t < max_toi)
                .unwrap_or(max_toi);
            assert_eq!(
                sweep.best[0].to_bits(),
                expect.to_bits(),
                "{segment:?} {ray:?} {pose:?}"
            );
            hits += got.is_some() as u32;
        }
        assert!(hits > 10_000, "{hits}");
    }

    #[test]
    fn bearing_culled_scans_equal_one_ray_per_beam_through_the_bvh() {
        let world = World::from_source("clutter.toml", CLUTTER).unwrap_or_else(|e| panic!("{e}"));
        let mut sim = Sim::new(world);
        let mut hits = 0;
        while !sim.finished() {
            for i in 0..sim.robot_count() {
                let scan = sim.lidar_scan_for(i).unwrap();
                let origin = scan.origin_in_world_m;
                for (k, ((_, hit), expect)) in
                    scan.beams.iter().zip(reference_ranges(&sim, i)).enumerate()
                {
                    let got = hit.map(|p| (p[0] - origin[0]).hypot(p[1] - origin[1]));
                    match (got, expect) {
                        (None, None) => {}
                        (Some(g), Some(e)) => {
                            hits += 1;
                            // The range is the same f32, re-projected through f64.
                            assert!((g - e as f64).abs() < 1e-6, "beam {k}: {g} vs {e}");
                        }
                        _ => panic!(
                            "robot {i}, beam {k} at t {}: {got:?} vs {expect:?}",
                            sim.time_s()
                        ),
                    }
                }
            }
            for _ in 0..24 {
                sim.tick_if_due();
                sim.advance();
            }
        }
        assert!(hits > 10_000, "{hits}");
    }
}
