//! The crowd models against pedestrian data: the scenarios and the measurements of `proxemic
//! bench crowd-validation` (docs/crowd.md gives the method and the numbers).
//!
//! - **Corridor (fundamental diagram).** A straight corridor 4 m wide and 500 m long (walls
//!   along y = 0 and y = 4 m), filled from x = 0 to 80 m ([`Corridor::VALIDATION`]) at a
//!   uniform density (walkers placed at
//!   random on the spawner's lattice), everyone walking along +x to a goal 500 m away on the
//!   centre line. A long corridor, not a periodic one: the measurement area x in [40, 50] m is
//!   sampled from t = 8 s (the start from rest on a lattice is over) to t = 20 s, while no
//!   edge of the block can reach it (the rear, at x = 0, would need 2 m/s for 20 s; the front's
//!   rarefaction starts 30 m ahead). Density is the **count density** (people in the area over
//!   its 40 m^2), speed the space-mean of their velocity along the corridor, flow `J_s = rho v`.
//! - **Bottleneck.** 150 walkers in a 10 m x 10 m room leave through one exit of width w
//!   centred in its right wall, a 0.2 m slab (or a thin wall), via the door's centre and a point
//!   1 m beyond, to a goal 10 m outside. The flow is counted where walkers clear the wall
//!   (x > 10.1 m): `J = (n_90% - n_10%) / (t_90% - t_10%)` between the passages of a tenth and
//!   of nine tenths of the room, `J_s = J / w`.

use crate::runner::Runner;
use crate::sim::Sim;
use crate::world::{CrowdModelKind, World, WorldError};
use std::collections::BTreeMap;

/// Weidmann (1993): walking speed at density `rho`,
/// `v(rho) = v0 (1 - exp(-gamma (1 / rho - 1 / rho_max)))`, `v0` = 1.34 m/s,
/// `gamma` = 1.913 /m^2, `rho_max` = 5.4 /m^2 (zero at and above it), m/s.
pub fn weidmann_speed_mps(density_per_m2: f64) -> f64 {
    const V0_MPS: f64 = 1.34;
    const GAMMA_PER_M2: f64 = 1.913;
    const RHO_MAX_PER_M2: f64 = 5.4;
    if density_per_m2 <= 0.0 {
        return V0_MPS;
    }
    (V0_MPS * (1.0 - (-GAMMA_PER_M2 * (1.0 / density_per_m2 - 1.0 / RHO_MAX_PER_M2)).exp()))
        .max(0.0)
}

/// The empirical range of the specific flow through bottlenecks, /(m s): about 1.3 to 1.9
/// (Seyfried et al. 2009, "New insights into pedestrian flow through bottlenecks"; Kretz et
/// al. 2006, "Experimental study of pedestrian flow through a bottleneck").
pub const EMPIRICAL_SPECIFIC_FLOW_PER_MS: [f64; 2] = [1.3, 1.9];

/// Body radius of every walker in the validation, m (JuPedSim's default, so that its runs are
/// the same scenario; the lattice then holds the 4 /m^2 of the densest corridor).
pub const RADIUS_M: f64 = 0.2;

/// The corridor's width, m.
pub const CORRIDOR_WIDTH_M: f64 = 4.0;

/// Where a corridor is filled and measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Corridor {
    /// Where the corridor is filled at t = 0, along x, m.
    pub fill_m: [f64; 2],
    /// The measurement area along x, m (the whole width across).
    pub measure_x_m: [f64; 2],
    /// The measurement window, s.
    pub measure_t_s: [f64; 2],
}

impl Corridor {
    /// The validation's corridor: filled over 80 m, measured in x in [40, 50] m from 8 s to
    /// 20 s. The rear (x = 0) would need 40 m / 20 s = 2 m/s, the cap of the preferred speeds
    /// (1.5 x 1.34 m/s), to reach the area by the window's end; the front is 30 m ahead.
    pub const VALIDATION: Corridor = Corridor {
        fill_m: [0.0, 80.0],
        measure_x_m: [40.0, 50.0],
        measure_t_s: [8.0, 20.0],
    };

