//! The collision-free speed model: Tordeux, Chraibi and Seyfried (2016), "Collision-free speed
//! model for pedestrian dynamics" (Traffic and Granular Flow '15, arXiv:1512.05597), with the
//! parameters and the form of JuPedSim's `CollisionFreeSpeedModel`, its default model.
//!
//! A first-order model: each walker's velocity is `v = V(s) e`, where
//! - the direction `e` is the desired direction `e0` turned by isotropic exponential repulsion,
//!   `e = normalise(e0 + sum_j a exp((l_ij - d_ij) / D) u_ji + sum_w a_w exp((r_i - d_iw) / D_w)
//!   n_w)` (`u_ji` the unit vector from neighbour `j` to `i`, `l_ij = r_i + r_j`, `n_w` the unit
//!   vector from a wall's nearest point to `i`), kept as the heading where it vanishes;
//! - the optimal speed is `V(s) = min(v0, max(0, s / T))` for the headway `s`: the smallest gap
//!   `d_ij - l_ij` to a neighbour ahead (`e . (x_j - x_i) >= 0`) whose disc overlaps the path
//!   swept along `e` (`|e_perp . (x_j - x_i)| <= l_ij`); no such neighbour leaves `v0`.
//!
//! Neighbours hidden behind a wall, box or obstacle (the segment between the two centres crosses
//! one) neither repel nor set the headway, as in JuPedSim. Robots count as neighbours with their
//! footprint's bounding radius, so walkers turn round them and queue behind them.
//!
//! How the first-order velocity enters the second-order pipeline (Rapier bodies near a robot,
//! the free walkers' integrator elsewhere) is `sim::crowd_step`'s: the acceleration that reaches
//! it within one step.

use super::crowd::len;
use super::free_walk::PointGrid;
use super::surfaces::Surfaces;
use crate::world::{ArenaSpec, SocialForceSpec};

/// How far each exponential is followed, in its ranges: beyond 10 ranges a term is below
/// `a e^-10 = 3.6e-4` of its strength `a` (8 for people, 5 for walls at JuPedSim's values),
/// a turn of the unit desired direction by less than 3e-3 rad.
pub const REPULSION_RANGES: f64 = 10.0;

/// One person (or robot) as the model sees them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Body {
    /// Centre, world frame, m.
    pub pos: [f64; 2],
    /// Unit heading, world frame (the direction kept where repulsion cancels the desire).
    pub heading: [f64; 2],
    /// Radius, m.
    pub radius_m: f64,
}

/// What blocks the line of sight between two people: walls (thick ones and boxes as their
/// outline: a segment between two points outside a slab that passes through it crosses its
/// outline) and circular obstacles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Sight {
    segments: Vec<([f64; 2], [f64; 2])>,
    circles: Vec<([f64; 2], f64)>,
}

impl Sight {
    /// The walls, boxes and obstacles of an arena.
    pub fn from_arena(arena: &ArenaSpec) -> Sight {
        let mut segments = Vec::new();
        let outline = |segments: &mut Vec<_>, center: [f64; 2], half: [f64; 2], angle: f64| {
            let (sn, cs) = angle.sin_cos();
            let corner = |sx: f64, sy: f64| {
                let (x, y) = (sx * half[0], sy * half[1]);
                [center[0] + x * cs - y * sn, center[1] + x * sn + y * cs]
            };
            let c = [
                corner(-1., -1.),
                corner(1., -1.),
                corner(1., 1.),
                corner(-1., 1.),
            ];
            for k in 0..4 {
                segments.push((c[k], c[(k + 1) % 4]));
            }
        };
        for w in &arena.walls {
            if w.thickness_m > 0.0 {
                let (dx, dy) = (w.to[0] - w.from[0], w.to[1] - w.from[1]);
                let mid = [(w.from[0] + w.to[0]) / 2.0, (w.from[1] + w.to[1]) / 2.0];
                outline(
                    &mut segments,
                    mid,
                    [len(dx, dy) / 2.0, w.thickness_m / 2.0],
                    dy.atan2(dx),
                );
            } else {
                segments.push((w.from, w.to));
            }
        }
        for b in &arena.boxes {
            outline(&mut segments, b.center, b.half_extents_m, b.angle_rad);
        }
        Sight {
            segments,
            circles: arena
                .obstacles
                .iter()
                .map(|o| (o.center, o.radius_m))
                .collect(),
        }
    }

