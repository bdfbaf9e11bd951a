//! Recorded headless runs: `trace.csv` (one row per control tick) and `summary.json`
//! (provenance, timing and metrics). Files are written under temporary names and renamed
//! when complete; an interrupted or diverged run still leaves a valid, flushed trace (up to
//! its last finite tick) and says so in `outcome`.

mod checkpoint;
mod crowd_csv;
pub mod foxglove;
mod output_size;
mod recorder;
pub mod replay;
mod summary;
mod trace;

pub use checkpoint::{CHECKPOINT_FILE, Checkpoint, CheckpointError, state_bytes};
pub use crowd_csv::CrowdWriter;
pub use output_size::{estimated_output_bytes, free_space_bytes, human_bytes};
pub use recorder::{FileMark, FinishError, Recorder, Synced, resume_file};
use summary::write_summary;
pub use summary::{Resumed, RobotSummary, RunTiming, Summary, WorldInfo};
pub use trace::{TraceWriter, columns, trace_file_name, trace_row};

use crate::files::{FileContext, FileError, WriteStopped, ensure_writable_dir};
use crate::metrics::Metrics;
use crate::runner::{Observer, ObserverError, Observers, Outcome, RunEnd, Runner};
use crate::sim::{ExternalControllers, Sim, SimError};
use crate::world::World;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::time::{Duration, Instant};

/// Options of a headless run.
#[derive(Default)]
pub struct RunOptions<'a> {
    /// Show a progress bar on a terminal once the run has taken a second.
    pub progress: bool,
    /// Set from elsewhere (a Ctrl-C handler) to stop the run cleanly.
    pub stop: Option<&'a AtomicBool>,
    /// Controllers for the robots whose world says `kind = "external"`, by robot id.
    pub controllers: ExternalControllers,
    /// Write `OUT/checkpoint.bin` every this many simulated seconds, and when the run is
    /// stopped (Ctrl-C); [`resume_headless`] continues from it.
    pub checkpoint_every_s: Option<f64>,
    /// Also write `OUT/run.mcap` for Foxglove ([`foxglove`]). A resumed run cannot continue
    /// one: [`resume_headless`] refuses this option, and leaves a stopped run's `run.mcap`
    /// as it was (the run up to where it stopped).
    pub mcap: bool,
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
    /// The run's traces would not fit in the free space of the output folder.
    #[error(
        "the run would write about {} into {}, which has {} free: shorten run.duration_s \
         (or pass --duration), write crowd.csv less often (crowd.trace_every_ticks), or \
         choose another output folder",
        human_bytes(*need_bytes), path.display(), human_bytes(*free_bytes)
    )]
    NoRoom {
        /// The output folder.
        path: PathBuf,
        /// The estimated size of the traces, bytes.
        need_bytes: u64,
        /// Free space for this user in the output folder, bytes.
        free_bytes: u64,
    },
    /// A file of the run could not be written mid-run (a full disk, an I/O error): the run
    /// stopped; its files keep their `.partial` names and end at their last complete row.
    // `stopped` is not marked as the source: its text is already this error's text, and a
    // report would print it twice.
    #[error("{stopped}{}", summary_note(summary_path.as_deref()))]
    WriteStopped {
        /// Which file, when, and how many rows it keeps.
        stopped: WriteStopped,
        /// `summary.json` with `"outcome": "write_failed"`, if it could still be written.
        summary_path: Option<PathBuf>,
    },
    /// A finished file could not be renamed to its final name.
    #[error(transparent)]
    Finish(#[from] FinishError),
    /// A checkpoint could not be written or resumed from.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// `run.mcap` cannot be continued from a checkpoint.
    #[error(
        "run.mcap cannot be continued from a checkpoint: it is written in one pass; resume \
         without it (a stopped run's run.mcap covers the run up to the stop), or run the world \
         again with --mcap"
    )]
    McapNotResumable,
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

fn summary_note(summary_path: Option<&Path>) -> String {
    match summary_path {
        Some(p) => format!(" ({} says \"outcome\": \"write_failed\")", p.display()),
        None => " (summary.json could not be written either)".to_string(),
    }
}

