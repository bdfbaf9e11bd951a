//! `proxemic sweep`: a grid of world edits run in parallel, one CSV row per run, and
//! `proxemic sweep merge`, which joins the CSVs of a sweep's shards.

use super::shared::world_report;
use miette::{IntoDiagnostic, Result};
use proxemic::experiment::{Param, Shard, Sweep, merge_csv};
use proxemic::files::{ensure_writable_dir, ensure_writable_file};
use proxemic::world::World;
use std::path::{Path, PathBuf};

/// Joins the shard CSVs `inputs` into `out`, sorted by job.
pub fn merge(inputs: &[PathBuf], out: &Path) -> Result<()> {
    let n = merge_csv(inputs, out).into_diagnostic()?;
    println!(
        "merged {n} rows from {} file(s) into {}",
        inputs.len(),
        out.display()
    );
    Ok(())
}

/// Runs this shard's part of the grid of `set` edits to the world at `path` on `jobs`
/// threads (one per core by default), writes one CSV row per job to `out` and prints the
/// first failures.
pub fn sweep(
    path: &Path,
    set: &[String],
    shard: &str,
    out: &Path,
    keep_runs: Option<PathBuf>,
    jobs: Option<usize>,
) -> Result<()> {
    // Validate the base world first, so a typo shows its line and column once.
    World::load(path).map_err(world_report)?;
    let params = set
        .iter()
        .map(|s| Param::parse(s))
        .collect::<std::result::Result<Vec<_>, _>>()
        .into_diagnostic()?;
    let shard = Shard::parse(shard).into_diagnostic()?;
    // Outputs that cannot be written fail now, not after every job has run.
    ensure_writable_file(out).into_diagnostic()?;
    if let Some(dir) = &keep_runs {
        ensure_writable_dir(dir).into_diagnostic()?;
    }
    let text = std::fs::read_to_string(path).into_diagnostic()?;
    let sweep = Sweep {
        file: path.to_path_buf(),
        text,
        params,
        keep_runs_in: keep_runs,
    };
    let mine = (0..sweep.job_count()).filter(|&j| shard.holds(j)).count() as u64;
    let bar = if std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        let b = indicatif::ProgressBar::new(mine);
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} runs (eta {eta})",
            )
            .expect("a valid template"),
        );
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .into_diagnostic()?;
    let rows = pool.install(|| sweep.run(shard, &|done| bar.set_position(done)));
    bar.finish_and_clear();
    sweep.write_csv(out, &rows).into_diagnostic()?;
    let failed = rows.iter().filter(|r| r.result.is_err()).count();
    let diverged = rows.iter().filter(|r| r.divergence.is_some()).count();
    println!(
        "sweep {}: {} of {} jobs (shard {}/{}), {failed} failed, {diverged} diverged; wrote {}",
        path.display(),
        rows.len(),
        sweep.job_count(),
        shard.index,
        shard.count,
        out.display()
    );
    for r in rows.iter().filter(|r| r.result.is_err()).take(5) {
        if let Err(e) = &r.result {
            let why = e.to_string();
            println!(
                "  job {} failed: {}",
                r.job,
                why.lines().next().unwrap_or("")
            );
        }
    }
    for r in rows.iter().filter(|r| r.divergence.is_some()).take(5) {
        if let Some(d) = &r.divergence {
            println!(
                "  job {} diverged at t = {:.3} s: {:?} {} = {}",
                r.job,
                d.at_s,
                d.id,
                d.quantity.as_str(),
                d.value
            );
        }
    }
    Ok(())
}
