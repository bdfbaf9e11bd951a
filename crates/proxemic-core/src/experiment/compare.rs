//! `compare`: one world run with several controllers, on one seed or the same several seeds,
//! and optionally with the target's walk fixed from a reference run, so that every controller
//! follows the same person.
//!
//! Where the target walks with the crowd model (`motion = "crowd"`) they react to the robot,
//! and so does a crowd: each controller then meets its own target walk and crowd, and a
//! comparison of one seed compares different situations as much as different controllers.
//! `seeds` averages over situations; `fixed_target` removes the target's reaction by replaying,
//! for every controller, the walk the target took in a reference run (the first controller's),
//! as a recorded walk (`motion = "replay"`) that reacts to nobody.

use super::{CsvRow, ExperimentError, metric_columns, with_controller, write_rows};
use crate::files::{FileContext, ensure_writable_dir};
use crate::record::{RunOptions, Summary, run_headless};
use crate::world::{ControllerKind, MotionKind, ReplaySpec, TrajectoryFormat, World};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// What a comparison runs besides its controllers.
#[derive(Debug, Clone, Default)]
pub struct CompareOptions {
    /// The seeds every controller runs on (`run.seed` replaced); `None`: the world's own seed,
    /// once, in `out/<controller>/`.
    pub seeds: Option<Vec<u64>>,
    /// Replay the target's walk from a reference run of the first controller (per seed).
    pub fixed_target: bool,
}

/// One controller's run in a comparison.
#[derive(Debug, Clone)]
pub struct CompareRun {
    /// The controller.
    pub kind: ControllerKind,
    /// The seed it ran with.
    pub seed: u64,
    /// Its run's summary.
    pub summary: Summary,
    /// Where its trace.csv and summary.json are.
    pub dir: PathBuf,
    /// The world as it ran (its controller, seed and, with a fixed target, the replay).
    pub world: World,
}

/// A comparison's runs, those that failed, and where the fixed target's walks are.
#[derive(Debug)]
pub struct Comparison {
    /// The runs that completed their outputs, by controller then seed.
    pub runs: Vec<CompareRun>,
    /// The runs that failed: controller, seed and why. Everything else is written.
    pub failed: Vec<(ControllerKind, u64, String)>,
    /// With `fixed_target`: the replayed walk of each seed (`reference[/seed-S]/target_walk.csv`).
    pub target_walks: Vec<(u64, PathBuf)>,
}

/// A mean with its 95% interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interval {
    /// Values the mean is over.
    pub n: usize,
    /// Their mean.
    pub mean: f64,
    /// Half the interval's width (0 for one value: no spread can be estimated).
    pub half_width: f64,
}

/// The mean of `values` with its 95% Student-t interval, `mean +- t(0.975, n - 1) s / sqrt(n)`
/// (`s` the sample standard deviation): the interval for the mean of a few runs, whose
/// spread is estimated from the runs themselves. `None` for no values.
pub fn t_interval(values: &[f64]) -> Option<Interval> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    if n == 1 {
        return Some(Interval {
            n,
            mean,
            half_width: 0.0,
        });
    }
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
    Some(Interval {
        n,
        mean,
        half_width: t_975(n - 1) * (var / n as f64).sqrt(),
    })
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom: tabulated to 3 decimals up
/// to 30, then the Cornish-Fisher expansion about the normal quantile (within 2e-4 there).
fn t_975(df: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    if (1..=30).contains(&df) {
        return TABLE[df - 1];
    }
    let z: f64 = 1.959_963_984_540_054;
    let d = df as f64;
    z + (z.powi(3) + z) / (4.0 * d)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * d * d)
}

/// Whether people in `world` react to its robot: a crowd, or a person who walks with the
/// crowd model. Then each controller of a comparison meets its own people.
pub fn people_react(world: &World) -> bool {
    let crowd = &world.spec.crowd;
    !crowd.groups.is_empty()
        || !crowd.flows.is_empty()
        || world
            .spec
            .people
            .iter()
            .any(|p| p.motion == MotionKind::Crowd)
}

