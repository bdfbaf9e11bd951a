//! Recorded headless runs: `trace.csv` (one row per control tick) and `summary.json`
//! (provenance, timing and metrics). Files are written under temporary names and renamed
//! when complete; an interrupted or diverged run still leaves a valid, flushed trace (up to
//! its last finite tick) and says so in `outcome`.

mod trace;

pub use trace::{CrowdWriter, Recorder, TraceWriter, columns, trace_file_name};

use crate::files::{FileContext, FileError};
use crate::metrics::Metrics;
use crate::runner::{Divergence, Observer, ObserverError, Observers, Outcome, RunEnd, Runner};
use crate::sim::{ExternalControllers, Sim, SimError};
use crate::world::World;
use serde::Serialize;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Where the world of a run came from.
#[derive(Debug, Clone, Serialize)]
pub struct WorldInfo {
    /// The world's name.
    pub name: String,
    /// The file it was read from.
    pub file: String,
    /// Hex SHA-256 of the file's bytes.
    pub sha256: String,
}

/// `summary.json`.
///
/// Crowd members (groups and flows) are in `crowd.csv`, not in `trace.csv`: they come and go.
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// The world.
    pub world: WorldInfo,
    /// The seed of the run.
    pub seed: u64,
    /// `physics` or `model`.
    pub plant: &'static str,
    /// The controller's name.
    pub controller: &'static str,
    /// Physics step, s.
    pub dt_s: f64,
    /// Control rate, Hz.
    pub control_hz: f64,
    /// Duration the world asks for, s.
    pub requested_duration_s: f64,
    /// Simulated time actually covered, s.
    pub duration_s: f64,
    /// Physics steps taken.
    pub physics_steps: u64,
    /// Trace rows (control ticks) written.
    pub trace_rows: u64,
    /// Wall-clock time of the loop, s.
    pub wall_time_s: f64,
    /// Simulated seconds per wall-clock second.
    pub real_time_factor: f64,
    /// How the run ended: `completed`, `interrupted` (Ctrl-C) or `diverged`.
    pub outcome: Outcome,
    /// True when the run was stopped before its end (Ctrl-C); the trace covers `duration_s`.
    pub interrupted: bool,
    /// When the state left physics, s (only when `outcome` is `diverged`; equals
    /// `duration_s`: the metrics and the trace stop before it).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub diverged_at_s: Option<f64>,
    /// Who blew up, what, and what to change (only when `outcome` is `diverged`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub divergence: Option<Divergence>,
    /// Metrics of the run (of `[robot]`).
    pub metrics: Metrics,
    /// The `[[robots]]` of the world, each with its trace and metrics; left out when none.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub robots: Vec<RobotSummary>,
}

/// One of the further robots in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct RobotSummary {
    /// The robot's id.
    pub id: String,
    /// Its controller's name.
    pub controller: &'static str,
    /// Whether it passes through the other robots.
    pub ghost: bool,
    /// Its trace file, next to `trace.csv`.
    pub trace: String,
    /// Its metrics.
    pub metrics: Metrics,
}

/// How much of a run a summary covers, how long it took and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct RunTiming {
    /// Simulated time covered, s.
    pub duration_s: f64,
    /// Trace rows written.
    pub trace_rows: u64,
    /// Wall-clock time, s.
    pub wall_time_s: f64,
    /// How the run ended.
    pub end: RunEnd,
}

impl Summary {
    /// The summary of `sim`'s run so far with the `metrics` of each robot, `[robot]` first
    /// (finished by the caller).
    pub fn of(sim: &Sim, metrics: Vec<Metrics>, timing: RunTiming) -> Summary {
        let mut metrics = metrics.into_iter();
        let primary = metrics.next().expect("the metrics of [robot]");
        let robots = metrics
            .enumerate()
            .map(|(k, m)| RobotSummary {
                id: sim.robot_id(k + 1).to_string(),
                controller: sim.controller_name(k + 1),
                ghost: sim.world().spec.robot_is_ghost(k + 1),
                trace: trace_file_name(sim, k + 1),
                metrics: m,
            })
            .collect();
        let w = sim.world();
        let spec = &w.spec;
        Summary {
            world: WorldInfo {
                name: w.name(),
                file: w.file.display().to_string(),
                sha256: w.sha256.clone(),
            },
            seed: spec.run.seed,
            plant: spec.plant.as_str(),
            controller: spec.controller.kind.as_str(),
            dt_s: spec.run.dt_s,
            control_hz: spec.run.control_hz,
            requested_duration_s: spec.run.duration_s,
            duration_s: timing.duration_s,
            physics_steps: sim.step_index(),
            trace_rows: timing.trace_rows,
            wall_time_s: timing.wall_time_s,
            real_time_factor: timing.duration_s / timing.wall_time_s.max(1e-9),
            outcome: timing.end.outcome(),
            interrupted: timing.end == RunEnd::Interrupted,
            diverged_at_s: timing.end.divergence().map(|d| d.at_s),
            divergence: timing.end.divergence().cloned(),
            metrics: primary,
            robots,
        }
    }
}

/// Options of a headless run.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Show a progress bar on a terminal once the run has taken a second.
    pub progress: bool,
    /// Set from elsewhere (a Ctrl-C handler) to stop the run cleanly.
    pub stop: Option<&'a AtomicBool>,
    /// Controllers for the robots whose world says `kind = "external"`, by robot id.
    pub controllers: ExternalControllers,
}

