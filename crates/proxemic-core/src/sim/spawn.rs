//! The crowd's membership: group walkers placed at t = 0, flow walkers arriving and leaving
//! as the run goes, and the seeded draws (speeds, spots, goals) that place them.

use super::Sim;
use super::crowd::{Goal, Grid, Walker};
use super::free_walk::PointGrid;
use super::people::{Driver, Person};
use super::surfaces::Surfaces;
use crate::math::Pose2;
use crate::scene::Scene;
use crate::world::{
    CrowdBodies, Leg, MotionKind, PersonMotion, Region, Role, SocialForceSpec, WorldSpec,
};
use rand::Rng;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier2d::prelude::*;

/// Crowd members (group and flow walkers) and what moves them.
pub(super) struct CrowdState {
    pub(super) members: Vec<Person>,
    /// Each member's Rapier body: only near a robot ([`CrowdState::near_m`]); the others
    /// walk in [`super::free_walk`].
    pub(super) bodies: Vec<Option<RigidBodyHandle>>,
    pub(super) serials: Vec<usize>,
    /// Which flow each member belongs to (`None` for group members).
    pub(super) flow_of: Vec<Option<usize>>,
    pub(super) next_serial: usize,
    /// Per flow: members spawned so far and currently alive.
    pub(super) flows: Vec<(u64, u32)>,
    pub(super) rng: ChaCha8Rng,
    pub(super) grid: Grid,
    pub(super) surfaces: Surfaces,
    /// What hides people from each other in the collision-free speed model.
    pub(super) sight: super::cfsm::Sight,
    pub(super) params: SocialForceSpec,
    /// A member comes nearer than this to a robot and gets a Rapier body, m: beyond the
    /// lidar's range and the robot's reach, so whatever a robot senses or touches is Rapier's.
    pub(super) near_m: f64,
    /// A member with a body gives it up farther than this from every robot, m (more than
    /// `near_m`, so nobody changes hands back and forth at one distance).
    pub(super) far_m: f64,
    /// Scratch for the free walkers' step.
    pub(super) free_grid: PointGrid,
    /// Scratch for the collision-free speed model's neighbours.
    pub(super) speed_grid: PointGrid,
    /// Scratch of a step: the members without a body (index into `members`, in member
    /// order) with their accelerations, ...
    pub(super) free_acc: Vec<(usize, [f64; 2])>,
    /// ... and where each of them is after the step, with its velocity, in the same order.
    pub(super) free_next: Vec<([f64; 2], [f64; 2])>,
}

/// Where every crowd group's walkers start, the first goal each walks to and their preferred
/// speeds, drawn from `rng` in the order [`super::Sim::new`] draws them (after the named
/// people's speeds): group by group, each placed clear of everything `taken` holds and of the
/// groups before it. A group whose region cannot hold its count once the groups before it
/// stand there comes out short.
pub(crate) fn group_spots(
    spec: &WorldSpec,
    rng: &mut ChaCha8Rng,
    surfaces: &Surfaces,
    mut taken: Vec<([f64; 2], f64)>,
) -> Vec<Vec<GroupSpot>> {
    spec.crowd
        .groups
        .iter()
        .map(|g| {
            let spots = place_on_lattice(
                rng,
                &g.region,
                g.count as usize,
                g.radius_m,
                surfaces,
                &taken,
            );
            let goal_region = g.goal_region.unwrap_or(g.region);
            spots
                .into_iter()
                .map(|pos| {
                    taken.push((pos, g.radius_m));
                    let goal = random_point(rng, &goal_region);
                    GroupSpot {
                        pos,
                        goal,
                        desired_speed_mps: draw_speed(rng, &spec.crowd.model),
                    }
                })
                .collect()
        })
        .collect()
}

/// A group walker's start, first goal and preferred speed.
pub(crate) struct GroupSpot {
    pub(crate) pos: [f64; 2],
    pub(crate) goal: [f64; 2],
    pub(crate) desired_speed_mps: f64,
}