/// Runs `world` once per controller of `kinds` and seed of `options` (in parallel) into
/// `out/<controller>/` (with several seeds `out/<controller>/seed-<S>/`), and writes
/// `out/compare.csv` (one row per run: controller, seed with several seeds, then the metrics)
/// and, with several seeds, `out/compare_summary.csv` (per controller and numeric metric: n,
/// mean and its 95% interval, [`t_interval`]). A run that fails is listed in
/// [`Comparison::failed`] and the others are written; a folder that cannot be written, or a
/// reference run that fails, is an error.
pub fn compare(
    world: &World,
    kinds: &[ControllerKind],
    options: &CompareOptions,
    out: &Path,
) -> Result<Comparison, ExperimentError> {
    ensure_writable_dir(out)?;
    let several = options.seeds.is_some();
    let seeds = options
        .seeds
        .clone()
        .unwrap_or_else(|| vec![world.spec.run.seed]);
    let seed_dir = |base: PathBuf, seed: u64| {
        if several {
            base.join(format!("seed-{seed}"))
        } else {
            base
        }
    };
    let seeded = |w: &World, seed: u64| {
        let mut w = w.clone();
        w.spec.run.seed = seed;
        w
    };
    // The worlds each seed's runs start from: the world itself, or with the target replayed.
    let mut target_walks = Vec::new();
    let mut bases: Vec<World> = seeds.iter().map(|&s| seeded(world, s)).collect();
    if options.fixed_target {
        let reference = *kinds.first().ok_or_else(|| {
            ExperimentError::Usage("a comparison needs at least one controller".into())
        })?;
        let walks: Vec<Result<(u64, PathBuf), ExperimentError>> = seeds
            .par_iter()
            .map(|&seed| {
                let dir = seed_dir(out.join("reference"), seed);
                let w = with_controller(&seeded(world, seed), reference);
                run_headless(w.clone(), &dir, RunOptions::default())?;
                let walk = dir.join("target_walk.csv");
                write_target_walk(&w, &dir.join("trace.csv"), &walk)?;
                Ok((seed, walk))
            })
            .collect();
        for (i, walk) in walks.into_iter().enumerate() {
            let (seed, path) = walk?;
            bases[i] = with_replayed_target(&bases[i], &path)?;
            target_walks.push((seed, path));
        }
    }
    let jobs: Vec<(ControllerKind, usize)> = kinds
        .iter()
        .flat_map(|&k| (0..seeds.len()).map(move |i| (k, i)))
        .collect();
    let results: Vec<Result<CompareRun, (ControllerKind, u64, String)>> = jobs
        .par_iter()
        .map(|&(kind, i)| {
            let seed = seeds[i];
            let dir = seed_dir(out.join(kind.as_str()), seed);
            let w = with_controller(&bases[i], kind);
            match run_headless(w.clone(), &dir, RunOptions::default()) {
                Ok(report) => Ok(CompareRun {
                    kind,
                    seed,
                    summary: report.summary,
                    dir,
                    world: w,
                }),
                Err(e) => Err((kind, seed, e.to_string())),
            }
        })
        .collect();
    let mut runs = Vec::new();
    let mut failed = Vec::new();
    for r in results {
        match r {
            Ok(run) => runs.push(run),
            Err(f) => failed.push(f),
        }
    }
    let rows: Vec<CsvRow> = runs
        .iter()
        .map(|r| {
            let mut lead = vec![r.kind.as_str().to_string()];
            if several {
                lead.push(r.seed.to_string());
            }
            (lead, metric_columns(&r.summary))
        })
        .collect();
    let leading: &[&str] = if several {
        &["controller", "seed"]
    } else {
        &["controller"]
    };
    write_rows(&out.join("compare.csv"), leading, &rows)?;
    if several {
        write_summary(&out.join("compare_summary.csv"), kinds, &runs)?;
    }
    Ok(Comparison {
        runs,
        failed,
        target_walks,
    })
}

/// `compare_summary.csv`: per controller (in `kinds` order) and numeric metric column (in
/// `compare.csv`'s order), the number of runs with a value, their mean and its 95% interval.
fn write_summary(
    path: &Path,
    kinds: &[ControllerKind],
    runs: &[CompareRun],
) -> Result<(), ExperimentError> {
    let csv_err = |source| ExperimentError::Csv {
        path: path.to_path_buf(),
        source,
    };
    let mut w = csv::Writer::from_path(path).map_err(csv_err)?;
    w.write_record(["controller", "metric", "n", "mean", "ci95_low", "ci95_high"])
        .map_err(csv_err)?;
    for &kind in kinds {
        let of_kind: Vec<Vec<(String, String)>> = runs
            .iter()
            .filter(|r| r.kind == kind)
            .map(|r| metric_columns(&r.summary))
            .collect();
        let Some(first) = of_kind.first() else {
            continue;
        };
        for (name, _) in first {
            let values: Vec<f64> = of_kind
                .iter()
                .filter_map(|cols| cols.iter().find(|(k, _)| k == name))
                .filter_map(|(_, v)| v.parse::<f64>().ok())
                .filter(|v| v.is_finite())
                .collect();
            if let Some(i) = t_interval(&values) {
                w.write_record([
                    kind.as_str().to_string(),
                    name.clone(),
                    i.n.to_string(),
                    i.mean.to_string(),
                    (i.mean - i.half_width).to_string(),
                    (i.mean + i.half_width).to_string(),
                ])
                .map_err(csv_err)?;
            }
        }
    }
    w.flush().file_context("cannot write", path)?;
    Ok(())
}

