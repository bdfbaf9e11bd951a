//! The static solids of an arena as the crowd sees them: every wall, box and obstacle is one
//! solid with a signed distance (a thick wall is one rectangle, not four segments), so it
//! repels a walker once, from its nearest point, and a walker pressed into it is put back out
//! of it whole ([`Surfaces::push_out`]). The solids are the shapes the scene gives Rapier.

use super::crowd::len;
use crate::world::ArenaSpec;

/// One static solid people keep out of: a thin wall, a rectangle (a thick wall or a box) or
/// a disc (an obstacle), as the scene gives it to Rapier.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Solid {
    /// A wall of no thickness from `a` to `b`: both sides face out, and it has no inside.
    Segment {
        /// One end, world frame, m.
        a: [f64; 2],
        /// The other end, world frame, m.
        b: [f64; 2],
    },
    /// A rectangle: a wall with a thickness, or a box.
    Rect {
        /// Centre, world frame, m.
        center: [f64; 2],
        /// Half extents along the rectangle's own axes, m.
        half_m: [f64; 2],
        /// The rectangle's first axis in the world frame `[cos, sin]` of its angle.
        axis: [f64; 2],
    },
    /// A disc.
    Circle {
        /// Centre, world frame, m.
        center: [f64; 2],
        /// Radius, m.
        radius_m: f64,
    },
}

impl Solid {
    /// The signed distance from `p` to the solid's surface (negative inside) and the unit
    /// normal out of the solid at the surface point nearest `p`; `None` on a thin wall's line,
    /// where no side is nearer.
    pub fn distance(&self, p: [f64; 2]) -> Option<(f64, [f64; 2])> {
        match *self {
            Solid::Segment { a, b } => {
                let q = nearest_on_segment(p, a, b);
                let r = [p[0] - q[0], p[1] - q[1]];
                let d = len(r[0], r[1]);
                (d > 1e-9).then(|| (d, [r[0] / d, r[1] / d]))
            }
            Solid::Rect {
                center,
                half_m,
                axis,
            } => {
                let (c, s) = (axis[0], axis[1]);
                let w = [p[0] - center[0], p[1] - center[1]];
                let local = [w[0] * c + w[1] * s, -w[0] * s + w[1] * c];
                let q = [local[0].abs() - half_m[0], local[1].abs() - half_m[1]];
                let (d, n_local) = if q[0] > 0.0 || q[1] > 0.0 {
                    let r = [
                        local[0] - local[0].clamp(-half_m[0], half_m[0]),
                        local[1] - local[1].clamp(-half_m[1], half_m[1]),
                    ];
                    let d = len(r[0], r[1]);
                    (d, [r[0] / d, r[1] / d])
                } else if q[0] > q[1] {
                    // Inside: out through the nearest face.
                    (q[0], [1f64.copysign(local[0]), 0.0])
                } else {
                    (q[1], [0.0, 1f64.copysign(local[1])])
                };
                let n = [
                    n_local[0] * c - n_local[1] * s,
                    n_local[0] * s + n_local[1] * c,
                ];
                Some((d, n))
            }
            Solid::Circle { center, radius_m } => {
                let r = [p[0] - center[0], p[1] - center[1]];
                let dc = len(r[0], r[1]);
                let n = if dc > 1e-12 {
                    [r[0] / dc, r[1] / dc]
                } else {
                    [1.0, 0.0]
                };
                Some((dc - radius_m, n))
            }
        }
    }

    /// The axis-aligned box that holds the whole solid, `[x_min, y_min, x_max, y_max]`, m.
    fn extent(&self) -> [f64; 4] {
        match *self {
            Solid::Segment { a, b } => [
                a[0].min(b[0]),
                a[1].min(b[1]),
                a[0].max(b[0]),
                a[1].max(b[1]),
            ],
            Solid::Rect {
                center,
                half_m,
                axis,
            } => {
                let hx = axis[0].abs() * half_m[0] + axis[1].abs() * half_m[1];
                let hy = axis[1].abs() * half_m[0] + axis[0].abs() * half_m[1];
                [
                    center[0] - hx,
                    center[1] - hy,
                    center[0] + hx,
                    center[1] + hy,
                ]
            }
            Solid::Circle { center, radius_m } => [
                center[0] - radius_m,
                center[1] - radius_m,
                center[0] + radius_m,
                center[1] + radius_m,
            ],
        }
    }
}