    /// A shorter one, for tests: filled over 40 m, measured in [20, 30] m from 5 s to 10 s
    /// (the rear is 20 m behind the area, 10 s away at 2 m/s).
    pub const SHORT: Corridor = Corridor {
        fill_m: [0.0, 40.0],
        measure_x_m: [20.0, 30.0],
        measure_t_s: [5.0, 10.0],
    };
}
/// How often the area is sampled, s.
pub const SAMPLE_EVERY_S: f64 = 0.1;
/// The physics step of every validation run, s (JuPedSim's default).
pub const DT_S: f64 = 0.01;

/// The `[crowd] model` table of a model at its defaults.
fn model_table(model: CrowdModelKind) -> String {
    match model {
        CrowdModelKind::SocialForce => "{}".to_string(),
        other => format!("{{ kind = \"{}\" }}", other.as_str()),
    }
}

/// A robot far outside the scene, standing still, so no walker is near it (and none has a
/// Rapier body: the crowd walks as it does away from robots).
const FAR_ROBOT: &str = r#"
[robot]
start = { x_m = -100.0, y_m = -100.0 }
footprint = { disc = { radius_m = 0.3 } }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;

/// How many walkers fill corridor `c` at `density_per_m2`.
pub fn corridor_count(c: &Corridor, density_per_m2: f64) -> u32 {
    (density_per_m2 * CORRIDOR_WIDTH_M * (c.fill_m[1] - c.fill_m[0])).round() as u32
}

/// The world of corridor `c` at `density_per_m2` with `model`.
pub fn corridor_world(
    c: &Corridor,
    model: CrowdModelKind,
    density_per_m2: f64,
    seed: u64,
) -> String {
    let w = CORRIDOR_WIDTH_M;
    let r = RADIUS_M;
    format!(
        r#"name = "validation_corridor"
[run]
duration_s = {duration}
dt_s = {DT_S}
seed = {seed}

[arena]
walls = [ {{ from = [0, 0], to = [500, 0] }}, {{ from = [0, {w}], to = [500, {w}] }} ]

[crowd]
trace_every_ticks = 0
model = {model}

[[crowd.groups]]
id = "c"
count = {count}
radius_m = {r}
region = {{ min = [{x0}, {r}], max = [{x1}, {y1}] }}
goal_region = {{ min = [499.0, {g0}], max = [500.0, {g1}] }}
{FAR_ROBOT}"#,
        duration = c.measure_t_s[1] + 0.5,
        model = model_table(model),
        count = corridor_count(c, density_per_m2),
        x0 = c.fill_m[0] + r,
        x1 = c.fill_m[1] - r,
        y1 = w - r,
        g0 = w / 2.0 - 0.05,
        g1 = w / 2.0 + 0.05,
    )
}

/// What a corridor run measured in its area and window.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct CorridorResult {
    /// Mean count density in the area, /m^2.
    pub density_per_m2: f64,
    /// Space-mean speed along the corridor, m/s.
    pub speed_mps: f64,
    /// Its standard error, m/s: the standard deviation of the walkers' own mean speeds in the
    /// area over the square root of their number (walkers as the independent samples; one
    /// walker's samples 0.1 s apart are not).
    pub speed_se_mps: f64,
    /// Specific flow `rho v`, /(m s).
    pub specific_flow_per_ms: f64,
    /// Standard deviation of the sideways velocity, m/s.
    pub lateral_sd_mps: f64,
    /// How often a walker's sideways velocity changes sign, per walker and second (sampled
    /// every [`SAMPLE_EVERY_S`]).
    pub lateral_sign_changes_per_s: f64,
    /// The share of sampled speeds above 2 m/s.
    pub share_over_2_mps: f64,
    /// The largest sampled speed, m/s.
    pub max_speed_mps: f64,
    /// Walker samples taken.
    pub samples: u64,
}

/// Accumulates the corridor's measurement from samples of `(id, position, velocity)`.
#[derive(Debug, Default)]
pub struct CorridorMeter {
    corridor: Option<Corridor>,
    samples: u64,
    frames: u64,
    sum_vx: f64,
    sum_vy: f64,
    sum_vy2: f64,
    over_2: u64,
    max_speed: f64,
    last_vy: BTreeMap<String, f64>,
    sign_changes: u64,
    pairs: u64,
    /// Per walker: the sum of its speeds along x and how many.
    own: BTreeMap<String, (f64, u64)>,
}

impl CorridorMeter {
    /// A meter for corridor `c`'s area.
    pub fn new(c: &Corridor) -> CorridorMeter {
        CorridorMeter {
            corridor: Some(*c),
            ..CorridorMeter::default()
        }
    }

