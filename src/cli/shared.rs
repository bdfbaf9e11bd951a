//! Helpers more than one subcommand uses: loading a world with the command line's overrides,
//! rendering world errors, the camera of `--follow` and the report of a run.

use super::{Overrides, PlantArg};
use miette::{IntoDiagnostic, Result, WrapErr};
use proxemic::metrics::Metrics;
use proxemic::record::RunReport;
use proxemic::render::Camera;
use proxemic::runner::divergence::AgentKind;
use proxemic::runner::{Divergence, Outcome};
use proxemic::world::lesson::{Changes, variant_text};
use proxemic::world::{PlantKind, World, WorldError};
use std::path::Path;

/// A world error as miette renders it: the core's diagnostic, with a snippet and a caret.
pub fn world_report(err: WorldError) -> miette::Report {
    miette::Report::new(err)
}

/// Loads the world file at `path` and applies the `--seed`, `--duration` and `--plant`
/// overrides.
pub fn load(path: &Path, overrides: &Overrides) -> Result<World> {
    let mut world = World::load(path).map_err(world_report)?;
    apply_overrides(&mut world, overrides)?;
    Ok(world)
}

/// Applies the `--seed`, `--duration` and `--plant` overrides to `world`.
fn apply_overrides(world: &mut World, overrides: &Overrides) -> Result<()> {
    if let Some(seed) = overrides.seed {
        world.spec.run.seed = seed;
    }
    if let Some(d) = overrides.duration {
        // The file's own duration was checked when it loaded; this one bypasses that.
        if let Some(why) = proxemic::world::duration_problem(d) {
            miette::bail!("--duration {d}: {why}");
        }
        world.spec.run.duration_s = d;
    }
    if let Some(p) = overrides.plant {
        world.spec.plant = match p {
            PlantArg::Physics => PlantKind::Physics,
            PlantArg::Model => PlantKind::Model,
        };
    }
    Ok(())
}

/// The `--set PATH=VALUE` changes, in order, as a map of dotted paths (a later one of the
/// same path wins).
pub fn parse_sets(set: &[String]) -> Result<Changes> {
    set.iter()
        .map(|s| proxemic::experiment::parse_set(s).map_err(|e| miette::miette!("{e}")))
        .collect()
}

/// [`load`], with the `--set PATH=VALUE` changes applied to the file's text first (as a
/// sweep job applies them); a change that makes the world invalid says which and why.
pub fn load_with_set(path: &Path, set: &[String], overrides: &Overrides) -> Result<World> {
    if set.is_empty() {
        return load(path, overrides);
    }
    let changes = parse_sets(set)?;
    // The file as it is first: a problem of its own shows its line and column.
    let original = World::load(path).map_err(world_report)?;
    let text = std::fs::read_to_string(path)
        .map_err(|e| miette::miette!("cannot read {}: {e}", path.display()))?;
    // A lesson's own table is left out: a run ignores it, and its changes were made for
    // the world as shipped.
    let changed = variant_text(&text, &changes)
        .map_err(|e| miette::miette!("{}: --set: {e}", path.display()))?;
    let name = format!("{} with --set {}", path.display(), set.join(" --set "));
    let mut world = World::from_source(&name, &changed).map_err(world_report)?;
    // The changed world keeps the file's name for its summary.
    world.spec.name = Some(original.name());
    apply_overrides(&mut world, overrides)?;
    Ok(world)
}

/// Follows the robot at `follow` pixels per metre, else fits the arena.
pub fn camera_for(follow: Option<f64>) -> Camera {
    match follow {
        Some(px_per_m) => Camera::Follow { px_per_m },
        None => Camera::default(),
    }
}

