//! Running a suite's episodes: every scenario x seed x controller is one job, numbered
//! scenario-major, then seed, then controller, run as an ordinary headless run (no files)
//! with the episode metrics beside the summary's. A job that fails or diverges is recorded
//! with its error and the suite goes on.

use super::Suite;
use crate::experiment::{JobRecord, Shard};
use crate::metrics::episode::{EpisodeMetrics, columns};
use crate::record::{RunOptions, run_metrics_with};
use crate::sim::ExternalControllers;
use rayon::prelude::*;

/// What a suite run covers: which controllers, and seeds 1 to `seeds` of every scenario.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// The controllers, in the order given (the tables and charts keep it).
    pub controllers: Vec<String>,
    /// Seeds per scenario.
    pub seeds: u64,
}

/// The leading fields of an episode's record, before its metrics.
pub const LEAD: [&str; 7] = [
    "scenario",
    "family",
    "seed",
    "controller",
    "world_sha256",
    "outcome",
    "error",
];

/// Controllers a program supplies (the Python package's `run_suite`): episodes of these
/// names run as `kind = "external"` with a controller made afresh for each.
pub struct External<'a> {
    /// The names of the program's controllers (in the plan beside built-in ones).
    pub names: Vec<String>,
    /// A fresh controller of a name, for one episode.
    pub make: &'a (dyn Fn(&str) -> Box<dyn crate::control::Controller> + Sync),
    /// After an episode: why its controller failed, if it did (an exception it raised), which
    /// records the episode as `failed` with that error.
    pub failure: &'a (dyn Fn() -> Option<String> + Sync),
}

impl Plan {
    /// Jobs in the whole suite.
    pub fn job_count(&self, suite: &Suite) -> u64 {
        suite.scenarios.len() as u64 * self.seeds * self.controllers.len() as u64
    }

    /// The scenario index, seed (from 1) and controller of job `job`.
    pub fn job(&self, job: u64) -> (usize, u64, &str) {
        let c = self.controllers.len() as u64;
        let controller = &self.controllers[(job % c) as usize];
        let per_scenario = job / c;
        let seed = per_scenario % self.seeds + 1;
        ((per_scenario / self.seeds) as usize, seed, controller)
    }

    /// The job of `scenario`, `seed` and `controller`, if the plan has it.
    pub fn job_of(&self, scenario: usize, seed: u64, controller: &str) -> Option<u64> {
        let c = self.controllers.iter().position(|x| x == controller)? as u64;
        (seed >= 1 && seed <= self.seeds)
            .then(|| (scenario as u64 * self.seeds + seed - 1) * self.controllers.len() as u64 + c)
    }

    /// The jobs of `shard`.
    pub fn shard_jobs(&self, suite: &Suite, shard: Shard) -> Vec<u64> {
        (0..self.job_count(suite))
            .filter(|&j| shard.holds(j))
            .collect()
    }
}

/// A metric value as the records keep it: empty when undefined, else Rust's shortest text
/// that reads back to the same float.
pub fn format_value(v: Option<f64>) -> String {
    v.map_or_else(String::new, |x| x.to_string())
}

/// Runs job `job` of `suite` under `plan` and records it.
pub fn run_episode(
    suite: &Suite,
    plan: &Plan,
    job: u64,
    external: Option<&External<'_>>,
) -> JobRecord {
    let (scenario, seed, controller) = plan.job(job);
    let s = &suite.scenarios[scenario];
    let mut lead = vec![
        s.name.clone(),
        s.family.clone(),
        seed.to_string(),
        controller.to_string(),
        String::new(),
        String::new(),
        String::new(),
    ];
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        let program = external.filter(|e| e.names.iter().any(|n| n == controller));
        let world = suite
            .world(scenario, seed, controller, program.is_some())
            .map_err(|e| e.to_string())?;
        let sha = world.sha256.clone();
        let mut episode = EpisodeMetrics::new();
        let mut controllers = ExternalControllers::new();
        if let Some(e) = program {
            controllers.insert("robot".into(), (e.make)(controller));
        }
        let options = RunOptions {
            controllers,
            ..RunOptions::default()
        };
        let summary = run_metrics_with(world, options, &mut [&mut episode]);
        // A controller that raised made the run stop as a divergence: it failed instead.
        if let Some(why) = program.and_then(|e| (e.failure)()) {
            return Err(format!("the controller raised: {why}"));
        }
        let summary = summary.map_err(|e| format!("{e}"))?;
        Ok::<_, String>((sha, summary, episode))
    }));
    let metrics = match outcome {
        Ok(Ok((sha, summary, episode))) => {
            lead[4] = sha;
            match &summary.divergence {
                Some(d) => {
                    lead[5] = "diverged".into();
                    lead[6] = d.to_string();
                }
                None => lead[5] = "ok".into(),
            }
            columns(&summary.metrics, &episode)
                .into_iter()
                .map(|(k, v)| (k.to_string(), format_value(v)))
                .collect()
        }
        Ok(Err(e)) => {
            lead[5] = "failed".into();
            lead[6] = e;
            Vec::new()
        }
        Err(panic) => {
            let why = panic
                .downcast_ref::<String>()
                .cloned()
                .or_else(|| panic.downcast_ref::<&str>().map(|s| s.to_string()))
                .unwrap_or_default();
            lead[5] = "failed".into();
            lead[6] = format!("panicked: {why}");
            Vec::new()
        }
    };
    JobRecord { job, lead, metrics }
}

/// Runs `jobs` in parallel on rayon's pool, calling `each` with every record as it finishes
/// (from the worker that ran it); the records come back in job order.
pub fn run_jobs(
    suite: &Suite,
    plan: &Plan,
    jobs: &[u64],
    external: Option<&External<'_>>,
    each: &(dyn Fn(&JobRecord) + Sync),
) -> Vec<JobRecord> {
    let mut records: Vec<JobRecord> = jobs
        .par_iter()
        .map(|&j| {
            let r = run_episode(suite, plan, j, external);
            each(&r);
            r
        })
        .collect();
    records.sort_by_key(|r| r.job);
    records
}
