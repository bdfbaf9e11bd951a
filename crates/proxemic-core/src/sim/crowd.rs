//! The social force model for crowd members: Helbing and Molnár (1995), "Social force model
//! for pedestrian dynamics", Phys. Rev. E 51, 4282, in its elliptical specification.
//! Relaxation towards a desired velocity, repulsion from other people (the elliptical potential,
//! weighted down outside a field of view), from walls and obstacles (nearest point) and from the
//! robot. Near a robot the forces act on Rapier bodies, so contacts there stay physical;
//! farther away the crowd's own step (`sim::free_walk`) integrates them and resolves
//! contacts by projection; nobody passes through a wall either way. docs/worlds.md ("The crowd")
//! lists each form choice and its source.
//!
//! No interaction the model defines is cut off: each potential is followed out to
//! [`CUTOFF_RANGES`] of its range (`b = 8 sigma` for people, `d = 8 R` for walls), where the
//! exponential is below 1e-3 of its contact value, and tapered smoothly to zero over the last
//! range so the force has no jump. Neighbours come from a uniform grid rebuilt every step
//! (O(N)) in which each person is registered in every cell that the region of their potential
//! (an ellipse stretched along their velocity) covers, so one cell holds everyone who can push
//! a person standing in it; iteration is in a fixed order (people ranked by the cell they
//! stand in, ties in agent order), so results do not depend on any hash order. The pair loop
//! runs in vector lanes with its own `exp` ([`exp_neg`]), bit for bit the scalar arithmetic.

use super::surfaces::Surfaces;
use crate::world::{Region, SocialForceSpec, WallLaw};

/// Euclidean length without libm's overflow-safe `hypot`, which costs several times more and
/// guards against magnitudes (1e150) no scene has.
#[inline]
pub(crate) fn len(x: f64, y: f64) -> f64 {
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

/// Where a crowd member walks now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Target {
    /// The point, world frame, m.
    pub point: [f64; 2],
    /// A preferred speed overriding the walker's own, m/s.
    pub speed_mps: Option<f64>,
    /// Whether they mean to stop there (a final point, or one they wait at): they slow down to
    /// arrive ([`desired_velocity`]) instead of walking through it at their speed.
    pub arrive: bool,
}

impl Goal {
    /// Where to walk now; `None` to stand (a route with no point).
    pub fn target(&self, now_s: f64) -> Option<Target> {
        match self {
            Goal::Waypoints {
                points,
                next,
                wait_until_s,
            } => {
                if now_s < *wait_until_s || *next >= points.len() {
                    // Waiting at the point last reached, or done: stay on it.
                    let (p, v, _) = points.get(next.checked_sub(1)?)?;
                    return Some(Target {
                        point: *p,
                        speed_mps: *v,
                        arrive: true,
                    });
                }
                let (p, v, pause_s) = points[*next];
                Some(Target {
                    point: p,
                    speed_mps: v,
                    arrive: pause_s > 0.0 || *next + 1 == points.len(),
                })
            }
            // Random goals are redrawn on reaching one and exits are walked through: no stop.
            Goal::Random { point, .. } | Goal::Leave { point, .. } => Some(Target {
                point: *point,
                speed_mps: None,
                arrive: false,
            }),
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
    /// Where to walk now; `None` to stand.
    pub fn target(&self, now_s: f64) -> Option<Target> {
        match self.via.first() {
            Some(p) => Some(Target {
                point: *p,
                speed_mps: None,
                arrive: false,
            }),
            None => self.goal.target(now_s),
        }
    }
}

/// The desired velocity of a walker at `here` heading for `target` at `speed_mps`: towards it
/// at that speed, or, when they mean to stop there, at `min(speed, d / (4 tau))` for a
/// distance `d` to go (Reynolds 1999, "Steering behaviors for autonomous characters": the
/// arrival behaviour, speed proportional to distance within a slowing radius). The slowing
/// radius `4 tau speed` makes the relaxation `dv/dt = (v0 - v)/tau` critically damped there
/// (`tau x'' + x' + x / (4 tau) = 0`): entering it at their speed, a walker closes on the point
/// as `x(t) = (4 tau v + v t) exp(-t / (2 tau))` and never passes it. (Without it they walked
/// at full speed to within the goal tolerance and relaxed to rest 0.17 m past the point.)
pub fn desired_velocity(here: [f64; 2], target: &Target, speed_mps: f64, tau_s: f64) -> [f64; 2] {
    let (dx, dy) = (target.point[0] - here[0], target.point[1] - here[1]);
    let dist = len(dx, dy);
    if dist < 1e-9 {
        return [0.0, 0.0];
    }
    let speed = if target.arrive {
        speed_mps.min(dist / (4.0 * tau_s))
    } else {
        speed_mps
    };
    [speed * dx / dist, speed * dy / dist]
}

/// How far each potential is followed, in units of its range (sigma for people, R for walls):
/// out to `b = 8 sigma` (2.4 m with sigma = 0.3 m) and `d = 8 R` (1.6 m with R = 0.2 m). The
/// exponential `exp(-x)` has fallen below 1e-3 of its contact value (`x = 0`) from
/// [`TAPER_FROM_RANGES`] = 7 on (`e^-7 = 9.1e-4`; at the default parameters
/// `V0/sigma e^-7 = 6.4e-3 m/s^2` from a person at rest, 3 mm/s of velocity over the
/// relaxation time, and `U0/R e^-7 = 4.6e-2 m/s^2` from a wall, against the 2.7 m/s^2 a
/// walker uses to reach their own speed).
/// Between 7 and 8 ranges the force is tapered smoothly to zero, so it has no jump anywhere.
pub const CUTOFF_RANGES: f64 = 8.0;

/// Where the taper of [`CUTOFF_RANGES`] begins, in ranges: below it the model is exact.
pub const TAPER_FROM_RANGES: f64 = 7.0;

/// The taper's weight at `x` ranges: 1 up to [`TAPER_FROM_RANGES`], a smoothstep down to 0 at
/// [`CUTOFF_RANGES`], 0 beyond; continuous with its first derivative (at most 1.5 in size).
/// Tapering the force `-V'(b) grad b` by a weight of `b` keeps it the gradient of a potential.
#[inline]
pub fn taper(x: f64) -> f64 {
    let t = (x - TAPER_FROM_RANGES) / (CUTOFF_RANGES - TAPER_FROM_RANGES);
    if t <= 0.0 {
        1.0
    } else if t >= 1.0 {
        0.0
    } else {
        1.0 - t * t * (3.0 - 2.0 * t)
    }
}

/// An axis-aligned box `[x_min, y_min, x_max, y_max]`, m.
pub type Extent = [f64; 4];

/// The box round everywhere `b`'s elliptical potential reaches (`b <= 8 sigma`): the ellipse
/// with foci `x_b` and `x_b + s` (`s = v_b dt`) and semi-minor axis `8 sigma`, whose semi-major
/// axis is `sqrt((8 sigma)^2 + |s|^2 / 4)`; its box's half-widths are
/// `sqrt((8 sigma)^2 + s_x^2 / 4)` and `sqrt((8 sigma)^2 + s_y^2 / 4)` round the centre
/// `x_b + s / 2`.
pub fn reach(b: &AgentState, range_m: f64, step_s: f64) -> Extent {
    let minor = CUTOFF_RANGES * range_m;
    let s = [b.vel[0] * step_s, b.vel[1] * step_s];
    let c = [b.pos[0] + 0.5 * s[0], b.pos[1] + 0.5 * s[1]];
    let hx = (minor * minor + 0.25 * s[0] * s[0]).sqrt();
    let hy = (minor * minor + 0.25 * s[1] * s[1]).sqrt();
    [c[0] - hx, c[1] - hy, c[0] + hx, c[1] + hy]
}

/// The cells of a uniform grid over a box: their size, the box's lower corner and how many
/// there are each way. Shared by the crowd's grids.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Cells {
    inv_cell_per_m: f64,
    origin: [f64; 2],
    /// Cells along x and along y.
    pub(crate) nx: usize,
    pub(crate) ny: usize,
}

impl Cells {
    /// Cells of `cell_m` from `lo` to `hi` (a box of no size where `lo` is past `hi`). The
    /// count is capped so a far-flung agent cannot blow up memory; points beyond are clamped
    /// into the border cells, queries alike, so they are still found.
    pub(crate) fn covering(mut lo: [f64; 2], mut hi: [f64; 2], cell_m: f64) -> Cells {
        if lo[0] > hi[0] || lo[1] > hi[1] {
            lo = [0.0; 2];
            hi = [0.0; 2];
        }
        let span = |k: usize| ((hi[k] - lo[k]) / cell_m).floor().min(4095.0) as usize + 1;
        Cells {
            inv_cell_per_m: 1.0 / cell_m,
            origin: lo,
            nx: span(0),
            ny: span(1),
        }
    }

