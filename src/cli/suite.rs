//! `proxemic bench suite`: a benchmark suite's episodes in parallel, their tables and the
//! report; `bench suite merge` joins the folders of a suite's shards.

use miette::{IntoDiagnostic, Result};
use proxemic::bench::suite::Suite;
use proxemic::bench::suite::output::{Manifest, open_journal, read_outputs, write_outputs};
use proxemic::bench::suite::run::{Plan, run_jobs};
use proxemic::experiment::{JobRecord, Shard};
use proxemic::suite_report::{self, RunFacts};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// What `bench suite` was asked for.
pub struct Options {
    /// Suite name or folder.
    pub suite: String,
    /// Controllers.
    pub controllers: Vec<String>,
    /// Seeds per scenario.
    pub seeds: u64,
    /// Output folder.
    pub out: PathBuf,
    /// `I/N`.
    pub shard: String,
    /// Worker threads.
    pub jobs: Option<usize>,
    /// Continue from the journal.
    pub resume: bool,
    /// Also write this results page.
    pub benchmark_doc: Option<PathBuf>,
}

/// Loads the suite and checks the controllers: an unknown one lists the valid ones.
fn load(name: &str, controllers: &[String]) -> Result<Suite> {
    let suite = Suite::find(name).map_err(|e| miette::miette!("{e}"))?;
    for c in controllers {
        suite
            .check_controller(c)
            .map_err(|e| miette::miette!("{e}"))?;
    }
    Ok(suite)
}

/// Runs the suite's episodes of this shard, writes the outputs and the report.
pub fn suite(o: &Options) -> Result<()> {
    let suite = load(&o.suite, &o.controllers)?;
    let shard = Shard::parse(&o.shard).into_diagnostic()?;
    let plan = Plan {
        controllers: o.controllers.clone(),
        seeds: o.seeds,
    };
    let manifest = Manifest::new(&suite, &plan, shard);
    let (journal, mut records) = open_journal(&o.out, &manifest, o.resume).into_diagnostic()?;
    let resumed = records.len();
    let todo: Vec<u64> = plan
        .shard_jobs(&suite, shard)
        .into_iter()
        .filter(|&j| !records.iter().any(|r| r.job == j))
        .collect();
    let total = (todo.len() + resumed) as u64;
    outln!(
        "bench suite {} ({}): {} scenarios x {} seeds x {} controllers, shard {}/{}: {} episodes{}",
        suite.name,
        &suite.sha256[..12],
        suite.scenarios.len(),
        plan.seeds,
        plan.controllers.len(),
        shard.index,
        shard.count,
        total,
        if resumed > 0 {
            format!(" ({resumed} done before)")
        } else {
            String::new()
        }
    );
    let started = Instant::now();
    let progress = Progress::new(total, resumed as u64);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(o.jobs.unwrap_or(0))
        .build()
        .into_diagnostic()?;
    let journal_error = std::sync::Mutex::new(None);
    let new = pool.install(|| {
        run_jobs(&suite, &plan, &todo, None, &|r| {
            if let Err(e) = journal.append(r) {
                journal_error
                    .lock()
                    .unwrap_or_else(|e| e.into_inner())
                    .get_or_insert(e);
            }
            progress.tick(started);
        })
    });
    progress.finish();
    if let Some(e) = journal_error
        .into_inner()
        .unwrap_or_else(|e| e.into_inner())
    {
        errln!("warning: {e} (the run could not have been resumed from it)");
    }
    records.extend(new);
    let wall_s = started.elapsed().as_secs_f64();
    finish(
        &o.out,
        &suite,
        &plan,
        &manifest,
        &mut records,
        wall_s,
        threads(&pool),
    )?;
    journal.remove().into_diagnostic()?;
    if let Some(page) = &o.benchmark_doc {
        let facts = RunFacts::of(&records, wall_s, threads(&pool));
        let cells = proxemic::bench::suite::stats::aggregate(&suite, &plan, &records);
        let command = format!(
            "proxemic bench suite {} --controllers {} --seeds {} --out {} --benchmark-doc {}",
            o.suite,
            plan.controllers.join(","),
            plan.seeds,
            o.out.display(),
            page.display()
        );
        let text = suite_report::benchmark_page(&suite, &plan, &cells, &records, &facts, &command);
        std::fs::write(page, text).into_diagnostic()?;
        outln!("  wrote {}", page.display());
    }
    Ok(())
}

fn threads(pool: &rayon::ThreadPool) -> usize {
    pool.current_num_threads()
}