    /// One sample of everyone: those in the area count.
    pub fn sample<'a>(&mut self, walkers: impl Iterator<Item = (&'a str, [f64; 2], [f64; 2])>) {
        let c = self.corridor.unwrap_or(Corridor::VALIDATION);
        self.frames += 1;
        let mut now = BTreeMap::new();
        for (id, p, v) in walkers {
            if !(c.measure_x_m[0]..c.measure_x_m[1]).contains(&p[0]) {
                continue;
            }
            let own = self.own.entry(id.to_string()).or_insert((0.0, 0));
            own.0 += v[0];
            own.1 += 1;
            self.samples += 1;
            self.sum_vx += v[0];
            self.sum_vy += v[1];
            self.sum_vy2 += v[1] * v[1];
            let speed = v[0].hypot(v[1]);
            self.max_speed = self.max_speed.max(speed);
            if speed > 2.0 {
                self.over_2 += 1;
            }
            if let Some(&before) = self.last_vy.get(id) {
                self.pairs += 1;
                if (before > 0.0) != (v[1] > 0.0) {
                    self.sign_changes += 1;
                }
            }
            now.insert(id.to_string(), v[1]);
        }
        self.last_vy = now;
    }

    /// The measurement so far.
    pub fn result(&self) -> CorridorResult {
        let c = self.corridor.unwrap_or(Corridor::VALIDATION);
        let area = CORRIDOR_WIDTH_M * (c.measure_x_m[1] - c.measure_x_m[0]);
        let n = self.samples.max(1) as f64;
        let density = self.samples as f64 / self.frames.max(1) as f64 / area;
        let speed = self.sum_vx / n;
        let mean_vy = self.sum_vy / n;
        let own: Vec<f64> = self.own.values().map(|&(s, k)| s / k as f64).collect();
        let walkers = own.len().max(2) as f64;
        let own_mean = own.iter().sum::<f64>() / walkers;
        let own_var = own.iter().map(|v| (v - own_mean).powi(2)).sum::<f64>() / (walkers - 1.0);
        CorridorResult {
            density_per_m2: density,
            speed_mps: speed,
            speed_se_mps: (own_var / walkers).sqrt(),
            specific_flow_per_ms: density * speed,
            lateral_sd_mps: (self.sum_vy2 / n - mean_vy * mean_vy).max(0.0).sqrt(),
            lateral_sign_changes_per_s: self.sign_changes as f64
                / (self.pairs.max(1) as f64 * SAMPLE_EVERY_S),
            share_over_2_mps: self.over_2 as f64 / n,
            max_speed_mps: self.max_speed,
            samples: self.samples,
        }
    }
}

/// Why a validation run could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    /// The scenario's world did not validate (a bug of this module).
    #[error("the validation world does not check: {0}")]
    World(#[from] Box<WorldError>),
    /// The run failed.
    #[error("the run failed: {0}")]
    Run(String),
}

fn load(name: &str, text: &str) -> Result<World, ValidationError> {
    World::from_source(name, text).map_err(|e| ValidationError::World(Box::new(e)))
}

/// Steps `runner` until `t_s`, calling `each` every [`SAMPLE_EVERY_S`] from `from_s` on.
fn run_sampling(
    runner: &mut Runner<Sim>,
    from_s: f64,
    t_s: f64,
    mut each: impl FnMut(&Sim) -> bool,
) -> Result<(), ValidationError> {
    let every = (SAMPLE_EVERY_S / DT_S).round() as u64;
    loop {
        let sim = runner.sim();
        if sim.time_s() >= t_s - 1e-9 {
            return Ok(());
        }
        if sim.time_s() >= from_s - 1e-9 && sim.step_index().is_multiple_of(every) && !each(sim) {
            return Ok(());
        }
        if !runner
            .step(&mut [])
            .map_err(|e| ValidationError::Run(e.to_string()))?
        {
            return Ok(());
        }
        if let Some(d) = runner.divergence() {
            return Err(ValidationError::Run(format!("{d:?}")));
        }
    }
}

