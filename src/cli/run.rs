//! `proxemic run` (a headless run to the end, optionally with frames and an animation) and
//! `proxemic snapshot` (one moment of a world as a PNG).

use super::Overrides;
use super::shared::{camera_for, load, load_with_set, print_run};
use miette::{IntoDiagnostic, Result, WrapErr};
use proxemic::record::{
    RunOptions, estimated_output_bytes, human_bytes, resume_headless, run_headless,
    run_headless_with,
};
use proxemic::render::{
    AnimationFormat, AnimationOutputs, AnimationWriter, Capture, Layers, Offscreen, RenderError,
};
use proxemic::runner::{self, Outcome};
use proxemic::sim::Sim;
use proxemic::view::{self, Traces};
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set by Ctrl-C: the run stops at its next step and writes what it has.
static STOP: AtomicBool = AtomicBool::new(false);

/// What `proxemic run` renders besides the trace and the summary.
pub struct RunFrames {
    /// Write a PNG every this many control ticks into `OUT/frames/`.
    pub every_ticks: Option<u64>,
    /// Write `OUT/animation.gif`.
    pub animation: bool,
    /// Image size, `[width, height]` pixels.
    pub size_px: [u32; 2],
    /// Follow the robot at this zoom, pixels per metre, instead of fitting the arena.
    pub follow_px_per_m: Option<f64>,
    /// Draw the labels layer and the legend.
    pub labels: bool,
    /// Text size as a multiple of the default (`Frame::font_scale`).
    pub font_scale: f64,
    /// Also write `OUT/run.mcap` for Foxglove.
    pub mcap: bool,
}

/// The layers of `run`'s and `snapshot`'s images: all, the labels and legend as asked.
pub(super) fn layers(labels: bool) -> Layers {
    Layers {
        labels,
        legend: labels,
        ..Layers::default()
    }
}

/// The exit code of a run whose state diverged (0 completed or interrupted, 1 an error, 2 a
/// usage error from clap).
pub const EXIT_DIVERGED: u8 = 3;

/// The exit code for a run that ended with `outcome`.
fn exit_code(outcome: Outcome) -> ExitCode {
    match outcome {
        Outcome::Diverged => ExitCode::from(EXIT_DIVERGED),
        // Ctrl-C is the user's own choice; the summary says `interrupted`.
        Outcome::Completed | Outcome::Interrupted => ExitCode::SUCCESS,
        // A failed write is an error (exit 1) before a report is made; kept for completeness.
        Outcome::WriteFailed => ExitCode::FAILURE,
    }
}

/// Runs the world at `path` headless into `out`, rendering frames only when asked for; the
/// exit code says how it ended ([`EXIT_DIVERGED`] for a divergence).
pub fn run(
    path: &Path,
    out: &Path,
    frames: &RunFrames,
    checkpoint_every_s: Option<f64>,
    set: &[String],
    overrides: &Overrides,
) -> Result<ExitCode> {
    let world = load_with_set(path, set, overrides)?;
    if checkpoint_every_s.is_some() && (frames.every_ticks.is_some() || frames.animation) {
        return Err(miette::miette!(
            help = "run with --checkpoint-every for the traces, then render with `proxemic snapshot` or a second run",
            "--checkpoint-every resumes traces and metrics, not rendered frames: drop --frames/--animation or --checkpoint-every"
        ));
    }
    outln!(
        "{}: {} s simulated; traces of about {} into {}",
        world.name(),
        world.spec.run.duration_s,
        human_bytes(estimated_output_bytes(&world.spec)),
        out.display()
    );
    let options = RunOptions {
        mcap: frames.mcap,
        ..interruptible(checkpoint_every_s)?
    };
    if frames.every_ticks.is_none() && !frames.animation {
        // Headless runs never touch the GPU unless frames are asked for.
        let report = run_headless(world, out, options).into_diagnostic()?;
        print_run(&report);
        return Ok(exit_code(report.summary.outcome));
    }
    let every = frames.every_ticks.unwrap_or(5);
    // `run` writes a GIF whether or not ffmpeg is on PATH: its file name is documented.
    let outputs = AnimationOutputs {
        png_dir: frames.every_ticks.map(|_| out.join("frames")),
        animation: frames
            .animation
            .then(|| (out.join("animation.gif"), AnimationFormat::Gif)),
        fps: world.spec.run.control_hz / every as f64,
    };
    std::fs::create_dir_all(out)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot create {}", out.display()))?;
    let offscreen = Offscreen::new(frames.size_px).into_diagnostic()?;
    tracing::info!("rendering on {}", offscreen.gpu().describe());
    let writer = AnimationWriter::create(outputs, offscreen.size_px()).into_diagnostic()?;
    let camera = camera_for(frames.follow_px_per_m);
    let mut recorder = FrameCapture {
        capture: Capture::new(offscreen, camera, writer, every),
        layers: layers(frames.labels),
        traces: Traces::default(),
        font_scale: frames.font_scale,
    };
    let report = run_headless_with(world, out, options, &mut [&mut recorder]).into_diagnostic()?;
    let written = recorder.finish().into_diagnostic()?;
    print_run(&report);
    if frames.every_ticks.is_some() {
        outln!(
            "  wrote {written} frame(s) into {}",
            out.join("frames").display()
        );
    }
    if frames.animation {
        outln!("  wrote {}", out.join("animation.gif").display());
    }
    Ok(exit_code(report.summary.outcome))
}