/// The crowd's random generator at t = 0 of a run of `spec`, with the preferred speeds of the
/// named crowd-driven people without one already drawn from it (in `spec.people` order, as
/// [`super::Sim::new`] draws them); the speeds come back by person (`None` for the others).
pub(crate) fn crowd_rng(spec: &WorldSpec) -> (ChaCha8Rng, Vec<Option<f64>>) {
    let mut rng = ChaCha8Rng::seed_from_u64(spec.run.seed);
    let speeds = spec
        .people
        .iter()
        .map(|p| match p.motion {
            MotionKind::Crowd => Some(
                p.desired_speed_mps
                    .unwrap_or_else(|| draw_speed(&mut rng, &spec.crowd.model)),
            ),
            _ => None,
        })
        .collect();
    (rng, speeds)
}

/// A preferred speed drawn from N(mean, sd), kept within half and one and a half times the mean.
pub(super) fn draw_speed(rng: &mut ChaCha8Rng, p: &SocialForceSpec) -> f64 {
    // Box-Muller: one standard normal from two uniforms in (0, 1].
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
    let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
    (p.desired_speed_mps + p.desired_speed_sd_mps * z)
        .clamp(0.5 * p.desired_speed_mps, 1.5 * p.desired_speed_mps)
}

/// A point drawn uniformly in `r`.
pub(super) fn random_point(rng: &mut ChaCha8Rng, r: &Region) -> [f64; 2] {
    [
        r.min[0] + rng.random::<f64>() * (r.max[0] - r.min[0]),
        r.min[1] + rng.random::<f64>() * (r.max[1] - r.min[1]),
    ]
}

/// Spacing of the densest lattice [`place_on_lattice`] uses for discs of `radius_m`, m: two
/// radii and 2 cm, so that neighbours never touch.
pub(crate) fn min_lattice_spacing_m(radius_m: f64) -> f64 {
    2.0 * radius_m + 0.02
}

/// Slots of a lattice spaced `spacing_m` over `region`, in x and in y (at least one each).
fn lattice_slots(region: &Region, spacing_m: f64) -> (usize, usize) {
    let (w, h) = (region.max[0] - region.min[0], region.max[1] - region.min[1]);
    (
        ((w / spacing_m).floor() as usize).max(1),
        ((h / spacing_m).floor() as usize).max(1),
    )
}

/// The centre of slot `k` of a lattice `nx` slots wide, spaced `spacing_m`, over `region`.
fn slot_centre(region: &Region, nx: usize, spacing_m: f64, k: usize) -> [f64; 2] {
    [
        region.min[0] + (k % nx) as f64 * spacing_m + spacing_m / 2.0,
        region.min[1] + (k / nx) as f64 * spacing_m + spacing_m / 2.0,
    ]
}

/// Whether a disc of `radius_m` at `p` keeps clear of `surfaces` and of everyone in `taken`,
/// as placement asks.
fn spot_is_free(
    p: [f64; 2],
    radius_m: f64,
    surfaces: &Surfaces,
    taken: &[([f64; 2], f64)],
) -> bool {
    taken
        .iter()
        .all(|(q, r)| (p[0] - q[0]).hypot(p[1] - q[1]) > r + radius_m + 0.01)
        && surfaces.clear(p, radius_m, 0.02)
}

/// How many discs of `radius_m` the densest lattice of [`place_on_lattice`] holds in `region`
/// clear of `surfaces` and `taken`, counted up to `enough` (a region may hold billions):
/// [`place_on_lattice`] places `count` walkers whenever this is at least `count`.
pub(crate) fn lattice_capacity(
    region: &Region,
    radius_m: f64,
    surfaces: &Surfaces,
    taken: &[([f64; 2], f64)],
    enough: usize,
) -> usize {
    let spacing_m = min_lattice_spacing_m(radius_m);
    let (nx, ny) = lattice_slots(region, spacing_m);
    let mut free = 0;
    for k in 0..nx.saturating_mul(ny) {
        if free >= enough {
            break;
        }
        if spot_is_free(
            slot_centre(region, nx, spacing_m, k),
            radius_m,
            surfaces,
            taken,
        ) {
            free += 1;
        }
    }
    free
}