    /// How many cells there are.
    pub(crate) fn count(&self) -> usize {
        self.nx * self.ny
    }

    /// The column and row of the cell holding `p` (clamped into the grid).
    #[inline]
    pub(crate) fn cell_xy(&self, p: [f64; 2]) -> (usize, usize) {
        // A multiply and a saturating cast (negatives and NaN to 0) instead of a division and
        // libm's `floor`: the map is monotonic, so a box's cells still hold every point in it.
        let ix = (((p[0] - self.origin[0]) * self.inv_cell_per_m) as usize).min(self.nx - 1);
        let iy = (((p[1] - self.origin[1]) * self.inv_cell_per_m) as usize).min(self.ny - 1);
        (ix, iy)
    }

    /// The index of the cell holding `p`, row by row.
    #[inline]
    pub(crate) fn cell_of(&self, p: [f64; 2]) -> usize {
        let (ix, iy) = self.cell_xy(p);
        iy * self.nx + ix
    }
}

/// A uniform grid of boxes, rebuilt every step: each item is registered in every cell its box
/// touches, so the one cell holding a point lists every item whose box may contain it.
/// Neighbour queries visit one cell instead of scanning all N.
#[derive(Debug, Clone, Default)]
pub struct Grid {
    cells: Cells,
    /// Start of each cell's run in `order`; `starts[c + 1]` ends it.
    starts: Vec<u32>,
    order: Vec<u32>,
    /// Each item's cell range `[x0, y0, x1, y1]` (inclusive), kept between the two passes.
    spans: Vec<[u32; 4]>,
    /// After [`Grid::rebuild_reach`], what each person's push needs, with the disc of their
    /// reach, in rank order: people sorted by the cell they stand in, so that the sources a
    /// cell lists lie close together in memory.
    sources: Vec<Source>,
    /// After [`Grid::rebuild_reach`], the person of each rank (the grid's items are ranks).
    ids: Vec<u32>,
    /// After [`Grid::rebuild_reach`], each person's rank.
    ranks: Vec<u32>,
    /// Buffers reused from step to step: a query's candidates and the sorts' keys.
    candidates: Candidates,
    sort_keys: Vec<u64>,
    sort_counts: Vec<u32>,
    visit: Vec<u32>,
}

impl Grid {
    /// Rebuilds the grid for `boxes` with cells of `cell_m`.
    pub fn rebuild(&mut self, boxes: &[Extent], cell_m: f64) {
        self.sources.clear();
        self.ids.clear();
        self.ranks.clear();
        self.frame(boxes, cell_m);
        self.register(boxes);
    }

    /// Lays the cells over everything in `boxes`.
    fn frame(&mut self, boxes: &[Extent], cell_m: f64) {
        let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
        for b in boxes {
            for k in 0..2 {
                lo[k] = lo[k].min(b[k]);
                hi[k] = hi[k].max(b[k + 2]);
            }
        }
        // A clamped box still covers its clamped cells, so queries (clamped alike) find it.
        self.cells = Cells::covering(lo, hi, cell_m);
    }

