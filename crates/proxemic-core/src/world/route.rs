//! Scripted routes: a list of legs compiled into timed segments that give a person's exact
//! pose and velocity at any time. Pure geometry; the scene moves kinematic bodies along it.

use super::people::Leg;
use crate::math::{Pose2, wrap_angle};

/// A person's motion at one instant, in the world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct PersonMotion {
    /// Pose.
    pub pose: Pose2,
    /// Velocity `[x, y]`, metres per second.
    pub velocity_mps: [f64; 2],
    /// Turning rate, radians per second.
    pub w_radps: f64,
    /// Forward speed along the heading (negative when stepping back), metres per second.
    pub speed_mps: f64,
}

/// Why a route cannot be compiled.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteError {
    /// Index of the leg in the route.
    pub leg: usize,
    /// Field of the leg that is wrong, such as `walk_to.speed_mps`.
    pub field: String,
    /// What is wrong.
    pub message: String,
    /// What would be valid.
    pub help: String,
}

#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
enum Shape {
    /// Straight line at speed that changes linearly from `v0` to `v1` (negative = backwards).
    Line { v0_mps: f64, v1_mps: f64 },
    /// Circular arc at constant speed, turning at `w_radps`.
    Arc { speed_mps: f64, w_radps: f64 },
    /// Turn in place at `w_radps` (0 for a stop).
    Spin { w_radps: f64 },
}

/// One compiled leg.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Segment {
    /// Index of the leg it came from.
    pub leg: usize,
    /// Start time, seconds from t = 0.
    pub start_s: f64,
    /// Duration, seconds.
    pub duration_s: f64,
    /// Pose at the start.
    pub start: Pose2,
    /// Pose at the end.
    pub end: Pose2,
    shape: Shape,
}

impl Segment {
    /// End time, seconds from t = 0.
    pub fn end_s(&self) -> f64 {
        self.start_s + self.duration_s
    }

    fn sample(&self, tau_s: f64) -> PersonMotion {
        let p = self.start;
        let (c, s) = (p.theta_rad.cos(), p.theta_rad.sin());
        match self.shape {
            Shape::Line { v0_mps, v1_mps } => {
                let a = (v1_mps - v0_mps) / self.duration_s;
                let dist = v0_mps * tau_s + 0.5 * a * tau_s * tau_s;
                let v = v0_mps + a * tau_s;
                PersonMotion {
                    pose: Pose2::new(p.x_m + dist * c, p.y_m + dist * s, p.theta_rad),
                    velocity_mps: [v * c, v * s],
                    w_radps: 0.0,
                    speed_mps: v,
                }
            }
            Shape::Arc { speed_mps, w_radps } => {
                let theta = p.theta_rad + w_radps * tau_s;
                let r = speed_mps / w_radps;
                PersonMotion {
                    pose: Pose2::new(
                        p.x_m + r * (theta.sin() - s),
                        p.y_m - r * (theta.cos() - c),
                        wrap_angle(theta),
                    ),
                    velocity_mps: [speed_mps * theta.cos(), speed_mps * theta.sin()],
                    w_radps,
                    speed_mps,
                }
            }
            Shape::Spin { w_radps } => PersonMotion {
                pose: Pose2::new(p.x_m, p.y_m, wrap_angle(p.theta_rad + w_radps * tau_s)),
                velocity_mps: [0.0, 0.0],
                w_radps,
                speed_mps: 0.0,
            },
        }
    }
}

/// A compiled route: segments back to back from t = 0, then standing still at the end.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Route {
    start: Pose2,
    segments: Vec<Segment>,
}

fn positive(leg: usize, field: &str, value: f64, what: &str) -> Result<f64, RouteError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(RouteError {
            leg,
            field: field.to_string(),
            message: format!("{what} must be a positive number, got {value}"),
            help: format!("give {field} a value greater than 0"),
        })
    }
}