/// Up to `count` non-overlapping spots for discs of `radius_m` in `region`: a lattice spaced
/// to spread them evenly, its slots shuffled (seeded) and jittered, skipping slots that touch
/// a surface or someone already there. When surfaces block too many slots of the spread-out
/// lattice, the densest one ([`lattice_capacity`]) is tried instead.
pub(super) fn place_on_lattice(
    rng: &mut ChaCha8Rng,
    region: &Region,
    count: usize,
    radius_m: f64,
    surfaces: &Surfaces,
    taken: &[([f64; 2], f64)],
) -> Vec<[f64; 2]> {
    let (w, h) = (region.max[0] - region.min[0], region.max[1] - region.min[1]);
    let min_spacing = min_lattice_spacing_m(radius_m);
    // As wide a spacing as still gives enough slots (a few spare for blocked ones).
    let mut spacing = (w * h / count.max(1) as f64).sqrt().max(min_spacing);
    while spacing > min_spacing && {
        let (nx, ny) = lattice_slots(region, spacing);
        nx * ny < count + count / 10 + 2
    } {
        spacing = (spacing * 0.98).max(min_spacing);
    }
    let mut out = place_at_spacing(rng, region, count, radius_m, surfaces, taken, spacing);
    if out.len() < count && spacing > min_spacing {
        out = place_at_spacing(rng, region, count, radius_m, surfaces, taken, min_spacing);
    }
    if out.len() < count {
        tracing::warn!(
            placed = out.len(),
            count,
            "the region has room for fewer walkers than asked"
        );
    }
    out
}

/// Up to `count` spots on the lattice spaced `spacing`, shuffled and jittered.
fn place_at_spacing(
    rng: &mut ChaCha8Rng,
    region: &Region,
    count: usize,
    radius_m: f64,
    surfaces: &Surfaces,
    taken: &[([f64; 2], f64)],
    spacing: f64,
) -> Vec<[f64; 2]> {
    let min_spacing = min_lattice_spacing_m(radius_m);
    let (nx, ny) = lattice_slots(region, spacing);
    let mut slots: Vec<[f64; 2]> = (0..nx * ny)
        .map(|k| slot_centre(region, nx, spacing, k))
        .collect();
    // Fisher-Yates with the run's generator: the same seed gives the same crowd.
    for i in (1..slots.len()).rev() {
        let j = rng.random_range(0..=i);
        slots.swap(i, j);
    }
    let slack = ((spacing - min_spacing) / 2.0).max(0.0);
    let mut out = Vec::with_capacity(count);
    for slot in slots {
        if out.len() == count {
            break;
        }
        let p = [
            slot[0] + (rng.random::<f64>() * 2.0 - 1.0) * slack,
            slot[1] + (rng.random::<f64>() * 2.0 - 1.0) * slack,
        ];
        if spot_is_free(p, radius_m, surfaces, taken) {
            out.push(p);
        }
    }
    out
}

/// The goals of a crowd person's route: each `walk_to` point, and the pause a `stop` after it adds.
pub(super) fn crowd_waypoints(route: &[Leg]) -> Vec<([f64; 2], Option<f64>, f64)> {
    let mut points: Vec<([f64; 2], Option<f64>, f64)> = Vec::new();
    for leg in route {
        match leg {
            Leg::WalkTo { to, speed_mps } => points.push((*to, *speed_mps, 0.0)),
            Leg::Stop { duration_s } => {
                if let Some(last) = points.last_mut() {
                    last.2 += duration_s;
                }
            }
            _ => {}
        }
    }
    points
}

/// A walker about to join the crowd.
pub(super) struct NewMember {
    pub(super) id: String,
    pub(super) pos: [f64; 2],
    pub(super) radius_m: f64,
    pub(super) via: Vec<[f64; 2]>,
    pub(super) goal: Goal,
    pub(super) flow: Option<usize>,
    /// The preferred speed, if already drawn (else [`CrowdState::spawn`] draws it).
    pub(super) desired_speed_mps: Option<f64>,
}

impl CrowdState {
    /// Adds a walker to the crowd with a drawn speed, without a Rapier body: the next hand-off
    /// ([`super::Sim::hand_off_crowd`]) gives one to those near a robot.
    pub(super) fn spawn(&mut self, new: NewMember) {
        let NewMember {
            id,
            pos,
            radius_m,
            via,
            goal,
            flow,
            desired_speed_mps,
        } = new;
        let serial = self.next_serial;
        self.next_serial += 1;
        let walker = Walker {
            desired_speed_mps: desired_speed_mps
                .unwrap_or_else(|| draw_speed(&mut self.rng, &self.params)),
            via,
            goal,
        };
        let heading = walker
            .target(0.0)
            .map_or(0.0, |t| (t.point[1] - pos[1]).atan2(t.point[0] - pos[0]));
        self.members.push(Person {
            id,
            role: Role::Bystander,
            radius_m,
            driver: Driver::Crowd(walker),
            motion: PersonMotion {
                pose: Pose2::new(pos[0], pos[1], heading),
                ..PersonMotion::default()
            },
        });
        self.bodies.push(None);
        self.serials.push(serial);
        self.flow_of.push(flow);
    }

