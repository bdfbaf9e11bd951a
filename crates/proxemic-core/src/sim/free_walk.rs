//! Crowd members far from every robot walk without a Rapier body: their step is integrated
//! here and their contacts resolved by projection, on a grid of cells two radii wide. Near a
//! robot (within its lidar's range and more) every walker has a Rapier body, so what a robot
//! senses and touches stays Rapier's. [`super::crowd_step`] hands walkers over both ways.
//!
//! The contact model: symplectic Euler as Rapier integrates (`v += a dt`, then `x += v dt`),
//! then one pass over the touching pairs in index order, each moved apart along the line of
//! centres by its overlap (half each between two free walkers, all of it against a disc that
//! does not yield), and the velocity of approach along that line taken away (inelastic,
//! frictionless: the walkers' colliders have no friction either). Walls, boxes and obstacles
//! come last ([`Surfaces::push_out`]), each solid in turn and round again until none is
//! overlapped, so that nobody ends a step inside one, whatever the crowd pressed them into.
//!
//! A Rapier-bodied crowd member (a disc that yields, [`FixedDisc::yields`]) feels the free
//! walkers it touches: where a free walker could not get out of it (pinned by a wall or by
//! others), the body is moved back by the overlap that is left, clear of every solid, and
//! loses its velocity of approach, as against a wall ([`Reaction`]). Without that the contact was one-way, and a Rapier-bodied walker walked
//! through a free one pressed against a wall. The free walker still takes the whole push and
//! the whole velocity of approach, as against a disc that does not yield: sharing the
//! approach as equal masses do was tried, and it slowed the shipped doorway's drain from 28 s
//! to 70 s (docs/crowd.md, "Contacts").

use super::crowd::Cells;
use super::surfaces::Surfaces;

/// A disc the free walkers are pushed out of but that does not yield to them: a person with a
/// Rapier body (a crowd member near a robot, a scripted, replayed or keyboard-driven person).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FixedDisc {
    /// Centre after the step, world frame, m.
    pub pos: [f64; 2],
    /// Velocity after the step, world frame, m/s.
    pub vel_mps: [f64; 2],
    /// Radius, m.
    pub radius_m: f64,
    /// Whether it yields to the free walkers as a body of their mass does: a crowd member's
    /// dynamic body (every crowd-driven person has the crowd's mass). A scripted, replayed or
    /// keyboard-driven person's body is kinematic and does not.
    pub yields: bool,
}

/// What the free walkers did to one [`FixedDisc`] that yields, to be applied to its body
/// after their step: where it is moved, and its velocity.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reaction {
    /// Its velocity, world frame, m/s: as after the step, less its approach to any free
    /// walker pinned against it (an inelastic contact with what does not give way).
    pub vel_mps: [f64; 2],
    /// Its centre, world frame, m: where it was after the step unless a pinned free walker
    /// pressed it back.
    pub pos: [f64; 2],
}

/// One free walker's state during its step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FreeBody {
    /// Centre, world frame, m.
    pub pos: [f64; 2],
    /// Velocity, world frame, m/s.
    pub vel_mps: [f64; 2],
    /// Radius, m.
    pub radius_m: f64,
}

/// Cells of points (each disc registered once, by its centre), rebuilt every step, reused
/// between steps to keep its buffers.
#[derive(Debug, Clone, Default)]
pub struct PointGrid {
    cells: Cells,
    starts: Vec<u32>,
    order: Vec<u32>,
    fill: Vec<u32>,
}

