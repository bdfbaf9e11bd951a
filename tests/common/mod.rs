//! Helpers shared by the integration tests: worlds from text, stepping, and the follower
//! tests' setups and samples.
#![allow(dead_code)]

use proxemic::control::RobotState;
use proxemic::math::Pose2;
use proxemic::runner::{OnTick, Runner};
use proxemic::sim::{Sim, relative_state};
use proxemic::world::World;

/// A world from TOML text, panicking with the rendered problems if it is invalid.
pub fn world(name: &str, toml: &str) -> World {
    World::from_source(name, toml).unwrap_or_else(|e| panic!("{e}"))
}

/// Runs `sim` to its end, calling `each_tick` after every control tick.
pub fn run_to_end(sim: &mut Sim, each_tick: impl FnMut(&Sim)) {
    Runner::new(sim)
        .run_to_end(&mut [&mut OnTick(each_tick)], None)
        .unwrap();
}

/// Runs `sim` to its end with metrics sampled as a headless run samples them (every step,
/// and at every tick), against the desired distance `rho_d_m`.
pub fn run_with_metrics(sim: &mut Sim, rho_d_m: f64) -> proxemic::metrics::Metrics {
    let mut m = proxemic::metrics::Metrics::new(sim, rho_d_m);
    Runner::new(sim).run_to_end(&mut [&mut m], None).unwrap();
    m
}

/// Advances `sim` by `steps` physics steps, ticking the controller when due.
pub fn steps(sim: &mut Sim, steps: u64) {
    let mut runner = Runner::new(sim);
    for _ in 0..steps {
        runner.step(&mut []).unwrap();
    }
}

/// The robot's state.
pub fn robot(sim: &Sim) -> RobotState {
    sim.robot_state()
}

/// A bare room-free world with the robot at the origin and an open-loop controller.
pub fn open_loop_world(extra_robot: &str, controller: &str, run: &str) -> String {
    format!(
        r#"
[run]
{run}

[robot]
start = {{ x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }}
{extra_robot}

[controller]
kind = "open_loop"
{controller}
"#
    )
}

/// How a follower world is set up.
pub struct Setup<'a> {
    /// `"model"` or `"physics"`.
    pub plant: &'a str,
    /// Physics step, s.
    pub dt_s: f64,
    /// Control rate, Hz.
    pub control_hz: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// Robot start pose.
    pub robot_start: Pose2,
    /// The target's start pose.
    pub person_start: Pose2,
    /// The target's route legs, TOML inline tables separated by commas.
    pub route: &'a str,
    /// Extra lines of `[controller.impedance]`.
    pub impedance: &'a str,
}

impl Default for Setup<'_> {
    fn default() -> Self {
        Setup {
            plant: "model",
            dt_s: 1.0 / 1000.0,
            control_hz: 1000.0,
            duration_s: 15.0,
            robot_start: Pose2::new(1.5, 3.0, 0.0),
            person_start: Pose2::new(3.0, 3.0, 0.0),
            route: "{ walk_to = { to = [40.0, 3.0], speed_mps = 0.8 } }",
            impedance: "",
        }
    }
}

impl Setup<'_> {
    /// The world file text.
    pub fn toml(&self) -> String {
        let r = self.robot_start;
        let p = self.person_start;
        format!(
            r#"
plant = "{plant}"
[run]
dt_s = {dt}
control_hz = {hz}
duration_s = {dur}

[[people]]
id = "target"
role = "target"
start = {{ x_m = {px}, y_m = {py}, theta_rad = {pth} }}
route = [ {route} ]

[robot]
start = {{ x_m = {rx}, y_m = {ry}, theta_rad = {rth} }}
footprint = {{ disc = {{ radius_m = 0.35 }} }}

[controller]
kind = "impedance"

[controller.impedance]
{imp}
"#,
            plant = self.plant,
            dt = self.dt_s,
            hz = self.control_hz,
            dur = self.duration_s,
            px = p.x_m,
            py = p.y_m,
            pth = p.theta_rad,
            route = self.route,
            rx = r.x_m,
            ry = r.y_m,
            rth = r.theta_rad,
            imp = self.impedance,
        )
    }

    /// The validated world.
    pub fn world(&self) -> World {
        World::from_source("test.toml", &self.toml()).unwrap_or_else(|e| panic!("{e:?}"))
    }

    /// Runs to the end and returns one sample per control tick.
    pub fn run(&self) -> Vec<Sample> {
        run_world(self.world())
    }
}