/// Continues the run saved at `checkpoint` into `out`; the exit code says how it ended, as
/// for [`run`].
pub fn resume(checkpoint: &Path, out: &Path, checkpoint_every_s: Option<f64>) -> Result<ExitCode> {
    let options = interruptible(checkpoint_every_s)?;
    let report =
        quietly_unwinding(|| resume_headless(checkpoint, out, options))?.into_diagnostic()?;
    print_run(&report);
    Ok(exit_code(report.summary.outcome))
}

/// Runs `f` with the panic hook's message held back. A checkpoint is untrusted input, and
/// `resume_headless` turns a state that breaks a step into an error naming the file, so
/// the hook's "panicked at" line would only repeat that error as if it were a crash. A panic
/// that still escapes is reported here, with its message, as a bug.
fn quietly_unwinding<T>(f: impl FnOnce() -> T) -> Result<T> {
    let held = std::sync::Arc::new(std::sync::Mutex::new(None::<String>));
    let default = std::panic::take_hook();
    let keep = held.clone();
    std::panic::set_hook(Box::new(move |info| {
        if let Ok(mut held) = keep.lock() {
            *held = Some(info.to_string());
        }
    }));
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    std::panic::set_hook(default);
    outcome.map_err(|_| {
        let message = held.lock().ok().and_then(|m| m.clone()).unwrap_or_default();
        miette::miette!(
            "proxemic failed while resuming ({message}): this is a bug, please report it"
        )
    })
}

/// The options of a run from the command line: a progress bar, Ctrl-C stopping it cleanly
/// (and checkpointing it, with `checkpoint_every_s`).
fn interruptible(checkpoint_every_s: Option<f64>) -> Result<RunOptions<'static>> {
    ctrlc::set_handler(|| STOP.store(true, Ordering::Relaxed))
        .into_diagnostic()
        .wrap_err("cannot install the Ctrl-C handler")?;
    Ok(RunOptions {
        progress: true,
        stop: Some(&STOP),
        checkpoint_every_s,
        ..RunOptions::default()
    })
}

/// What `proxemic snapshot` shows.
pub struct SnapshotView {
    /// Simulation time to show, s.
    pub at_s: f64,
    /// Image size, `[width, height]` pixels.
    pub size_px: [u32; 2],
    /// Follow the robot at this zoom, pixels per metre, instead of fitting the arena.
    pub follow_px_per_m: Option<f64>,
    /// Seconds of path history drawn behind everyone.
    pub trace_s: f64,
    /// Draw the labels layer and the legend.
    pub labels: bool,
    /// Text size as a multiple of the default (`Frame::font_scale`).
    pub font_scale: f64,
}

/// Simulates the world at `path` up to `shot.at_s` and writes that moment to the PNG `out`.
pub fn snapshot(path: &Path, out: &Path, shot: &SnapshotView, overrides: &Overrides) -> Result<()> {
    let world = load(path, overrides)?;
    let mut traces = Traces::new(shot.trace_s);
    let sim = runner::simulate_to(world, shot.at_s, &mut [&mut traces])
        .map_err(|e| miette::miette!("{e}"))?;
    let mut frame = view::build_frame(&sim, &layers(shot.labels), Some(&traces));
    frame.font_scale = Some(shot.font_scale);
    let camera = camera_for(shot.follow_px_per_m);
    let mut offscreen = Offscreen::new(shot.size_px).into_diagnostic()?;
    let image = offscreen.render(&frame, &camera).into_diagnostic()?;
    image.save_png(out).into_diagnostic()?;
    outln!(
        "wrote {} ({}x{}, t = {:.3} s, {})",
        out.display(),
        shot.size_px[0],
        shot.size_px[1],
        sim.time_s(),
        offscreen.gpu().describe()
    );
    Ok(())
}

/// Renders a run's frames as it goes, joining the core's view (`&Sim` -> `Frame`) to the
/// renderer's [`Capture`] (`Frame` -> pixels), which know nothing of each other: the traces at
/// every control tick, and the due ticks drawn into PNGs and/or an animation.
pub(super) struct FrameCapture {
    pub(super) capture: Capture,
    pub(super) layers: Layers,
    pub(super) traces: Traces,
    /// Text size as a multiple of the default.
    pub(super) font_scale: f64,
}

impl FrameCapture {
    /// Records the traces and, when due, renders and writes a frame.
    fn tick(&mut self, sim: &Sim) -> std::result::Result<(), RenderError> {
        self.traces.record(sim);
        if self.capture.due() {
            let mut frame = view::build_frame(sim, &self.layers, Some(&self.traces));
            frame.font_scale = Some(self.font_scale);
            self.capture.push(&frame)?;
        }
        Ok(())
    }

    /// Finishes the outputs and returns the number of frames written.
    pub(super) fn finish(self) -> std::result::Result<u64, RenderError> {
        self.capture.finish()
    }
}

/// A capture renders at every control tick it is due.
impl runner::Observer for FrameCapture {
    fn on_tick(&mut self, sim: &Sim) -> std::result::Result<(), runner::ObserverError> {
        Ok(self.tick(sim)?)
    }
}