impl Route {
    /// Compiles `legs` starting from `start`. Every leg must take time and go somewhere.
    pub fn compile(start: Pose2, legs: &[Leg]) -> Result<Route, RouteError> {
        let mut segments = Vec::with_capacity(legs.len());
        let mut pose = start;
        let mut speed_mps = 0.0_f64;
        let mut t = 0.0;
        for (i, leg) in legs.iter().enumerate() {
            let kind = leg.kind();
            let speed_or_current = |given: Option<f64>| -> Result<f64, RouteError> {
                match given {
                    Some(v) => positive(i, &format!("{kind}.speed_mps"), v, "the walking speed"),
                    None if speed_mps > 0.0 => Ok(speed_mps),
                    None => Err(RouteError {
                        leg: i,
                        field: format!("{kind}.speed_mps"),
                        message:
                            "no walking speed: the person is standing at the start of this leg"
                                .into(),
                        help: "add speed_mps, for example speed_mps = 1.0".into(),
                    }),
                }
            };
            let (duration_s, shape, next_speed) = match *leg {
                Leg::WalkTo {
                    to,
                    speed_mps: given,
                } => {
                    let v = speed_or_current(given)?;
                    let (dx, dy) = (to[0] - pose.x_m, to[1] - pose.y_m);
                    let dist = dx.hypot(dy);
                    if !(dist.is_finite() && dist > 1e-6) {
                        return Err(RouteError {
                            leg: i,
                            field: "walk_to.to".into(),
                            message: format!(
                                "walk_to goes nowhere: the person is already at ({:.3}, {:.3})",
                                pose.x_m, pose.y_m
                            ),
                            help: "give a point away from where the previous leg ends, or use stop"
                                .into(),
                        });
                    }
                    pose.theta_rad = dy.atan2(dx);
                    (
                        dist / v,
                        Shape::Line {
                            v0_mps: v,
                            v1_mps: v,
                        },
                        v,
                    )
                }
                Leg::Arc {
                    radius_m,
                    angle_rad,
                    speed_mps: given,
                } => {
                    let r = positive(i, "arc.radius_m", radius_m, "the arc radius")?;
                    if !(angle_rad.is_finite() && angle_rad.abs() > 1e-9) {
                        return Err(RouteError {
                            leg: i,
                            field: "arc.angle_rad".into(),
                            message: format!("an arc must turn: angle_rad is {angle_rad}"),
                            help: "give a non-zero angle; positive turns left".into(),
                        });
                    }
                    let v = speed_or_current(given)?;
                    let duration = r * angle_rad.abs() / v;
                    (
                        duration,
                        Shape::Arc {
                            speed_mps: v,
                            w_radps: angle_rad / duration,
                        },
                        v,
                    )
                }
                Leg::Stop { duration_s } => {
                    let d = positive(i, "stop.duration_s", duration_s, "the stop's duration")?;
                    (d, Shape::Spin { w_radps: 0.0 }, 0.0)
                }
                Leg::Turn {
                    angle_rad,
                    duration_s,
                } => {
                    let d = positive(i, "turn.duration_s", duration_s, "the turn's duration")?;
                    if !(angle_rad.is_finite() && angle_rad.abs() > 1e-9) {
                        return Err(RouteError {
                            leg: i,
                            field: "turn.angle_rad".into(),
                            message: format!("a turn must turn: angle_rad is {angle_rad}"),
                            help: "give a non-zero angle (positive turns left), or use stop".into(),
                        });
                    }
                    (
                        d,
                        Shape::Spin {
                            w_radps: angle_rad / d,
                        },
                        0.0,
                    )
                }
                Leg::StepBack {
                    distance_m,
                    speed_mps: v,
                } => {
                    let dist = positive(i, "step_back.distance_m", distance_m, "the distance")?;
                    let v = positive(i, "step_back.speed_mps", v, "the backward speed")?;
                    (
                        dist / v,
                        Shape::Line {
                            v0_mps: -v,
                            v1_mps: -v,
                        },
                        0.0,
                    )
                }
                Leg::SpeedChange { to_mps, over_s } => {
                    let d = positive(i, "speed_change.over_s", over_s, "the ramp's duration")?;
                    if !(to_mps.is_finite() && to_mps >= 0.0) {
                        return Err(RouteError {
                            leg: i,
                            field: "speed_change.to_mps".into(),
                            message: format!("the new speed must be 0 or more, got {to_mps}"),
                            help: "use step_back to walk backwards".into(),
                        });
                    }
                    if to_mps == 0.0 && speed_mps == 0.0 {
                        return Err(RouteError {
                            leg: i,
                            field: "speed_change.to_mps".into(),
                            message: "speed_change goes nowhere: from standing to standing".into(),
                            help: "give to_mps > 0, or use stop".into(),
                        });
                    }
                    (
                        d,
                        Shape::Line {
                            v0_mps: speed_mps,
                            v1_mps: to_mps,
                        },
                        to_mps,
                    )
                }
            };
            let mut seg = Segment {
                leg: i,
                start_s: t,
                duration_s,
                start: pose,
                end: pose,
                shape,
            };
            seg.end = seg.sample(duration_s).pose;
            if let Leg::WalkTo { to, .. } = *leg {
                // Land exactly on the written point, not on its floating-point reconstruction.
                seg.end.x_m = to[0];
                seg.end.y_m = to[1];
            }
            pose = seg.end;
            speed_mps = next_speed;
            t += duration_s;
            segments.push(seg);
        }
        Ok(Route { start, segments })
    }