/// What one control tick saw and did.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    /// Time, s.
    pub time_s: f64,
    /// Centre-to-centre distance, m.
    pub rho_m: f64,
    /// Bearing of the robot from the person (pi = behind), rad.
    pub alpha_rad: f64,
    /// Heading error theta_h - theta_r, rad.
    pub beta_rad: f64,
    /// X_r - X_d in the world frame, m (rho_d from the world's impedance table).
    pub x_e_in_world_m: [f64; 2],
    /// Forward speed, m/s.
    pub v_mps: f64,
    /// Turning rate, rad/s.
    pub w_radps: f64,
    /// Whether the compensator acted.
    pub compensator_active: bool,
    /// Repulsion magnitude, N.
    pub repulsion_n: f64,
    /// The target's velocity as observed, world frame, m/s.
    pub person_vel_in_world_mps: [f64; 2],
}

/// The sample of the current tick: the robot against `people[target]`, with X_d at `rho_d`
/// straight behind the person.
fn sample(sim: &Sim, target: usize, rho_d: f64) -> Sample {
    let robot = sim.robot_state();
    let person = sim.people()[target].motion.pose;
    let (rho, alpha, beta) = relative_state(&robot.pose, &person);
    let x_d = [
        person.x_m - rho_d * person.theta_rad.cos(),
        person.y_m - rho_d * person.theta_rad.sin(),
    ];
    let d = &sim.output().diagnostics;
    Sample {
        time_s: sim.time_s(),
        rho_m: rho,
        alpha_rad: alpha,
        beta_rad: beta,
        x_e_in_world_m: [robot.pose.x_m - x_d[0], robot.pose.y_m - x_d[1]],
        v_mps: robot.v_mps,
        w_radps: robot.w_radps,
        compensator_active: d.compensator_active.unwrap_or(false),
        repulsion_n: d.repulsion_n.unwrap_or(0.0),
        person_vel_in_world_mps: sim.people()[target].motion.velocity_mps,
    }
}

/// Steps `world` to its end, sampling at every control tick.
pub fn run_world(world: World) -> Vec<Sample> {
    run_world_to_end(world).0
}

/// Steps `world` to its end (or its divergence), sampling at every control tick, and says how
/// the run ended.
pub fn run_world_to_end(world: World) -> (Vec<Sample>, proxemic::runner::RunEnd) {
    let rho_d = world
        .spec
        .controller
        .impedance
        .as_ref()
        .map_or(1.0, |i| i.rho_d_m);
    let mut sim = Sim::new(world);
    let target = sim.target_index().expect("a target");
    let mut out = Vec::new();
    let end = Runner::new(&mut sim)
        .run_to_end(
            &mut [&mut OnTick(|sim: &Sim| {
                out.push(sample(sim, target, rho_d))
            })],
            None,
        )
        .unwrap();
    (out, end)
}

/// The first time from which `|rho - rho_d| < 0.05 m` and `|beta| < 0.05 rad` hold for at
/// least `hold_s`, if any.
pub fn settling_time_s(samples: &[Sample], rho_d_m: f64, hold_s: f64) -> Option<f64> {
    let mut since: Option<f64> = None;
    for s in samples {
        let ok = (s.rho_m - rho_d_m).abs() < 0.05 && s.beta_rad.abs() < 0.05;
        match (ok, since) {
            (true, None) => since = Some(s.time_s),
            (false, _) => since = None,
            _ => {}
        }
        if let Some(t0) = since
            && s.time_s - t0 >= hold_s
        {
            return Some(t0);
        }
    }
    None
}

/// Smallest rho over the run, m.
pub fn min_rho_m(samples: &[Sample]) -> f64 {
    samples
        .iter()
        .map(|s| s.rho_m)
        .fold(f64::INFINITY, f64::min)
}

