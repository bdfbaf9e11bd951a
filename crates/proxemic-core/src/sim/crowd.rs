//! The social force model for crowd members: relaxation towards a desired velocity, repulsion
//! from other people (Helbing and Molnar 1995's elliptical potential, weighted down outside a
//! field of view), from walls and obstacles (nearest point) and from the robot. Forces act on
//! Rapier bodies, so contacts stay physical: nobody passes through a wall however hard pushed.
//!
//! Neighbours come from a uniform grid rebuilt every step (O(N)); iteration is in agent order,
//! so results do not depend on any hash order.

use crate::world::{ArenaSpec, Region, SocialForceSpec};

/// Euclidean length without libm's overflow-safe `hypot`, which costs several times more and
/// guards against magnitudes (1e150) no scene has.
#[inline]
fn len(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

/// What a crowd member is walking towards.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Goal {
    /// Successive points; `pause_s` after a point makes them wait there.
    Waypoints {
        /// `(point, preferred speed override, pause after arriving in s)`.
        points: Vec<([f64; 2], Option<f64>, f64)>,
        /// Index of the point being walked to; `points.len()` when done.
        next: usize,
        /// Standing still until this time, s.
        wait_until_s: f64,
    },
    /// A random point in `region`, drawn anew whenever it is reached.
    Random {
        /// Where goals are drawn.
        region: Region,
        /// The current goal.
        point: [f64; 2],
    },
    /// Walk to `point` inside `region`, then leave the scene.
    Leave {
        /// The exit region.
        region: Region,
        /// Where in it.
        point: [f64; 2],
    },
}

impl Goal {
    /// The point being walked to now, with an optional speed override; `None` to stand.
    pub fn target(&self, now_s: f64) -> Option<([f64; 2], Option<f64>)> {
        match self {
            Goal::Waypoints {
                points,
                next,
                wait_until_s,
            } => {
                if now_s < *wait_until_s {
                    return None;
                }
                points.get(*next).map(|(p, v, _)| (*p, *v))
            }
            Goal::Random { point, .. } | Goal::Leave { point, .. } => Some((*point, None)),
        }
    }
}

/// The state of one crowd member besides its Rapier body.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Walker {
    /// Preferred speed, m/s.
    pub desired_speed_mps: f64,
    /// Points still to pass through, first one next, before heading for `goal`.
    pub via: Vec<[f64; 2]>,
    /// What they walk to.
    pub goal: Goal,
}

impl Walker {
    /// The point being walked to now, with an optional speed override; `None` to stand.
    pub fn target(&self, now_s: f64) -> Option<([f64; 2], Option<f64>)> {
        match self.via.first() {
            Some(p) => Some((*p, None)),
            None => self.goal.target(now_s),
        }
    }
}

/// Static surfaces people keep away from: segments and circles.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Surfaces {
    segments: Vec<([f64; 2], [f64; 2])>,
    circles: Vec<([f64; 2], f64)>,
}

impl Surfaces {
    /// The walls (thick ones as their outline), boxes and obstacles of an arena.
    pub fn from_arena(arena: &ArenaSpec) -> Surfaces {
        let mut segments = Vec::new();
        let outline = |center: [f64; 2], half: [f64; 2], angle: f64| {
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
            (0..4)
                .map(move |k| (c[k], c[(k + 1) % 4]))
                .collect::<Vec<_>>()
        };
        for w in &arena.walls {
            if w.thickness_m > 0.0 {
                let (dx, dy) = (w.to[0] - w.from[0], w.to[1] - w.from[1]);
                let mid = [(w.from[0] + w.to[0]) / 2.0, (w.from[1] + w.to[1]) / 2.0];
                segments.extend(outline(
                    mid,
                    [dx.hypot(dy) / 2.0, w.thickness_m / 2.0],
                    dy.atan2(dx),
                ));
            } else {
                segments.push((w.from, w.to));
            }
        }
        for b in &arena.boxes {
            segments.extend(outline(b.center, b.half_extents_m, b.angle_rad));
        }
        let mut s = Surfaces {
            segments,
            circles: Vec::new(),
        };
        s.circles = arena
            .obstacles
            .iter()
            .map(|o| (o.center, o.radius_m))
            .collect();
        s
    }