/// Runs corridor `c` at `density_per_m2` with `model`.
pub fn run_corridor(
    c: &Corridor,
    model: CrowdModelKind,
    density_per_m2: f64,
    seed: u64,
) -> Result<CorridorResult, ValidationError> {
    let world = load(
        "validation_corridor.toml",
        &corridor_world(c, model, density_per_m2, seed),
    )?;
    let mut runner = Runner::new(Sim::new(world));
    let mut meter = CorridorMeter::new(c);
    run_sampling(&mut runner, c.measure_t_s[0], c.measure_t_s[1], |sim| {
        meter.sample(sim.crowd().iter().map(|p| {
            (
                p.id.as_str(),
                p.motion.pose.position(),
                p.motion.velocity_mps,
            )
        }));
        true
    })?;
    Ok(meter.result())
}

/// Walkers in the bottleneck room.
pub const ROOM_WALKERS: u32 = 150;
/// The room's side, m.
pub const ROOM_M: f64 = 10.0;
/// The thickness of the exit's wall in the validation, m.
pub const EXIT_WALL_M: f64 = 0.2;
/// How long a bottleneck run may last, s: at the lowest empirical flow (1.3 /(m s)) through the
/// narrowest door (0.8 m) 150 walkers pass in 144 s; 200 s leaves time for the walk to the door.
pub const ROOM_DURATION_S: f64 = 200.0;

/// The bottleneck world: `ROOM_WALKERS` walkers leaving the room through an exit `width_m`
/// wide in a wall `thickness_m` thick, with `model`.
pub fn bottleneck_world(
    model: CrowdModelKind,
    width_m: f64,
    thickness_m: f64,
    seed: u64,
) -> String {
    bottleneck_world_with(&model_table(model), width_m, thickness_m, seed)
}

/// The bottleneck world of [`bottleneck_world`] with the `[crowd] model` table `model`
/// written out (for a model's options: `{ wall_law = "body_surface" }`).
pub fn bottleneck_world_with(model: &str, width_m: f64, thickness_m: f64, seed: u64) -> String {
    let l = ROOM_M;
    let (lo, hi) = (l / 2.0 - width_m / 2.0, l / 2.0 + width_m / 2.0);
    let r = RADIUS_M;
    format!(
        r#"name = "validation_bottleneck"
[run]
duration_s = {ROOM_DURATION_S}
dt_s = {DT_S}
seed = {seed}

[arena]
walls = [
  {{ from = [0, 0], to = [{l}, 0] }}, {{ from = [0, {l}], to = [{l}, {l}] }},
  {{ from = [0, 0], to = [0, {l}] }},
  {{ from = [{l}, 0], to = [{l}, {lo}], thickness_m = {thickness_m} }},
  {{ from = [{l}, {hi}], to = [{l}, {l}], thickness_m = {thickness_m} }},
]

[crowd]
trace_every_ticks = 0
model = {model}

[[crowd.groups]]
id = "room"
count = {ROOM_WALKERS}
radius_m = {r}
region = {{ min = [0.5, 0.5], max = [{x1}, {y1}] }}
via = [ [{l}, {mid}], [{beyond}, {mid}] ]
goal_region = {{ min = [{g0}, {gy0}], max = [{g1}, {gy1}] }}
{FAR_ROBOT}"#,
        x1 = l - 1.0,
        y1 = l - 0.5,
        mid = l / 2.0,
        beyond = l + 1.0,
        g0 = 2.0 * l,
        g1 = 2.0 * l + 1.0,
        gy0 = l / 2.0 - 1.0,
        gy1 = l / 2.0 + 1.0,
    )
}

/// What a bottleneck run measured.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct BottleneckResult {
    /// The exit's width, m.
    pub width_m: f64,
    /// Walkers that cleared the exit within the run.
    pub passed: u32,
    /// Walkers in the room at the start.
    pub walkers: u32,
    /// When the last one cleared it (or the run's end), s.
    pub last_s: f64,
    /// Flow between the passages of a tenth and nine tenths of the room, /s (0 when fewer
    /// passed).
    pub flow_per_s: f64,
    /// `flow_per_s / width_m`, /(m s).
    pub specific_flow_per_ms: f64,
}

/// The flow `(n_b - n_a) / (t_b - t_a)` between the passages of a tenth and nine tenths of
/// `walkers`, from passage times in order; 0 when fewer passed.
pub fn flow_between_tenths(times_s: &[f64], walkers: u32) -> f64 {
    let a = (walkers as f64 * 0.1).round() as usize;
    let b = (walkers as f64 * 0.9).round() as usize;
    if times_s.len() < b || b <= a || a == 0 {
        return 0.0;
    }
    let dt = times_s[b - 1] - times_s[a - 1];
    if dt <= 0.0 {
        return 0.0;
    }
    (b - a) as f64 / dt
}