/// The spec of a shipped world file, `worlds/<name>.toml`, to be modified by a test.
pub fn shipped_spec(name: &str) -> proxemic::world::WorldSpec {
    let path = format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    // Validate the file as shipped before a test changes it.
    World::from_source(&path, &text).unwrap_or_else(|e| panic!("{e:?}"));
    toml::from_str(&text).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// A validated world from a (modified) spec, through its TOML text as a user would write it.
pub fn world_from_spec(spec: &proxemic::world::WorldSpec) -> World {
    let text = toml::to_string(spec).expect("a spec serialises");
    World::from_source("modified.toml", &text).unwrap_or_else(|e| panic!("{e:?}\n{text}"))
}

/// The impedance table of a spec, created with Table I defaults if absent.
pub fn impedance_mut(spec: &mut proxemic::world::WorldSpec) -> &mut proxemic::world::ImpedanceSpec {
    spec.controller
        .impedance
        .get_or_insert_with(Default::default)
}

/// The last time at which `|rho - rho_d| < 0.05 m` and `|beta| < 0.05 rad` became true and
/// then held to the end of the run; `None` if they do not hold at the end. Non-finite
/// samples count as unsettled.
pub fn settled_for_good_since_s(samples: &[Sample], rho_d_m: f64) -> Option<f64> {
    let ok = |s: &Sample| (s.rho_m - rho_d_m).abs() < 0.05 && s.beta_rad.abs() < 0.05;
    let last_bad = samples.iter().rposition(|s| !ok(s));
    match last_bad {
        None => samples.first().map(|s| s.time_s),
        Some(i) if i + 1 < samples.len() => Some(samples[i + 1].time_s),
        Some(_) => None,
    }
}

/// A run of a shipped world with the metrics a recorded run would report.
pub struct MetricsRun {
    /// The run's metrics.
    pub metrics: proxemic::metrics::Metrics,
    /// The control-tick samples (rho_d 1 m for x_e).
    pub samples: Vec<Sample>,
    /// Largest |beta| over the run, rad.
    pub max_abs_beta_rad: f64,
    /// Whether the robot's state stayed finite.
    pub all_finite: bool,
}

impl MetricsRun {
    /// The following metrics (every shipped follower world has a target).
    pub fn following(&self) -> &proxemic::metrics::Following {
        self.metrics.following.as_ref().expect("a target")
    }

    /// Robot contacts of every kind.
    pub fn collisions(&self) -> u64 {
        self.metrics.collisions.iter().map(|c| c.count).sum()
    }

    /// One line for test output.
    pub fn describe(&self, label: &str) -> String {
        let m = &self.metrics;
        let f = self.following();
        format!(
            "{label}: collisions {}, intimate entries {}, threshold entries {}, settling {:?}, \
             settled at end {}, peak jerk {:.1} m/s^3, min rho {:.3} m, clearance {:.3} m, \
             peak v {:.2}, peak w {:.2}, max |beta| {:.2}",
            self.collisions(),
            f.intimate_zone_entries,
            f.threshold_zone_entries,
            f.settling_time_s,
            f.settled_at_end,
            m.motion.peak_jerk_mps3,
            f.min_rho_m,
            m.motion.min_obstacle_clearance_m,
            m.motion.peak_speed_mps,
            m.motion.peak_turn_rate_radps,
            self.max_abs_beta_rad,
        )
    }
}

/// Runs `worlds/<name>.toml` with `kind` and whatever `tweak` changes, collecting the metrics
/// exactly as `record::run_headless` does (rho_d from the world's controller).
pub fn shipped_run(
    name: &str,
    kind: proxemic::world::ControllerKind,
    tweak: impl FnOnce(&mut World),
) -> MetricsRun {
    let mut w = World::load(format!("{}/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR")))
        .unwrap_or_else(|e| panic!("{e:?}"));
    w.spec.controller.kind = kind;
    tweak(&mut w);
    let rho_d = w.spec.controller.rho_d_m();
    let mut sim = Sim::new(w);
    let mut m = proxemic::metrics::Metrics::new(&sim, rho_d);
    let target = sim.target_index().expect("a target");
    let mut samples = Vec::new();
    let mut max_abs_beta_rad = 0.0f64;
    let mut all_finite = true;
    let mut each_tick = OnTick(|sim: &Sim| {
        let r = sim.robot_state();
        let s = sample(sim, target, rho_d);
        max_abs_beta_rad = max_abs_beta_rad.max(s.beta_rad.abs());
        all_finite &= [r.pose.x_m, r.pose.y_m, r.v_mps, r.w_radps]
            .iter()
            .all(|x| x.is_finite());
        samples.push(s);
    });
    Runner::new(&mut sim)
        .run_to_end(&mut [&mut m, &mut each_tick], None)
        .unwrap();
    MetricsRun {
        metrics: m,
        samples,
        max_abs_beta_rad,
        all_finite,
    }
}

/// RMS of rho - rho_d over all samples, m.
pub fn rho_error_rms_m(samples: &[Sample], rho_d_m: f64) -> f64 {
    (samples
        .iter()
        .map(|s| (s.rho_m - rho_d_m).powi(2))
        .sum::<f64>()
        / samples.len() as f64)
        .sqrt()
}