    /// Registers each of `boxes` (items `0..`) in every cell it touches.
    fn register(&mut self, boxes: &[Extent]) {
        let cells = self.cells.count();
        let nx = self.cells.nx;
        self.starts.clear();
        self.starts.resize(cells + 1, 0);
        self.spans.clear();
        for b in boxes {
            let (x0, y0) = self.cells.cell_xy([b[0], b[1]]);
            let (x1, y1) = self.cells.cell_xy([b[2], b[3]]);
            self.spans
                .push([x0 as u32, y0 as u32, x1 as u32, y1 as u32]);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    self.starts[y * nx + x + 1] += 1;
                }
            }
        }
        for c in 0..cells {
            self.starts[c + 1] += self.starts[c];
        }
        self.order.clear();
        self.order.resize(self.starts[cells] as usize, 0);
        let mut fill = self.starts.clone();
        for (i, sp) in self.spans.iter().enumerate() {
            for y in sp[1] as usize..=sp[3] as usize {
                for x in sp[0] as usize..=sp[2] as usize {
                    let c = y * nx + x;
                    self.order[fill[c] as usize] = i as u32;
                    fill[c] += 1;
                }
            }
        }
    }

    /// Rebuilds the grid for everyone in `agents`, each registered where their elliptical
    /// potential reaches ([`reach`]), with cells of 4 sigma: a still person covers 5 x 5
    /// cells, and a query's candidates are those whose box comes within a cell of it.
    /// People are ranked by the cell they stand in (ties in agent order), and the grid holds
    /// ranks: a cell's list, in rank order, then reads memory close together.
    pub fn rebuild_reach(&mut self, agents: &[AgentState], params: &SocialForceSpec) {
        let boxes: Vec<Extent> = agents
            .iter()
            .map(|a| reach(a, params.person_range_m, params.step_time_s))
            .collect();
        self.frame(&boxes, Self::reach_cell_m(params));
        let mut ids = std::mem::take(&mut self.ids);
        self.cell_order(agents.iter().map(|a| a.pos), &mut ids);
        let ranked: Vec<Extent> = ids.iter().map(|&i| boxes[i as usize]).collect();
        self.register(&ranked);
        let minor = CUTOFF_RANGES * params.person_range_m;
        self.sources.clear();
        self.sources.extend(
            ids.iter()
                .map(|&i| Source::of(&agents[i as usize], params.step_time_s, minor)),
        );
        self.ranks.clear();
        self.ranks.resize(agents.len(), 0);
        for (rank, &i) in ids.iter().enumerate() {
            self.ranks[i as usize] = rank as u32;
        }
        self.ids = ids;
    }

    /// After [`Grid::rebuild_reach`]: calls `f(j)` for every person `j` whose potential may
    /// reach `p` (a superset of those with `b <= 8 sigma` there), in a fixed order (by rank).
    pub fn for_each_reaching(&self, p: [f64; 2], mut f: impl FnMut(usize)) {
        for &rank in self.cell_list(p) {
            if self.sources[rank as usize].reaches(p) {
                f(self.ids[rank as usize] as usize);
            }
        }
    }

    /// The indices of `points` sorted by the cell holding each, ties in index order, so that
    /// queries made in this order read each cell's list while it is in cache. A counting sort
    /// where there are enough points for the cells, else a sort of (cell, index) keys: the
    /// same order either way, so the choice changes no result.
    fn cell_order(
        &mut self,
        points: impl ExactSizeIterator<Item = [f64; 2]>,
        order: &mut Vec<u32>,
    ) {
        let n = points.len();
        let count = self.cells.count();
        order.clear();
        if count == 0 {
            order.extend(0..n as u32);
            return;
        }
        let keys = &mut self.sort_keys;
        keys.clear();
        if n * 8 < count {
            keys.extend(
                points
                    .enumerate()
                    .map(|(k, p)| ((self.cells.cell_of(p) as u64) << 32) | k as u64),
            );
            keys.sort_unstable();
            order.extend(keys.iter().map(|&key| key as u32));
            return;
        }
        keys.extend(points.map(|p| self.cells.cell_of(p) as u64));
        let starts = &mut self.sort_counts;
        starts.clear();
        starts.resize(count + 1, 0);
        for &c in keys.iter() {
            starts[c as usize + 1] += 1;
        }
        for c in 1..starts.len() {
            starts[c] += starts[c - 1];
        }
        order.resize(n, 0);
        for (k, &c) in keys.iter().enumerate() {
            order[starts[c as usize] as usize] = k as u32;
            starts[c as usize] += 1;
        }
    }

    /// The cell size [`Grid::rebuild_reach`] uses.
    pub fn reach_cell_m(params: &SocialForceSpec) -> f64 {
        0.5 * CUTOFF_RANGES * params.person_range_m
    }

    /// Calls `f(j)` for every item registered in the cell holding `p` (a superset of those
    /// whose box contains `p`), in a fixed order.
    pub fn for_each_at(&self, p: [f64; 2], mut f: impl FnMut(usize)) {
        for &j in self.cell_list(p) {
            f(j as usize);
        }
    }

    /// The items registered in the cell holding `p`, in item order.
    #[inline]
    fn cell_list(&self, p: [f64; 2]) -> &[u32] {
        if self.order.is_empty() {
            return &[];
        }
        let c = self.cells.cell_of(p);
        &self.order[self.starts[c] as usize..self.starts[c + 1] as usize]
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

/// The semi-minor axis `b` of Helbing and Molnar's ellipse through `a`'s position with foci at
/// `b`'s position and one step `s = v_b dt` ahead of it (their eq. 4):
/// `2b = sqrt((|r| + |r - s|)^2 - |s|^2)`, `r = x_a - x_b`.
pub fn ellipse_b(a: &AgentState, b: &AgentState, step_s: f64) -> f64 {
    let r = [a.pos[0] - b.pos[0], a.pos[1] - b.pos[1]];
    let s = [b.vel[0] * step_s, b.vel[1] * step_s];
    let rs = [r[0] - s[0], r[1] - s[1]];
    let (rn, rsn, sn) = (len(r[0], r[1]), len(rs[0], rs[1]), len(s[0], s[1]));
    0.5 * ((rn + rsn).powi(2) - sn * sn).max(0.0).sqrt()
}

/// What a person's push on others needs of them, computed once per step rather than once per
/// pair: their position, the step `s = v_b dt` with its length, and the disc round their
/// ellipse's centre with its semi-major axis (a cheap test, no square root, that rejects most
/// candidates a cell lists before the exact one). One cache line each.
#[derive(Debug, Clone, Copy, Default)]
#[repr(align(64))]
struct Source {
    pos: [f64; 2],
    s: [f64; 2],
    sn: f64,
    /// The disc: centre `x_b + s / 2` and squared radius.
    centre: [f64; 2],
    reach2: f64,
}

impl Source {
    /// `b` as a source, with the disc of a reach out to `minor_m` (`8 sigma`).
    #[inline]
    fn of(b: &AgentState, step_s: f64, minor_m: f64) -> Source {
        let s = [b.vel[0] * step_s, b.vel[1] * step_s];
        Source {
            pos: b.pos,
            s,
            sn: len(s[0], s[1]),
            centre: [b.pos[0] + 0.5 * s[0], b.pos[1] + 0.5 * s[1]],
            reach2: minor_m * minor_m + 0.25 * (s[0] * s[0] + s[1] * s[1]),
        }
    }

    /// Whether `p` lies in the disc round this source's reach (a superset of its ellipse).
    #[inline]
    fn reaches(&self, p: [f64; 2]) -> bool {
        let (dx, dy) = (p[0] - self.centre[0], p[1] - self.centre[1]);
        dx * dx + dy * dy <= self.reach2
    }

    /// The repulsion of [`person_repulsion`] on someone at `a_pos`, and `r = a_pos - pos`
    /// with its length (for the field-of-view weight); exactly zero beyond its reach or where
    /// `a` stands on `pos`. Written without branches (each test a select), so that a loop of it
    /// over a cell's candidates vectorises and gives, lane by lane, the scalar's bits.
    #[inline(always)]
    fn push_on(&self, a_pos: [f64; 2], k: &PairConstants) -> ([f64; 2], [f64; 2], f64) {
        let r = [a_pos[0] - self.pos[0], a_pos[1] - self.pos[1]];
        let rs = [r[0] - self.s[0], r[1] - self.s[1]];
        let (rn, rsn, sn) = (len(r[0], r[1]), len(rs[0], rs[1]), self.sn);
        let sum = rn + rsn;
        // `(2b)^2`, tested against the cut-off's before the square root.
        let inner = (sum * sum - sn * sn).max(0.0);
        let live = rn >= 1e-9 && inner < k.cutoff_inner_m2;
        let bb = (0.5 * inner.sqrt()).max(1e-6);
        let x = bb * k.inv_range_per_m;
        let mag = k.strength_over_range * exp_neg(x) * taper(x) * sum / (4.0 * bb);
        let (inv_rn, inv_rsn) = (1.0 / rn.max(1e-9), 1.0 / rsn.max(1e-9));
        let f = [
            mag * (r[0] * inv_rn + rs[0] * inv_rsn),
            mag * (r[1] * inv_rn + rs[1] * inv_rsn),
        ];
        (if live { f } else { [0.0, 0.0] }, r, rn)
    }
}

/// `e^-x` for `x >= 0` (clamped to 700, where it is below 1e-304), within 1 ulp of libm's
/// `exp`. It uses only IEEE adds and multiplies and integer bit operations (no table, no
/// call): a loop of it vectorises, and every lane rounds exactly as the scalar does, so
/// results do not depend on the vector width. Cody and Waite's reduction `x = k ln 2 + r`,
/// `|r| <= ln 2 / 2`, then Taylor's series to degree 13 (truncation below 5e-18).
#[inline(always)]
pub fn exp_neg(x: f64) -> f64 {
    // fdlibm's split of ln 2 (by its bits): `k * LN2_HI` is exact for |k| < 2^11.
    const LN2_HI: f64 = f64::from_bits(0x3fe6_2e42_fee0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3dea_39ef_3579_3c76);
    // 1.5 * 2^52: adding it rounds to an integer held in the low bits.
    const ROUND: f64 = 6_755_399_441_055_744.0;
    let y = -x.clamp(0.0, 700.0);
    let t = y * std::f64::consts::LOG2_E + ROUND;
    let k = t - ROUND;
    let r = (y - k * LN2_HI) - k * LN2_LO;
    let mut p = 1.0 / 6_227_020_800.0;
    for inv_fact in [
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ] {
        p = p * r + inv_fact;
    }
    // `k` in two's complement, from the low bits of `t`; `2^k` built from its exponent.
    let k_bits = t.to_bits().wrapping_sub(ROUND.to_bits());
    p * f64::from_bits(k_bits.wrapping_add(1023) << 52)
}

/// What every pair's repulsion shares, computed once: `V0 / sigma`, `1 / sigma` and the
/// square of `2b` at the cut-off (`2 x 8 sigma`).
#[derive(Debug, Clone, Copy)]
struct PairConstants {
    strength_over_range: f64,
    inv_range_per_m: f64,
    cutoff_inner_m2: f64,
}

impl PairConstants {
    fn new(strength_m2ps2: f64, range_m: f64) -> PairConstants {
        PairConstants {
            strength_over_range: strength_m2ps2 / range_m,
            inv_range_per_m: 1.0 / range_m,
            cutoff_inner_m2: (2.0 * CUTOFF_RANGES * range_m).powi(2),
        }
    }
}

/// The repulsive acceleration of Helbing and Molnar's elliptical potential on `a` from `b`:
/// `V(b) = V0 exp(-b/sigma)` with `2b = sqrt((|r| + |r - s|)^2 - |s|^2)`, `r = x_a - x_b`,
/// `s = v_b dt` (see [`ellipse_b`]). Returns `-grad V`, m/s^2, tapered to zero between 7 and
/// 8 sigma of `b` ([`taper`]) and exactly zero beyond.
pub fn person_repulsion(
    a: &AgentState,
    b: &AgentState,
    strength_m2ps2: f64,
    range_m: f64,
    step_s: f64,
) -> [f64; 2] {
    Source::of(b, step_s, CUTOFF_RANGES * range_m)
        .push_on(a.pos, &PairConstants::new(strength_m2ps2, range_m))
        .0
}

/// The repulsive acceleration `U0/R exp(-d/R)` of a wall or obstacle at distance `d`, tapered
/// to zero between 7 and 8 R ([`taper`]), m/s^2.
#[inline]
pub fn wall_repulsion(d_m: f64, strength_m2ps2: f64, range_m: f64) -> f64 {
    let x = d_m / range_m;
    strength_m2ps2 / range_m * (-x).exp() * taper(x)
}

/// How far from a walker's centre the model's wall law reaches, m: 8 ranges
/// ([`CUTOFF_RANGES`]) from the centre (HM1995) or from the body's surface (body surface).
pub fn wall_reach_m(params: &SocialForceSpec, radius_m: f64) -> f64 {
    match params.wall_law {
        WallLaw::Hm1995 => CUTOFF_RANGES * params.wall_range_m,
        WallLaw::BodySurface => radius_m + CUTOFF_RANGES * params.body_wall_range_m,
    }
}

/// The push of a wall, box or obstacle whose nearest point is `d_m` from the centre of a
/// walker of radius `radius_m`, by the model's wall law, m/s^2. Inside a solid, or (body
/// surface) with the body pressed into it, the push stays at its contact value: the contacts
/// put the walker back out, and a push growing without bound there would only make the
/// contact resolution fight it.
#[inline]
pub fn wall_push_mps2(params: &SocialForceSpec, d_m: f64, radius_m: f64) -> f64 {
    match params.wall_law {
        WallLaw::Hm1995 => wall_repulsion(
            d_m.max(0.0),
            params.wall_strength_m2ps2,
            params.wall_range_m,
        ),
        WallLaw::BodySurface => {
            let x = (d_m - radius_m).max(0.0) / params.body_wall_range_m;
            params.body_wall_strength_mps2 * (-x).exp() * taper(x)
        }
    }
}

/// The door rule: the preferred speed above which a lone walker of radius `radius_m`, walking
/// on a door's centre line, passes a door `width_m` wide in a wall, m/s. Ahead of the door
/// (and ahead of a thick wall's face alike) each jamb's nearest point is its corner, so the
/// two jambs push back with `2 f(rho) x / rho` at `x` before the door plane, `rho` the
/// distance to each corner; within a thick wall's passage the pushes are sideways and cancel.
/// A walker standing where that push is largest is held there if its driving term at rest,
/// `v0 / tau`, is no larger, so this returns `tau` times the largest push (sampled every
/// 0.1 mm, well below the walls' ranges). Faster walkers pass; slower ones stop before the
/// door for good, unless their momentum carries them over (the rule holds a walker that
/// reaches the door slowly).
pub fn door_pass_speed_mps(params: &SocialForceSpec, width_m: f64, radius_m: f64) -> f64 {
    let h = 0.5 * width_m;
    let reach = wall_reach_m(params, radius_m);
    let mut most = 0.0f64;
    let samples = (reach / 1e-4).ceil() as usize;
    for k in 1..=samples {
        let x = k as f64 * 1e-4;
        let rho = len(x, h);
        if rho > reach {
            break;
        }
        most = most.max(2.0 * wall_push_mps2(params, rho, radius_m) * x / rho);
    }
    params.relaxation_time_s * most
}

/// Two standard normal numbers for the fluctuation term of walker `who` at step `step` of a
/// run seeded `seed`: a hash of the three (SplitMix64, Steele, Lea and Flood 2014) gives two
/// uniforms, Box-Muller two normals. Drawn from the key rather than from a generator that
/// walks on, so that it holds no state (nothing to checkpoint) and a walker's noise does not
/// depend on who else is in the scene or in which order they are stepped.
pub fn fluctuation(seed: u64, who: u64, step: u64) -> [f64; 2] {
    fn mix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    let h = mix(mix(mix(seed) ^ who) ^ step);
    // 53-bit uniforms, the first in (0, 1] so that its logarithm is finite.
    let unit = |x: u64| (x >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
    let (u1, u2) = (1.0 - unit(h), unit(mix(h)));
    let r = (-2.0 * u1.ln()).sqrt();
    let (s, c) = (2.0 * std::f64::consts::PI * u2).sin_cos();
    [r * c, r * s]
}

/// The person a query asks for: where they stand and look, the pair constants of the pushes
/// on them, and the field of view's weights.
#[derive(Debug, Clone, Copy)]
struct Asker<'a> {
    pos: [f64; 2],
    heading: [f64; 2],
    k: &'a PairConstants,
    cos_fov: f64,
    out_of_view: f64,
}

impl Asker<'_> {
    /// The push of `b` on the asker, weighted by the field of view: in full where `b` lies
    /// within the half-angle round the asker's heading, by `out_of_view` elsewhere.
    #[inline(always)]
    fn push_from(&self, b: &Source) -> [f64; 2] {
        let (f, r, rn) = b.push_on(self.pos, self.k);
        // `-r` points from the asker to b and has length `rn` (negation is exact).
        let in_view = self.heading[0] * -r[0] + self.heading[1] * -r[1] >= rn * self.cos_fov;
        let w = if in_view { 1.0 } else { self.out_of_view };
        [w * f[0], w * f[1]]
    }
}