pub(super) fn io<T>(
    r: std::io::Result<T>,
    action: &'static str,
    path: &Path,
) -> Result<T, RecordError> {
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
    /// Path of `run.mcap`, when the run wrote one.
    pub mcap: Option<PathBuf>,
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
    // An output folder that cannot be written fails here, before the run starts.
    ensure_writable_dir(out_dir)?;
    // Refuse up front rather than fill the disk and fail hours in.
    let need_bytes = estimated_output_bytes(&world.spec);
    if let Some(free_bytes) = free_space_bytes(out_dir)
        && need_bytes > free_bytes
    {
        return Err(RecordError::NoRoom {
            path: out_dir.to_path_buf(),
            need_bytes,
            free_bytes,
        });
    }
    let checkpoint_every_s = options.checkpoint_every_s;
    let sim = Sim::with_controllers(world, options.controllers)?;
    let plan = match checkpoint_every_s {
        Some(every_s) => {
            // A controller that cannot be checkpointed fails now, not at the first checkpoint.
            sim.save_state().map_err(CheckpointError::from)?;
            Some(checkpoint::Plan::new(every_s, out_dir, &sim, 0.0))
        }
        None => None,
    };
    let mut recorder = io(Recorder::create(out_dir, &sim), "cannot write", out_dir)?;
    if options.mcap {
        recorder = recorder.with_mcap(out_dir, &sim)?;
    }
    let recording = checkpoint::Recording {
        recorder,
        metrics: Metrics::for_every_robot(&sim),
        plan,
    };
    drive(
        Runner::new(sim),
        recording,
        out_dir,
        options.progress,
        options.stop,
        extra,
        None,
    )
}

/// Continues the run saved in the checkpoint at `checkpoint` into `out_dir`: its files are
/// taken up where the checkpoint left them (cut back in the checkpoint's own folder, or copied
/// from there into another) and the run goes on to its end, so `trace.csv`, `crowd.csv` and the
/// metrics are byte-identical to those of a run that was never stopped. The resumed run goes
/// on checkpointing at `options.checkpoint_every_s`, or at the interval of the checkpoint.
/// External controllers must be supplied again, in the state the checkpoint restores.
pub fn resume_headless(
    checkpoint: &Path,
    out_dir: &Path,
    options: RunOptions<'_>,
) -> Result<RunReport, RecordError> {
    if options.mcap {
        return Err(RecordError::McapNotResumable);
    }
    let saved = Checkpoint::read(checkpoint)?;
    ensure_writable_dir(out_dir)?;
    let sim = saved.restore(options.controllers)?;
    let source_dir = match checkpoint.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    };
    let recorder = io(
        Recorder::resume(out_dir, source_dir, &sim, saved.files()),
        "cannot resume the run's files into",
        out_dir,
    )?;
    let every_s = options.checkpoint_every_s.unwrap_or(saved.every_s());
    let recording = checkpoint::Recording {
        recorder,
        metrics: saved.metrics()?,
        plan: Some(checkpoint::Plan::new(
            every_s,
            out_dir,
            &sim,
            saved.wall_time_s(),
        )),
    };
    let resumed = Resumed {
        checkpoint: checkpoint.display().to_string(),
        at_s: saved.at_s(),
    };
    drive(
        Runner::resume(sim),
        recording,
        out_dir,
        options.progress,
        options.stop,
        &mut [],
        Some((resumed, &saved)),
    )
}

