//! `[sensing]`: the robot's person tracker and lidar.

use super::limits::{BEAMS_WHY, MAX_LIDAR_BEAMS, MAX_LIDAR_RANGE_M, MIN_SENSOR_HZ};
use super::validate::Checker;
use serde::{Deserialize, Serialize};

/// The robot's sensors.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensingSpec {
    /// The tracker that reports the target person's pose.
    #[serde(default)]
    pub tracker: TrackerSpec,
    /// The 2D lidar that finds obstacles.
    #[serde(default)]
    pub lidar: LidarSpec,
}

/// The person tracker (the paper used an electromagnetic tracker at 20 Hz). Exact by default:
/// a sample at every control tick, no latency, no noise.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackerSpec {
    /// Sample rate, Hz; absent = a fresh sample at every control tick.
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// Age of a sample when it reaches the controller, s.
    #[serde(default)]
    pub latency_s: f64,
    /// Standard deviation of the position noise on each axis, m (seeded).
    #[serde(default)]
    pub position_noise_m: f64,
    /// Standard deviation of the heading noise, rad (seeded).
    #[serde(default)]
    pub heading_noise_rad: f64,
}

/// A planar lidar at the robot's centroid; its hits are clustered into circles and points.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LidarSpec {
    /// Whether the robot has one.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Scan rate, Hz; absent = a fresh scan at every control tick. Between scans the
    /// controller sees the last one (real 2D lidars turn at 5-40 Hz).
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// Number of beams over the field of view.
    #[serde(default = "lidar_beams")]
    pub beams: u32,
    /// Field of view centred on the heading, rad (2 pi = all round).
    #[serde(default = "lidar_fov")]
    pub fov_rad: f64,
    /// Maximum range, m.
    #[serde(default = "lidar_range")]
    pub range_m: f64,
    /// Standard deviation of the range noise, m (seeded).
    #[serde(default)]
    pub noise_m: f64,
    /// Neighbouring hits closer than this belong to one cluster, m.
    #[serde(default = "lidar_gap")]
    pub cluster_gap_m: f64,
    /// Clusters wider than this (walls) are reported as points this far apart, m.
    #[serde(default = "lidar_max_circle")]
    pub max_circle_diameter_m: f64,
    /// Whether the target person's own hits are left out of the obstacles.
    #[serde(default = "yes")]
    pub ignore_target: bool,
}

fn yes() -> bool {
    true
}
fn lidar_beams() -> u32 {
    360
}
fn lidar_fov() -> f64 {
    2.0 * std::f64::consts::PI
}
fn lidar_range() -> f64 {
    8.0
}
fn lidar_gap() -> f64 {
    0.15
}
fn lidar_max_circle() -> f64 {
    1.2
}

impl Default for LidarSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            rate_hz: None,
            beams: lidar_beams(),
            fov_rad: lidar_fov(),
            range_m: lidar_range(),
            noise_m: 0.0,
            cluster_gap_m: lidar_gap(),
            max_circle_diameter_m: lidar_max_circle(),
            ignore_target: true,
        }
    }
}

/// Checks `[sensing]`.
pub(super) fn check(c: &mut Checker, sensing: &SensingSpec, dt_s: f64) {
    // A sensor samples at most once per physics step, and one slower than every ten seconds
    // is a typo.
    let rate = |c: &mut Checker, path: &str, rate_hz: f64, what: &str| {
        c.positive(path, rate_hz, what);
        if rate_hz > 0.0 && rate_hz < MIN_SENSOR_HZ {
            c.fail(
                path,
                format!("{what} of {rate_hz} Hz is too slow"),
                "use 0.1 Hz or more, or leave rate_hz out for a sample at every control tick",
            );
        }
        if dt_s > 0.0 && rate_hz.is_finite() && rate_hz * dt_s > 1.0 + 1e-9 {
            c.fail(
                path,
                format!("{what} of {rate_hz} Hz is faster than the physics step"),
                format!(
                    "use at most {:.0} Hz (1/dt_s): sensors sample on physics steps",
                    1.0 / dt_s
                ),
            );
        }
    };
    let t = &sensing.tracker;
    if let Some(r) = t.rate_hz {
        rate(c, "sensing.tracker.rate_hz", r, "the tracker rate");
    }
    for (name, v) in [
        ("latency_s", t.latency_s),
        ("position_noise_m", t.position_noise_m),
        ("heading_noise_rad", t.heading_noise_rad),
    ] {
        let path = format!("sensing.tracker.{name}");
        if c.finite(&path, v) && v < 0.0 {
            c.fail(
                &path,
                format!("{name} must be 0 or more, got {v}"),
                "0 means none",
            );
        }
    }
    let l = &sensing.lidar;
    if let Some(r) = l.rate_hz {
        rate(c, "sensing.lidar.rate_hz", r, "the scan rate");
    }
    c.count_at_most(
        "sensing.lidar.beams",
        u64::from(l.beams),
        MAX_LIDAR_BEAMS,
        "the number of beams",
        BEAMS_WHY,
    );
    if l.beams == 0 {
        c.fail(
            "sensing.lidar.beams",
            "a lidar with no beams",
            "give beams >= 1, or enabled = false",
        );
    }
    c.positive("sensing.lidar.fov_rad", l.fov_rad, "the field of view");
    if l.fov_rad > 2.0 * std::f64::consts::PI + 1e-9 {
        c.fail(
            "sensing.lidar.fov_rad",
            "the field of view exceeds a full turn",
            "at most 2 pi",
        );
    }
    c.positive("sensing.lidar.range_m", l.range_m, "the range");
    c.at_most(
        "sensing.lidar.range_m",
        l.range_m,
        MAX_LIDAR_RANGE_M,
        "the range",
        "real 2D lidars reach tens of metres, and a beam is cast out to its range",
    );
    c.positive(
        "sensing.lidar.cluster_gap_m",
        l.cluster_gap_m,
        "the cluster gap",
    );
    c.positive(
        "sensing.lidar.max_circle_diameter_m",
        l.max_circle_diameter_m,
        "the largest circle",
    );
    if c.finite("sensing.lidar.noise_m", l.noise_m) && l.noise_m < 0.0 {
        c.fail(
            "sensing.lidar.noise_m",
            "noise must be 0 or more",
            "0 means none",
        );
    }
}