/// One query's candidates as a structure of arrays, so that the pair loop over them
/// vectorises; reused from query to query.
#[derive(Debug, Clone, Default)]
struct Candidates {
    pos_x: Vec<f64>,
    pos_y: Vec<f64>,
    s_x: Vec<f64>,
    s_y: Vec<f64>,
    sn: Vec<f64>,
    f_x: Vec<f64>,
    f_y: Vec<f64>,
}

impl Candidates {
    /// Grows every array to hold at least `len` candidates.
    fn fit(&mut self, len: usize) {
        if self.pos_x.len() < len {
            for v in [
                &mut self.pos_x,
                &mut self.pos_y,
                &mut self.s_x,
                &mut self.s_y,
                &mut self.sn,
                &mut self.f_x,
                &mut self.f_y,
            ] {
                v.resize(len, 0.0);
            }
        }
    }

    /// Copies in the sources whose reach disc holds `p` from the cell holding it, in rank
    /// order, leaving out person `skip` (the one asking); returns how many. Branch-free: every
    /// candidate is written and the count moves on only for those kept, as about half of a
    /// cell's list is rejected in no order a predictor could learn.
    #[inline]
    fn gather(&mut self, grid: &Grid, p: [f64; 2], skip: usize) -> usize {
        let list = grid.cell_list(p);
        let skip = grid.ranks[skip];
        self.fit(list.len());
        let len = list.len();
        let (px, py, sx, sy, sn) = (
            &mut self.pos_x[..len],
            &mut self.pos_y[..len],
            &mut self.s_x[..len],
            &mut self.s_y[..len],
            &mut self.sn[..len],
        );
        let sources = &grid.sources[..];
        let mut n = 0;
        for &j in list {
            let d = &sources[j as usize];
            let keep = d.reaches(p) & (j != skip);
            // `n` never passes the candidates seen so far, so it stays within the list.
            px[n] = d.pos[0];
            py[n] = d.pos[1];
            sx[n] = d.s[0];
            sy[n] = d.s[1];
            sn[n] = d.sn;
            n += keep as usize;
        }
        n
    }

