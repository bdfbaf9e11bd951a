//! Experiments over many runs: side-by-side comparisons of controllers on one world, and
//! parameter sweeps (a grid of world edits run in parallel, shardable across machines).
//! Every run is an ordinary headless run, so a sweep row equals the single run it stands for.

use crate::record::{RunOptions, Summary, run_headless, run_metrics};
use crate::world::{ControllerKind, World};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// Why an experiment could not run or write its results.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A `--set` argument or a shard spec is malformed.
    #[error("{0}")]
    Usage(String),
    /// Reading or writing a file failed.
    #[error("{action} {}: {source}", path.display())]
    Io {
        /// What was being done.
        action: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// A CSV file could not be read or written.
    #[error("{}: {source}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: csv::Error,
    },
    /// A single run failed to write its outputs.
    #[error(transparent)]
    Record(#[from] crate::record::RecordError),
}

/// Metric columns as `(name, value)` pairs.
pub type Columns = Vec<(String, String)>;

/// A CSV row: its leading fields, then named columns.
type CsvRow = (Vec<String>, Columns);

/// The metrics of a summary as flat `(column, value)` pairs: nested keys joined with `.`,
/// per-person and per-kind lists keyed by their `id` or `with`. Only deterministic fields
/// (no wall time), so equal runs give equal rows.
pub fn metric_columns(summary: &Summary) -> Vec<(String, String)> {
    let mut out = vec![
        ("duration_s".to_string(), summary.duration_s.to_string()),
        ("interrupted".to_string(), summary.interrupted.to_string()),
    ];
    let value = serde_json::to_value(&summary.metrics).expect("metrics serialise");
    flatten("", &value, &mut out);
    // Further robots' columns are `robots.<id>.metrics.<metric>` (and their controller).
    if !summary.robots.is_empty() {
        let value = serde_json::to_value(&summary.robots).expect("robots serialise");
        flatten("robots", &value, &mut out);
    }
    out
}

fn flatten(prefix: &str, value: &serde_json::Value, out: &mut Vec<(String, String)>) {
    use serde_json::Value;
    let key = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match value {
        Value::Object(map) => {
            for (k, v) in map {
                flatten(&key(k), v, out);
            }
        }
        Value::Array(items) => {
            for (i, item) in items.iter().enumerate() {
                let name = item
                    .get("id")
                    .or_else(|| item.get("with"))
                    .and_then(Value::as_str)
                    .map_or_else(|| i.to_string(), str::to_string);
                // The name itself is the key, not a value.
                if let Value::Object(map) = item {
                    for (k, v) in map {
                        if k != "id" && k != "with" {
                            flatten(&format!("{}.{k}", key(&name)), v, out);
                        }
                    }
                } else {
                    flatten(&key(&name), item, out);
                }
            }
        }
        Value::Null => out.push((prefix.to_string(), String::new())),
        Value::String(s) => out.push((prefix.to_string(), s.clone())),
        other => out.push((prefix.to_string(), other.to_string())),
    }
}

/// `world` with its controller switched to `kind`, keeping that kind's parameter table if the
/// world has one and dropping the others.
pub fn with_controller(world: &World, kind: ControllerKind) -> World {
    let mut w = world.clone();
    let c = &mut w.spec.controller;
    if c.kind != kind {
        c.kind = kind;
        if kind != ControllerKind::OpenLoop {
            c.open_loop = None;
        }
        if kind != ControllerKind::Impedance {
            c.impedance = None;
        }
        if kind != ControllerKind::ImpedancePlus {
            c.impedance_plus = None;
        }
        if kind != ControllerKind::Pid {
            c.pid = None;
        }
        if kind != ControllerKind::PotentialField {
            c.potential_field = None;
        }
    }
    w
}

/// One controller's run in a comparison.
#[derive(Debug, Clone)]
pub struct CompareRun {
    /// The controller.
    pub kind: ControllerKind,
    /// Its run's summary.
    pub summary: Summary,
    /// Where its trace.csv and summary.json are.
    pub dir: PathBuf,
}

