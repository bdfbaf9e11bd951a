//! Experiments over many runs: side-by-side comparisons of controllers on one world, and
//! parameter sweeps (a grid of world edits run in parallel, shardable across machines).
//! Every run is an ordinary headless run, so a sweep row equals the single run it stands for.

use crate::files::{FileContext, FileError};
use crate::metrics::{COLLISION_KINDS, Metrics};
use crate::record::{RecordError, Summary};
use crate::world::{ControllerKind, Role, World, WorldSpec};
use std::path::{Path, PathBuf};

mod compare;
mod sweep;

pub use compare::{
    CompareOptions, CompareRun, Comparison, Interval, compare, people_react, t_interval,
};
pub use sweep::{
    JobError, JobRecord, Journal, Param, Shard, Sweep, SweepIdentity, SweepRow, job_values,
    merge_csv, parse_set,
};

/// Why an experiment could not run or write its results.
#[derive(Debug, thiserror::Error)]
pub enum ExperimentError {
    /// A `--set` argument or a shard spec is malformed, or shard CSVs do not fit together.
    // Text: the cause is what the user wrote, not an error value; where a number does not
    // parse, the message names the part, which says more than the parse error would.
    #[error("{0}")]
    Usage(String),
    /// Reading or writing a file failed.
    #[error(transparent)]
    Io(#[from] FileError),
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
    Record(#[from] RecordError),
}

/// Metric columns as `(name, value)` pairs.
pub type Columns = Vec<(String, String)>;

/// A CSV row: its leading fields, then named columns.
pub(crate) type CsvRow = (Vec<String>, Columns);

/// The metrics of a summary as flat `(column, value)` pairs: nested keys joined with `.`,
/// per-person and per-kind lists keyed by their `id` or `with`. Only deterministic fields
/// (no wall time), so equal runs give equal rows.
pub fn metric_columns(summary: &Summary) -> Vec<(String, String)> {
    let mut out = vec![
        ("duration_s".to_string(), summary.duration_s.to_string()),
        ("interrupted".to_string(), summary.interrupted.to_string()),
        ("outcome".to_string(), summary.outcome.as_str().to_string()),
        (
            "diverged_at_s".to_string(),
            summary
                .diverged_at_s
                .map_or_else(String::new, |t| t.to_string()),
        ),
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

/// Every column [`metric_columns`] gives for a run of `spec`, known before it runs: the
/// summary's own fields, the metrics of `[robot]` and those of each `[[robots]]` entry.
/// Lessons check their questions' metric names against it.
pub fn metric_names(spec: &WorldSpec) -> Vec<String> {
    let ids: Vec<String> = spec.people.iter().map(|p| p.id.clone()).collect();
    let has_target = spec.people.iter().any(|p| p.role == Role::Target);
    let robots = spec.robot_count() > 1;
    let of_robot = |prefix: &str, index: usize, out: &mut Vec<(String, String)>| {
        let sight = index == 0 && has_target && spec.sensing.tracker.line_of_sight;
        let m = Metrics::empty(&ids, has_target, spec.controller_of(index).rho_d_m())
            .with_perception(sight)
            .with_formations(&spec.o_spaces());
        let value = serde_json::to_value(&m).expect("metrics serialise");
        flatten(prefix, &value, out);
        // Contacts are listed once the run has begun; the kinds are fixed.
        let kinds = COLLISION_KINDS.into_iter().chain(robots.then_some("robot"));
        for with in kinds {
            for field in ["count", "duration_s"] {
                let name = format!("collisions.{with}.{field}");
                out.push((join_key(prefix, &name), String::new()));
            }
        }
    };
    let mut out: Vec<(String, String)> = ["duration_s", "interrupted", "outcome", "diverged_at_s"]
        .into_iter()
        .map(|k| (k.to_string(), String::new()))
        .collect();
    of_robot("", 0, &mut out);
    for i in 1..spec.robot_count() {
        let prefix = format!("robots.{}", spec.robot_id(i));
        out.push((format!("{prefix}.controller"), String::new()));
        out.push((format!("{prefix}.ghost"), String::new()));
        out.push((format!("{prefix}.trace"), String::new()));
        of_robot(&format!("{prefix}.metrics"), i, &mut out);
    }
    out.into_iter().map(|(k, _)| k).collect()
}

fn join_key(prefix: &str, k: &str) -> String {
    if prefix.is_empty() {
        k.to_string()
    } else {
        format!("{prefix}.{k}")
    }
}

pub(crate) fn flatten(prefix: &str, value: &serde_json::Value, out: &mut Vec<(String, String)>) {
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
        if kind != ControllerKind::External {
            c.external = None;
        }
    }
    w
}

/// Writes rows of leading fields and `(column, value)` pairs; the header is the leading
/// names then the union of columns in first-seen order, missing values left empty.
pub(crate) fn write_rows(
    path: &Path,
    leading: &[&str],
    rows: &[CsvRow],
) -> Result<(), ExperimentError> {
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
        std::fs::create_dir_all(parent).file_context("cannot create", parent)?;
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
    w.flush().file_context("cannot write", &partial)?;
    drop(w);
    Ok(std::fs::rename(&partial, path).file_context("cannot rename", &partial)?)
}