/// Prints a run's summary: timing, the closest approaches, zone times, collisions and each
/// further robot's metrics, then where its files are. A diverged run prints what diverged
/// and the hint instead of the metrics, which would read as if the run were fine.
pub fn print_run(report: &RunReport) {
    let s = &report.summary;
    outln!(
        "{}{}: {:.2} s simulated in {:.3} s wall ({:.0}x real time), {} physics steps, {} trace rows",
        s.world.name,
        match s.outcome {
            Outcome::Completed => "",
            Outcome::Interrupted => " (INTERRUPTED)",
            Outcome::Diverged => " (DIVERGED)",
            Outcome::WriteFailed => " (WRITE FAILED)",
        },
        s.duration_s,
        s.wall_time_s,
        s.real_time_factor,
        s.physics_steps,
        s.trace_rows
    );
    outln!(
        "  plant {}, controller {}, seed {}",
        s.plant,
        s.controller,
        s.seed
    );
    if let Some(r) = &s.resumed_from {
        outln!("  resumed at t = {:.3} s from {}", r.at_s, r.checkpoint);
    }
    if let Some(m) = &report.mcap {
        outln!("  wrote {} (open it in Foxglove)", m.display());
    }
    if let Some(c) = &s.checkpoint {
        if s.outcome == Outcome::Interrupted {
            outln!(
                "  checkpoint written at the stop: `proxemic resume {c} --out DIR` continues the run"
            );
        } else {
            outln!("  latest checkpoint: {c}");
        }
    }
    if let Some(d) = &s.divergence {
        print_divergence(d);
        outln!(
            "  the trace stops at the last finite tick; summary.json's metrics cover 0 to {:.3} s",
            d.at_s
        );
        outln!(
            "  wrote {} and {}",
            report.trace.display(),
            report.summary_path.display()
        );
        return;
    }
    for m in &s.metrics.min_distance {
        outln!(
            "  closest to {:<12} {:.3} m at t = {:.2} s",
            m.id,
            m.min_distance_m,
            m.at_s
        );
    }
    let z = &s.metrics.target_zone_time;
    if s.metrics.min_distance.iter().any(|_| true) {
        outln!(
            "  time in the target's zones: intimate {:.2} s, personal {:.2} s, social {:.2} s, public {:.2} s",
            z.intimate_s,
            z.personal_s,
            z.social_s,
            z.public_s
        );
    }
    outln!("  collisions: {}", collisions_line(&s.metrics));
    for r in &s.robots {
        let f = r.metrics.following.as_ref();
        outln!(
            "  robot {}{} ({}): min rho {}, intimate-zone entries {}, collisions: {}; in {}",
            r.id,
            if r.ghost { " (ghost)" } else { "" },
            r.controller,
            f.map_or("-".to_string(), |f| format!("{:.3} m", f.min_rho_m)),
            f.map_or("-".to_string(), |f| f.intimate_zone_entries.to_string()),
            collisions_line(&r.metrics),
            r.trace
        );
    }
    outln!(
        "  wrote {} and {}",
        report.trace.display(),
        report.summary_path.display()
    );
}

/// The divergence of a run and what to change, on three lines.
pub fn print_divergence(d: &Divergence) {
    let who = match d.agent {
        AgentKind::Robot => "robot",
        AgentKind::Person => "person",
    };
    outln!(
        "  DIVERGED at t = {:.3} s (step {}): {who} {:?} {} = {}{}",
        d.at_s,
        d.step,
        d.id,
        d.quantity.as_str(),
        d.value,
        d.bound
            .map_or(String::new(), |b| format!(", beyond the bound {b:.2}"))
    );
    outln!("  hint: {}", d.hint);
}

/// `"none"`, or each kind of partner touched with its count and time.
fn collisions_line(m: &Metrics) -> String {
    let hits: Vec<String> = m
        .collisions
        .iter()
        .filter(|c| c.count > 0)
        .map(|c| format!("{} x{} ({:.2} s)", c.with, c.count, c.duration_s))
        .collect();
    if hits.is_empty() {
        "none".to_string()
    } else {
        hits.join(", ")
    }
}

/// The named columns of a CSV file (a trace), row by row, in the order of `names`; a cell
/// that is empty or not a number reads NaN. A missing column is an error naming the file.
pub fn read_columns(path: &Path, names: &[&str]) -> Result<Vec<Vec<f64>>> {
    let mut reader = csv::Reader::from_path(path)
        .into_diagnostic()
        .wrap_err_with(|| format!("cannot read {}", path.display()))?;
    let header = reader.headers().into_diagnostic()?.clone();
    let cols = names
        .iter()
        .map(|name| {
            header
                .iter()
                .position(|h| h == *name)
                .ok_or_else(|| miette::miette!("{}: no {name} column", path.display()))
        })
        .collect::<Result<Vec<_>>>()?;
    reader
        .records()
        .map(|record| {
            let record = record.into_diagnostic()?;
            Ok(cols
                .iter()
                .map(|&i| record[i].parse::<f64>().unwrap_or(f64::NAN))
                .collect())
        })
        .collect()
}