/// Runs `world` once per controller into `out/<controller>/` (in parallel) and writes
/// `out/compare.csv`, one row of metrics per controller.
pub fn compare(
    world: &World,
    kinds: &[ControllerKind],
    out: &Path,
) -> Result<Vec<CompareRun>, ExperimentError> {
    let runs: Vec<Result<CompareRun, ExperimentError>> = kinds
        .par_iter()
        .map(|&kind| {
            let dir = out.join(kind.as_str());
            let report = run_headless(with_controller(world, kind), &dir, RunOptions::default())?;
            Ok(CompareRun {
                kind,
                summary: report.summary,
                dir,
            })
        })
        .collect();
    let runs = runs.into_iter().collect::<Result<Vec<_>, _>>()?;
    let rows: Vec<CsvRow> = runs
        .iter()
        .map(|r| {
            (
                vec![r.kind.as_str().to_string()],
                metric_columns(&r.summary),
            )
        })
        .collect();
    write_rows(&out.join("compare.csv"), &["controller"], &rows)?;
    Ok(runs)
}

/// Writes rows of leading fields and `(column, value)` pairs; the header is the leading
/// names then the union of columns in first-seen order, missing values left empty.
fn write_rows(path: &Path, leading: &[&str], rows: &[CsvRow]) -> Result<(), ExperimentError> {
    let mut columns: Vec<String> = Vec::new();
    for (_, pairs) in rows {
        for (k, _) in pairs {
            if !columns.contains(k) {
                columns.push(k.clone());
            }
        }
    }
    let csv_err = |source| ExperimentError::Csv {
        path: path.to_path_buf(),
        source,
    };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(|source| ExperimentError::Io {
            action: "cannot create",
            path: parent.to_path_buf(),
            source,
        })?;
    }
    let partial = path.with_extension("csv.partial");
    let mut w = csv::Writer::from_path(&partial).map_err(csv_err)?;
    let header: Vec<&str> = leading
        .iter()
        .copied()
        .chain(columns.iter().map(String::as_str))
        .collect();
    w.write_record(&header).map_err(csv_err)?;
    for (lead, pairs) in rows {
        let mut record = lead.clone();
        for c in &columns {
            record.push(
                pairs
                    .iter()
                    .find(|(k, _)| k == c)
                    .map(|(_, v)| v.clone())
                    .unwrap_or_default(),
            );
        }
        w.write_record(&record).map_err(csv_err)?;
    }
    w.flush().map_err(|source| ExperimentError::Io {
        action: "cannot write",
        path: partial.clone(),
        source,
    })?;
    drop(w);
    std::fs::rename(&partial, path).map_err(|source| ExperimentError::Io {
        action: "cannot rename",
        path: partial,
        source,
    })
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

/// Sets `path` (dotted) to `value` in a TOML document, creating tables as needed. A part
/// `name[i]` steps into entry `i` of an array of tables that the world already has
/// (`robots[0].controller.kind`).
fn set_path(doc: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop().expect("paths have a part");
    let mut table = doc;
    for part in parts {
        let (name, index) = match part.strip_suffix(']').and_then(|p| p.split_once('[')) {
            Some((name, i)) => {
                let i: usize = i
                    .parse()
                    .map_err(|_| format!("{path}: {part}: the index is not a number"))?;
                (name, Some(i))
            }
            None => (part, None),
        };
        let entry = match index {
            None => table
                .entry(name.to_string())
                .or_insert_with(|| toml::Value::Table(toml::Table::new())),
            Some(i) => {
                let items = table
                    .get_mut(name)
                    .and_then(toml::Value::as_array_mut)
                    .ok_or_else(|| format!("{path}: the world has no [[{name}]]"))?;
                let n = items.len();
                items.get_mut(i).ok_or_else(|| {
                    format!("{path}: the world has {n} [[{name}]] entries, so {part} is not one")
                })?
            }
        };
        table = entry
            .as_table_mut()
            .ok_or_else(|| format!("{path}: {part} is not a table"))?;
    }
    table.insert(last.to_string(), value);
    Ok(())
}

