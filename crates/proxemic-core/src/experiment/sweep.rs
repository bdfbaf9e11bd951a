//! Parameter sweeps: a grid of `--set` edits to a world file, each job an ordinary headless
//! run, shardable across machines (`--shard I/N`) and merged back by job.

use super::{CsvRow, ExperimentError, metric_columns, write_rows};
use crate::files::FileContext;
use crate::record::{RecordError, RunOptions, run_headless, run_metrics};
use crate::runner::Divergence;
use crate::world::{SetPathError, World, WorldError, set_path};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

mod journal;
pub use journal::{Journal, SweepIdentity};

/// Why one job of a sweep has no metrics: its edited world could not be made or is not
/// valid, or its run failed. The message is what the sweep CSV's `error` column shows.
#[derive(Debug, thiserror::Error)]
pub enum JobError {
    /// The world file's text is not TOML.
    #[error("{}: {source}", file.display())]
    Toml {
        /// The world file.
        file: PathBuf,
        /// The cause.
        #[source]
        source: toml::de::Error,
    },
    /// A parameter's path leads nowhere in the world file.
    #[error(transparent)]
    Path(#[from] SetPathError),
    /// The edited document could not be written back as TOML.
    #[error(transparent)]
    Serialize(#[from] toml::ser::Error),
    /// The edited world is not a valid world.
    #[error(transparent)]
    World(#[from] WorldError),
    /// The run failed.
    #[error(transparent)]
    Run(#[from] RecordError),
}

/// One swept parameter: a dotted path into the world file and the values it takes.
#[derive(Debug, Clone, PartialEq)]
pub struct Param {
    /// Dotted path, e.g. `controller.impedance.stiffness_npm`; `seed` means `run.seed`.
    pub path: String,
    /// The values, in order.
    pub values: Vec<toml::Value>,
}

impl Param {
    /// Parses `PATH=VALUES` where VALUES is `a:b:n` (n evenly spaced numbers from a to b),
    /// `a..b` (the integers a to b inclusive), `v1,v2,...` or a single TOML value.
    pub fn parse(arg: &str) -> Result<Param, ExperimentError> {
        let usage = |why: &str| {
            ExperimentError::Usage(format!(
                "--set {arg:?}: {why}; write PATH=a:b:n, PATH=a..b, PATH=v1,v2 or PATH=v"
            ))
        };
        let (path, spec) = arg.split_once('=').ok_or_else(|| usage("no '='"))?;
        let path = path.trim();
        if path.is_empty() || path.split('.').any(str::is_empty) {
            return Err(usage("the path is empty or has an empty part"));
        }
        let path = if path == "seed" { "run.seed" } else { path }.to_string();
        let spec = spec.trim();
        let values = if let Some((a, rest)) = spec.split_once(':') {
            let (b, n) = rest
                .split_once(':')
                .ok_or_else(|| usage("a:b:n needs three parts"))?;
            let (a, b): (f64, f64) = (
                a.trim().parse().map_err(|_| usage("a is not a number"))?,
                b.trim().parse().map_err(|_| usage("b is not a number"))?,
            );
            let n: usize = n.trim().parse().map_err(|_| usage("n is not a count"))?;
            if n == 0 || !a.is_finite() || !b.is_finite() {
                return Err(usage("n must be at least 1 and a, b finite"));
            }
            (0..n)
                .map(|i| {
                    let t = if n == 1 {
                        0.0
                    } else {
                        i as f64 / (n - 1) as f64
                    };
                    toml::Value::Float(a + t * (b - a))
                })
                .collect()
        } else if let Some((a, b)) = spec.split_once("..") {
            let (a, b): (i64, i64) = (
                a.trim().parse().map_err(|_| usage("a is not an integer"))?,
                b.trim().parse().map_err(|_| usage("b is not an integer"))?,
            );
            if b < a {
                return Err(usage("the range a..b runs backwards"));
            }
            (a..=b).map(toml::Value::Integer).collect()
        } else {
            spec.split(',').map(|v| parse_value(v.trim())).collect()
        };
        Ok(Param { path, values })
    }
}

/// One `PATH=VALUE` change (`proxemic run --set`, `proxemic lesson --set`): a dotted path
/// and one value, read as `sweep --set` reads it (`seed` for `run.seed`).
pub fn parse_set(arg: &str) -> Result<(String, toml::Value), ExperimentError> {
    let mut p = Param::parse(arg)?;
    if p.values.len() != 1 {
        return Err(ExperimentError::Usage(format!(
            "--set {arg:?}: gives {} values; this --set takes one, PATH=v (a sweep takes several)",
            p.values.len()
        )));
    }
    Ok((p.path, p.values.remove(0)))
}

/// A bare value as TOML would read it: integer, float, boolean, else a string.
fn parse_value(text: &str) -> toml::Value {
    if let Ok(i) = text.parse::<i64>() {
        toml::Value::Integer(i)
    } else if let Ok(f) = text.parse::<f64>() {
        toml::Value::Float(f)
    } else if let Ok(b) = text.parse::<bool>() {
        toml::Value::Boolean(b)
    } else {
        toml::Value::String(text.trim_matches('"').to_string())
    }
}

/// Which jobs of a sweep this process runs: every `count`-th starting at `index`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This shard's index, from 0.
    pub index: u64,
    /// How many shards in all.
    pub count: u64,
}

impl Shard {
    /// Parses `I/N` (0 <= I < N).
    pub fn parse(text: &str) -> Result<Shard, ExperimentError> {
        let bad = || ExperimentError::Usage(format!("--shard {text:?}: write I/N with 0 <= I < N"));
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let (index, count): (u64, u64) = (
            i.trim().parse().map_err(|_| bad())?,
            n.trim().parse().map_err(|_| bad())?,
        );
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// Whether job `job` belongs to this shard.
    pub fn holds(&self, job: u64) -> bool {
        job % self.count == self.index
    }
}

/// The values of job `job` in a grid of `params` (the last parameter varies fastest).
pub fn job_values(params: &[Param], mut job: u64) -> Vec<toml::Value> {
    let mut values = vec![toml::Value::Boolean(false); params.len()];
    for (k, p) in params.iter().enumerate().rev() {
        let n = p.values.len() as u64;
        values[k] = p.values[(job % n) as usize].clone();
        job /= n;
    }
    values
}

/// One row of a sweep.
#[derive(Debug)]
pub struct SweepRow {
    /// The job's index in the full grid.
    pub job: u64,
    /// The parameter values, as written in the world file.
    pub values: Vec<String>,
    /// `Ok(metrics)` or `Err(why the job failed)`.
    pub result: Result<Vec<(String, String)>, JobError>,
    /// When the run diverged (its metrics then cover the time before it).
    pub divergence: Option<Divergence>,
}

impl SweepRow {
    /// The CSV's `status`: `ok`, `diverged` or `failed`.
    pub fn status(&self) -> &'static str {
        match (&self.result, &self.divergence) {
            (Err(_), _) => "failed",
            (Ok(_), Some(_)) => "diverged",
            (Ok(_), None) => "ok",
        }
    }
}

/// A sweep: the world's text, its parameters and where each run's files go.
pub struct Sweep {
    /// The world file's name (for errors).
    pub file: PathBuf,
    /// The world file's text.
    pub text: String,
    /// The grid.
    pub params: Vec<Param>,
    /// Keep each run's trace.csv and summary.json under this folder (`job-NNNNNN/`).
    pub keep_runs_in: Option<PathBuf>,
}

impl Sweep {
    /// Jobs in the full grid.
    pub fn job_count(&self) -> u64 {
        self.params.iter().map(|p| p.values.len() as u64).product()
    }

    /// The world of job `job`, or why it is not a valid world.
    pub fn world(&self, job: u64) -> Result<World, JobError> {
        let mut doc: toml::Table = toml::from_str(&self.text).map_err(|source| JobError::Toml {
            file: self.file.clone(),
            source,
        })?;
        for (p, v) in self.params.iter().zip(job_values(&self.params, job)) {
            set_path(&mut doc, &p.path, v)?;
        }
        let text = toml::to_string(&doc)?;
        let name = format!("{} [job {job}]", self.file.display());
        let mut world = World::from_source(&name, &text)?;
        // Keep the file's own name (not the job label) for summaries.
        world.spec.name.get_or_insert_with(|| {
            self.file
                .file_stem()
                .map_or_else(|| "world".into(), |s| s.to_string_lossy().into_owned())
        });
        Ok(world)
    }

    /// Runs job `job` headless: its files go into the kept-runs folder if there is one, else
    /// only its metrics are measured.
    pub fn run_job(&self, job: u64) -> SweepRow {
        let values = job_values(&self.params, job)
            .iter()
            .map(|v| match v {
                toml::Value::String(s) => s.clone(),
                other => other.to_string(),
            })
            .collect();
        let mut divergence = None;
        let result = self.world(job).and_then(|world| {
            let summary = match &self.keep_runs_in {
                Some(root) => run_headless(
                    world,
                    &root.join(format!("job-{job:06}")),
                    RunOptions::default(),
                )
                .map(|r| r.summary),
                // Only the metrics are wanted: no files.
                None => run_metrics(world, RunOptions::default()),
            };
            let summary = summary?;
            divergence = summary.divergence.clone();
            Ok(metric_columns(&summary))
        });
        SweepRow {
            job,
            values,
            result,
            divergence,
        }
    }

    /// Runs this shard's jobs in parallel (each job once, on rayon's pool), calling `progress`
    /// with the number done so far; rows come back in job order.
    pub fn run(&self, shard: Shard, progress: &(dyn Fn(u64) + Sync)) -> Vec<SweepRow> {
        let jobs: Vec<u64> = (0..self.job_count()).filter(|&j| shard.holds(j)).collect();
        let done = AtomicU64::new(0);
        self.run_jobs(&jobs, &|_| {
            progress(done.fetch_add(1, Ordering::Relaxed) + 1)
        })
    }

    /// Runs `jobs` in parallel (each once, on rayon's pool), calling `each` with every row as
    /// it finishes (from the worker that ran it); rows come back in job order.
    pub fn run_jobs(&self, jobs: &[u64], each: &(dyn Fn(&SweepRow) + Sync)) -> Vec<SweepRow> {
        let mut rows: Vec<SweepRow> = jobs
            .par_iter()
            .map(|&j| {
                let row = self.run_job(j);
                each(&row);
                row
            })
            .collect();
        rows.sort_by_key(|r| r.job);
        rows
    }

    /// Row `r` as the CSV writes it: `job, status, error`, the parameter values, then the
    /// metrics. `status` is `ok`, `diverged` (the metrics cover the time before it, `error`
    /// and `diverged_at_s` say when and what) or `failed`.
    pub fn record(&self, r: &SweepRow) -> JobRecord {
        // A diverged run keeps its metrics (of the time before it); `error` says why.
        let (error, metrics) = match (&r.result, &r.divergence) {
            (Ok(m), Some(d)) => (d.to_string(), m.clone()),
            (Ok(m), None) => (String::new(), m.clone()),
            (Err(e), _) => (e.to_string(), Vec::new()),
        };
        let mut lead = vec![r.job.to_string(), r.status().to_string(), error];
        lead.extend(r.values.iter().cloned());
        JobRecord {
            job: r.job,
            lead,
            metrics,
        }
    }

    /// Writes rows as CSV (see [`Sweep::record`] for the columns).
    pub fn write_csv(&self, path: &Path, rows: &[SweepRow]) -> Result<(), ExperimentError> {
        let records: Vec<JobRecord> = rows.iter().map(|r| self.record(r)).collect();
        self.write_records(path, &records)
    }

    /// Writes finished jobs as CSV in job order, as [`Sweep::write_csv`] writes rows: a sweep
    /// resumed from its journal writes the same file as one that was never stopped.
    pub fn write_records(&self, path: &Path, records: &[JobRecord]) -> Result<(), ExperimentError> {
        let mut leading = vec!["job", "status", "error"];
        leading.extend(self.params.iter().map(|p| p.path.as_str()));
        let mut sorted: Vec<&JobRecord> = records.iter().collect();
        sorted.sort_by_key(|r| r.job);
        let rows: Vec<CsvRow> = sorted
            .into_iter()
            .map(|r| (r.lead.clone(), r.metrics.clone()))
            .collect();
        write_rows(path, &leading, &rows)
    }
}

/// A finished job as the sweep CSV writes it (and its journal keeps it).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JobRecord {
    /// The job's index in the full grid.
    pub job: u64,
    /// `job, status, error` and the parameter values, as written.
    pub lead: Vec<String>,
    /// The metrics as `(column, value)` pairs.
    pub metrics: Vec<(String, String)>,
}

impl JobRecord {
    /// `ok`, `diverged` or `failed`.
    pub fn status(&self) -> &str {
        self.lead.get(1).map_or("", String::as_str)
    }

    /// Why the job failed or diverged (empty when it is `ok`).
    pub fn error(&self) -> &str {
        self.lead.get(2).map_or("", String::as_str)
    }
}

/// Joins shard CSVs of one sweep into `out`: same header required, rows sorted by job, each
/// job exactly once.
pub fn merge_csv(inputs: &[PathBuf], out: &Path) -> Result<usize, ExperimentError> {
    let mut header: Option<csv::StringRecord> = None;
    let mut rows: Vec<(u64, csv::StringRecord)> = Vec::new();
    for path in inputs {
        let csv_err = |source| ExperimentError::Csv {
            path: path.clone(),
            source,
        };
        let mut reader = csv::Reader::from_path(path).map_err(csv_err)?;
        let h = reader.headers().map_err(csv_err)?.clone();
        match &header {
            None => header = Some(h),
            Some(first) if *first != h => {
                return Err(ExperimentError::Usage(format!(
                    "{}: its columns differ from {}'s; shards of one sweep share a header",
                    path.display(),
                    inputs[0].display()
                )));
            }
            _ => {}
        }
        for record in reader.records() {
            let record = record.map_err(csv_err)?;
            let job: u64 = record.get(0).and_then(|j| j.parse().ok()).ok_or_else(|| {
                ExperimentError::Usage(format!("{}: a row without a job number", path.display()))
            })?;
            rows.push((job, record));
        }
    }
    rows.sort_by_key(|(j, _)| *j);
    if let Some(w) = rows.windows(2).find(|w| w[0].0 == w[1].0) {
        return Err(ExperimentError::Usage(format!(
            "job {} appears twice: were the same shards given twice?",
            w[0].0
        )));
    }
    let header = header.ok_or_else(|| ExperimentError::Usage("no input files".into()))?;
    let csv_err = |source| ExperimentError::Csv {
        path: out.to_path_buf(),
        source,
    };
    let mut w = csv::Writer::from_path(out).map_err(csv_err)?;
    w.write_record(&header).map_err(csv_err)?;
    for (_, r) in &rows {
        w.write_record(r).map_err(csv_err)?;
    }
    w.flush().file_context("cannot write", out)?;
    Ok(rows.len())
}

#[cfg(test)]
mod tests;
