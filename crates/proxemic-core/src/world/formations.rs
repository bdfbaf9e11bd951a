//! `[[formations]]`: standing conversational groups, Kendon's F-formations (Kendon 1990,
//! "Conducting Interaction", ch. 7). A formation names two or more `[[people]]` who stand
//! still facing a shared centre: the o-space is the disc between them that the conversation
//! owns, the p-space the ring their bodies stand on. The members are ordinary people (a
//! scripted person with no route, or `stop` legs only, stands where it starts); the formation
//! only says which of them talk together, so that the metrics can count the robot's
//! intrusions into the o-space and the frames can draw it.

use super::people::{MotionKind, PersonSpec, Role};
use super::validate::{Checker, show, usable_id};
use super::{Leg, WorldSpec};
use crate::geometry::Surfaces;
use crate::math::wrap_angle;
use serde::{Deserialize, Serialize};

/// The most members one formation may have: a conversation of more than eight splits into
/// several (Kendon's circular arrangements hold a handful).
pub const MAX_FORMATION_MEMBERS: usize = 8;

/// How far a member's body may stand off the o-space's edge, m: the p-space is about a body
/// wide; a person further off is beside the conversation, not in it.
pub const P_SPACE_GAP_MAX_M: f64 = 0.5;

/// How far a member's heading may turn from the o-space's centre, rad (60 degrees): enough
/// for Kendon's vis-a-vis, L-shaped and side-by-side arrangements, whose members face the
/// shared space more or less squarely.
pub const FACING_TOLERANCE_RAD: f64 = std::f64::consts::FRAC_PI_3;

/// One standing conversational group.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FormationSpec {
    /// A unique id, for the metrics (`formations.<id>.intrusion_s`): letters, digits, `_`.
    pub id: String,
    /// The ids of the `[[people]]` who talk together (2 to 8), each standing still and
    /// facing the centre.
    pub members: Vec<String>,
    /// The o-space's centre `[x, y]`, m; default: the mean of the members' start positions.
    #[serde(default)]
    pub center: Option<[f64; 2]>,
    /// The o-space's radius, m; default: the largest disc round the centre that no member's
    /// body reaches into.
    #[serde(default)]
    pub o_space_radius_m: Option<f64>,
}

/// A formation's o-space as the metrics and frames use it, defaults filled in.
#[derive(Debug, Clone, PartialEq)]
pub struct OSpace {
    /// The formation's id.
    pub id: String,
    /// The centre, m.
    pub center_in_world_m: [f64; 2],
    /// The radius, m.
    pub radius_m: f64,
}

impl FormationSpec {
    /// The o-space of this formation among `people` (their start poses): `None` when a
    /// member is unknown or has no start (a world that failed its checks).
    pub fn o_space(&self, people: &[PersonSpec]) -> Option<OSpace> {
        let bodies: Vec<([f64; 2], f64)> = self
            .members
            .iter()
            .map(|id| {
                let p = people.iter().find(|p| &p.id == id)?;
                Some((p.start?.position(), p.radius_m))
            })
            .collect::<Option<_>>()?;
        if bodies.is_empty() {
            return None;
        }
        let n = bodies.len() as f64;
        let center = self.center.unwrap_or_else(|| {
            let sum = bodies
                .iter()
                .fold([0.0, 0.0], |s, (p, _)| [s[0] + p[0], s[1] + p[1]]);
            [sum[0] / n, sum[1] / n]
        });
        let radius_m = self.o_space_radius_m.unwrap_or_else(|| {
            bodies
                .iter()
                .map(|(p, r)| distance(*p, center) - r)
                .fold(f64::INFINITY, f64::min)
        });
        Some(OSpace {
            id: self.id.clone(),
            center_in_world_m: center,
            radius_m,
        })
    }
}