    /// The pushes of the first `n` candidates on `q` ([`Asker::push_from`]), into
    /// `f_x` and `f_y`. Four lanes at a time where the CPU has AVX2, two (SSE2) elsewhere:
    /// each lane does the same IEEE operations in the same order (Rust never fuses a multiply
    /// and an add on its own), so the bits do not depend on which.
    #[inline]
    fn weighted_pushes(&mut self, n: usize, q: &Asker) {
        #[cfg(target_arch = "x86_64")]
        if std::arch::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2, checked on the line above.
            unsafe { self.weighted_pushes_avx2(n, q) };
            return;
        }
        self.weighted_pushes_lanes(n, q);
    }

    /// [`Candidates::weighted_pushes`] compiled for AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn weighted_pushes_avx2(&mut self, n: usize, q: &Asker) {
        self.weighted_pushes_lanes(n, q);
    }

    /// The loop of [`Candidates::weighted_pushes`], inlined into each caller so that it is
    /// compiled for the caller's instruction set.
    #[inline(always)]
    fn weighted_pushes_lanes(&mut self, n: usize, q: &Asker) {
        let (px, py, sx, sy, sn) = (
            &self.pos_x[..n],
            &self.pos_y[..n],
            &self.s_x[..n],
            &self.s_y[..n],
            &self.sn[..n],
        );
        let (fx, fy) = (&mut self.f_x[..n], &mut self.f_y[..n]);
        for l in 0..n {
            let b = Source {
                pos: [px[l], py[l]],
                s: [sx[l], sy[l]],
                sn: sn[l],
                ..Source::default()
            };
            [fx[l], fy[l]] = q.push_from(&b);
        }
    }
}

