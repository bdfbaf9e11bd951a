//! `proxemic render RUN_DIR`: frames and an animation of a recorded run, made afterwards,
//! also of a run whose robot was driven from Python (`kind = "external"`), which `proxemic
//! run` cannot draw because it has no such controller.
//!
//! The run is simulated again from its world and seed: runs are deterministic, so built-in
//! controllers give the recorded run bit for bit, and each external robot is driven by the
//! commands of its trace (`v_ref`, `w_ref` at every control tick). A trace holds its numbers
//! to 6 decimals, so an external robot's replay can drift from its recording by the
//! rounding's effect; every tick's robot pose is compared with the trace's, and the largest
//! difference is reported (and a warning given past 1 cm).

use super::run::{FrameCapture, RunFrames, layers};
use super::shared::{camera_for, load, read_columns};
use super::{Overrides, PlantArg};
use miette::{IntoDiagnostic, Result, WrapErr};
use proxemic::control::{Command, Controller, Observation, Output};
use proxemic::render::{AnimationFormat, AnimationOutputs, AnimationWriter, Capture, Offscreen};
use proxemic::runner::{Observer, ObserverError, Runner};
use proxemic::sim::{ExternalControllers, Sim};
use proxemic::view::Traces;
use proxemic::world::World;
use std::path::{Path, PathBuf};

/// A past distance between a replayed and a recorded robot pose that is worth a warning, m.
const DRIFT_WARNING_M: f64 = 0.01;

/// One recorded tick of a robot: time, pose and the command it held.
#[derive(Debug, Clone, Copy)]
struct Row {
    time_s: f64,
    pose: [f64; 2],
    command: Command,
}

/// Reads the rows of a trace file, up to its first non-finite one (a diverged run's last row:
/// nothing after it can be replayed).
fn read_trace(path: &Path) -> Result<Vec<Row>> {
    let rows = read_columns(
        path,
        &["time_s", "robot_x_m", "robot_y_m", "v_ref", "w_ref"],
    )?;
    Ok(rows
        .into_iter()
        .take_while(|v| v.iter().all(|x| x.is_finite()))
        .map(|v| Row {
            time_s: v[0],
            pose: [v[1], v[2]],
            command: Command {
                v_ref: v[3],
                w_ref: v[4],
            },
        })
        .collect())
}

/// An external robot's controller in the replay: the command its trace holds for each tick.
struct Replay {
    rows: Vec<Row>,
    next: usize,
}

impl Controller for Replay {
    fn name(&self) -> &'static str {
        "replay"
    }

    fn tick(&mut self, obs: &Observation) -> Output {
        // Past the recording (it ended early), the robot stops.
        let command = match self.rows.get(self.next) {
            Some(r) if (r.time_s - obs.time_s).abs() < 1e-5 => r.command,
            _ => Command::default(),
        };
        self.next += 1;
        Output {
            command,
            diagnostics: Default::default(),
        }
    }
}

/// Compares each robot's pose at every tick with its recorded row.
struct Drift {
    recorded: Vec<Vec<Row>>,
    ticks: usize,
    worst_m: f64,
    worst_at_s: f64,
}

impl Observer for Drift {
    fn on_tick(&mut self, sim: &Sim) -> std::result::Result<(), ObserverError> {
        for (i, rows) in self.recorded.iter().enumerate() {
            if let Some(r) = rows.get(self.ticks) {
                let p = sim.robot_state_of(i).pose;
                let d = (p.x_m - r.pose[0]).hypot(p.y_m - r.pose[1]);
                if d > self.worst_m {
                    self.worst_m = d;
                    self.worst_at_s = sim.time_s();
                }
            }
        }
        self.ticks += 1;
        Ok(())
    }
}

/// The world a run in `run_dir` ran: `run_dir/world.toml` (what `proxemic.run(..., out=)`
/// writes) or the file its summary names, with the summary's seed, plant and duration; the
/// file must still be the one the run read (its SHA-256).
fn world_of(run_dir: &Path, summary: &serde_json::Value) -> Result<World> {
    let recorded = summary["world"]["sha256"].as_str().unwrap_or_default();
    let copy = run_dir.join("world.toml");
    let file = if copy.exists() {
        copy
    } else {
        PathBuf::from(summary["world"]["file"].as_str().unwrap_or_default())
    };
    let number = |key: &str| {
        summary[key]
            .as_f64()
            .ok_or_else(|| miette::miette!("summary.json has no {key}"))
    };
    // The run's seed, duration and plant, as the command line would override them.
    let overrides = Overrides {
        seed: Some(
            summary["seed"]
                .as_u64()
                .ok_or_else(|| miette::miette!("summary.json has no seed"))?,
        ),
        duration: Some(number("requested_duration_s")?),
        plant: Some(match summary["plant"].as_str() {
            Some("model") => PlantArg::Model,
            _ => PlantArg::Physics,
        }),
    };
    let world = load(&file, &overrides)?;
    if world.sha256 != recorded {
        miette::bail!(
            "{} changed since the run (SHA-256 {}, the run's {recorded}): render needs the world \
             the run read",
            file.display(),
            world.sha256
        );
    }
    Ok(world)
}