/// Whether `p` is at least `margin_m` outside the box `e` along x or y: then nothing in the
/// box is nearer than `margin_m`, with no square root.
#[inline]
fn beyond(e: &[f64; 4], p: [f64; 2], margin_m: f64) -> bool {
    p[0] <= e[0] - margin_m
        || p[0] >= e[2] + margin_m
        || p[1] <= e[1] - margin_m
        || p[1] >= e[3] + margin_m
}

/// The point of the segment `a`-`b` nearest `p`.
fn nearest_on_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> [f64; 2] {
    let ab = [b[0] - a[0], b[1] - a[1]];
    let len2 = ab[0] * ab[0] + ab[1] * ab[1];
    if len2 <= 0.0 {
        return a;
    }
    let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0);
    [a[0] + t * ab[0], a[1] + t * ab[1]]
}

/// Whether the path from `p0` to `p1` crosses the segment `a`-`b` (touching counts).
fn crosses(p0: [f64; 2], p1: [f64; 2], a: [f64; 2], b: [f64; 2]) -> bool {
    let cross = |o: [f64; 2], u: [f64; 2], v: [f64; 2]| {
        (u[0] - o[0]) * (v[1] - o[1]) - (u[1] - o[1]) * (v[0] - o[0])
    };
    let (d1, d2) = (cross(a, b, p0), cross(a, b, p1));
    let (d3, d4) = (cross(p0, p1, a), cross(p0, p1, b));
    d1 * d2 <= 0.0 && d3 * d4 <= 0.0 && (d1 != 0.0 || d2 != 0.0)
}

/// How many times [`Surfaces::push_out`] goes round the solids a disc touches before it gives
/// up: each round moves the disc out of each solid in turn, which settles a wedge between a
/// wall and a pillar in a few rounds.
pub const PUSH_OUT_ROUNDS: usize = 16;

/// How deep a disc may stay in a solid after [`Surfaces::push_out`], m: a micrometre, far
/// below the 5 mm Rapier's solver leaves in its own contacts.
pub const PUSH_OUT_SLACK_M: f64 = 1e-6;

/// Static solids people keep away from and out of: the arena's walls, boxes and obstacles,
/// each one solid (a thick wall is one rectangle, not four segments), so each pushes once.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Surfaces {
    solids: Vec<Solid>,
    /// Each solid's [`Solid::extent`], in the same order: most queries are far from most
    /// solids, and a box test rejects them without a distance.
    extents: Vec<[f64; 4]>,
}

impl Surfaces {
    /// The walls (thick ones as rectangles), boxes and obstacles of an arena, as the scene
    /// builds their colliders.
    pub fn from_arena(arena: &ArenaSpec) -> Surfaces {
        let mut solids = Vec::new();
        for w in &arena.walls {
            if w.thickness_m > 0.0 {
                let (dx, dy) = (w.to[0] - w.from[0], w.to[1] - w.from[1]);
                let length = len(dx, dy);
                let axis = if length > 0.0 {
                    [dx / length, dy / length]
                } else {
                    [1.0, 0.0]
                };
                solids.push(Solid::Rect {
                    center: [(w.from[0] + w.to[0]) / 2.0, (w.from[1] + w.to[1]) / 2.0],
                    half_m: [length / 2.0, w.thickness_m / 2.0],
                    axis,
                });
            } else {
                solids.push(Solid::Segment { a: w.from, b: w.to });
            }
        }
        for b in &arena.boxes {
            let (s, c) = b.angle_rad.sin_cos();
            solids.push(Solid::Rect {
                center: b.center,
                half_m: b.half_extents_m,
                axis: [c, s],
            });
        }
        for o in &arena.obstacles {
            solids.push(Solid::Circle {
                center: o.center,
                radius_m: o.radius_m,
            });
        }
        let extents = solids.iter().map(Solid::extent).collect();
        Surfaces { solids, extents }
    }

    /// The solids, in the arena's order: walls, boxes, obstacles.
    pub fn solids(&self) -> &[Solid] {
        &self.solids
    }

