//! `proxemic compare`: one world run with several controllers, their metrics printed side by
//! side (a table) and their robot paths drawn over the world in one image (`compare.png`).

use super::Overrides;
use super::shared::{load, read_columns};
use miette::{IntoDiagnostic, Result};
use proxemic::experiment::{self, CompareOptions, CompareRun};
use proxemic::math::Pose2;
use proxemic::metrics::Metrics;
use proxemic::render::frame::Rgba;
use proxemic::render::{Camera, Image, Offscreen};
use proxemic::runner;
use proxemic::view::{self, Traces};
use proxemic::world::{ControllerKind, World};
use std::path::{Path, PathBuf};

/// How one row of the comparison table is read from a run's metrics: a number (None where
/// the run has none, for example no settling), its decimals, and what to print for none.
struct MetricRow {
    label: &'static str,
    value: fn(&Metrics) -> Option<f64>,
    decimals: usize,
    none: &'static str,
}

const fn row(
    label: &'static str,
    value: fn(&Metrics) -> Option<f64>,
    decimals: usize,
    none: &'static str,
) -> MetricRow {
    MetricRow {
        label,
        value,
        decimals,
        none,
    }
}

/// The table's rows.
const ROWS: [MetricRow; 11] = [
    row(
        "settling time (s)",
        |m| m.following.as_ref().and_then(|f| f.settling_time_s),
        2,
        "never",
    ),
    row(
        "rho error RMS after settling (m)",
        |m| m.following.as_ref().and_then(|f| f.rho_error_rms_m),
        3,
        "-",
    ),
    row(
        "rho error RMS, whole run (m)",
        |m| m.following.as_ref().and_then(|f| f.rho_error_rms_run_m),
        3,
        "-",
    ),
    row(
        "closest bystander (m)",
        |m| Some(m.bystanders.closest_m).filter(|v| v.is_finite()),
        3,
        "-",
    ),
    row(
        "min rho (m)",
        |m| m.following.as_ref().map(|f| f.min_rho_m),
        3,
        "-",
    ),
    row(
        "intimate-zone entries",
        |m| m.following.as_ref().map(|f| f.intimate_zone_entries as f64),
        0,
        "-",
    ),
    row(
        "threshold-zone entries",
        |m| {
            m.following
                .as_ref()
                .map(|f| f.threshold_zone_entries as f64)
        },
        0,
        "-",
    ),
    row(
        "collisions",
        |m| Some(m.collisions.iter().map(|c| c.count).sum::<u64>() as f64),
        0,
        "-",
    ),
    row(
        "min obstacle clearance (m)",
        |m| Some(m.motion.min_obstacle_clearance_m),
        3,
        "-",
    ),
    row(
        "peak |w| (rad/s)",
        |m| Some(m.motion.peak_turn_rate_radps),
        2,
        "-",
    ),
    row(
        "peak jerk (m/s^3)",
        |m| Some(m.motion.peak_jerk_mps3),
        1,
        "-",
    ),
];

/// The controllers `compare` takes: every kind but `external`, whose controller lives in
/// Python (`proxemic.run` with `controllers=`).
fn comparable() -> Vec<&'static str> {
    ControllerKind::ALL
        .iter()
        .filter(|k| **k != ControllerKind::External)
        .map(|k| k.as_str())
        .collect()
}

