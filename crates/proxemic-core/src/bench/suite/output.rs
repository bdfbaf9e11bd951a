//! A suite run's files in its folder: `suite.json` (what ran), `episodes.jsonl`, `episodes.csv`
//! and `summary.csv`, each a pure function of the suite, the plan and the finished episodes,
//! so that a run with any number of threads, a sharded and merged run and a killed and
//! resumed run write the same bytes. The journal (`episodes.jobs`) keeps finished episodes
//! while a run goes on.

use super::Suite;
use super::run::{LEAD, Plan};
use super::stats::{Cell, aggregate};
use crate::experiment::{ExperimentError, JobRecord, Journal, Shard, SweepIdentity};
use crate::files::FileContext;
use std::path::{Path, PathBuf};

/// The version of `episodes.jsonl`'s line layout.
pub const SCHEMA_VERSION: u32 = 1;

/// `suite.json`: what a suite run covers, which `merge` checks its shards against.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Manifest {
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// The suite's name.
    pub suite: String,
    /// Its SHA-256.
    pub suite_sha256: String,
    /// The controllers, in order.
    pub controllers: Vec<String>,
    /// Seeds per scenario.
    pub seeds: u64,
    /// The shard these files hold, `I/N` (`0/1` for all, also after a merge).
    pub shard: String,
    /// Jobs in the whole suite.
    pub jobs: u64,
}

impl Manifest {
    /// The manifest of `plan` over `suite` for `shard`.
    pub fn new(suite: &Suite, plan: &Plan, shard: Shard) -> Manifest {
        Manifest {
            schema_version: SCHEMA_VERSION,
            suite: suite.name.clone(),
            suite_sha256: suite.sha256.clone(),
            controllers: plan.controllers.clone(),
            seeds: plan.seeds,
            shard: format!("{}/{}", shard.index, shard.count),
            jobs: plan.job_count(suite),
        }
    }

    /// What the journal checks a resumed run against.
    pub fn identity(&self) -> SweepIdentity {
        SweepIdentity {
            world_sha256: self.suite_sha256.clone(),
            set: vec![
                format!("suite={}", self.suite),
                format!("controllers={}", self.controllers.join(",")),
                format!("seeds={}", self.seeds),
            ],
            shard: self.shard.clone(),
        }
    }
}

/// The journal of a suite run into `dir`: `dir/episodes.jobs`.
pub fn journal_base(dir: &Path) -> PathBuf {
    dir.join("episodes")
}

/// Starts (or, with `resume`, continues) the journal of a run into `dir`, with the episodes
/// it already holds.
pub fn open_journal(
    dir: &Path,
    manifest: &Manifest,
    resume: bool,
) -> Result<(Journal, Vec<JobRecord>), ExperimentError> {
    std::fs::create_dir_all(dir).file_context("cannot create", dir)?;
    let base = journal_base(dir);
    if resume {
        Journal::resume(&base, &manifest.identity())
    } else {
        Ok((Journal::create(&base, manifest.identity())?, Vec::new()))
    }
}

fn json_value(text: &str) -> serde_json::Value {
    text.parse::<f64>()
        .ok()
        .and_then(serde_json::Number::from_f64)
        .map_or(serde_json::Value::Null, serde_json::Value::Number)
}

/// One line of `episodes.jsonl`.
pub fn episode_json(manifest: &Manifest, r: &JobRecord) -> String {
    let mut line = serde_json::Map::new();
    let mut put = |k: &str, v: serde_json::Value| line.insert(k.to_string(), v);
    put("schema_version", manifest.schema_version.into());
    put("suite", manifest.suite.clone().into());
    put("suite_sha256", manifest.suite_sha256.clone().into());
    put("job", r.job.into());
    for (k, v) in LEAD.iter().zip(&r.lead) {
        let value = match *k {
            "seed" => v.parse::<u64>().map_or(serde_json::Value::Null, Into::into),
            "error" if v.is_empty() => serde_json::Value::Null,
            _ => v.clone().into(),
        };
        put(k, value);
    }
    let metrics: serde_json::Map<String, serde_json::Value> = r
        .metrics
        .iter()
        .map(|(k, v)| (k.clone(), json_value(v)))
        .collect();
    put("metrics", metrics.into());
    serde_json::to_string(&line).expect("JSON serialises")
}