/// One row of a sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The job's index in the full grid.
    pub job: u64,
    /// The parameter values, as written in the world file.
    pub values: Vec<String>,
    /// `Ok(metrics)` or `Err(why the run failed)`.
    pub result: Result<Vec<(String, String)>, String>,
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
    pub fn world(&self, job: u64) -> Result<World, String> {
        let mut doc: toml::Table =
            toml::from_str(&self.text).map_err(|e| format!("{}: {e}", self.file.display()))?;
        for (p, v) in self.params.iter().zip(job_values(&self.params, job)) {
            set_path(&mut doc, &p.path, v)?;
        }
        let text = toml::to_string(&doc).map_err(|e| e.to_string())?;
        let name = format!("{} [job {job}]", self.file.display());
        let mut world = World::from_source(&name, &text).map_err(|e| e.to_string())?;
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
            summary
                .map(|s| metric_columns(&s))
                .map_err(|e| e.to_string())
        });
        SweepRow {
            job,
            values,
            result,
        }
    }

    /// Runs this shard's jobs in parallel (each job once, on rayon's pool), calling `progress`
    /// with the number done so far; rows come back in job order.
    pub fn run(&self, shard: Shard, progress: &(dyn Fn(u64) + Sync)) -> Vec<SweepRow> {
        let jobs: Vec<u64> = (0..self.job_count()).filter(|&j| shard.holds(j)).collect();
        let done = AtomicU64::new(0);
        let mut rows: Vec<SweepRow> = jobs
            .par_iter()
            .map(|&j| {
                let row = self.run_job(j);
                progress(done.fetch_add(1, Ordering::Relaxed) + 1);
                row
            })
            .collect();
        rows.sort_by_key(|r| r.job);
        rows
    }

    /// Writes rows as CSV: `job, status, error`, one column per parameter, then the metrics.
    pub fn write_csv(&self, path: &Path, rows: &[SweepRow]) -> Result<(), ExperimentError> {
        let mut leading = vec!["job", "status", "error"];
        leading.extend(self.params.iter().map(|p| p.path.as_str()));
        let rows: Vec<CsvRow> = rows
            .iter()
            .map(|r| {
                let (status, error, metrics) = match &r.result {
                    Ok(m) => ("ok", String::new(), m.clone()),
                    Err(e) => ("failed", e.clone(), Vec::new()),
                };
                let mut lead = vec![r.job.to_string(), status.to_string(), error];
                lead.extend(r.values.iter().cloned());
                (lead, metrics)
            })
            .collect();
        write_rows(path, &leading, &rows)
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
    w.flush().map_err(|source| ExperimentError::Io {
        action: "cannot write",
        path: out.to_path_buf(),
        source,
    })?;
    Ok(rows.len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_values_parse_as_ranges_lists_and_grids() {
        let p = Param::parse("controller.impedance.stiffness_npm=0.1:0.5:5").unwrap();
        assert_eq!(p.values.len(), 5);
        assert_eq!(p.values[4], toml::Value::Float(0.5));
        let s = Param::parse("seed=1..3").unwrap();
        assert_eq!(s.path, "run.seed");
        assert_eq!(s.values, vec![1.into(), 2.into(), 3.into()]);
        let l = Param::parse("plant=physics,model").unwrap();
        assert_eq!(l.values[1], toml::Value::String("model".into()));
        assert!(Param::parse("nothing").is_err());
        assert!(Param::parse("x=3..1").is_err());
        // The last parameter varies fastest.
        let grid = [s, l];
        assert_eq!(job_values(&grid, 0), vec![1.into(), "physics".into()]);
        assert_eq!(job_values(&grid, 1), vec![1.into(), "model".into()]);
        assert_eq!(job_values(&grid, 2), vec![2.into(), "physics".into()]);
    }

    #[test]
    fn paths_step_into_arrays_of_tables_that_exist() {
        let mut doc: toml::Table =
            toml::from_str("[[robots]]\nid = \"a\"\n[robots.controller]\nkind = \"pid\"\n")
                .unwrap();
        set_path(&mut doc, "robots[0].controller.pid.kp_distance", 2.0.into()).unwrap();
        let robot = &doc["robots"].as_array().unwrap()[0];
        assert_eq!(
            robot["controller"]["pid"]["kp_distance"].as_float(),
            Some(2.0)
        );
        let err = set_path(&mut doc, "robots[1].ghost", true.into()).unwrap_err();
        assert!(err.contains("has 1 [[robots]] entries"), "{err}");
        let err = set_path(&mut doc, "people[0].radius_m", 0.3.into()).unwrap_err();
        assert!(err.contains("no [[people]]"), "{err}");
        assert!(set_path(&mut doc, "robots[x].ghost", true.into()).is_err());
    }

    #[test]
    fn shards_partition_the_jobs() {
        let a = Shard::parse("0/3").unwrap();
        let b = Shard::parse("1/3").unwrap();
        let c = Shard::parse("2/3").unwrap();
        for j in 0..30 {
            assert_eq!([a, b, c].iter().filter(|s| s.holds(j)).count(), 1);
        }
        assert!(Shard::parse("3/3").is_err());
        assert!(Shard::parse("1/0").is_err());
    }
}