    /// The compiled segments, in time order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// When the last leg ends, seconds.
    pub fn end_s(&self) -> f64 {
        self.segments.last().map_or(0.0, Segment::end_s)
    }

    /// Pose and velocity at time `t_s`; standing still before 0 and after the end.
    pub fn sample(&self, t_s: f64) -> PersonMotion {
        let still = |pose| PersonMotion {
            pose,
            ..PersonMotion::default()
        };
        if t_s <= 0.0 {
            // A first walk_to faces its point at once, so t = 0 already has that heading.
            return still(self.segments.first().map_or(self.start, |s| s.start));
        }
        // Segments are sorted by start time; the first that ends after t holds it.
        let idx = self.segments.partition_point(|s| s.end_s() <= t_s);
        match self.segments.get(idx) {
            Some(seg) => seg.sample(t_s - seg.start_s),
            None => still(self.segments.last().map_or(self.start, |s| s.end)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn route(legs: Vec<Leg>) -> Route {
        Route::compile(Pose2::new(0.0, 0.0, 0.0), &legs).unwrap()
    }

    #[test]
    fn arc_ends_on_the_circle() {
        let r = route(vec![Leg::Arc {
            radius_m: 2.0,
            angle_rad: PI / 2.0,
            speed_mps: Some(1.0),
        }]);
        let end = r.sample(r.end_s() + 1.0).pose;
        assert!((end.x_m - 2.0).abs() < 1e-9 && (end.y_m - 2.0).abs() < 1e-9);
        assert!((end.theta_rad - PI / 2.0).abs() < 1e-9);
        assert!((r.end_s() - PI).abs() < 1e-9);
    }

    #[test]
    fn speed_change_covers_the_trapezoid() {
        let r = route(vec![
            Leg::WalkTo {
                to: [1.0, 0.0],
                speed_mps: Some(1.0),
            },
            Leg::SpeedChange {
                to_mps: 0.5,
                over_s: 2.0,
            },
        ]);
        let end = r.sample(10.0).pose;
        assert!((end.x_m - (1.0 + 1.5)).abs() < 1e-9);
        assert_eq!(r.sample(10.0).speed_mps, 0.0);
    }

    #[test]
    fn legs_that_go_nowhere_are_rejected() {
        let err = Route::compile(
            Pose2::default(),
            &[Leg::WalkTo {
                to: [0.0, 0.0],
                speed_mps: Some(1.0),
            }],
        )
        .unwrap_err();
        assert_eq!((err.leg, err.field.as_str()), (0, "walk_to.to"));
        let err = Route::compile(
            Pose2::default(),
            &[Leg::WalkTo {
                to: [1.0, 0.0],
                speed_mps: None,
            }],
        )
        .unwrap_err();
        assert_eq!(err.field, "walk_to.speed_mps");
    }
}