fn csv_err(path: &Path) -> impl Fn(csv::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Csv {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` through a `.partial` file, so a killed run leaves no torn file.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), ExperimentError> {
    let partial = path.with_extension("partial");
    std::fs::write(&partial, bytes).file_context("cannot write", &partial)?;
    std::fs::rename(&partial, path).file_context("cannot rename", &partial)?;
    Ok(())
}

/// `episodes.csv`: the leading fields, then every metric; one row per episode in job order.
fn episodes_csv(
    manifest: &Manifest,
    records: &[JobRecord],
    path: &Path,
) -> Result<Vec<u8>, ExperimentError> {
    let names = crate::metrics::episode::names();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["suite", "suite_sha256", "job"];
    header.extend(LEAD);
    header.extend(names.iter().copied());
    w.write_record(&header).map_err(csv_err(path))?;
    for r in records {
        let mut row = vec![
            manifest.suite.clone(),
            manifest.suite_sha256.clone(),
            r.job.to_string(),
        ];
        row.extend(r.lead.iter().cloned());
        for n in &names {
            row.push(
                r.metrics
                    .iter()
                    .find(|(k, _)| k == n)
                    .map(|(_, v)| v.clone())
                    .unwrap_or_default(),
            );
        }
        w.write_record(&row).map_err(csv_err(path))?;
    }
    w.into_inner()
        .map_err(|e| ExperimentError::Usage(format!("{}: {e}", path.display())))
}

/// `summary.csv`: one row per scenario, controller and metric (long form, for pandas).
fn summary_csv(
    suite: &Suite,
    manifest: &Manifest,
    cells: &[Cell],
    path: &Path,
) -> Result<Vec<u8>, ExperimentError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record([
        "suite",
        "suite_sha256",
        "scenario",
        "family",
        "controller",
        "metric",
        "n",
        "mean",
        "ci_low",
        "ci_high",
        "interval",
    ])
    .map_err(csv_err(path))?;
    for c in cells {
        let s = &suite.scenarios[c.scenario];
        let [mean, lo, hi] = c
            .value
            .map_or([String::new(), String::new(), String::new()], |v| {
                v.map(|x| x.to_string())
            });
        w.write_record([
            manifest.suite.as_str(),
            manifest.suite_sha256.as_str(),
            s.name.as_str(),
            s.family.as_str(),
            c.controller.as_str(),
            c.metric.as_str(),
            &c.n.to_string(),
            &mean,
            &lo,
            &hi,
            c.interval,
        ])
        .map_err(csv_err(path))?;
    }
    w.into_inner()
        .map_err(|e| ExperimentError::Usage(format!("{}: {e}", path.display())))
}

/// Writes `suite.json`, `episodes.jsonl`, `episodes.csv` and `summary.csv` of `records`
/// (sorted by job here) into `dir`; returns the aggregated cells for the report.
pub fn write_outputs(
    dir: &Path,
    suite: &Suite,
    plan: &Plan,
    manifest: &Manifest,
    records: &mut [JobRecord],
) -> Result<Vec<Cell>, ExperimentError> {
    std::fs::create_dir_all(dir).file_context("cannot create", dir)?;
    records.sort_by_key(|r| r.job);
    let mut manifest_text = serde_json::to_string_pretty(manifest).expect("JSON serialises");
    manifest_text.push('\n');
    write_atomic(&dir.join("suite.json"), manifest_text.as_bytes())?;
    let mut jsonl = String::new();
    for r in records.iter() {
        jsonl.push_str(&episode_json(manifest, r));
        jsonl.push('\n');
    }
    write_atomic(&dir.join("episodes.jsonl"), jsonl.as_bytes())?;
    let path = dir.join("episodes.csv");
    write_atomic(&path, &episodes_csv(manifest, records, &path)?)?;
    let cells = aggregate(suite, plan, records);
    let path = dir.join("summary.csv");
    write_atomic(&path, &summary_csv(suite, manifest, &cells, &path)?)?;
    Ok(cells)
}

/// The metrics of an `episodes.jsonl` line as their text, in [`names`](crate::metrics::episode::names)
/// order. serde_json reads floats to within an ulp, not always exactly: the numbers are read
/// from the text with Rust's exact parser instead (the object is flat: names, numbers, nulls).
fn raw_metrics(line: &str) -> Option<Vec<(String, String)>> {
    let key = "\"metrics\":{";
    // The last occurrence: an error text before it might quote anything.
    let start = line.rfind(key)? + key.len();
    let body = &line[start..start + line[start..].find('}')?];
    let mut found = std::collections::BTreeMap::new();
    for pair in body.split(',').filter(|p| !p.is_empty()) {
        let (k, v) = pair.split_once(':')?;
        let v = if v == "null" {
            String::new()
        } else {
            v.parse::<f64>().ok()?.to_string()
        };
        found.insert(k.trim_matches('"').to_string(), v);
    }
    if found.is_empty() {
        return Some(Vec::new());
    }
    let names = crate::metrics::episode::names();
    Some(
        names
            .iter()
            .map(|n| (n.to_string(), found.get(*n).cloned().unwrap_or_default()))
            .collect(),
    )
}

/// Reads the `suite.json` and `episodes.jsonl` a run wrote into `dir` (a shard's, for merge).
pub fn read_outputs(dir: &Path) -> Result<(Manifest, Vec<JobRecord>), ExperimentError> {
    let path = dir.join("suite.json");
    let text = std::fs::read_to_string(&path).file_context("cannot read", &path)?;
    let manifest: Manifest = serde_json::from_str(&text)
        .map_err(|e| ExperimentError::Usage(format!("{}: {e}", path.display())))?;
    let path = dir.join("episodes.jsonl");
    let text = std::fs::read_to_string(&path).file_context("cannot read", &path)?;
    let mut records = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let bad =
            |why: String| ExperimentError::Usage(format!("{}:{}: {why}", path.display(), i + 1));
        let v: serde_json::Value = serde_json::from_str(line).map_err(|e| bad(e.to_string()))?;
        let text_of = |x: &serde_json::Value| match x {
            serde_json::Value::Null => String::new(),
            serde_json::Value::String(s) => s.clone(),
            serde_json::Value::Number(n) => n.as_u64().map_or_else(
                || n.as_f64().map_or_else(String::new, |f| f.to_string()),
                |u| u.to_string(),
            ),
            other => other.to_string(),
        };
        let job = v["job"]
            .as_u64()
            .ok_or_else(|| bad("no job number".into()))?;
        let lead = LEAD.iter().map(|k| text_of(&v[*k])).collect();
        let metrics = raw_metrics(line).ok_or_else(|| bad("no metrics object".into()))?;
        records.push(JobRecord { job, lead, metrics });
    }
    Ok((manifest, records))
}