/// Runs the world at `path` once per controller in `names` (on `seeds` seeds, and with the
/// target's walk fixed from a reference run when `fixed_target`) into `out` (by default
/// `out/compare-<world>/`), prints the metrics side by side and writes `compare.png`; a
/// missing GPU costs only the image. Failed runs are an error after everything is written.
pub fn compare(
    path: &Path,
    names: &[String],
    out: Option<PathBuf>,
    seeds: Option<u64>,
    fixed_target: bool,
    overrides: &Overrides,
) -> Result<()> {
    let world = load(path, overrides)?;
    let kinds = names
        .iter()
        .map(|n| match ControllerKind::from_name(n.trim()) {
            Some(ControllerKind::External) => Err(miette::miette!(
                "controller \"external\" is driven from Python: compare it with proxemic.run \
                 (controllers={{...}}) beside these; compare takes {}",
                comparable().join(", ")
            )),
            Some(k) => Ok(k),
            None => Err(miette::miette!(
                "unknown controller {n:?}; known: {}",
                comparable().join(", ")
            )),
        })
        .collect::<Result<Vec<_>>>()?;
    if fixed_target && world.target_index().is_none() {
        miette::bail!("--fixed-target: {} has no target person", path.display());
    }
    let out = out.unwrap_or_else(|| PathBuf::from("out").join(format!("compare-{}", world.name())));
    let s0 = world.spec.run.seed;
    let options = CompareOptions {
        seeds: seeds.map(|n| (0..n).map(|k| s0.wrapping_add(k)).collect()),
        fixed_target,
    };
    let comparison = experiment::compare(&world, &kinds, &options, &out).into_diagnostic()?;
    let runs = &comparison.runs;
    let shown: Vec<ControllerKind> = kinds
        .iter()
        .copied()
        .filter(|k| runs.iter().any(|r| r.kind == *k))
        .collect();
    let title = match seeds {
        Some(n) => format!("{} ({n} seeds from {s0})", world.name()),
        None => world.name(),
    };
    let width = if seeds.is_some() { 22 } else { 16 };
    out!("{title:<34}");
    for k in &shown {
        out!("{:>width$}", k.as_str());
    }
    outln!();
    // A diverged run's metrics cover only the time before it: say so above them.
    out!("{:<34}", "outcome");
    for k in &shown {
        let of: Vec<&CompareRun> = runs.iter().filter(|r| r.kind == *k).collect();
        let diverged = of
            .iter()
            .filter(|r| r.summary.diverged_at_s.is_some())
            .count();
        let outcome = match (seeds, of.first()) {
            (None, Some(r)) => match r.summary.diverged_at_s {
                Some(t) => format!("diverged at {t:.2}"),
                None => r.summary.outcome.as_str().to_string(),
            },
            _ if diverged > 0 => format!("{diverged}/{} diverged", of.len()),
            _ => format!("{} runs", of.len()),
        };
        out!("{outcome:>width$}");
    }
    outln!();
    for r in &ROWS {
        out!("{:<34}", r.label);
        for k in &shown {
            let values: Vec<Option<f64>> = runs
                .iter()
                .filter(|run| run.kind == *k)
                .map(|run| (r.value)(&run.summary.metrics))
                .collect();
            out!("{:>width$}", cell(r, &values, seeds.is_some()));
        }
        outln!();
    }
    if seeds.is_some() {
        outln!("(mean +- half the 95% interval over seeds; (k/n): only k of n runs have a value)");
    }
    outln!("wrote {}", out.join("compare.csv").display());
    if seeds.is_some() {
        outln!("wrote {}", out.join("compare_summary.csv").display());
    }
    for (seed, walk) in &comparison.target_walks {
        outln!(
            "seed {seed}: every controller followed the walk in {}",
            walk.display()
        );
    }
    // `{e}`: the error's own message, without the causes a report would list below it.
    let first_seed: Vec<CompareRun> = runs
        .iter()
        .filter(|r| r.seed == runs[0].seed)
        .cloned()
        .collect();
    if !first_seed.is_empty() {
        match compare_image(&world, &first_seed, &out.join("compare.png")) {
            Ok(()) => outln!("wrote {}", out.join("compare.png").display()),
            Err(e) => errln!("no compare.png: {e}"),
        }
    }
    if !comparison.failed.is_empty() {
        for (kind, seed, why) in comparison.failed.iter().take(5) {
            errln!("  {} (seed {seed}) failed: {why}", kind.as_str());
        }
        miette::bail!(
            "{} of {} runs failed (the others are written in {})",
            comparison.failed.len(),
            comparison.failed.len() + runs.len(),
            out.display()
        );
    }
    Ok(())
}

/// One table cell: the value of one run, or the mean and interval of several.
fn cell(row: &MetricRow, values: &[Option<f64>], several: bool) -> String {
    let d = row.decimals;
    if !several {
        return match values.first().copied().flatten() {
            Some(v) => format!("{v:.d$}"),
            None => row.none.to_string(),
        };
    }
    let present: Vec<f64> = values.iter().flatten().copied().collect();
    match experiment::t_interval(&present) {
        None => row.none.to_string(),
        Some(i) => {
            let d = d.max(1);
            let text = format!("{:.d$} +- {:.d$}", i.mean, i.half_width);
            if present.len() < values.len() {
                format!("{text} ({}/{})", present.len(), values.len())
            } else {
                text
            }
        }
    }
}

