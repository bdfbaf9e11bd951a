//! Aggregation of a suite's episodes per scenario and controller: the mean of every metric
//! with a 95% percentile bootstrap interval (1000 resamples, seeded), and the success rate
//! with a Wilson score interval.

use super::Suite;
use super::run::Plan;
use crate::experiment::JobRecord;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sha2::{Digest, Sha256};

/// Bootstrap resamples per interval.
pub const RESAMPLES: usize = 1000;
/// The standard normal quantile of 0.975: a 95% two-sided interval.
pub const Z_95: f64 = 1.959_963_984_540_054;

/// The mean of `values` and its 95% percentile bootstrap interval: `RESAMPLES` resamples
/// with replacement drawn with ChaCha8 from `seed` (index `random_range(0..n)` n times per
/// resample), their means sorted, and the 2.5% and 97.5% quantiles read by linear
/// interpolation between order statistics (R's type 7). `None` for an empty sample.
pub fn bootstrap_mean(values: &[f64], seed: u64) -> Option<[f64; 3]> {
    let n = values.len();
    if n == 0 {
        return None;
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut means: Vec<f64> = (0..RESAMPLES)
        .map(|_| (0..n).map(|_| values[rng.random_range(0..n)]).sum::<f64>() / n as f64)
        .collect();
    means.sort_by(f64::total_cmp);
    Some([mean, quantile(&means, 0.025), quantile(&means, 0.975)])
}

/// The `q` quantile of sorted `x` by linear interpolation (type 7).
pub fn quantile(x: &[f64], q: f64) -> f64 {
    let h = (x.len() - 1) as f64 * q;
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    let hi = (lo + 1).min(x.len() - 1);
    x[lo] + frac * (x[hi] - x[lo])
}

/// The success rate `k / n` and its 95% Wilson score interval:
/// `(p + z^2/2n ± z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n)`. `None` when `n` is 0.
pub fn wilson(k: u64, n: u64) -> Option<[f64; 3]> {
    if n == 0 {
        return None;
    }
    let (k, n) = (k as f64, n as f64);
    let p = k / n;
    let z2 = Z_95 * Z_95;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = Z_95 / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    Some([p, (centre - half).max(0.0), (centre + half).min(1.0)])
}

/// One aggregated number: a metric of one scenario and controller.
#[derive(Debug, Clone, PartialEq)]
pub struct Cell {
    /// The scenario's index in the suite.
    pub scenario: usize,
    /// The controller.
    pub controller: String,
    /// The metric's name.
    pub metric: String,
    /// Episodes the mean is over.
    pub n: u64,
    /// Mean, low and high end of the 95% interval (`None` without episodes).
    pub value: Option<[f64; 3]>,
    /// `bootstrap` or `wilson`.
    pub interval: &'static str,
}

/// The seed of one bootstrap: the first 8 bytes of SHA-256 of `suite/scenario/controller/metric`,
/// so that each interval is the same whichever others are computed.
fn bootstrap_seed(suite: &str, scenario: &str, controller: &str, metric: &str) -> u64 {
    let d = Sha256::digest(format!("{suite}/{scenario}/{controller}/{metric}").as_bytes());
    u64::from_le_bytes(d[..8].try_into().expect("8 bytes"))
}

/// Every scenario x controller x metric of `records`, in suite, plan and metric order.
/// Success is over every episode (a failed or diverged one did not succeed), with Wilson's
/// interval; the other metrics are over the episodes that ran to their end (`ok`), with the
/// bootstrap, each over the episodes where the metric is defined.
pub fn aggregate(suite: &Suite, plan: &Plan, records: &[JobRecord]) -> Vec<Cell> {
    let names: Vec<&'static str> = crate::metrics::episode::names();
    let mut cells = Vec::new();
    for (si, s) in suite.scenarios.iter().enumerate() {
        for c in &plan.controllers {
            let group: Vec<&JobRecord> = records
                .iter()
                .filter(|r| r.lead[0] == s.name && r.lead[3] == *c)
                .collect();
            let ok: Vec<&JobRecord> = group
                .iter()
                .copied()
                .filter(|r| r.status_of() == "ok")
                .collect();
            for &m in &names {
                let values: Vec<f64> = ok
                    .iter()
                    .filter_map(|r| r.metrics.iter().find(|(k, _)| k == m))
                    .filter_map(|(_, v)| v.parse::<f64>().ok())
                    .collect();
                let (n, value, interval) = if m == "success" {
                    let k = values.iter().filter(|&&v| v == 1.0).count() as u64;
                    let n = group.len() as u64;
                    (n, wilson(k, n), "wilson")
                } else {
                    let seed = bootstrap_seed(&suite.name, &s.name, c, m);
                    (
                        values.len() as u64,
                        bootstrap_mean(&values, seed),
                        "bootstrap",
                    )
                };
                cells.push(Cell {
                    scenario: si,
                    controller: c.clone(),
                    metric: m.to_string(),
                    n,
                    value,
                    interval,
                });
            }
        }
    }
    cells
}

/// Record status helpers for suite records (`outcome` is the sixth leading field).
trait Status {
    fn status_of(&self) -> &str;
}

impl Status for JobRecord {
    fn status_of(&self) -> &str {
        self.lead.get(5).map_or("", String::as_str)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_bootstrap_of_a_constant_sample_is_the_constant() {
        assert_eq!(bootstrap_mean(&[2.5; 7], 1), Some([2.5, 2.5, 2.5]));
        assert_eq!(bootstrap_mean(&[], 1), None);
    }

    #[test]
    fn the_bootstrap_matches_a_direct_computation() {
        // The same resampling written out: 1000 means of 5 draws each, sorted, and the order
        // statistics at (1000 - 1) * 0.025 = 24.975 and (1000 - 1) * 0.975 = 974.025.
        let x = [1.0, 2.0, 4.0, 8.0, 16.0];
        let mut rng = ChaCha8Rng::seed_from_u64(42);
        let mut means = Vec::new();
        for _ in 0..1000 {
            let mut sum = 0.0;
            for _ in 0..5 {
                sum += x[rng.random_range(0..5)];
            }
            means.push(sum / 5.0);
        }
        means.sort_by(f64::total_cmp);
        let low = means[24] + 0.975 * (means[25] - means[24]);
        let high = means[974] + 0.025 * (means[975] - means[974]);
        let [mean, lo, hi] = bootstrap_mean(&x, 42).unwrap();
        assert_eq!(mean, 6.2);
        assert!(
            (lo - low).abs() < 1e-12 && (hi - high).abs() < 1e-12,
            "{lo} {hi}"
        );
        // And the interval is a plausible one for the mean: the sample's range narrowed.
        assert!(1.0 < lo && lo < 6.2 && 6.2 < hi && hi < 16.0);
    }

    #[test]
    fn wilson_matches_its_formula() {
        // 8 of 10: centre (0.8 + 0.19207) / 1.38415 = 0.71673, half-width
        // 1.95996 / 1.38415 * sqrt(0.016 + 0.0096037) = 0.22657.
        let [p, lo, hi] = wilson(8, 10).unwrap();
        assert_eq!(p, 0.8);
        assert!(
            (lo - 0.49016).abs() < 1e-4 && (hi - 0.94331).abs() < 1e-4,
            "{lo} {hi}"
        );
        // 0 of 20 keeps a non-zero upper end, z^2 / (n + z^2) = 0.16113.
        let [_, lo, hi] = wilson(0, 20).unwrap();
        assert_eq!(lo, 0.0);
        assert!((hi - 0.16113).abs() < 1e-4, "{hi}");
        assert_eq!(wilson(0, 0), None);
    }

    #[test]
    fn quantiles_interpolate_between_order_statistics() {
        let x = [0.0, 10.0, 20.0, 30.0, 40.0];
        assert_eq!(quantile(&x, 0.5), 20.0);
        assert_eq!(quantile(&x, 0.1), 4.0);
        assert_eq!(quantile(&x, 1.0), 40.0);
    }
}