/// Accelerations of the crowd members `members` (indices into `agents`) for one step.
/// `agents` holds everyone (scripted people too, as obstacles that move), `radii_m` their body
/// radii (for the wall law that measures from the body's surface); `robots` are the robots as
/// agents (each checked, however far). `grid` must be built over `agents` with
/// [`Grid::rebuild_reach`]; its buffers are reused.
#[allow(clippy::too_many_arguments)]
pub fn accelerations(
    params: &SocialForceSpec,
    agents: &[AgentState],
    radii_m: &[f64],
    desired_vel: &[[f64; 2]],
    members: &[usize],
    grid: &mut Grid,
    surfaces: &Surfaces,
    robots: &[AgentState],
) -> Vec<[f64; 2]> {
    let cos_fov = params.fov_half_angle_rad.cos();
    let step_s = params.step_time_s;
    let minor = CUTOFF_RANGES * params.person_range_m;
    let robot_sources: Vec<Source> = robots
        .iter()
        .map(|b| Source::of(b, step_s, minor))
        .collect();
    let person_k = PairConstants::new(params.person_strength_m2ps2, params.person_range_m);
    let robot_k = PairConstants::new(params.robot_strength_m2ps2, params.person_range_m);
    let mut visit = std::mem::take(&mut grid.visit);
    grid.cell_order(members.iter().map(|&i| agents[i].pos), &mut visit);
    let mut candidates = std::mem::take(&mut grid.candidates);
    let mut out = vec![[0.0; 2]; members.len()];
    for &k in &visit {
        let (k, i, v0) = (k as usize, members[k as usize], &desired_vel[k as usize]);
        let a = &agents[i];
        let mut acc = [
            (v0[0] - a.vel[0]) / params.relaxation_time_s,
            (v0[1] - a.vel[1]) / params.relaxation_time_s,
        ];
        let asker = |k| Asker {
            pos: a.pos,
            heading: a.heading,
            k,
            cos_fov,
            out_of_view: params.out_of_view_weight,
        };
        let n = candidates.gather(grid, a.pos, i);
        candidates.weighted_pushes(n, &asker(&person_k));
        for (fx, fy) in candidates.f_x[..n].iter().zip(&candidates.f_y[..n]) {
            acc[0] += fx;
            acc[1] += fy;
        }
        let by_robot = asker(&robot_k);
        for robot in &robot_sources {
            let f = by_robot.push_from(robot);
            acc[0] += f[0];
            acc[1] += f[1];
        }
        let radius_m = radii_m[i];
        surfaces.for_each_near(a.pos, wall_reach_m(params, radius_m), |d, n| {
            let mag = wall_push_mps2(params, d, radius_m);
            acc[0] += mag * n[0];
            acc[1] += mag * n[1];
        });
        out[k] = acc;
    }
    grid.candidates = candidates;
    grid.visit = visit;
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::ArenaSpec;

    #[test]
    fn the_fluctuation_is_standard_normal_and_independent_per_walker_and_step() {
        // 40 000 draws (20 000 keys, two axes): the mean's standard error is 0.005 and the
        // variance's 0.007, so 5 of each bounds a chance failure below 1e-6.
        let n = 20_000u64;
        let (mut sum, mut sq, mut cross) = (0.0, 0.0, 0.0);
        for k in 0..n {
            let z = fluctuation(7, k % 100, k / 100);
            sum += z[0] + z[1];
            sq += z[0] * z[0] + z[1] * z[1];
            cross += z[0] * z[1];
        }
        let m = 2.0 * n as f64;
        assert!((sum / m).abs() < 5.0 * (1.0 / m).sqrt(), "mean {}", sum / m);
        assert!(
            (sq / m - 1.0).abs() < 5.0 * (2.0 / m).sqrt(),
            "variance {}",
            sq / m
        );
        assert!(
            (cross / n as f64).abs() < 5.0 / (n as f64).sqrt(),
            "axes correlate"
        );
        assert_eq!(fluctuation(7, 3, 9), fluctuation(7, 3, 9));
        assert_ne!(fluctuation(7, 3, 9), fluctuation(7, 4, 9));
        assert_ne!(fluctuation(7, 3, 9), fluctuation(7, 3, 10));
        assert_ne!(fluctuation(7, 3, 9), fluctuation(8, 3, 9));
    }

    #[test]
    fn the_body_surface_law_pushes_from_the_bodys_surface() {
        let p = SocialForceSpec {
            wall_law: WallLaw::BodySurface,
            ..SocialForceSpec::default()
        };
        let (a, b, r) = (p.body_wall_strength_mps2, p.body_wall_range_m, 0.25);
        // A/m at the surface, and inside it; then A/m exp(-(d - r)/B) out to the taper.
        assert_eq!(wall_push_mps2(&p, r, r), a);
        assert_eq!(wall_push_mps2(&p, 0.1, r), a);
        for d in [0.3, 0.4, 0.6, r + 6.9 * b] {
            let expect = a * (-(d - r) / b).exp();
            assert!(
                (wall_push_mps2(&p, d, r) - expect).abs() < 1e-12 * a,
                "at {d} m"
            );
        }
        assert_eq!(wall_push_mps2(&p, r + CUTOFF_RANGES * b, r), 0.0);
        assert_eq!(wall_reach_m(&p, r), r + CUTOFF_RANGES * b);
        // HM1995's law keeps its bits: the push of `wall_repulsion` from the centre.
        let hm = SocialForceSpec::default();
        assert_eq!(
            wall_push_mps2(&hm, 0.3, r).to_bits(),
            wall_repulsion(0.3, hm.wall_strength_m2ps2, hm.wall_range_m).to_bits()
        );
    }

    #[test]
    fn exp_neg_is_within_an_ulp_of_libm() {
        // Dense over the pair loop's range (b up to 8 sigma), then out to the clamp.
        let xs = (0..=80_000)
            .map(|i| i as f64 * 1e-4)
            .chain((0..=7_000).map(|i| i as f64 * 0.1));
        for x in xs {
            let (ours, libm) = (exp_neg(x), (-x).exp());
            let ulp = libm * f64::EPSILON;
            assert!((ours - libm).abs() <= ulp, "x = {x}: {ours:e} vs {libm:e}");
        }
        assert_eq!(exp_neg(0.0), 1.0);
        assert!(exp_neg(1e9) > 0.0 && exp_neg(1e9) < 1e-300);
    }

    /// Candidates round a person at the origin: near and far, moving and still, one on top.
    fn some_candidates(n: usize) -> Candidates {
        let mut c = Candidates::default();
        c.fit(n);
        for l in 0..n {
            let t = l as f64 * 0.7;
            c.pos_x[l] = 3.0 * (t * 1.3).sin() * (l % 5) as f64 / 4.0;
            c.pos_y[l] = 2.5 * (t * 0.9).cos();
            c.s_x[l] = 2.7 * (t * 2.1).sin();
            c.s_y[l] = 1.1 * (t * 0.4).cos();
            c.sn[l] = len(c.s_x[l], c.s_y[l]);
        }
        c.pos_x[3] = 0.0;
        c.pos_y[3] = 0.0;
        c
    }

    #[test]
    fn the_pair_loop_gives_the_same_bits_in_every_width_and_as_one_pair() {
        let a = AgentState {
            pos: [0.0, 0.0],
            vel: [1.0, 0.2],
            heading: [0.98, 0.2],
        };
        let k = PairConstants::new(2.1, 0.3);
        let n = 37; // not a multiple of any vector width
        let q = Asker {
            pos: a.pos,
            heading: a.heading,
            k: &k,
            cos_fov: 0.2,
            out_of_view: 0.5,
        };
        let mut narrow = some_candidates(n);
        narrow.weighted_pushes_lanes(n, &q);
        let mut dispatched = some_candidates(n);
        dispatched.weighted_pushes(n, &q);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&narrow.f_x), bits(&dispatched.f_x));
        assert_eq!(bits(&narrow.f_y), bits(&dispatched.f_y));
        // And each lane is the one-pair function's answer.
        let c = some_candidates(n);
        for l in 0..n {
            let b = Source {
                pos: [c.pos_x[l], c.pos_y[l]],
                s: [c.s_x[l], c.s_y[l]],
                sn: c.sn[l],
                ..Source::default()
            };
            let f = q.push_from(&b);
            assert_eq!(f[0].to_bits(), narrow.f_x[l].to_bits(), "lane {l}");
            assert_eq!(f[1].to_bits(), narrow.f_y[l].to_bits(), "lane {l}");
        }
        assert_eq!(
            [narrow.f_x[3], narrow.f_y[3]],
            [0.0, 0.0],
            "no push from on top"
        );
        assert!(narrow.f_x.iter().any(|&f| f != 0.0));
    }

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
        grid.rebuild_reach(&[walker], &params);
        let mut acc = |robots: &[AgentState]| {
            accelerations(
                &params,
                &[walker],
                &[0.25],
                &[[0.0, 0.0]],
                &[0],
                &mut grid,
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
    fn the_grid_lists_every_box_holding_a_point() {
        // Boxes of all sizes, some far bigger than a cell, and points everywhere.
        let boxes: Vec<Extent> = (0..200)
            .map(|i| {
                let t = i as f64 * 0.37;
                let c = [(t * 1.3).sin() * 7.0, (t * 0.7).cos() * 5.0];
                let h = [
                    0.1 + 3.0 * (t * 0.9).sin().abs(),
                    0.1 + 2.0 * (t * 1.7).cos().abs(),
                ];
                [c[0] - h[0], c[1] - h[1], c[0] + h[0], c[1] + h[1]]
            })
            .collect();
        let mut grid = Grid::default();
        grid.rebuild(&boxes, 1.2);
        for k in 0..2000 {
            let t = k as f64 * 0.131;
            let p = [(t * 0.77).sin() * 11.0, (t * 1.21).cos() * 8.0];
            let mut found = Vec::new();
            grid.for_each_at(p, |j| found.push(j));
            let mut sorted = found.clone();
            sorted.sort();
            assert_eq!(found, sorted, "not in item order");
            for (j, b) in boxes.iter().enumerate() {
                if b[0] <= p[0] && p[0] <= b[2] && b[1] <= p[1] && p[1] <= b[3] {
                    assert!(found.contains(&j), "{p:?} misses box {j}");
                }
            }
        }
    }

    /// The scene of the continuity checks: `b` walks along +x from the origin at `v_b`, `a`
    /// walks at it (along -x at 1.34 m/s, facing it) at `x = d`, 0.3 m to its side.
    fn approaching(d: f64, v_b: f64) -> (AgentState, AgentState) {
        let a = AgentState {
            pos: [d, 0.3],
            vel: [-1.34, 0.0],
            heading: [-1.0, 0.0],
        };
        let b = AgentState {
            pos: [0.0, 0.0],
            vel: [v_b, 0.0],
            heading: [1.0, 0.0],
        };
        (a, b)
    }

    /// The force on `a` from everything but its own driving term, through the grid and
    /// `accelerations` as a step computes it: `b` as a person, or as the robot.
    fn social_force_on(a: AgentState, b: AgentState, b_is_robot: bool) -> [f64; 2] {
        let params = SocialForceSpec::default();
        let (agents, robots) = if b_is_robot {
            (vec![a], vec![b])
        } else {
            (vec![a, b], vec![])
        };
        let mut grid = Grid::default();
        grid.rebuild_reach(&agents, &params);
        accelerations(
            &params,
            &agents,
            &vec![0.25; agents.len()],
            &[a.vel],
            &[0],
            &mut grid,
            &Surfaces::default(),
            &robots,
        )[0]
    }

    /// Helbing and Molnar's force magnitude in the scene of [`approaching`], written out
    /// independently of the implementation, with the documented taper, and its derivative in
    /// `d`. With `r1 = |r|`, `r2 = |r - s|`, `a = (r1 + r2) / 2` and `b^2 = a^2 - |s|^2 / 4`, the
    /// law of cosines gives `|grad b| = a / sqrt(r1 r2)`, so
    /// `F = V0/sigma exp(-b/sigma) w(b/sigma) a / sqrt(r1 r2)`.
    fn model_force(d: f64, v_b: f64) -> (f64, f64) {
        let p = SocialForceSpec::default();
        let (v0, sigma, y) = (p.person_strength_m2ps2, p.person_range_m, 0.3);
        let l = v_b * p.step_time_s;
        let (r1, r2) = ((d * d + y * y).sqrt(), ((d - l).powi(2) + y * y).sqrt());
        let (dr1, dr2) = (d / r1, (d - l) / r2);
        let a = 0.5 * (r1 + r2);
        let da = 0.5 * (dr1 + dr2);
        let b = (a * a - 0.25 * l * l).sqrt();
        let db = a * da / b;
        let x = b / sigma;
        let t = (x - TAPER_FROM_RANGES).clamp(0.0, 1.0);
        let (w, dw) = (taper(x), -6.0 * t * (1.0 - t) / sigma * db);
        let g = a / (r1 * r2).sqrt();
        let dg = da / (r1 * r2).sqrt() - a * (dr1 * r2 + r1 * dr2) / (2.0 * (r1 * r2).powf(1.5));
        let e = v0 / sigma * (-x).exp();
        let f = e * w * g;
        let df = e * (-db / sigma * w * g + dw * g + w * dg);
        (f, df)
    }

    /// Checks samples `f` of a force magnitude at `d_k = d0 - k h` against its derivative
    /// `df`: consecutive samples differ by no more than the mean value theorem allows,
    /// `h max |F'|` over the interval, the max taken over 16 sub-samples plus one
    /// sub-interval's change of `F'` (what the sub-samples can miss of the sup).
    fn assert_continuous(what: &str, f: &[f64], d0: f64, h: f64, df: impl Fn(f64) -> f64) {
        for k in 0..f.len() - 1 {
            let (hi, lo) = (d0 - k as f64 * h, d0 - (k + 1) as f64 * h);
            let subs: Vec<f64> = (0..=16)
                .map(|m| df(hi + (lo - hi) * m as f64 / 16.0).abs())
                .collect();
            let slope = subs.iter().cloned().fold(0.0, f64::max)
                + subs
                    .windows(2)
                    .map(|p| (p[1] - p[0]).abs())
                    .fold(0.0, f64::max);
            let jump = (f[k + 1] - f[k]).abs();
            assert!(
                jump <= h * slope,
                "{what}: the force jumps by {jump} m/s^2 between d = {hi:.3} and {lo:.3} m, \
                 where its slope allows {}",
                h * slope
            );
        }
    }

    #[test]
    fn the_force_between_two_people_walking_at_each_other_is_continuous_and_uncut() {
        // At their speed and at the speed cap (1.3 x 1.34 m/s), as a person and as the robot:
        // from 8 m apart down to 0.4 m, every 1 cm.
        let (d0, h, n) = (8.0, 0.01, 761);
        for v_b in [1.34, 1.3 * 1.34] {
            for robot in [false, true] {
                let what = format!("v_b = {v_b} m/s, robot: {robot}");
                let f: Vec<f64> = (0..n)
                    .map(|k| {
                        let d = d0 - k as f64 * h;
                        let (a, b) = approaching(d, v_b);
                        let f = social_force_on(a, b, robot);
                        let m = f[0].hypot(f[1]);
                        // The implementation is the model at every distance: nothing cut.
                        let (expect, _) = model_force(d, v_b);
                        assert!(
                            (m - expect).abs() <= 1e-9 * (1.0 + expect),
                            "{what}: at d = {d} m the force is {m} m/s^2, the model's {expect}"
                        );
                        m
                    })
                    .collect();
                assert_continuous(&what, &f, d0, h, |d| model_force(d, v_b).1);
                // The sweep does cross the ellipse's reach: from nothing at 8 m to a push.
                assert!(
                    f[0] == 0.0 && f[n - 1] > 1.0,
                    "{what}: {} .. {}",
                    f[0],
                    f[n - 1]
                );
            }
        }
    }

    #[test]
    fn a_walker_at_the_tip_of_an_approaching_walkers_ellipse_is_pushed_as_the_model_says() {
        // b walks at a at 1.34 m/s: its ellipse reaches 2.68 m ahead. a is 2.5 m away, 0.3 m
        // to the side, beyond the old 2.4 m neighbour cut-off (which gave it nothing).
        let (a, b) = approaching((2.5f64 * 2.5 - 0.09).sqrt(), 1.34);
        let f = social_force_on(a, b, false);
        // The model's value: -grad V of V = V0 exp(-b/sigma), b from Helbing and Molnar's
        // eq. (4) written out here, by central differences (error O(delta^2), ~1e-10).
        let p = SocialForceSpec::default();
        let v = |x: f64, y: f64| {
            let (r1, r2) = (x.hypot(y), (x - 1.34 * p.step_time_s).hypot(y));
            let bb = 0.5 * ((r1 + r2).powi(2) - (1.34 * p.step_time_s).powi(2)).sqrt();
            p.person_strength_m2ps2 * (-bb / p.person_range_m).exp()
        };
        let delta = 1e-5;
        let (x, y) = (a.pos[0], a.pos[1]);
        let expect = [
            -(v(x + delta, y) - v(x - delta, y)) / (2.0 * delta),
            -(v(x, y + delta) - v(x, y - delta)) / (2.0 * delta),
        ];
        let norm = expect[0].hypot(expect[1]);
        assert!(norm > 1.0, "the model's push is {norm} m/s^2");
        assert!(
            (f[0] - expect[0]).hypot(f[1] - expect[1]) < 1e-6 * norm,
            "pushed {f:?}, the model says {expect:?}"
        );
    }

    #[test]
    fn the_force_from_a_wall_is_continuous_as_one_walks_up_to_it() {
        // A wall along y = 0; a walker at (0, d) facing it, d from 3 m down to 0.3 m.
        let params = SocialForceSpec::default();
        let arena = ArenaSpec {
            walls: vec![crate::world::WallSpec {
                from: [-10.0, 0.0],
                to: [10.0, 0.0],
                thickness_m: 0.0,
            }],
            ..Default::default()
        };
        let surfaces = Surfaces::from_arena(&arena);
        let (d0, h, n) = (3.0, 0.001, 2701);
        let (u0, r) = (params.wall_strength_m2ps2, params.wall_range_m);
        let model = |d: f64| {
            let x = d / r;
            let t = (x - TAPER_FROM_RANGES).clamp(0.0, 1.0);
            let e = u0 / r * (-x).exp();
            (e * taper(x), e * (-taper(x) - 6.0 * t * (1.0 - t)) / r)
        };
        let f: Vec<f64> = (0..n)
            .map(|k| {
                let d = d0 - k as f64 * h;
                let a = AgentState {
                    pos: [0.0, d],
                    heading: [0.0, -1.0],
                    ..Default::default()
                };
                let mut grid = Grid::default();
                grid.rebuild_reach(&[a], &params);
                let acc = accelerations(
                    &params,
                    &[a],
                    &[0.25],
                    &[[0.0; 2]],
                    &[0],
                    &mut grid,
                    &surfaces,
                    &[],
                );
                let (expect, _) = model(d);
                assert!(
                    (acc[0][1] - expect).abs() <= 1e-9 * (1.0 + expect),
                    "at {d} m"
                );
                acc[0][1]
            })
            .collect();
        assert_continuous("wall", &f, d0, h, |d| model(d).1);
        assert!(f[0] == 0.0 && f[n - 1] > 10.0);
    }

    #[test]
    fn walkers_slow_down_only_for_points_they_stop_at() {
        let points = vec![
            ([5.0, 0.0], None, 0.0),
            ([9.0, 0.0], None, 2.0),
            ([9.0, 6.0], Some(0.8), 0.0),
        ];
        let walker = |via: Vec<[f64; 2]>, next: usize, wait_until_s: f64| Walker {
            desired_speed_mps: 1.34,
            via,
            goal: Goal::Waypoints {
                points: points.clone(),
                next,
                wait_until_s,
            },
        };
        // The desired speed at `here` (tau = 0.5 s).
        let speed_at = |w: &Walker, here: [f64; 2], now_s: f64| {
            let t = w.target(now_s).unwrap();
            let v = desired_velocity(here, &t, t.speed_mps.unwrap_or(1.34), 0.5);
            v[0].hypot(v[1])
        };
        // A via point and an intermediate waypoint are walked through at full speed.
        assert_eq!(
            speed_at(&walker(vec![[1.0, 0.0]], 0, 0.0), [0.9, 0.0], 0.0),
            1.34
        );
        assert_eq!(speed_at(&walker(vec![], 0, 0.0), [4.9, 0.0], 0.0), 1.34);
        // A point with a pause: full speed beyond 4 tau v = 2.68 m, then d / (4 tau).
        let w = walker(vec![], 1, 0.0);
        assert_eq!(speed_at(&w, [6.0, 0.0], 0.0), 1.34);
        assert!((speed_at(&w, [8.0, 0.0], 0.0) - 0.5).abs() < 1e-12);
        // Waiting there, they hold the point.
        let t = walker(vec![], 2, 5.0).target(1.0).unwrap();
        assert_eq!((t.point, t.arrive), ([9.0, 0.0], true));
        // The last point at its own speed, slowed within 4 tau 0.8 m/s = 1.6 m of it.
        let w = walker(vec![], 2, 5.0);
        assert_eq!(speed_at(&w, [9.0, 1.0], 6.0), 0.8);
        assert!((speed_at(&w, [9.0, 5.0], 6.0) - 0.5).abs() < 1e-12);
        // Done: they stay on it.
        let t = walker(vec![], 3, 0.0).target(7.0).unwrap();
        assert_eq!((t.point, t.arrive), ([9.0, 6.0], true));
        // Random goals are redrawn on reaching them, not stopped at.
        let r = Goal::Random {
            region: Region {
                min: [0.0; 2],
                max: [1.0; 2],
            },
            point: [0.5, 0.5],
        };
        assert!(!r.target(0.0).unwrap().arrive);
    }
}