/// Renders the run recorded in `run_dir` into `out` (by default `run_dir` itself): PNG frames
/// and/or `animation.gif` as `proxemic run --frames/--animation` would have drawn them.
pub fn render(run_dir: &Path, out: Option<PathBuf>, frames: &RunFrames) -> Result<()> {
    let summary_path = run_dir.join("summary.json");
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(&summary_path)
            .into_diagnostic()
            .wrap_err_with(|| format!("{} is not a run folder", run_dir.display()))?,
    )
    .into_diagnostic()
    .wrap_err_with(|| format!("cannot read {}", summary_path.display()))?;
    let world = world_of(run_dir, &summary)?;
    // Every robot's recorded trace, [robot] first, as the summary names them.
    let mut trace_files = vec![run_dir.join("trace.csv")];
    if let Some(robots) = summary["robots"].as_array() {
        for r in robots {
            let file = r["trace"].as_str().unwrap_or_default();
            trace_files.push(run_dir.join(file));
        }
    }
    let recorded = trace_files
        .iter()
        .map(|f| read_trace(f))
        .collect::<Result<Vec<_>>>()?;
    let mut external = ExternalControllers::new();
    for id in world.spec.external_robots() {
        let i = (0..world.spec.robot_count())
            .find(|&i| world.spec.robot_id(i) == id)
            .expect("an external robot is a robot");
        let rows = recorded.get(i).cloned().unwrap_or_default();
        external.insert(id.to_string(), Box::new(Replay { rows, next: 0 }));
    }
    let end_s = summary["duration_s"]
        .as_f64()
        .unwrap_or(world.spec.run.duration_s);
    let out = out.unwrap_or_else(|| run_dir.to_path_buf());
    let every = frames.every_ticks.unwrap_or(5);
    let animation = frames.animation || frames.every_ticks.is_none();
    std::fs::create_dir_all(&out)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot create {}", out.display()))?;
    let outputs = AnimationOutputs {
        png_dir: frames.every_ticks.map(|_| out.join("frames")),
        animation: animation.then(|| (out.join("animation.gif"), AnimationFormat::Gif)),
        fps: world.spec.run.control_hz / every as f64,
    };
    let offscreen = Offscreen::new(frames.size_px).into_diagnostic()?;
    let writer = AnimationWriter::create(outputs, offscreen.size_px()).into_diagnostic()?;
    let mut capture = FrameCapture {
        capture: Capture::new(offscreen, camera_for(frames.follow_px_per_m), writer, every),
        layers: layers(frames.labels),
        traces: Traces::default(),
        font_scale: frames.font_scale,
    };
    let mut drift = Drift {
        recorded,
        ticks: 0,
        worst_m: 0.0,
        worst_at_s: 0.0,
    };
    let name = world.name();
    let sim = Sim::with_controllers(world, external).map_err(|e| miette::miette!("{e}"))?;
    let mut runner = Runner::new(sim);
    runner
        .run_until(end_s, &mut [&mut capture, &mut drift])
        .map_err(|e| miette::miette!("{e}"))?;
    let written = capture.finish().into_diagnostic()?;
    outln!(
        "{name}: replayed {} ticks of {}; the robots stayed within {:.2e} m of their recorded \
         paths (the trace rounds positions to 1e-6 m)",
        drift.ticks,
        run_dir.display(),
        drift.worst_m
    );
    if drift.worst_m > DRIFT_WARNING_M {
        errln!(
            "warning: the replay drifted {:.3} m from the recording by t = {:.2} s (an external \
             robot's commands are recorded to 6 decimals); frames after that show a nearby run, \
             not the recorded one",
            drift.worst_m,
            drift.worst_at_s
        );
    }
    if frames.every_ticks.is_some() {
        outln!(
            "  wrote {written} frame(s) into {}",
            out.join("frames").display()
        );
    }
    if animation {
        outln!("  wrote {}", out.join("animation.gif").display());
    }
    Ok(())
}