impl WorldSpec {
    /// Every formation's o-space, in file order (those that cannot be resolved left out).
    pub fn o_spaces(&self) -> Vec<OSpace> {
        self.formations
            .iter()
            .filter_map(|f| f.o_space(&self.people))
            .collect()
    }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// Checks `[[formations]]` against `people` (whole-file replays expanded) and the arena.
pub(super) fn check(c: &mut Checker, spec: &WorldSpec, people: &[PersonSpec]) {
    let surfaces = Surfaces::from_arena(&spec.arena);
    // Which formation each person is already a member of.
    let mut taken: Vec<(&str, &str)> = Vec::new();
    for (i, f) in spec.formations.iter().enumerate() {
        let path = format!("formations[{i}]");
        if !usable_id(&f.id) {
            c.fail(
                &format!("{path}.id"),
                format!("id {:?} is not usable as a metric name", f.id),
                "use letters, digits and _ only, for example \"pair\"",
            );
        }
        if spec.formations[..i].iter().any(|g| g.id == f.id) {
            c.fail(
                &format!("{path}.id"),
                format!("two formations have the id {:?}", f.id),
                "give each formation its own id",
            );
        }
        // Geometry is checked only for a formation whose members all check out.
        let before = c.problem_count();
        let n = f.members.len();
        if !(2..=MAX_FORMATION_MEMBERS).contains(&n) {
            c.fail(
                &format!("{path}.members"),
                format!("a formation has 2 to {MAX_FORMATION_MEMBERS} members, got {n}"),
                "name the ids of the people who talk together, for example [\"ana\", \"ben\"]",
            );
        }
        let mut bodies: Vec<(&str, [f64; 2], f64, f64)> = Vec::new();
        for (k, id) in f.members.iter().enumerate() {
            let mpath = format!("{path}.members[{k}]");
            let Some(p) = people.iter().find(|p| &p.id == id) else {
                let ids: Vec<&str> = people.iter().map(|p| p.id.as_str()).collect();
                c.fail(
                    &mpath,
                    format!("no person has the id {id:?}"),
                    if ids.is_empty() {
                        "add the members as [[people]] first".to_string()
                    } else {
                        format!("the people are {}", ids.join(", "))
                    },
                );
                continue;
            };
            if f.members[..k].contains(id) {
                c.fail(
                    &mpath,
                    format!("{id} is named twice"),
                    "name each member once",
                );
                continue;
            }
            if let Some((_, other)) = taken.iter().find(|(m, _)| *m == id) {
                c.fail(
                    &mpath,
                    format!("{id} already talks in formation {other:?}"),
                    "a person stands in one formation at a time",
                );
            }
            taken.push((id, &f.id));
            if p.role == Role::Target {
                c.fail(
                    &mpath,
                    format!("{id} is the target, who walks"),
                    "a formation's members are bystanders standing still",
                );
                continue;
            }
            let still = p.motion == MotionKind::Script
                && p.route.iter().all(|l| matches!(l, Leg::Stop { .. }));
            if !still {
                c.fail(
                    &mpath,
                    format!("{id} does not stand still"),
                    "a member is a scripted person with no route or `stop` legs only",
                );
                continue;
            }
            if let Some(start) = p.start {
                bodies.push((id, start.position(), start.theta_rad, p.radius_m));
            }
        }
        if let Some(center) = f.center {
            c.point(&format!("{path}.center"), center);
        }
        if let Some(r) = f.o_space_radius_m {
            let rpath = format!("{path}.o_space_radius_m");
            c.positive(&rpath, r, "the o-space's radius");
            c.length_at_most_extent(&rpath, r, "the o-space's radius");
        }
        if c.problem_count() > before || bodies.len() != n {
            continue;
        }
        let Some(o) = f.o_space(people) else {
            continue;
        };
        check_bodies(c, &path, f, &o, &bodies, &surfaces);
    }
}

/// The members' bodies against the o-space `o`, each other and the arena, and their headings.
fn check_bodies(
    c: &mut Checker,
    path: &str,
    f: &FormationSpec,
    o: &OSpace,
    bodies: &[(&str, [f64; 2], f64, f64)],
    surfaces: &Surfaces,
) {
    let member = |k: usize| format!("{path}.members[{k}]");
    if f.o_space_radius_m.is_none() && o.radius_m <= 0.0 {
        c.fail(
            path,
            format!(
                "the members' bodies cover the o-space's centre ({}, {}): no o-space is left",
                show(o.center_in_world_m[0]),
                show(o.center_in_world_m[1])
            ),
            "stand the members further apart round a shared centre",
        );
        return;
    }
    for (k, &(id, p, theta, r)) in bodies.iter().enumerate() {
        let gap_m = distance(p, o.center_in_world_m) - r - o.radius_m;
        if gap_m < -1e-9 {
            c.fail(
                &member(k),
                format!(
                    "{id}'s body reaches {:.2} m into the o-space (radius {:.2} m)",
                    -gap_m, o.radius_m
                ),
                "give a smaller o_space_radius_m, or stand the member further out",
            );
        } else if gap_m > P_SPACE_GAP_MAX_M {
            c.fail(
                &member(k),
                format!(
                    "{id} stands {gap_m:.2} m off the o-space's edge, beside the conversation rather than in it"
                ),
                format!(
                    "a member's body is within {P_SPACE_GAP_MAX_M} m of the o-space (its p-space): stand it closer or give a larger o_space_radius_m"
                ),
            );
        }
        let to_center = (o.center_in_world_m[1] - p[1]).atan2(o.center_in_world_m[0] - p[0]);
        let off_rad = wrap_angle(theta - to_center).abs();
        if gap_m + r + o.radius_m > 1e-6 && off_rad > FACING_TOLERANCE_RAD {
            c.fail(
                &member(k),
                format!(
                    "{id} faces {theta:.2} rad, {off_rad:.2} rad away from the o-space's centre"
                ),
                format!("turn the member towards the centre: theta_rad = {to_center:.3}"),
            );
        }
        let clearance_m = surfaces.nearest_distance(p) - r;
        if clearance_m < 0.0 {
            c.fail(
                &member(k),
                format!(
                    "{id}'s body overlaps a wall, box or obstacle by {:.2} m",
                    -clearance_m
                ),
                "stand the member clear of the arena's surfaces",
            );
        }
        for &(other, q, _, s) in &bodies[..k] {
            let overlap_m = r + s - distance(p, q);
            if overlap_m > 0.0 {
                c.fail(
                    &member(k),
                    format!("{id}'s body overlaps {other}'s by {overlap_m:.2} m"),
                    "stand the members at least their two radii apart",
                );
            }
        }
    }
}