    /// Removes member `k` and its body; its flow, if any, has one fewer alive.
    pub(super) fn despawn(&mut self, scene: &mut Scene, k: usize) {
        if let Some(body) = self.bodies[k] {
            scene.physics.remove_body(body);
        }
        if let Some(f) = self.flow_of[k] {
            self.flows[f].1 -= 1;
        }
        self.members.remove(k);
        self.bodies.remove(k);
        self.serials.remove(k);
        self.flow_of.remove(k);
    }
}

impl Sim {
    /// Lets each flow's walkers arrive: a Poisson trial per flow and step, then a free spot.
    pub(super) fn spawn_flows(&mut self, dt_s: f64) {
        if self.world.spec.crowd.flows.is_empty() {
            return;
        }
        let robot_r = self.world.spec.robot.footprint.bounding_radius_m();
        let robots: Vec<([f64; 2], f64)> = (0..self.robots.len())
            .map(|i| (self.robot_state_of(i).pose.position(), robot_r))
            .collect();
        for (f, flow) in self.world.spec.crowd.flows.iter().enumerate() {
            let crowd = &mut self.crowd;
            // Poisson arrivals, one Bernoulli trial per step (rate x dt << 1).
            if crowd.rng.random::<f64>() >= flow.rate_per_s * dt_s
                || crowd.flows[f].1 >= flow.max_alive
            {
                continue;
            }
            let occupied: Vec<([f64; 2], f64)> = self
                .people
                .iter()
                .chain(&crowd.members)
                .map(|p| (p.motion.pose.position(), p.radius_m))
                .collect();
            // A few tries for a free spot; a full doorway just delays the arrival.
            for _ in 0..10 {
                let p = random_point(&mut crowd.rng, &flow.from);
                let free = occupied
                    .iter()
                    .chain(&robots)
                    .all(|(q, r)| (p[0] - q[0]).hypot(p[1] - q[1]) > r + flow.radius_m + 0.05);
                if free && crowd.surfaces.clear(p, flow.radius_m, 0.02) {
                    let n = crowd.flows[f].0;
                    crowd.flows[f].0 += 1;
                    crowd.flows[f].1 += 1;
                    let goal = Goal::Leave {
                        region: flow.to,
                        point: random_point(&mut crowd.rng, &flow.to),
                    };
                    let id = format!("{}_{n}", flow.id);
                    let new = NewMember {
                        id,
                        pos: p,
                        radius_m: flow.radius_m,
                        via: Vec::new(),
                        goal,
                        flow: Some(f),
                        desired_speed_mps: None,
                    };
                    crowd.spawn(new);
                    break;
                }
            }
        }
    }
}

/// How much farther than [`hand_off_near_m`] a walker must be from every robot to give up its
/// Rapier body, m.
pub(super) const HAND_OFF_HYSTERESIS_M: f64 = 1.0;

/// The distance from a robot within which every crowd member has a Rapier body, m: the
/// lidar's range (when it is on), plus the robot's and the widest walker's radius, plus a
/// metre of margin, which neither a robot nor a walker closes in the one step between two
/// hand-offs.
/// Infinite with `crowd.bodies = "all"`.
pub(super) fn hand_off_near_m(spec: &WorldSpec) -> f64 {
    if spec.crowd.bodies == CrowdBodies::All {
        return f64::INFINITY;
    }
    let lidar = &spec.sensing.lidar;
    let sensed = if lidar.enabled { lidar.range_m } else { 0.0 };
    let widest = spec
        .crowd
        .groups
        .iter()
        .map(|g| g.radius_m)
        .chain(spec.crowd.flows.iter().map(|f| f.radius_m))
        .fold(0.0, f64::max);
    sensed + spec.robot.footprint.bounding_radius_m() + widest + 1.0
}