    /// Distance from `p` to the nearest surface and the unit vector from it to `p`, for every
    /// surface within `range_m` (called once per surface).
    pub fn for_each_near(&self, p: [f64; 2], range_m: f64, mut f: impl FnMut(f64, [f64; 2])) {
        for &(a, b) in &self.segments {
            let ab = [b[0] - a[0], b[1] - a[1]];
            let len2 = ab[0] * ab[0] + ab[1] * ab[1];
            let t = (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1]) / len2).clamp(0.0, 1.0);
            let q = [a[0] + t * ab[0], a[1] + t * ab[1]];
            let r = [p[0] - q[0], p[1] - q[1]];
            let d = len(r[0], r[1]);
            if d < range_m && d > 1e-9 {
                f(d, [r[0] / d, r[1] / d]);
            }
        }
        for &(c, radius) in &self.circles {
            let r = [p[0] - c[0], p[1] - c[1]];
            let dc = len(r[0], r[1]);
            let d = (dc - radius).max(1e-6);
            if d < range_m && dc > 1e-9 {
                f(d, [r[0] / dc, r[1] / dc]);
            }
        }
    }

    /// Distance from `p` to the nearest surface (infinite when there is none).
    pub fn nearest_distance(&self, p: [f64; 2]) -> f64 {
        let mut best = f64::INFINITY;
        self.for_each_near(p, f64::INFINITY, |d, _| best = best.min(d));
        best
    }

    /// Whether a disc of `radius_m` at `p` clears every surface by `margin_m`.
    pub fn clear(&self, p: [f64; 2], radius_m: f64, margin_m: f64) -> bool {
        let mut clear = true;
        self.for_each_near(p, radius_m + margin_m, |_, _| clear = false);
        clear
    }
}

/// A uniform grid over agent positions, rebuilt every step: neighbour queries in O(1) per
/// neighbour instead of O(N).
#[derive(Debug, Clone, Default)]
pub struct Grid {
    cell_m: f64,
    origin: [f64; 2],
    nx: usize,
    ny: usize,
    /// Start of each cell's run in `order`; `starts[c + 1]` ends it.
    starts: Vec<u32>,
    order: Vec<u32>,
}