impl PointGrid {
    /// Rebuilds the grid over `points` with cells of `cell_m`; each cell lists its points in
    /// index order.
    pub fn rebuild(&mut self, points: impl Iterator<Item = [f64; 2]> + Clone, cell_m: f64) {
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for p in points.clone() {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        // Capped as the crowd's reach grid is, so a far-flung walker cannot blow up memory.
        self.cells = Cells::covering(lo, hi, cell_m);
        let cells = self.cells.count();
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        let mut count = 0;
        for p in points.clone() {
            let c = self.cells.cell_of(p);
            self.starts[c + 1] += 1;
            count += 1;
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.order.clear();
        self.order.resize(count, 0);
        self.fill.clear();
        self.fill.extend_from_slice(&self.starts[..cells]);
        for (i, p) in points.enumerate() {
            let c = self.cells.cell_of(p);
            self.order[self.fill[c] as usize] = i as u32;
            self.fill[c] += 1;
        }
    }

    /// Calls `f(j)` for every point in the 3 x 3 cells round the one holding `p`, cell by
    /// cell in a fixed order: with cells at least as wide as the largest sum of two radii,
    /// every disc that can touch one at `p` is among them.
    pub fn for_each_near(&self, p: [f64; 2], mut f: impl FnMut(usize)) {
        if self.order.is_empty() {
            return;
        }
        let (ix, iy) = self.cells.cell_xy(p);
        let (nx, ny) = (self.cells.nx, self.cells.ny);
        for y in iy.saturating_sub(1)..=(iy + 1).min(ny - 1) {
            let row = y * nx;
            let (x0, x1) = (ix.saturating_sub(1), (ix + 1).min(nx - 1));
            let (a, b) = (self.starts[row + x0], self.starts[row + x1 + 1]);
            for &j in &self.order[a as usize..b as usize] {
                f(j as usize);
            }
        }
    }
}

/// One step of the free walkers: each accelerated by its `acc_mps2` over `dt_s`, then their
/// contacts with each other, with `fixed` and with `surfaces` resolved. `grid` is scratch.
/// Returns what they did to each of `fixed` ([`Reaction`]).
pub fn step(
    bodies: &mut [FreeBody],
    acc_mps2: &[[f64; 2]],
    fixed: &[FixedDisc],
    surfaces: &Surfaces,
    dt_s: f64,
    grid: &mut PointGrid,
) -> Vec<Reaction> {
    let mut reactions: Vec<Reaction> = fixed
        .iter()
        .map(|d| Reaction {
            vel_mps: d.vel_mps,
            pos: d.pos,
        })
        .collect();
    // Where each walker starts the step, clear of every solid: a thin wall is left on this
    // side, and a walker wedged with no clear place nearby stays here.
    let from: Vec<[f64; 2]> = bodies.iter().map(|b| b.pos).collect();
    for (b, a) in bodies.iter_mut().zip(acc_mps2) {
        b.vel_mps[0] += a[0] * dt_s;
        b.vel_mps[1] += a[1] * dt_s;
        b.pos[0] += b.vel_mps[0] * dt_s;
        b.pos[1] += b.vel_mps[1] * dt_s;
    }
    let n = bodies.len();
    let widest = bodies
        .iter()
        .map(|b| b.radius_m)
        .chain(fixed.iter().map(|d| d.radius_m))
        .fold(0.0, f64::max);
    if widest > 0.0 {
        let points = bodies
            .iter()
            .map(|b| b.pos)
            .chain(fixed.iter().map(|d| d.pos));
        grid.rebuild(points, 2.0 * widest);
    }
    for i in 0..n {
        let here = bodies[i].pos;
        // Indices below n are free walkers (each pair once, from its lower index), the rest
        // the fixed discs.
        grid.for_each_near(here, |j| {
            if j == i || (j < n && j < i) {
                return;
            }
            let (pos_j, vel_j, radius_j) = if j < n {
                (bodies[j].pos, bodies[j].vel_mps, bodies[j].radius_m)
            } else {
                let d = &fixed[j - n];
                (d.pos, d.vel_mps, d.radius_m)
            };
            let b = &bodies[i];
            let r = [b.pos[0] - pos_j[0], b.pos[1] - pos_j[1]];
            let dist = (r[0] * r[0] + r[1] * r[1]).sqrt();
            let overlap = b.radius_m + radius_j - dist;
            if overlap <= 0.0 || dist < 1e-12 {
                return;
            }
            let normal = [r[0] / dist, r[1] / dist];
            let closing =
                (b.vel_mps[0] - vel_j[0]) * normal[0] + (b.vel_mps[1] - vel_j[1]) * normal[1];
            // Equal masses share a push. A Rapier body has stepped and is not moved within
            // this pass, so the free walker takes all of it; the body gives up only what the
            // walker could not take (after the walls, below).
            let share = if j < n { 0.5 } else { 1.0 };
            let b = &mut bodies[i];
            b.pos[0] += share * overlap * normal[0];
            b.pos[1] += share * overlap * normal[1];
            if closing < 0.0 {
                b.vel_mps[0] -= share * closing * normal[0];
                b.vel_mps[1] -= share * closing * normal[1];
            }
            if j < n {
                let o = &mut bodies[j];
                o.pos[0] -= share * overlap * normal[0];
                o.pos[1] -= share * overlap * normal[1];
                if closing < 0.0 {
                    o.vel_mps[0] += share * closing * normal[0];
                    o.vel_mps[1] += share * closing * normal[1];
                }
            }
        });
    }
    for (b, from) in bodies.iter_mut().zip(from) {
        surfaces.push_out(from, &mut b.pos, &mut b.vel_mps, b.radius_m);
    }
    // Kinematic people only (or nobody with a body near): nothing yields, and the pass below
    // would ask the grid round every walker for nothing.
    if !fixed.iter().any(|d| d.yields) {
        return reactions;
    }
    // What a free walker could not get out of (pinned by a wall or by others), the Rapier
    // body that yields gives up: it is moved back along the line of centres by the overlap
    // that is left, in free-walker order, then kept clear of every solid as a free walker is.
    let mut pressed = vec![false; fixed.len()];
    for b in bodies.iter() {
        // The grid holds every fixed disc where it is (index n + k); the walkers have moved
        // by their overlaps since, and the 3 x 3 cells round where one is now still hold
        // every disc it can touch.
        grid.for_each_near(b.pos, |j| {
            if j < n || !fixed[j - n].yields {
                return;
            }
            let (k, d) = (j - n, &fixed[j - n]);
            let at = reactions[k].pos;
            let r = [at[0] - b.pos[0], at[1] - b.pos[1]];
            let dist = (r[0] * r[0] + r[1] * r[1]).sqrt();
            let overlap = b.radius_m + d.radius_m - dist;
            if overlap <= 0.0 || dist < 1e-12 {
                return;
            }
            let n_b = [r[0] / dist, r[1] / dist];
            let re = &mut reactions[k];
            re.pos = [at[0] + overlap * n_b[0], at[1] + overlap * n_b[1]];
            let rel =
                (re.vel_mps[0] - b.vel_mps[0]) * n_b[0] + (re.vel_mps[1] - b.vel_mps[1]) * n_b[1];
            if rel < 0.0 {
                re.vel_mps[0] -= rel * n_b[0];
                re.vel_mps[1] -= rel * n_b[1];
            }
            pressed[k] = true;
        });
    }
    for ((d, re), pressed) in fixed.iter().zip(&mut reactions).zip(pressed) {
        if pressed {
            surfaces.push_out(d.pos, &mut re.pos, &mut re.vel_mps, d.radius_m);
        }
    }
    reactions
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::{ArenaSpec, WallSpec};

    fn walker(x: f64, y: f64, vx: f64) -> FreeBody {
        FreeBody {
            pos: [x, y],
            vel_mps: [vx, 0.0],
            radius_m: 0.25,
        }
    }

    #[test]
    fn the_grid_lists_every_point_within_a_cell() {
        let points: Vec<[f64; 2]> = (0..500)
            .map(|k| {
                let t = k as f64 * 0.173;
                [(t * 0.71).sin() * 9.0, (t * 1.37).cos() * 6.0]
            })
            .collect();
        let mut grid = PointGrid::default();
        let cell_m = 0.6;
        grid.rebuild(points.iter().copied(), cell_m);
        for (i, p) in points.iter().enumerate() {
            let mut near = Vec::new();
            grid.for_each_near(*p, |j| near.push(j));
            for (j, q) in points.iter().enumerate() {
                if (p[0] - q[0]).hypot(p[1] - q[1]) < cell_m {
                    assert!(
                        near.contains(&j),
                        "{j} is {cell_m} m from {i} and not listed"
                    );
                }
            }
        }
    }

    #[test]
    fn two_walkers_running_into_each_other_end_touching_and_at_rest_along_the_line() {
        // Closing at 2 m/s, 1 mm apart: after a step they overlap by 19 mm before the pass.
        let mut bodies = [walker(-0.2505, 0.0, 1.0), walker(0.2505, 0.0, -1.0)];
        let mut grid = PointGrid::default();
        step(
            &mut bodies,
            &[[0.0; 2]; 2],
            &[],
            &Surfaces::default(),
            0.01,
            &mut grid,
        );
        let gap = bodies[1].pos[0] - bodies[0].pos[0] - 0.5;
        assert!(gap.abs() < 1e-12, "gap {gap}");
        // Equal masses, inelastic: both stop along the line; the momentum (zero) is kept.
        assert!(bodies[0].vel_mps[0].abs() < 1e-12 && bodies[1].vel_mps[0].abs() < 1e-12);
    }

    #[test]
    fn a_walker_pushed_into_a_wall_stays_out_of_it() {
        // A wall along y = 0; a walker pushed at it with 20 m/s^2 (far beyond any social
        // force) for 10 s.
        let arena = ArenaSpec {
            walls: vec![WallSpec {
                from: [-5.0, 0.0],
                to: [5.0, 0.0],
                thickness_m: 0.0,
            }],
            ..ArenaSpec::default()
        };
        let surfaces = Surfaces::from_arena(&arena);
        let mut bodies = [FreeBody {
            pos: [0.0, 1.0],
            vel_mps: [0.3, 0.0],
            radius_m: 0.25,
        }];
        let mut grid = PointGrid::default();
        for _ in 0..1000 {
            step(
                &mut bodies,
                &[[0.0, -20.0]],
                &[],
                &surfaces,
                0.01,
                &mut grid,
            );
            // One step's push (20 m/s^2 dt^2 = 2 mm) is all it can be in before the pass.
            assert!(bodies[0].pos[1] >= 0.25 - 1e-12, "{:?}", bodies[0]);
        }
        // Frictionless: it slides along at its speed, and rests against the wall.
        assert!((bodies[0].vel_mps[0] - 0.3).abs() < 1e-12);
        assert!((bodies[0].pos[1] - 0.25).abs() < 1e-9);
    }

    #[test]
    fn a_walker_crushed_against_a_box_by_a_body_that_does_not_yield_stays_out_of_the_box() {
        // The soak's failure: a person with a Rapier body walks into a free walker resting on
        // a box's face. The walker yields to it entirely, so the pair pass alone would shove
        // its centre past the face; the wall pass must still put it back outside, never
        // further in (as an outline's unsigned distance did), and a check must see the depth.
        let arena = ArenaSpec {
            boxes: vec![crate::world::BoxSpec {
                center: [0.0, 0.0],
                half_extents_m: [1.0, 0.4],
                angle_rad: 0.0,
            }],
            ..ArenaSpec::default()
        };
        let surfaces = Surfaces::from_arena(&arena);
        let mut bodies = [FreeBody {
            pos: [0.0, 0.65],
            vel_mps: [0.0, 0.0],
            radius_m: 0.25,
        }];
        let mut grid = PointGrid::default();
        for k in 0..60 {
            // Down through where the walker stands, 1 cm a step.
            let fixed = [FixedDisc {
                pos: [0.0, 1.2 - 0.01 * k as f64],
                vel_mps: [0.0, -1.0],
                radius_m: 0.25,
                // A scripted person: kinematic, so nothing the walker does moves it back.
                yields: false,
            }];
            step(&mut bodies, &[[0.0; 2]], &fixed, &surfaces, 0.01, &mut grid);
            let depth = surfaces.depth(bodies[0].pos, 0.25);
            assert!(depth <= 1e-6, "step {k}: {:?} is {depth} m in", bodies[0]);
        }
    }

    #[test]
    fn a_disc_that_does_not_yield_takes_the_whole_push() {
        let mut bodies = [walker(0.0, 0.0, 1.0)];
        let fixed = [FixedDisc {
            pos: [0.49, 0.0],
            vel_mps: [0.0, 0.0],
            radius_m: 0.25,
            yields: false,
        }];
        let mut grid = PointGrid::default();
        step(
            &mut bodies,
            &[[0.0; 2]],
            &fixed,
            &Surfaces::default(),
            0.01,
            &mut grid,
        );
        assert!(
            (bodies[0].pos[0] - (0.49 - 0.5)).abs() < 1e-12,
            "{:?}",
            bodies[0]
        );
        assert!(bodies[0].vel_mps[0].abs() < 1e-12);
    }

    #[test]
    fn a_body_that_yields_pressing_a_walker_into_a_wall_is_pushed_back_out_of_it() {
        // A wall along y = 0, a free walker resting on it, a Rapier-bodied walker 1 cm into it
        // from above.
        let arena = ArenaSpec {
            walls: vec![WallSpec {
                from: [-5.0, 0.0],
                to: [5.0, 0.0],
                thickness_m: 0.0,
            }],
            ..ArenaSpec::default()
        };
        let surfaces = Surfaces::from_arena(&arena);
        let mut bodies = [FreeBody {
            pos: [0.0, 0.25],
            vel_mps: [0.0, 0.0],
            radius_m: 0.25,
        }];
        let fixed = [FixedDisc {
            pos: [0.0, 0.74],
            vel_mps: [0.0, -0.5],
            radius_m: 0.25,
            yields: true,
        }];
        let mut grid = PointGrid::default();
        let r = step(&mut bodies, &[[0.0; 2]], &fixed, &surfaces, 0.01, &mut grid);
        // The walker cannot leave the wall, so the body gives up the whole overlap.
        assert!((bodies[0].pos[1] - 0.25).abs() < 1e-12, "{:?}", bodies[0]);
        assert!((r[0].pos[1] - 0.75).abs() < 1e-12, "{:?}", r[0]);
        // ... and stops against it: the walker, on the wall, does not give way.
        assert!(r[0].vel_mps[1].abs() < 1e-12, "{:?}", r[0]);
        // A disc that does not yield is left where it is.
        let kinematic = [FixedDisc {
            yields: false,
            ..fixed[0]
        }];
        let r = step(
            &mut bodies,
            &[[0.0; 2]],
            &kinematic,
            &surfaces,
            0.01,
            &mut grid,
        );
        assert_eq!(r[0].pos, kinematic[0].pos);
        assert_eq!(r[0].vel_mps, kinematic[0].vel_mps);
    }
}
