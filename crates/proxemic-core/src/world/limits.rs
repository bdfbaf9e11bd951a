//! Bounds on the counts, sizes, rates and durations a world file may ask for: each one is
//! what this program can do on one machine, so that a hostile or mistyped value is a
//! validation problem at its line and column, never an allocation failure, a silent change
//! or a run that fills the disk. docs/worlds.md ("Bounds") lists them with their reasons.

/// Every coordinate (people, robot starts, route points, walls, boxes, obstacles, crowd
/// regions and via points) lies within `|x|, |y| <= EXTENT_M`, metres.
pub const EXTENT_M: f64 = 10_000.0;
/// Why [`EXTENT_M`].
pub const EXTENT_WHY: &str = "a 20 km square holds any building or campus, and keeps f64 \
                              positions accurate to well under a micrometre";

/// Body radius of a person, a crowd walker or the robot's footprint, at most, metres.
pub const MAX_BODY_RADIUS_M: f64 = 5.0;
/// Why [`MAX_BODY_RADIUS_M`].
pub const BODY_WHY: &str = "a person or a robot, not a building; model big things as obstacles";

/// Walkers in one crowd group, or alive at once in one flow, at most.
pub const MAX_CROWD: u64 = 100_000;
/// Why [`MAX_CROWD`].
pub const CROWD_WHY: &str = "the crowd model runs about 130 000 walker-steps per second \
                             (docs/performance.md), so 100 000 walkers take about 3 minutes \
                             of wall time per simulated second";

/// Lidar beams, at most.
pub const MAX_LIDAR_BEAMS: u64 = 10_000;
/// Why [`MAX_LIDAR_BEAMS`].
pub const BEAMS_WHY: &str = "real 2D lidars have a few thousand beams, and every beam is a \
                             ray cast at every scan";

/// Lidar range, at most, metres.
pub const MAX_LIDAR_RANGE_M: f64 = 1_000.0;

/// Physics time step, at least, seconds.
pub const MIN_DT_S: f64 = 1e-5;
/// Physics time step, at most, seconds.
pub const MAX_DT_S: f64 = 0.05;

/// Control rate, at least, hertz.
pub const MIN_CONTROL_HZ: f64 = 1.0;
/// Sensor rates (tracker, lidar), at least, hertz.
pub const MIN_SENSOR_HZ: f64 = 0.1;

/// Simulated duration, at most, seconds (24 h).
pub const MAX_DURATION_S: f64 = 86_400.0;
/// Why [`MAX_DURATION_S`].
pub const DURATION_WHY: &str = "a day of simulated time; longer runs write traces of many \
                                gigabytes (split them into several runs)";

/// A flow's arrival rate times the physics step, at most: arrivals are one Bernoulli trial
/// per step, which follows a Poisson process only while rate x dt is small.
pub const MAX_FLOW_RATE_X_DT: f64 = 0.1;