    /// Signed distance from `p` to each solid's surface (negative inside) and the unit vector
    /// out of it, for every solid nearer than `range_m` (called once per solid, in order).
    pub fn for_each_near(&self, p: [f64; 2], range_m: f64, mut f: impl FnMut(f64, [f64; 2])) {
        for (s, e) in self.solids.iter().zip(&self.extents) {
            if beyond(e, p, range_m) {
                continue;
            }
            if let Some((d, n)) = s.distance(p)
                && d < range_m
            {
                f(d, n);
            }
        }
    }

    /// Signed distance from `p` to the nearest surface, negative inside a solid (infinite
    /// when there is none).
    pub fn nearest_distance(&self, p: [f64; 2]) -> f64 {
        let mut best = f64::INFINITY;
        self.for_each_near(p, f64::INFINITY, |d, _| best = best.min(d));
        best
    }

    /// How deep a disc of `radius_m` at `p` is in the solid it overlaps most, m (0 when clear).
    pub fn depth(&self, p: [f64; 2], radius_m: f64) -> f64 {
        let mut depth = 0.0f64;
        self.for_each_near(p, radius_m, |d, _| depth = depth.max(radius_m - d));
        depth
    }

    /// Whether a disc of `radius_m` at `p` clears every surface by `margin_m`.
    pub fn clear(&self, p: [f64; 2], radius_m: f64, margin_m: f64) -> bool {
        let mut clear = true;
        self.for_each_near(p, radius_m + margin_m, |_, _| clear = false);
        clear
    }

    /// Moves a disc of `radius_m` that came from `from` (where it was clear) to `pos` out of
    /// every solid, taking away its velocity into each one it touches (inelastic,
    /// frictionless). A thin wall is pushed out of on the side the disc came from, so a disc
    /// shoved across one goes back. The solids are visited one after another, each seeing the
    /// moves of those before, for up to [`PUSH_OUT_ROUNDS`]; a disc wedged where no place
    /// nearby is clear of all of them (a gap narrower than itself) goes back to `from` and
    /// stops, so nobody ends a step inside a solid.
    pub fn push_out(
        &self,
        from: [f64; 2],
        pos: &mut [f64; 2],
        vel_mps: &mut [f64; 2],
        radius_m: f64,
    ) {
        let mut touched = false;
        for _ in 0..PUSH_OUT_ROUNDS {
            let mut moved = false;
            for (s, e) in self.solids.iter().zip(&self.extents) {
                // A thin wall crossed on the way from `from` lies within the way's length of
                // `pos` (as it is now, after the solids before this one).
                let reach_m = radius_m + len(pos[0] - from[0], pos[1] - from[1]);
                if beyond(e, *pos, reach_m) {
                    continue;
                }
                let hit = match *s {
                    Solid::Segment { a, b } if crosses(from, *pos, a, b) => {
                        // Shoved across: back to the side it came from.
                        let q = nearest_on_segment(*pos, a, b);
                        let t = [b[0] - a[0], b[1] - a[1]];
                        let mut n = [-t[1], t[0]];
                        let nl = len(n[0], n[1]);
                        if nl <= 0.0 {
                            continue;
                        }
                        n = [n[0] / nl, n[1] / nl];
                        let side = (from[0] - a[0]) * n[0] + (from[1] - a[1]) * n[1];
                        if side < 0.0 {
                            n = [-n[0], -n[1]];
                        }
                        Some(((pos[0] - q[0]) * n[0] + (pos[1] - q[1]) * n[1], n))
                    }
                    _ => s.distance(*pos),
                };
                let Some((d, n)) = hit else { continue };
                if d >= radius_m {
                    continue;
                }
                let depth = radius_m - d;
                pos[0] += depth * n[0];
                pos[1] += depth * n[1];
                let into = vel_mps[0] * n[0] + vel_mps[1] * n[1];
                if into < 0.0 {
                    vel_mps[0] -= into * n[0];
                    vel_mps[1] -= into * n[1];
                }
                moved |= depth > PUSH_OUT_SLACK_M;
                touched = true;
            }
            if !moved {
                return;
            }
        }
        if touched {
            let depth = self.depth(*pos, radius_m);
            if depth > PUSH_OUT_SLACK_M && self.depth(from, radius_m) < depth {
                *pos = from;
                *vel_mps = [0.0, 0.0];
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::crowd::{AgentState, Grid, accelerations, wall_repulsion};
    use crate::world::{BoxSpec, ObstacleSpec, SocialForceSpec, WallSpec};

    /// A 0.2 m slab from (10, 0) to (10, 4.4), as a door's jamb is written.
    fn slab() -> ArenaSpec {
        ArenaSpec {
            walls: vec![WallSpec {
                from: [10.0, 0.0],
                to: [10.0, 4.4],
                thickness_m: 0.2,
            }],
            ..ArenaSpec::default()
        }
    }

    /// The distance from `p` to a polygon's outline by brute force over points along it, and
    /// whether `p` is inside (ray crossing): an independent reading of the solid.
    fn brute_distance(p: [f64; 2], corners: &[[f64; 2]]) -> f64 {
        let mut best = f64::INFINITY;
        let mut inside = false;
        for k in 0..corners.len() {
            let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
            for i in 0..=20_000 {
                let t = i as f64 / 20_000.0;
                let q = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
                best = best.min((p[0] - q[0]).hypot(p[1] - q[1]));
            }
            if (a[1] > p[1]) != (b[1] > p[1])
                && p[0] < a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0])
            {
                inside = !inside;
            }
        }
        if inside { -best } else { best }
    }

    #[test]
    fn a_rotated_box_has_the_signed_distance_of_its_outline() {
        let arena = ArenaSpec {
            boxes: vec![BoxSpec {
                center: [1.0, 2.0],
                half_extents_m: [0.8, 0.3],
                angle_rad: 0.7,
            }],
            ..ArenaSpec::default()
        };
        let s = Surfaces::from_arena(&arena);
        let (sn, cs) = 0.7f64.sin_cos();
        let corners: Vec<[f64; 2]> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(sx, sy)| {
                let (x, y) = (sx * 0.8, sy * 0.3);
                [1.0 + x * cs - y * sn, 2.0 + x * sn + y * cs]
            })
            .collect();
        for k in 0..200 {
            let t = k as f64 * 0.37;
            let p = [1.0 + 1.3 * (t * 1.1).sin(), 2.0 + 1.1 * (t * 0.7).cos()];
            let d = s.nearest_distance(p);
            // The brute force samples the outline 1e-4 of a side apart.
            assert!(
                (d - brute_distance(p, &corners)).abs() < 1e-4,
                "at {p:?}: {d}"
            );
        }
    }

