//! `proxemic render RUN_DIR`: frames and an animation of a recorded run, made afterwards,
//! also of a run whose robot was driven from Python (`kind = "external"`), which `proxemic
//! run` cannot draw because it has no such controller.
//!
//! The run is simulated again from its world and seed by the core's
//! [`proxemic::record::replay`] (which the Python package's `RunResult` uses too): built-in
//! controllers give the recorded run bit for bit, and each external robot is driven by the
//! commands of its trace. Every tick's robot pose is compared with the trace's, and the
//! largest difference is reported (and a warning given past 1 cm).

use super::run::{FrameCapture, RunFrames, layers};
use super::shared::{camera_for, load, read_columns};
use super::{Overrides, PlantArg};
use miette::{IntoDiagnostic, Result, WrapErr};
use proxemic::record::replay::{DRIFT_WARNING_M, REPLAY_COLUMNS, RecordedTick, Replay};
use proxemic::render::{AnimationFormat, AnimationOutputs, AnimationWriter, Capture, Offscreen};
use proxemic::view::Traces;
use proxemic::world::World;
use std::path::{Path, PathBuf};

/// Reads the ticks of a trace file, up to its first non-finite row (a diverged run's last
/// row: nothing after it can be replayed).
fn read_trace(path: &Path) -> Result<Vec<RecordedTick>> {
    let rows = read_columns(path, &REPLAY_COLUMNS)?;
    Ok(RecordedTick::from_rows(
        rows.into_iter().map(|v| [v[0], v[1], v[2], v[3], v[4]]),
    ))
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
    let name = world.name();
    let mut replay = Replay::new(world, recorded).map_err(|e| miette::miette!("{e}"))?;
    replay
        .run_until(end_s, &mut [&mut capture])
        .map_err(|e| miette::miette!("{e}"))?;
    let drift = replay.drift();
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