/// Why a run could not be made or could not write its outputs.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// A file or folder could not be written.
    #[error(transparent)]
    Io(#[from] FileError),
    /// The simulation could not be built (an external controller missing, say).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// An observer of the run (a recorder, a frame capture) failed.
    #[error("while recording into {}: {source}", path.display())]
    Observer {
        /// The output folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: ObserverError,
    },
}

fn io<T>(r: std::io::Result<T>, action: &'static str, path: &Path) -> Result<T, RecordError> {
    Ok(r.file_context(action, path)?)
}

/// The outcome of a headless run.
#[derive(Debug, Clone)]
pub struct RunReport {
    /// What was written to `summary.json`.
    pub summary: Summary,
    /// Path of `trace.csv`.
    pub trace: PathBuf,
    /// Path of `summary.json`.
    pub summary_path: PathBuf,
}

/// Runs `world` to its end (or until `stop` is set, or until it diverges) as fast as possible,
/// writing `trace.csv` and `summary.json` into `out_dir` (created if missing). A divergence is
/// an outcome, not an error: it is in the summary's `outcome` and `divergence`.
pub fn run_headless(
    world: World,
    out_dir: &Path,
    options: RunOptions<'_>,
) -> Result<RunReport, RecordError> {
    run_headless_with(world, out_dir, options, &mut [])
}

/// [`run_headless`] with `extra` observers after the recorder and the metrics (rendered
/// frames, say); an error from one ends the run with that error.
pub fn run_headless_with(
    world: World,
    out_dir: &Path,
    options: RunOptions<'_>,
    extra: Observers,
) -> Result<RunReport, RecordError> {
    io(std::fs::create_dir_all(out_dir), "cannot create", out_dir)?;
    let sim = Sim::with_controllers(world, options.controllers)?;
    let mut recorder = io(Recorder::create(out_dir, &sim), "cannot write", out_dir)?;
    let mut metrics = Metrics::for_every_robot(&sim);
    let mut progress = Progress::new(options.progress, &sim);
    let started = Instant::now();
    let mut runner = Runner::new(sim);
    let end = {
        let mut observers: Vec<&mut dyn Observer> =
            vec![&mut recorder, &mut metrics, &mut progress];
        observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
        runner.run_to_end(&mut observers, options.stop)
    }
    .map_err(|source| RecordError::Observer {
        path: out_dir.to_path_buf(),
        source,
    })?;
    let wall_time_s = started.elapsed().as_secs_f64();
    let sim = runner.sim();
    let trace_rows = recorder.rows();
    let trace_path = io(recorder.finish(), "cannot finish", out_dir)?;

    let summary = Summary::of(
        sim,
        metrics,
        RunTiming {
            duration_s: sim.time_s(),
            trace_rows,
            wall_time_s,
            end,
        },
    );
    let summary_path = out_dir.join("summary.json");
    let partial = out_dir.join("summary.json.partial");
    let json = serde_json::to_string_pretty(&summary).expect("the summary serialises");
    io(
        std::fs::write(&partial, json + "\n"),
        "cannot write",
        &partial,
    )?;
    io(
        std::fs::rename(&partial, &summary_path),
        "cannot rename",
        &partial,
    )?;
    Ok(RunReport {
        summary,
        trace: trace_path,
        summary_path,
    })
}

/// Runs `world` to its end (or its divergence) and returns its summary without writing any
/// file: the metrics of a run, as `summary.json` would hold them (sweeps use this).
pub fn run_metrics(world: World, options: RunOptions<'_>) -> Result<Summary, RecordError> {
    let sim = Sim::with_controllers(world, options.controllers)?;
    let mut metrics = Metrics::for_every_robot(&sim);
    let mut ticks = TickCount(0);
    let started = Instant::now();
    let mut runner = Runner::new(sim);
    let end = runner
        .run_to_end(&mut [&mut metrics, &mut ticks], options.stop)
        .map_err(|source| RecordError::Observer {
            path: PathBuf::new(),
            source,
        })?;
    let sim = runner.sim();
    Ok(Summary::of(
        sim,
        metrics,
        RunTiming {
            duration_s: sim.time_s(),
            trace_rows: ticks.0,
            wall_time_s: started.elapsed().as_secs_f64(),
            end,
        },
    ))
}

/// Counts control ticks (the rows a trace would have).
struct TickCount(u64);

impl Observer for TickCount {
    fn on_tick(&mut self, _: &Sim) -> Result<(), ObserverError> {
        self.0 += 1;
        Ok(())
    }
}

/// A progress bar on a terminal, shown once a run has taken a second.
struct Progress {
    enabled: bool,
    bar: Option<indicatif::ProgressBar>,
    started: Instant,
    total_steps: u64,
}

impl Progress {
    fn new(enabled: bool, sim: &Sim) -> Progress {
        Progress {
            enabled,
            bar: None,
            started: Instant::now(),
            total_steps: (sim.world().spec.run.duration_s / sim.dt_s()).round() as u64,
        }
    }
}

impl Observer for Progress {
    fn on_step(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        // The step about to be taken is number step_index + 1.
        let step = sim.step_index() + 1;
        if !self.enabled || !step.is_multiple_of(512) {
            return Ok(());
        }
        if self.bar.is_none() {
            if self.started.elapsed() < Duration::from_secs(1) || !std::io::stderr().is_terminal() {
                return Ok(());
            }
            let b = indicatif::ProgressBar::new(self.total_steps);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} steps (eta {eta})",
                )
                .expect("a valid template"),
            );
            self.bar = Some(b);
        }
        if let Some(b) = &self.bar {
            b.set_position(step);
        }
        Ok(())
    }

    fn on_end(&mut self, _: &Sim) -> Result<(), ObserverError> {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
        Ok(())
    }
}
