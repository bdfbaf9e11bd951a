//! `proxemic.bench.run_suite`'s native half: a benchmark suite run with Python controllers
//! beside the built-in ones, as `proxemic bench suite` runs it (the same episodes, journal,
//! `episodes.jsonl`, `episodes.csv` and `summary.csv`; the charts and `report.md` are the
//! binary's).

use crate::sim::{ErrorSlot, python_controller};
use proxemic_core::bench::suite::Suite;
use proxemic_core::bench::suite::output::{Manifest, open_journal, write_outputs};
use proxemic_core::bench::suite::run::{External, Plan, run_jobs};
use proxemic_core::experiment::Shard;
use pyo3::exceptions::{PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::cell::RefCell;
use std::path::PathBuf;

thread_local! {
    /// The error slot of the episode this worker thread runs (one at a time per thread).
    static EPISODE_ERROR: RefCell<Option<ErrorSlot>> = const { RefCell::new(None) };
}

/// Runs `suite` with `controllers` (name to a Python controller, or None for a built-in
/// controller of the suite) and `seeds` seeds into `out`; returns `(episodes, failed)`.
/// Python controllers run with the GIL, one at a time; the built-in ones run on every core.
#[pyfunction]
#[pyo3(signature = (controllers, suite = "follow-v2", seeds = 20, out = PathBuf::from("bench-out"), shard = "0/1", resume = false, jobs = None))]
#[allow(clippy::too_many_arguments)]
pub fn run_suite(
    py: Python<'_>,
    controllers: &Bound<'_, PyDict>,
    suite: &str,
    seeds: u64,
    out: PathBuf,
    shard: &str,
    resume: bool,
    jobs: Option<usize>,
) -> PyResult<(usize, usize)> {
    let s = Suite::find(suite).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let mut names = Vec::new();
    let mut python: Vec<(String, Py<PyAny>)> = Vec::new();
    for (key, value) in controllers.iter() {
        let name: String = key
            .extract()
            .map_err(|_| PyTypeError::new_err("controllers are keyed by name"))?;
        if value.is_none() {
            s.check_controller(&name)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
        } else if !value.hasattr("tick")? && !value.is_callable() {
            return Err(PyTypeError::new_err(format!(
                "the controller {name:?} is neither callable nor has a tick method (None runs \
                 the suite's built-in controller of that name)"
            )));
        } else {
            python.push((name.clone(), value.unbind()));
        }
        names.push(name);
    }
    if names.is_empty() {
        return Err(PyValueError::new_err("give at least one controller"));
    }
    if seeds == 0 {
        return Err(PyValueError::new_err("seeds must be at least 1"));
    }
    let shard = Shard::parse(shard).map_err(|e| PyValueError::new_err(e.to_string()))?;
    let plan = Plan {
        controllers: names,
        seeds,
    };
    let manifest = Manifest::new(&s, &plan, shard);
    let os = |e: proxemic_core::experiment::ExperimentError| PyOSError::new_err(e.to_string());
    let (journal, mut records) = open_journal(&out, &manifest, resume).map_err(os)?;
    let todo: Vec<u64> = plan
        .shard_jobs(&s, shard)
        .into_iter()
        .filter(|&j| !records.iter().any(|r| r.job == j))
        .collect();
    let make = |name: &str| {
        let error = ErrorSlot::default();
        EPISODE_ERROR.with(|slot| *slot.borrow_mut() = Some(error.clone()));
        let target = Python::attach(|py| {
            python
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, t)| t.clone_ref(py))
                .expect("only the Python controllers are made here")
        });
        python_controller("robot", target, error)
    };
    let failure = || {
        let slot = EPISODE_ERROR.with(|slot| slot.borrow_mut().take())?;
        let err = slot.lock().expect("the error slot").take()?;
        Some(err.to_string())
    };
    let external = External {
        names: python.iter().map(|(n, _)| n.clone()).collect(),
        make: &make,
        failure: &failure,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.unwrap_or(0))
        .build()
        .map_err(|e| PyOSError::new_err(e.to_string()))?;
    let journal_ref = &journal;
    let new = py.detach(|| {
        pool.install(|| {
            run_jobs(&s, &plan, &todo, Some(&external), &|r| {
                // A journal that cannot keep up costs only the resume.
                let _ = journal_ref.append(r);
            })
        })
    });
    records.extend(new);
    write_outputs(&out, &s, &plan, &manifest, &mut records).map_err(os)?;
    journal.remove().map_err(os)?;
    let failed = records.iter().filter(|r| r.lead[5] == "failed").count();
    Ok((records.len(), failed))
}