impl Grid {
    /// Rebuilds the grid for `positions` with cells of `cell_m`.
    pub fn rebuild(&mut self, positions: &[[f64; 2]], cell_m: f64) {
        self.cell_m = cell_m;
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for p in positions {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        if positions.is_empty() {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        self.origin = lo;
        // Cap the cell count so a far-flung agent cannot blow up memory.
        let span = |k: usize| ((hi[k] - lo[k]) / cell_m).floor().min(4095.0) as usize + 1;
        self.nx = span(0);
        self.ny = span(1);
        let cells = self.nx * self.ny;
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        let cell_of: Vec<usize> = positions.iter().map(|p| self.cell_index(*p)).collect();
        for &c in &cell_of {
            self.starts[c + 1] += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.order.clear();
        self.order.resize(positions.len(), 0);
        let mut fill = self.starts.clone();
        for (i, &c) in cell_of.iter().enumerate() {
            self.order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
    }

    fn cell_xy(&self, p: [f64; 2]) -> (usize, usize) {
        let ix = ((p[0] - self.origin[0]) / self.cell_m)
            .floor()
            .clamp(0.0, (self.nx - 1) as f64);
        let iy = ((p[1] - self.origin[1]) / self.cell_m)
            .floor()
            .clamp(0.0, (self.ny - 1) as f64);
        (ix as usize, iy as usize)
    }

    fn cell_index(&self, p: [f64; 2]) -> usize {
        let (ix, iy) = self.cell_xy(p);
        iy * self.nx + ix
    }

    /// Calls `f(j)` for every agent in the 3x3 cells round `p` (a superset of those within
    /// one cell size), in a fixed order.
    pub fn for_each_near(&self, p: [f64; 2], mut f: impl FnMut(usize)) {
        if self.order.is_empty() {
            return;
        }
        let (ix, iy) = self.cell_xy(p);
        for y in iy.saturating_sub(1)..=(iy + 1).min(self.ny - 1) {
            for x in ix.saturating_sub(1)..=(ix + 1).min(self.nx - 1) {
                let c = y * self.nx + x;
                for &j in &self.order[self.starts[c] as usize..self.starts[c + 1] as usize] {
                    f(j as usize);
                }
            }
        }
    }
}

/// One person as the force model sees them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AgentState {
    /// Position, world frame, m.
    pub pos: [f64; 2],
    /// Velocity, world frame, m/s.
    pub vel: [f64; 2],
    /// Unit heading, world frame.
    pub heading: [f64; 2],
}

/// The repulsive acceleration of Helbing and Molnar's elliptical potential on `a` from `b`:
/// `V(b) = V0 exp(-b/sigma)` with `2b = sqrt((|r| + |r - s|)^2 - |s|^2)`, `r = x_a - x_b`,
/// `s = v_b dt`. Returns `-grad V`, m/s^2.
pub fn person_repulsion(
    a: &AgentState,
    b: &AgentState,
    strength_m2ps2: f64,
    range_m: f64,
    step_s: f64,
) -> [f64; 2] {
    let r = [a.pos[0] - b.pos[0], a.pos[1] - b.pos[1]];
    let s = [b.vel[0] * step_s, b.vel[1] * step_s];
    let rs = [r[0] - s[0], r[1] - s[1]];
    let (rn, rsn, sn) = (len(r[0], r[1]), len(rs[0], rs[1]), len(s[0], s[1]));
    if rn < 1e-9 {
        return [0.0, 0.0];
    }
    let inner = ((rn + rsn).powi(2) - sn * sn).max(0.0);
    let bb = (0.5 * inner.sqrt()).max(1e-6);
    let k = strength_m2ps2 / range_m * (-bb / range_m).exp() * (rn + rsn) / (4.0 * bb);
    let rsn = rsn.max(1e-9);
    [k * (r[0] / rn + rs[0] / rsn), k * (r[1] / rn + rs[1] / rsn)]
}

/// Accelerations of the crowd members `members` (indices into `agents`) for one step.
/// `agents` holds everyone (scripted people too, as obstacles that move); `robots` are the
/// robots as agents. `grid` must be built over `agents` with cells of `cell_m`.
#[allow(clippy::too_many_arguments)]
pub fn accelerations(
    params: &SocialForceSpec,
    agents: &[AgentState],
    desired_vel: &[[f64; 2]],
    members: &[usize],
    grid: &Grid,
    cell_m: f64,
    surfaces: &Surfaces,
    robots: &[AgentState],
) -> Vec<[f64; 2]> {
    let cos_fov = params.fov_half_angle_rad.cos();
    let weight = |a: &AgentState, toward: [f64; 2]| {
        // In view when the source lies within the half-angle round the heading.
        let d = len(toward[0], toward[1]);
        if d < 1e-9 || a.heading[0] * toward[0] + a.heading[1] * toward[1] >= d * cos_fov {
            1.0
        } else {
            params.out_of_view_weight
        }
    };
    members
        .iter()
        .zip(desired_vel)
        .map(|(&i, v0)| {
            let a = &agents[i];
            // The repulsion from `b` (a person or a robot), weighted by whether a sees it.
            let social = |b: &AgentState, toward: [f64; 2], strength_m2ps2: f64| {
                let f = person_repulsion(
                    a,
                    b,
                    strength_m2ps2,
                    params.person_range_m,
                    params.step_time_s,
                );
                let w = weight(a, toward);
                [w * f[0], w * f[1]]
            };
            let mut acc = [
                (v0[0] - a.vel[0]) / params.relaxation_time_s,
                (v0[1] - a.vel[1]) / params.relaxation_time_s,
            ];
            grid.for_each_near(a.pos, |j| {
                if j == i {
                    return;
                }
                let b = &agents[j];
                let toward = [b.pos[0] - a.pos[0], b.pos[1] - a.pos[1]];
                if toward[0] * toward[0] + toward[1] * toward[1] > cell_m * cell_m {
                    return;
                }
                let f = social(b, toward, params.person_strength_m2ps2);
                acc[0] += f[0];
                acc[1] += f[1];
            });
            for robot in robots {
                let to_robot = [robot.pos[0] - a.pos[0], robot.pos[1] - a.pos[1]];
                if len(to_robot[0], to_robot[1]) < cell_m {
                    let f = social(robot, to_robot, params.robot_strength_m2ps2);
                    acc[0] += f[0];
                    acc[1] += f[1];
                }
            }
            let u = params.wall_strength_m2ps2 / params.wall_range_m;
            surfaces.for_each_near(a.pos, 8.0 * params.wall_range_m, |d, n| {
                let mag = u * (-d / params.wall_range_m).exp();
                acc[0] += mag * n[0];
                acc[1] += mag * n[1];
            });
            acc
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repulsion_points_away_and_decays_with_distance() {
        let b = AgentState::default();
        let near = AgentState {
            pos: [0.5, 0.0],
            ..Default::default()
        };
        let far = AgentState {
            pos: [1.5, 0.0],
            ..Default::default()
        };
        let f_near = person_repulsion(&near, &b, 2.1, 0.3, 2.0);
        let f_far = person_repulsion(&far, &b, 2.1, 0.3, 2.0);
        assert!(f_near[0] > f_far[0] && f_far[0] > 0.0);
        assert!(f_near[1].abs() < 1e-12);
        // At rest the ellipse is a circle: b = |r| and |f| = V0/sigma exp(-|r|/sigma).
        let expect = 2.1 / 0.3 * (-0.5f64 / 0.3).exp();
        assert!((f_near[0] - expect).abs() < 1e-9);
    }

    #[test]
    fn every_robot_repels_a_walker() {
        // A walker at rest at the origin facing +y (both robots in view), wanting to stand:
        // one robot 1 m to its right pushes it left; a second robot 1 m to its left cancels
        // the push.
        let params = SocialForceSpec::default();
        let walker = AgentState {
            heading: [0.0, 1.0],
            ..Default::default()
        };
        let robot_at = |x: f64| AgentState {
            pos: [x, 0.0],
            heading: [1.0, 0.0],
            ..Default::default()
        };
        let mut grid = Grid::default();
        grid.rebuild(&[walker.pos], 2.4);
        let acc = |robots: &[AgentState]| {
            accelerations(
                &params,
                &[walker],
                &[[0.0, 0.0]],
                &[0],
                &grid,
                2.4,
                &Surfaces::default(),
                robots,
            )[0]
        };
        assert_eq!(acc(&[]), [0.0, 0.0]);
        let one = acc(&[robot_at(1.0)]);
        let expect = params.robot_strength_m2ps2 / params.person_range_m
            * (-1.0 / params.person_range_m).exp();
        assert!(
            (one[0] + expect).abs() < 1e-9 && one[1].abs() < 1e-12,
            "{one:?}"
        );
        let two = acc(&[robot_at(1.0), robot_at(-1.0)]);
        assert!(two[0].abs() < 1e-12 && two[1].abs() < 1e-12, "{two:?}");
    }

    #[test]
    fn grid_finds_every_neighbour_within_a_cell() {
        let pts: Vec<[f64; 2]> = (0..200)
            .map(|i| {
                let t = i as f64 * 0.37;
                [(t * 1.3).sin() * 7.0, (t * 0.7).cos() * 5.0]
            })
            .collect();
        let mut grid = Grid::default();
        grid.rebuild(&pts, 1.5);
        for (i, p) in pts.iter().enumerate() {
            let mut found = Vec::new();
            grid.for_each_near(*p, |j| found.push(j));
            for (j, q) in pts.iter().enumerate() {
                if (p[0] - q[0]).hypot(p[1] - q[1]) <= 1.5 {
                    assert!(found.contains(&j), "{i} misses {j}");
                }
            }
        }
    }
}