/// Writes the target's positions of `trace` (a run of `world`) as a replay file (`time_s, id,
/// x_m, y_m`, one sample per control tick).
fn write_target_walk(world: &World, trace: &Path, walk: &Path) -> Result<(), ExperimentError> {
    let t = world
        .target_index()
        .ok_or_else(|| ExperimentError::Usage("--fixed-target: the world has no target".into()))?;
    let id = &world.spec.people[t].id;
    let csv_err = |path: &Path| {
        let path = path.to_path_buf();
        move |source| ExperimentError::Csv { path, source }
    };
    let mut reader = csv::Reader::from_path(trace).map_err(csv_err(trace))?;
    let header = reader.headers().map_err(csv_err(trace))?.clone();
    let col = |name: String| {
        header.iter().position(|h| h == name).ok_or_else(|| {
            ExperimentError::Usage(format!("{} has no column {name}", trace.display()))
        })
    };
    let (it, ix, iy) = (
        col("time_s".into())?,
        col(format!("{id}_x_m"))?,
        col(format!("{id}_y_m"))?,
    );
    let mut writer = csv::Writer::from_path(walk).map_err(csv_err(walk))?;
    writer
        .write_record(["time_s", "id", "x_m", "y_m"])
        .map_err(csv_err(walk))?;
    for row in reader.records() {
        let row = row.map_err(csv_err(trace))?;
        writer
            .write_record([&row[it], id.as_str(), &row[ix], &row[iy]])
            .map_err(csv_err(walk))?;
    }
    writer.flush().file_context("cannot write", walk)?;
    Ok(())
}

/// `world` with its target walking the recorded `walk` (`motion = "replay"`), validated again
/// (which reads the walk).
fn with_replayed_target(world: &World, walk: &Path) -> Result<World, ExperimentError> {
    let t = world
        .target_index()
        .ok_or_else(|| ExperimentError::Usage("--fixed-target: the world has no target".into()))?;
    let file = std::path::absolute(walk).file_context("cannot resolve", walk)?;
    let mut spec = world.spec.clone();
    let p = &mut spec.people[t];
    p.motion = MotionKind::Replay;
    // A replayed person starts where the walk starts: at the reference run's start.
    p.start = None;
    p.route.clear();
    p.desired_speed_mps = None;
    p.replay = Some(ReplaySpec {
        file,
        format: Some(TrajectoryFormat::Csv),
        track: Some(p.id.clone()),
        frame_rate_hz: None,
        offset_m: [0.0, 0.0],
        scale: 1.0,
        swap_xy: false,
    });
    World::from_spec(&world.file, world.sha256.clone(), spec)
        .map_err(|e| ExperimentError::Usage(format!("--fixed-target: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_t_interval_matches_its_formula_and_table() {
        // 1..5: mean 3, s = sqrt(2.5), t(0.975, 4) = 2.776.
        let i = t_interval(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!(i.n, 5);
        assert!((i.mean - 3.0).abs() < 1e-12);
        let expected = 2.776 * (2.5f64 / 5.0).sqrt();
        assert!((i.half_width - expected).abs() < 1e-12);
        assert_eq!(t_interval(&[4.0]).unwrap().half_width, 0.0);
        assert!(t_interval(&[]).is_none());
        // The expansion joins the table: t(0.975, 30) = 2.042, t(0.975, 60) = 2.000,
        // t(0.975, 120) = 1.980 (to 3 decimals).
        assert!((t_975(31) - 2.040).abs() < 1e-3);
        assert!((t_975(60) - 2.000).abs() < 1e-3);
        assert!((t_975(120) - 1.980).abs() < 1e-3);
    }
}