/// Runs a recorded run to its end and writes its summary.
fn drive(
    mut runner: Runner,
    mut recording: checkpoint::Recording,
    out_dir: &Path,
    progress: bool,
    stop: Option<&AtomicBool>,
    extra: Observers,
    resumed: Option<(Resumed, &Checkpoint)>,
) -> Result<RunReport, RecordError> {
    let mut progress = Progress::new(progress, runner.sim());
    let started = Instant::now();
    let (resumed, checkpoint) = resumed.unzip();
    let end = {
        let mut observers: Vec<&mut dyn Observer> = vec![&mut recording, &mut progress];
        observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
        match checkpoint {
            // A checkpoint is untrusted input: a state that breaks a later step is an error
            // naming the file, not a panic.
            Some(checkpoint) => checkpoint.guard(&mut runner, |runner| {
                runner.run_to_end(&mut observers, stop)
            }),
            None => Ok(runner.run_to_end(&mut observers, stop)),
        }
    };
    let end = match end {
        Ok(end) => end,
        Err(inconsistent) => {
            recording.recorder.abandon(runner.sim().time_s());
            return Err(inconsistent.into());
        }
    };
    // A run stopped from outside leaves a checkpoint where it stopped.
    if matches!(end, Ok(RunEnd::Interrupted)) && recording.plan.is_some() {
        recording.checkpoint(runner.sim())?;
    }
    let wall_time_s = match &recording.plan {
        Some(plan) => plan.wall_time_s(),
        None => started.elapsed().as_secs_f64(),
    };
    let checkpoint_path = recording
        .plan
        .as_ref()
        .filter(|p| p.written > 0 || resumed.is_some())
        .map(|_| out_dir.join(CHECKPOINT_FILE).display().to_string());
    let checkpoint::Recording {
        recorder, metrics, ..
    } = recording;
    let sim = runner.sim();
    let trace_rows = recorder.rows();
    let mcap = recorder.mcap_path();
    let timing = |end| RunTiming {
        duration_s: sim.time_s(),
        trace_rows,
        wall_time_s,
        end,
    };
    let stopped = match end {
        Ok(end) => match recorder.finish(sim.time_s()) {
            Ok(trace) => Ok((trace, end)),
            Err(FinishError::Write(w)) => Err(Ok(w)),
            Err(e @ FinishError::File(_)) => return Err(e.into()),
        },
        Err(source) => {
            recorder.abandon(sim.time_s());
            match source.downcast::<WriteStopped>() {
                Ok(w) => Err(Ok(*w)),
                Err(source) => Err(Err(source)),
            }
        }
    };
    let (trace_path, end) = match stopped {
        Ok(done) => done,
        Err(failure) => {
            // The run stopped early: say so in summary.json (the metrics cover the time before
            // the failure) if it can still be written, and keep the `.partial` names.
            let mut metrics = metrics;
            for m in &mut metrics {
                m.finish(sim);
            }
            let mut summary = Summary::of(sim, metrics, timing(RunEnd::Completed));
            summary.outcome = Outcome::WriteFailed;
            summary.resumed_from = resumed;
            summary.checkpoint = checkpoint_path;
            summary.error = Some(match &failure {
                Ok(w) => w.to_string(),
                Err(other) => other.to_string(),
            });
            let summary_path = write_summary(out_dir, &summary).ok();
            return Err(match failure {
                Ok(stopped) => RecordError::WriteStopped {
                    stopped,
                    summary_path,
                },
                Err(source) => RecordError::Observer {
                    path: out_dir.to_path_buf(),
                    source,
                },
            });
        }
    };

    let mut summary = Summary::of(sim, metrics, timing(end));
    summary.resumed_from = resumed;
    summary.checkpoint = checkpoint_path;
    let summary_path = write_summary(out_dir, &summary)?;
    Ok(RunReport {
        summary,
        trace: trace_path,
        summary_path,
        mcap,
    })
}

/// Runs `world` to its end (or its divergence) and returns its summary without writing any
/// file: the metrics of a run, as `summary.json` would hold them (sweeps use this).
pub fn run_metrics(world: World, options: RunOptions<'_>) -> Result<Summary, RecordError> {
    run_metrics_with(world, options, &mut [])
}

/// [`run_metrics`], with `observer` shown every step and tick too (a lesson keeps the trace
/// it quotes this way, without writing it to a file).
pub fn run_metrics_observed(
    world: World,
    options: RunOptions<'_>,
    observer: &mut dyn Observer,
) -> Result<Summary, RecordError> {
    run_metrics_with(world, options, &mut [observer])
}

/// [`run_metrics`] with `extra` observers after the metrics (the benchmark suite's episode
/// metrics, say); an error from one ends the run with that error.
pub fn run_metrics_with(
    world: World,
    options: RunOptions<'_>,
    extra: Observers,
) -> Result<Summary, RecordError> {
    let sim = Sim::with_controllers(world, options.controllers)?;
    let mut metrics = Metrics::for_every_robot(&sim);
    let mut ticks = TickCount(0);
    let started = Instant::now();
    let mut runner = Runner::new(sim);
    let end = {
        let mut observers: Vec<&mut dyn Observer> = vec![&mut metrics, &mut ticks];
        observers.extend(extra.iter_mut().map(|o| &mut **o as &mut dyn Observer));
        runner.run_to_end(&mut observers, options.stop)
    }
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