/// Runs the bottleneck with an exit of `width_m` in a wall of `thickness_m`, with `model`.
pub fn run_bottleneck(
    model: CrowdModelKind,
    width_m: f64,
    thickness_m: f64,
    seed: u64,
) -> Result<BottleneckResult, ValidationError> {
    run_bottleneck_with(&model_table(model), width_m, thickness_m, seed)
}

/// [`run_bottleneck`] with the `[crowd] model` table `model` written out
/// ([`bottleneck_world_with`]).
pub fn run_bottleneck_with(
    model: &str,
    width_m: f64,
    thickness_m: f64,
    seed: u64,
) -> Result<BottleneckResult, ValidationError> {
    let world = load(
        "validation_bottleneck.toml",
        &bottleneck_world_with(model, width_m, thickness_m, seed),
    )?;
    let walkers = world.spec.crowd.groups[0].count;
    let mut runner = Runner::new(Sim::new(world));
    let mut passed: BTreeMap<String, f64> = BTreeMap::new();
    let mut times = Vec::new();
    let line = ROOM_M + EXIT_WALL_M / 2.0;
    let mut last_s = ROOM_DURATION_S;
    run_sampling(&mut runner, 0.0, ROOM_DURATION_S, |sim| {
        for p in sim.crowd() {
            if p.motion.pose.x_m > line && !passed.contains_key(&p.id) {
                passed.insert(p.id.clone(), sim.time_s());
                times.push(sim.time_s());
            }
        }
        if passed.len() as u32 >= walkers {
            last_s = sim.time_s();
            return false;
        }
        true
    })?;
    let flow = flow_between_tenths(&times, walkers);
    Ok(BottleneckResult {
        width_m,
        passed: passed.len() as u32,
        walkers,
        last_s,
        flow_per_s: flow,
        specific_flow_per_ms: flow / width_m,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weidmanns_curve_has_its_published_points() {
        assert_eq!(weidmann_speed_mps(0.0), 1.34);
        assert_eq!(weidmann_speed_mps(5.4), 0.0);
        // At 1 /m^2: 1.34 (1 - exp(-1.913 (1 - 1/5.4))) = 1.34 (1 - 0.2104) = 1.058 m/s.
        assert!((weidmann_speed_mps(1.0) - 1.058).abs() < 5e-4);
        assert!(weidmann_speed_mps(6.0) == 0.0);
    }

    #[test]
    fn the_flow_is_counted_between_a_tenth_and_nine_tenths() {
        // 10 walkers, one a second from t = 1 s: the 1st at 1 s, the 9th at 9 s.
        let times: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(flow_between_tenths(&times, 10), 1.0);
        assert_eq!(flow_between_tenths(&times[..5], 10), 0.0);
    }

    #[test]
    fn the_meter_counts_density_speed_and_sign_changes_in_its_area() {
        let mut m = CorridorMeter::new(&Corridor::VALIDATION);
        // Two frames; in each, 4 walkers in the 40 m^2 area (one outside), walking 1 m/s along
        // x; the first walker's sideways velocity flips sign between them.
        for vy in [0.1, -0.1] {
            let walkers = [
                ("a", [41.0, 1.0], [1.0, vy]),
                ("b", [42.0, 1.0], [1.0, 0.0]),
                ("c", [43.0, 1.0], [1.0, 0.0]),
                ("d", [44.0, 1.0], [1.0, 0.0]),
                ("out", [60.0, 1.0], [5.0, 0.0]),
            ];
            m.sample(walkers.iter().map(|&(id, p, v)| (id, p, v)));
        }
        let r = m.result();
        assert_eq!(r.density_per_m2, 0.1);
        assert_eq!(r.speed_mps, 1.0);
        assert!((r.specific_flow_per_ms - 0.1).abs() < 1e-15);
        // 4 walkers seen twice: 4 pairs, 1 change in 0.4 walker-seconds.
        assert!((r.lateral_sign_changes_per_s - 2.5).abs() < 1e-12);
        assert_eq!(r.samples, 8);
    }
}