/// Writes the tables and the report of `records` and says what the run did.
fn finish(
    out: &Path,
    suite: &Suite,
    plan: &Plan,
    manifest: &Manifest,
    records: &mut [JobRecord],
    wall_s: f64,
    threads: usize,
) -> Result<()> {
    let cells = write_outputs(out, suite, plan, manifest, records).into_diagnostic()?;
    suite_report::write_report(out, suite, plan, manifest, &cells, records).into_diagnostic()?;
    let facts = RunFacts::of(records, wall_s, threads);
    // A merge ran nothing: it has no wall time to tell.
    let timing = if threads > 0 {
        format!(" in {wall_s:.1} s wall on {threads} threads")
    } else {
        String::new()
    };
    outln!(
        "  {} episodes ({} failed, {} diverged), {:.0} simulated s{timing}; wrote {}",
        facts.episodes,
        facts.failed,
        facts.diverged,
        facts.simulated_s,
        out.join("report.md").display()
    );
    for r in records.iter().filter(|r| r.lead[5] != "ok").take(5) {
        outln!(
            "  {} seed {} {}: {}: {}",
            r.lead[0],
            r.lead[2],
            r.lead[3],
            r.lead[5],
            r.lead[6].lines().next().unwrap_or("")
        );
    }
    Ok(())
}

/// `bench suite merge`: the shards' episodes joined, every episode once, written as an
/// unsharded run writes them; `suite` is the suite's folder when it is not built in.
pub fn merge(inputs: &[PathBuf], out: &Path, suite: Option<&str>) -> Result<()> {
    let mut first: Option<Manifest> = None;
    let mut records: Vec<JobRecord> = Vec::new();
    for dir in inputs {
        let (m, r) = read_outputs(dir).into_diagnostic()?;
        match &first {
            None => first = Some(m),
            Some(f) => {
                let same = Manifest {
                    shard: f.shard.clone(),
                    ..m.clone()
                };
                if same != *f {
                    return Err(miette::miette!(
                        "{}: another run than {}'s (suite, controllers or seeds differ)",
                        dir.display(),
                        inputs[0].display()
                    ));
                }
            }
        }
        records.extend(r);
    }
    let first = first.ok_or_else(|| miette::miette!("no shard folders given"))?;
    records.sort_by_key(|r| r.job);
    if let Some(w) = records.windows(2).find(|w| w[0].job == w[1].job) {
        return Err(miette::miette!(
            "episode {} appears twice: were the same shards given twice?",
            w[0].job
        ));
    }
    if records.len() as u64 != first.jobs {
        return Err(miette::miette!(
            "the shards hold {} of the suite's {} episodes: a shard is missing or unfinished",
            records.len(),
            first.jobs
        ));
    }
    let suite = load(suite.unwrap_or(&first.suite), &first.controllers)?;
    if suite.sha256 != first.suite_sha256 {
        return Err(miette::miette!(
            "the shards ran {} with SHA-256 {}, this binary's is {}",
            first.suite,
            first.suite_sha256,
            suite.sha256
        ));
    }
    let plan = Plan {
        controllers: first.controllers.clone(),
        seeds: first.seeds,
    };
    let manifest = Manifest::new(&suite, &plan, Shard { index: 0, count: 1 });
    finish(out, &suite, &plan, &manifest, &mut records, 0.0, 0)
}

/// Progress with an ETA: a bar on a terminal, else a line at every tenth.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: u64,
    done: AtomicU64,
    resumed: u64,
}

impl Progress {
    fn new(total: u64, resumed: u64) -> Progress {
        let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
            let b = indicatif::ProgressBar::new(total);
            b.set_style(
                indicatif::ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} episodes (eta {eta})",
                )
                .expect("a valid template"),
            );
            b.set_position(resumed);
            b
        });
        Progress {
            bar,
            total,
            done: AtomicU64::new(resumed),
            resumed,
        }
    }

    fn tick(&self, started: Instant) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        if let Some(b) = &self.bar {
            b.inc(1);
            return;
        }
        let step = (self.total / 10).max(1);
        if done.is_multiple_of(step) || done == self.total {
            let ran = done - self.resumed;
            let elapsed = started.elapsed().as_secs_f64();
            let eta = elapsed / ran as f64 * (self.total - done) as f64;
            errln!(
                "  {done}/{} episodes after {elapsed:.0} s (eta {eta:.0} s)",
                self.total
            );
        }
    }

    fn finish(&self) {
        if let Some(b) = &self.bar {
            b.finish_and_clear();
        }
    }
}