    #[test]
    fn a_slab_pushes_once_from_its_nearest_point_with_no_jump_round_its_outline() {
        let params = SocialForceSpec::default();
        let s = Surfaces::from_arena(&slab());
        let corners = [[9.9, 0.0], [10.1, 0.0], [10.1, 4.4], [9.9, 4.4]];
        let (u0, r) = (params.wall_strength_m2ps2, params.wall_range_m);
        let force_at = |p: [f64; 2]| {
            let a = AgentState {
                pos: p,
                heading: [1.0, 0.0],
                ..Default::default()
            };
            let mut grid = Grid::default();
            grid.rebuild_reach(&[a], &params);
            accelerations(
                &params,
                &[a],
                &[0.25],
                &[[0.0; 2]],
                &[0],
                &mut grid,
                &s,
                &[],
            )[0]
        };
        // Round the top end at 0.3 m from the solid: across the west face, the cap, the east
        // face. The push is always the model's at the distance to the solid, pointing away
        // from its nearest point, so its size is the same all the way round.
        let expect = wall_repulsion(0.3, u0, r);
        let mut last: Option<[f64; 2]> = None;
        let n = 2000;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            // The curve 0.3 m off the solid: up the west face, round the corner, along the
            // cap, round the other corner, down the east face.
            let quarter = std::f64::consts::FRAC_PI_2 * 0.3;
            let legs = [1.0, quarter, 0.2, quarter, 1.0];
            let mut along = t * legs.iter().sum::<f64>();
            let mut leg = 0;
            while leg < 4 && along > legs[leg] {
                along -= legs[leg];
                leg += 1;
            }
            let arc = |c: [f64; 2], phi: f64| [c[0] + 0.3 * phi.cos(), c[1] + 0.3 * phi.sin()];
            let half_pi = std::f64::consts::FRAC_PI_2;
            let p = match leg {
                0 => [9.6, 3.4 + along],
                1 => arc([9.9, 4.4], 2.0 * half_pi - along / 0.3),
                2 => [9.9 + along, 4.7],
                3 => arc([10.1, 4.4], half_pi - along / 0.3),
                _ => [10.4, 4.4 - along],
            };
            let independent = brute_distance(p, &corners);
            assert!((independent - 0.3).abs() < 1e-3, "at {p:?}: {independent}");
            let f = force_at(p);
            let size = f[0].hypot(f[1]);
            assert!(
                (size - expect).abs() < 1e-2 * expect,
                "at {p:?} the push is {size}, the nearest point's {expect}"
            );
            if let Some(l) = last {
                let jump = (f[0] - l[0]).hypot(f[1] - l[1]);
                // The path's steps are under 2 mm; the push turns with it, no faster.
                assert!(jump < 0.05 * expect, "a jump of {jump} m/s^2 at {p:?}");
            }
            last = Some(f);
        }
    }

    #[test]
    fn a_disc_pressed_into_the_wedge_of_a_wall_and_a_pillar_ends_clear_of_both() {
        let arena = ArenaSpec {
            walls: vec![WallSpec {
                from: [-5.0, 0.0],
                to: [5.0, 0.0],
                thickness_m: 0.0,
            }],
            obstacles: vec![ObstacleSpec {
                center: [0.0, 0.7],
                radius_m: 0.5,
            }],
            ..ArenaSpec::default()
        };
        let s = Surfaces::from_arena(&arena);
        // From a clear place, pressed 5 cm into the wedge beside the pillar's foot, moving in.
        let from = [-0.7, 0.4];
        assert_eq!(s.depth(from, 0.25), 0.0);
        let (mut pos, mut vel) = ([-0.4, 0.22], [1.0, -0.5]);
        s.push_out(from, &mut pos, &mut vel, 0.25);
        assert!(s.depth(pos, 0.25) <= PUSH_OUT_SLACK_M, "{pos:?}");
        // Hardly moving into either afterwards (each round takes a little more of it away).
        assert!(vel[1] >= -1e-5, "{vel:?}");
    }

    #[test]
    fn a_disc_shoved_across_a_thin_wall_goes_back_to_its_side() {
        let arena = ArenaSpec {
            walls: vec![WallSpec {
                from: [-5.0, 0.0],
                to: [5.0, 0.0],
                thickness_m: 0.0,
            }],
            ..ArenaSpec::default()
        };
        let s = Surfaces::from_arena(&arena);
        let (mut pos, mut vel) = ([0.0, -0.05], [0.0, -1.0]);
        s.push_out([0.0, 0.26], &mut pos, &mut vel, 0.25);
        assert!((pos[1] - 0.25).abs() < 1e-12, "{pos:?}");
        assert_eq!(vel, [0.0, 0.0]);
        // Shoved farther across than its radius: the wall is still within reach of the way.
        let (mut pos, mut vel) = ([0.1, -0.4], [0.0, -1.0]);
        s.push_out([0.0, 0.26], &mut pos, &mut vel, 0.25);
        assert!((pos[1] - 0.25).abs() < 1e-12, "{pos:?}");
    }

    #[test]
    fn a_disc_wedged_in_a_gap_narrower_than_itself_stays_where_it_was() {
        // Two pillars 0.3 m apart: no place between them holds a 0.5 m disc.
        let arena = ArenaSpec {
            obstacles: vec![
                ObstacleSpec {
                    center: [-0.65, 0.0],
                    radius_m: 0.5,
                },
                ObstacleSpec {
                    center: [0.65, 0.0],
                    radius_m: 0.5,
                },
            ],
            ..ArenaSpec::default()
        };
        let s = Surfaces::from_arena(&arena);
        let from = [0.0, 0.6];
        let (mut pos, mut vel) = ([0.0, 0.1], [0.0, -1.0]);
        s.push_out(from, &mut pos, &mut vel, 0.25);
        assert!(s.depth(pos, 0.25) <= PUSH_OUT_SLACK_M, "{pos:?}");
    }
}
