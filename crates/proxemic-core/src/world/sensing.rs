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
/// a sample at every control tick, no latency, no noise, and it sees through everything.
/// With `line_of_sight` it reports the target only when the robot could see them.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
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
    /// Whether the tracker sees only what `[robot]`'s sensor could see: walls, boxes,
    /// obstacles, other people and other robots hide the target, and the range and field of
    /// view bound it. Off (the default), it sees the target everywhere, as the paper assumes.
    #[serde(default)]
    pub line_of_sight: bool,
    /// With `line_of_sight`: the farthest a person's centre may be from the sensor to be
    /// seen, m; absent = no limit.
    #[serde(default)]
    pub range_m: Option<f64>,
    /// With `line_of_sight`: the field of view centred on the robot's heading, rad (2 pi =
    /// all round); the part of a person's disc outside it counts as hidden.
    #[serde(default = "full_turn")]
    pub fov_rad: f64,
    /// With `line_of_sight`: where the sensor sits in the robot's frame (x forward, y left)
    /// from its centroid, m.
    #[serde(default)]
    pub mount_in_robot_m: [f64; 2],
    /// With `line_of_sight`: the share (0 to 1) of the angular width of a person's disc,
    /// seen from the sensor, that must be unhidden for them to be seen; with 0, any unhidden
    /// sliver will do.
    #[serde(default = "half")]
    pub min_visible_fraction: f64,
    /// With `line_of_sight`: the chance (0 to 1) that a visible person is detected at a
    /// sample (seeded), at distance 0 when `detection_decay_m` is given.
    #[serde(default = "one")]
    pub detection_probability: f64,
    /// With `line_of_sight`: the chance of detection falls with the distance `d` of the
    /// person's centre as `detection_probability * exp(-d / detection_decay_m)`, m; absent
    /// = no fall.
    #[serde(default)]
    pub detection_decay_m: Option<f64>,
    /// With `line_of_sight`: how the tracker knows who is who.
    #[serde(default)]
    pub association: Association,
    /// With `association = "nearest"`: while the tracked person is unseen, a visible person
    /// whose centre is within this distance of the track's predicted position is taken as
    /// the target, m.
    #[serde(default = "gate")]
    pub gate_m: f64,
}

/// How a line-of-sight tracker tells the target from other people.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Association {
    /// The tracker always knows who is who: it reports the target or nobody.
    #[default]
    Identity,
    /// The tracker knows only where people are: while its track is unseen, the visible
    /// person nearest its prediction within `gate_m` becomes the track (and may be someone
    /// else).
    Nearest,
}

impl Default for TrackerSpec {
    fn default() -> Self {
        Self {
            rate_hz: None,
            latency_s: 0.0,
            position_noise_m: 0.0,
            heading_noise_rad: 0.0,
            line_of_sight: false,
            range_m: None,
            fov_rad: full_turn(),
            mount_in_robot_m: [0.0, 0.0],
            min_visible_fraction: half(),
            detection_probability: one(),
            detection_decay_m: None,
            association: Association::Identity,
            gate_m: gate(),
        }
    }
}

fn full_turn() -> f64 {
    2.0 * std::f64::consts::PI
}
fn half() -> f64 {
    0.5
}
fn one() -> f64 {
    1.0
}
fn gate() -> f64 {
    1.0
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
    check_sight(c, t);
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

/// Checks the line-of-sight bounds of `[sensing.tracker]` (checked whether or not it is on,
/// so that turning it on never reveals an old typo).
fn check_sight(c: &mut Checker, t: &TrackerSpec) {
    if let Some(r) = t.range_m {
        c.positive("sensing.tracker.range_m", r, "the tracker range");
        c.length_at_most_extent("sensing.tracker.range_m", r, "the tracker range");
    }
    c.positive("sensing.tracker.fov_rad", t.fov_rad, "the field of view");
    if t.fov_rad.is_finite() && t.fov_rad > 2.0 * std::f64::consts::PI + 1e-9 {
        c.fail(
            "sensing.tracker.fov_rad",
            format!("the field of view of {} rad exceeds a full turn", t.fov_rad),
            "at most 2 pi (6.283185) rad, which is all round",
        );
    }
    c.point("sensing.tracker.mount_in_robot_m", t.mount_in_robot_m);
    for (name, v) in [
        ("min_visible_fraction", t.min_visible_fraction),
        ("detection_probability", t.detection_probability),
    ] {
        let path = format!("sensing.tracker.{name}");
        if c.finite(&path, v) && !(0.0..=1.0).contains(&v) {
            c.fail(
                &path,
                format!("{name} must be between 0 and 1, got {v}"),
                "a share: 0 to 1",
            );
        }
    }
    if let Some(d) = t.detection_decay_m {
        c.positive(
            "sensing.tracker.detection_decay_m",
            d,
            "the detection decay length",
        );
    }
    if c.finite("sensing.tracker.gate_m", t.gate_m) && t.gate_m < 0.0 {
        c.fail(
            "sensing.tracker.gate_m",
            format!("gate_m must be 0 or more, got {}", t.gate_m),
            "0 takes nobody else as the target",
        );
    }
}