/// The colours of the compared paths, in run order, with their names for the terminal:
/// Okabe-Ito, skipping the colours the scene already uses for people and the robot.
const PATH_COLORS: [(Rgba, &str); 6] = [
    (Rgba::rgb8(0xd5, 0x5e, 0x00), "vermillion"),
    (Rgba::rgb8(0x00, 0x9e, 0x73), "bluish green"),
    (Rgba::rgb8(0xcc, 0x79, 0xa7), "reddish purple"),
    (Rgba::rgb8(0x56, 0xb4, 0xe9), "sky blue"),
    (Rgba::rgb8(0xf0, 0xe4, 0x42), "yellow"),
    (Rgba::rgb8(0x00, 0x00, 0x00), "black"),
];

/// `compare.png`: the world at its end with every controller's robot path in its own colour.
/// Where people react to the robot ([`experiment::people_react`]) each controller met its own
/// target and crowd, so each gets its own panel with its own people; otherwise one picture
/// holds every path over the people they all met.
fn compare_image(world: &World, runs: &[CompareRun], file: &Path) -> Result<()> {
    let paths = runs
        .iter()
        .zip(PATH_COLORS.iter().cycle())
        .map(|(run, (color, _))| {
            Ok((
                *color,
                run.kind.as_str().to_string(),
                robot_path(&run.dir.join("trace.csv"))?,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let size_px = [1280, 720];
    let panels = experiment::people_react(world);
    let image = if panels {
        let n = runs.len() as u32;
        let cols = (n as f64).sqrt().ceil() as u32;
        let rows = n.div_ceil(cols);
        let panel_px = [size_px[0] / cols, size_px[1] / rows];
        let mut offscreen = Offscreen::new(panel_px).into_diagnostic()?;
        let mut canvas = Image {
            size_px,
            rgba: vec![255; (size_px[0] * size_px[1] * 4) as usize],
        };
        for (k, (run, path)) in runs.iter().zip(&paths).enumerate() {
            let (sim, traces) = at_end(&run.world)?;
            let frame = view::compare_frame(&sim, &traces, std::slice::from_ref(path));
            let panel = offscreen
                .render(&frame, &Camera::default())
                .into_diagnostic()?;
            let k = k as u32;
            blit(
                &mut canvas,
                &panel,
                [(k % cols) * panel_px[0], (k / cols) * panel_px[1]],
            );
        }
        canvas
    } else {
        let (sim, traces) = at_end(&runs[0].world)?;
        let frame = view::compare_frame(&sim, &traces, &paths);
        Offscreen::new(size_px)
            .into_diagnostic()?
            .render(&frame, &Camera::default())
            .into_diagnostic()?
    };
    image.save_png(file).into_diagnostic()?;
    let legend: Vec<String> = runs
        .iter()
        .zip(PATH_COLORS.iter().cycle())
        .map(|(r, (_, name))| format!("{} = {name}", r.kind.as_str()))
        .collect();
    let layout = if panels {
        " (one panel each: people react to the robot, so each met its own)"
    } else {
        ""
    };
    outln!("compare.png paths: {}{layout}", legend.join(", "));
    Ok(())
}

/// `world` simulated to its end (the run a comparison made, again: runs are deterministic),
/// with the whole history of everyone's paths.
fn at_end(world: &World) -> Result<(proxemic::sim::Sim, Traces)> {
    let mut traces = Traces::new(f64::INFINITY);
    let end = world.spec.run.duration_s;
    let sim = runner::simulate_to(world.clone(), end, &mut [&mut traces])
        .map_err(|e| miette::miette!("{e}"))?;
    Ok((sim, traces))
}

/// The robot's poses of a trace file, oldest first (NaN where a cell does not parse).
fn robot_path(trace: &Path) -> Result<Vec<Pose2>> {
    let rows = read_columns(trace, &["robot_x_m", "robot_y_m", "robot_theta_rad"])?;
    Ok(rows
        .into_iter()
        .map(|v| Pose2::new(v[0], v[1], v[2]))
        .collect())
}

/// Copies `panel` into `canvas` with its top-left corner at `at_px`, clipped to the canvas.
fn blit(canvas: &mut Image, panel: &Image, at_px: [u32; 2]) {
    let [cw, ch] = canvas.size_px;
    let [pw, ph] = panel.size_px;
    for y in 0..ph.min(ch.saturating_sub(at_px[1])) {
        let w = pw.min(cw.saturating_sub(at_px[0])) as usize * 4;
        let from = (y * pw) as usize * 4;
        let to = (((at_px[1] + y) * cw) + at_px[0]) as usize * 4;
        canvas.rgba[to..to + w].copy_from_slice(&panel.rgba[from..from + w]);
    }
}