    /// Whether a wall, box or obstacle lies across the segment from `a` to `b`.
    pub fn blocked(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let cross = |o: [f64; 2], p: [f64; 2], q: [f64; 2]| {
            (p[0] - o[0]) * (q[1] - o[1]) - (p[1] - o[1]) * (q[0] - o[0])
        };
        let crosses = |p: [f64; 2], q: [f64; 2]| {
            // Proper crossings only: a segment that ends on the other's line touches, and two
            // people are never inside a wall.
            let (d1, d2) = (cross(p, q, a), cross(p, q, b));
            let (d3, d4) = (cross(a, b, p), cross(a, b, q));
            (d1 > 0.0) != (d2 > 0.0) && (d3 > 0.0) != (d4 > 0.0) && d1 != 0.0 && d3 != 0.0
        };
        if self.segments.iter().any(|&(p, q)| crosses(p, q)) {
            return true;
        }
        let ab = [b[0] - a[0], b[1] - a[1]];
        let ab2 = ab[0] * ab[0] + ab[1] * ab[1];
        self.circles.iter().any(|&(c, radius)| {
            let t = if ab2 > 0.0 {
                (((c[0] - a[0]) * ab[0] + (c[1] - a[1]) * ab[1]) / ab2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
            len(c[0] - q[0], c[1] - q[1]) < radius
        })
    }
}

/// What the model's terms share, from the world's parameters.
#[derive(Debug, Clone, Copy)]
struct Terms {
    time_gap_s: f64,
    neighbour_strength: f64,
    inv_neighbour_range_per_m: f64,
    geometry_strength: f64,
    geometry_range_m: f64,
}

impl Terms {
    fn new(p: &SocialForceSpec) -> Terms {
        Terms {
            time_gap_s: p.time_gap_s,
            neighbour_strength: p.neighbour_strength,
            inv_neighbour_range_per_m: 1.0 / p.neighbour_range_m,
            geometry_strength: p.geometry_strength,
            geometry_range_m: p.geometry_range_m,
        }
    }
}

/// How far a neighbour can matter to a walker, m: the headway sets the speed only below
/// `v0 T` (beyond, `V(s) = v0`), and the repulsion is followed out to [`REPULSION_RANGES`]
/// ranges past contact; both measured from contact, `l = r_i + r_j`, at most twice the widest
/// radius.
pub fn reach_m(params: &SocialForceSpec, widest_radius_m: f64, fastest_mps: f64) -> f64 {
    2.0 * widest_radius_m
        + (fastest_mps * params.time_gap_s).max(REPULSION_RANGES * params.neighbour_range_m)
}

/// The model's velocity of each of `members` (indices into `bodies`), in member order.
/// `bodies` holds everyone (people not driven by the model too, as neighbours); `desired` is
/// each member's desired velocity (its direction `e0`, its length the free speed `v0`, which
/// already holds the arrival slowdown); `robots` are the robots as bodies. `grid` is scratch.
#[allow(clippy::too_many_arguments)]
pub fn velocities(
    params: &SocialForceSpec,
    bodies: &[Body],
    desired: &[[f64; 2]],
    members: &[usize],
    robots: &[Body],
    surfaces: &Surfaces,
    sight: &Sight,
    grid: &mut PointGrid,
) -> Vec<[f64; 2]> {
    let terms = Terms::new(params);
    let widest = bodies.iter().map(|b| b.radius_m).fold(0.0, f64::max);
    let fastest = desired.iter().map(|v| len(v[0], v[1])).fold(0.0, f64::max);
    let reach = reach_m(params, widest, fastest);
    // Cells one reach wide: the 3 x 3 cells round a walker hold everyone within reach.
    grid.rebuild(bodies.iter().map(|b| b.pos), reach);
    let mut near: Vec<Body> = Vec::new();
    members
        .iter()
        .zip(desired)
        .map(|(&i, &v0)| {
            let me = &bodies[i];
            near.clear();
            grid.for_each_near(me.pos, |j| {
                let b = &bodies[j];
                if j != i
                    && len(b.pos[0] - me.pos[0], b.pos[1] - me.pos[1]) < reach
                    && !sight.blocked(me.pos, b.pos)
                {
                    near.push(*b);
                }
            });
            // Robots are few and may be wide: each checked, however far.
            near.extend(
                robots
                    .iter()
                    .filter(|r| !sight.blocked(me.pos, r.pos))
                    .copied(),
            );
            velocity(&terms, me, v0, &near, surfaces)
        })
        .collect()
}

/// The velocity of `me` with desired velocity `desired` among `near` (those it can see).
fn velocity(
    t: &Terms,
    me: &Body,
    desired: [f64; 2],
    near: &[Body],
    surfaces: &Surfaces,
) -> [f64; 2] {
    let v0 = len(desired[0], desired[1]);
    if v0 < 1e-12 {
        // Nowhere to go: V(s) <= v0 = 0.
        return [0.0, 0.0];
    }
    let mut e = [desired[0] / v0, desired[1] / v0];
    for b in near {
        let r = [me.pos[0] - b.pos[0], me.pos[1] - b.pos[1]];
        let d = len(r[0], r[1]);
        if d < 1e-12 {
            continue;
        }
        let l = me.radius_m + b.radius_m;
        let mag = t.neighbour_strength * ((l - d) * t.inv_neighbour_range_per_m).exp();
        e[0] += mag * r[0] / d;
        e[1] += mag * r[1] / d;
    }
    let range = me.radius_m + REPULSION_RANGES * t.geometry_range_m;
    surfaces.for_each_near(me.pos, range, |d, n| {
        let mag = t.geometry_strength * ((me.radius_m - d) / t.geometry_range_m).exp();
        e[0] += mag * n[0];
        e[1] += mag * n[1];
    });
    let norm = len(e[0], e[1]);
    let e = if norm > 1e-12 {
        [e[0] / norm, e[1] / norm]
    } else {
        me.heading
    };
    // The headway along e: the nearest neighbour whose disc overlaps the swept path ahead.
    let left = [-e[1], e[0]];
    let mut headway = f64::INFINITY;
    for b in near {
        let r = [b.pos[0] - me.pos[0], b.pos[1] - me.pos[1]];
        let l = me.radius_m + b.radius_m;
        if e[0] * r[0] + e[1] * r[1] >= 0.0 && (left[0] * r[0] + left[1] * r[1]).abs() <= l {
            headway = headway.min(len(r[0], r[1]) - l);
        }
    }
    let speed = (headway / t.time_gap_s).clamp(0.0, v0);
    [speed * e[0], speed * e[1]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{CrowdModelKind, WallSpec};

    fn params() -> SocialForceSpec {
        SocialForceSpec {
            kind: CrowdModelKind::CollisionFreeSpeed,
            ..SocialForceSpec::default()
        }
    }

    fn body(x: f64, y: f64) -> Body {
        Body {
            pos: [x, y],
            heading: [1.0, 0.0],
            radius_m: 0.2,
        }
    }

    fn run(bodies: &[Body], desired: &[[f64; 2]], surfaces: &Surfaces) -> Vec<[f64; 2]> {
        let members: Vec<usize> = (0..desired.len()).collect();
        velocities(
            &params(),
            bodies,
            desired,
            &members,
            &[],
            surfaces,
            &Sight::default(),
            &mut PointGrid::default(),
        )
    }

    #[test]
    fn a_lone_walker_walks_at_its_desired_velocity() {
        let v = run(&[body(0.0, 0.0)], &[[1.0, 0.5]], &Surfaces::default())[0];
        // Normalising and scaling back rounds in the last bit.
        assert!(
            (v[0] - 1.0).abs() < 1e-15 && (v[1] - 0.5).abs() < 1e-15,
            "{v:?}"
        );
    }

    #[test]
    fn the_speed_is_the_headway_over_the_time_gap_and_the_direction_the_repulsion_turns() {
        // One walker 0.9 m behind another, both on y = 0, wanting 1.34 m/s along +x; a third
        // 0.7 m to the side of the first, off its path (|0.7| > l = 0.4).
        let bodies = [body(0.0, 0.0), body(0.9, 0.0), body(0.0, 0.7)];
        let desired = [[1.34, 0.0], [0.0; 2], [0.0; 2]];
        let v = run(&bodies, &desired, &Surfaces::default())[0];
        // Written out from the model: the repulsions 8 exp((0.4 - d) / 0.1) along -x from
        // the one ahead and along -y from the one at the side.
        let ahead = 8.0 * ((0.4f64 - 0.9) / 0.1).exp();
        let side = 8.0 * ((0.4f64 - 0.7) / 0.1).exp();
        let e = [1.0 - ahead, -side];
        let n = e[0].hypot(e[1]);
        let e = [e[0] / n, e[1] / n];
        // The one ahead is in the path along e (its offset |e_perp . r| is tiny) at gap 0.5 m.
        let speed = (0.5f64 / 1.0).min(1.34);
        let expect = [speed * e[0], speed * e[1]];
        assert!(
            (v[0] - expect[0]).abs() < 1e-12 && (v[1] - expect[1]).abs() < 1e-12,
            "{v:?} vs {expect:?}"
        );
    }

    #[test]
    fn walkers_too_close_back_away_and_those_behind_a_wall_do_not_count() {
        // Below a gap of D ln a = 0.1 ln 8 = 0.21 m the repulsion of the one ahead outweighs
        // the unit desire: the direction turns round, and with nobody behind the walker backs
        // away at its free speed (the model's own: JuPedSim's walkers do the same).
        let v = run(
            &[body(0.0, 0.0), body(0.5, 0.0)],
            &[[1.0, 0.0], [0.0; 2]],
            &Surfaces::default(),
        )[0];
        assert!((v[0] + 1.0).abs() < 1e-15 && v[1] == 0.0, "{v:?}");
        // Above it the walker keeps its way at the headway's speed: gap 0.3 m, 0.3 m/s.
        let v = run(
            &[body(0.0, 0.0), body(0.7, 0.0)],
            &[[1.0, 0.0], [0.0; 2]],
            &Surfaces::default(),
        )[0];
        assert!((v[0] - 0.3).abs() < 1e-15 && v[1] == 0.0, "{v:?}");
        // A thin wall between them at x = 0.6: no repulsion, no headway.
        let arena = ArenaSpec {
            walls: vec![WallSpec {
                from: [0.6, -5.0],
                to: [0.6, 5.0],
                thickness_m: 0.0,
            }],
            ..ArenaSpec::default()
        };
        let sight = Sight::from_arena(&arena);
        assert!(sight.blocked([0.0, 0.0], [1.0, 0.0]));
        assert!(!sight.blocked([0.0, 0.0], [0.5, 3.0]));
        let v = velocities(
            &params(),
            &[body(0.0, 0.0), body(1.0, 0.0)],
            &[[1.0, 0.0], [0.0; 2]],
            &[0],
            &[],
            &Surfaces::default(),
            &sight,
            &mut PointGrid::default(),
        )[0];
        assert_eq!(v, [1.0, 0.0]);
    }

    #[test]
    fn a_wall_turns_a_walker_away_by_its_exponential() {
        // A wall along y = 0; a walker of radius 0.2 at y = 0.25 walking along +x.
        let arena = ArenaSpec {
            walls: vec![WallSpec {
                from: [-10.0, 0.0],
                to: [10.0, 0.0],
                thickness_m: 0.0,
            }],
            ..ArenaSpec::default()
        };
        let v = run(
            &[body(0.0, 0.25)],
            &[[1.2, 0.0]],
            &Surfaces::from_arena(&arena),
        )[0];
        let w = 5.0 * ((0.2f64 - 0.25) / 0.02).exp();
        let n = 1.0f64.hypot(w);
        assert!((v[0] - 1.2 / n).abs() < 1e-12 && (v[1] - 1.2 * w / n).abs() < 1e-12);
    }

    #[test]
    fn a_robot_ahead_sets_the_headway() {
        let robot = Body {
            pos: [1.5, 0.0],
            heading: [1.0, 0.0],
            radius_m: 0.4,
        };
        let v = velocities(
            &params(),
            &[body(0.0, 0.0)],
            &[[1.34, 0.0]],
            &[0],
            &[robot],
            &Surfaces::default(),
            &Sight::default(),
            &mut PointGrid::default(),
        )[0];
        // Gap 1.5 - 0.6 = 0.9 m: 0.9 m/s along +x (the repulsion from straight ahead only
        // shortens e0 and normalising undoes it).
        assert!((v[0] - 0.9).abs() < 1e-12 && v[1].abs() < 1e-12, "{v:?}");
    }
}
