//! `[[people]]`: the target person and bystanders, and the legs of their routes (compiled
//! into timed motion by `route.rs`).

use super::limits::{BODY_WHY, DURATION_WHY, MAX_BODY_RADIUS_M, MAX_DURATION_S};
use super::route::Route;
use super::validate::{Checker, usable_id};
use crate::math::Pose2;
use serde::{Deserialize, Serialize};

/// One person in the world.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PersonSpec {
    /// A unique id; used for trace column names, so letters, digits and `_` only.
    pub id: String,
    /// Whether the robot follows this person.
    #[serde(default)]
    pub role: Role,
    /// Pose at t = 0.
    pub start: Pose2,
    /// Body radius, metres.
    #[serde(default = "default_person_radius_m")]
    pub radius_m: f64,
    /// How the person moves.
    #[serde(default)]
    pub motion: MotionKind,
    /// The scripted route with `motion = "script"`; with `motion = "crowd"`, the `walk_to`
    /// points (and `stop` pauses) the person heads for through the crowd.
    #[serde(default)]
    pub route: Vec<Leg>,
    /// Preferred walking speed of a crowd person, m/s (default: the crowd's).
    #[serde(default)]
    pub desired_speed_mps: Option<f64>,
}

/// Also the default body radius of crowd walkers.
pub(super) fn default_person_radius_m() -> f64 {
    0.25
}

/// A person's role.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The person the robot follows; at most one per world.
    Target,
    /// Anyone else.
    #[default]
    Bystander,
}

/// How a person moves.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// Follows `route` exactly, then stands still.
    #[default]
    Script,
    /// Driven from the keyboard in the interactive viewer; stands still in headless runs.
    Keyboard,
    /// Moved by the social force model towards its route's `walk_to` points.
    Crowd,
}

/// One leg of a scripted route. Exactly one kind per table, for example
/// `{ walk_to = { to = [10, 3], speed_mps = 1.2 } }`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Leg {
    /// Face a point and walk to it in a straight line.
    WalkTo {
        /// Goal `[x, y]`, metres.
        to: [f64; 2],
        /// Walking speed; defaults to the speed the previous leg ended with.
        #[serde(default)]
        speed_mps: Option<f64>,
    },
    /// Walk along a circular arc, turning by `angle_rad` (positive = left).
    Arc {
        /// Arc radius, metres.
        radius_m: f64,
        /// Heading change over the arc, radians; positive turns left.
        angle_rad: f64,
        /// Walking speed; defaults to the speed the previous leg ended with.
        #[serde(default)]
        speed_mps: Option<f64>,
    },
    /// Stand still.
    Stop {
        /// How long, seconds.
        duration_s: f64,
    },
    /// Turn in place at a constant rate.
    Turn {
        /// Heading change, radians; positive turns left.
        angle_rad: f64,
        /// How long the turn takes, seconds.
        duration_s: f64,
    },
    /// Step backwards along the current heading, facing the same way.
    StepBack {
        /// Distance, metres.
        distance_m: f64,
        /// Backward speed (positive), metres per second.
        speed_mps: f64,
    },
    /// Keep walking straight ahead while the speed ramps linearly to a new value.
    SpeedChange {
        /// Speed at the end of the ramp, metres per second.
        to_mps: f64,
        /// Duration of the ramp, seconds.
        over_s: f64,
    },
}

impl Leg {
    /// The leg's kind as written in the file.
    pub fn kind(&self) -> &'static str {
        match self {
            Leg::WalkTo { .. } => "walk_to",
            Leg::Arc { .. } => "arc",
            Leg::Stop { .. } => "stop",
            Leg::Turn { .. } => "turn",
            Leg::StepBack { .. } => "step_back",
            Leg::SpeedChange { .. } => "speed_change",
        }
    }
}

/// Checks `[[people]]` and compiles each person's route; returns the routes, in `people`
/// order, and the index of the target person.
pub(super) fn check(c: &mut Checker, people: &[PersonSpec]) -> (Vec<Route>, Option<usize>) {
    let mut routes = Vec::with_capacity(people.len());
    let mut ids: Vec<(&str, usize)> = Vec::new();
    let mut target: Option<usize> = None;
    for (i, person) in people.iter().enumerate() {
        let p = format!("people[{i}]");
        if !usable_id(&person.id) {
            c.fail(
                &format!("{p}.id"),
                format!("id {:?} is not usable as a column name", person.id),
                "use letters, digits and _ only, for example \"alice\"",
            );
        }
        if let Some((_, first)) = ids.iter().find(|(id, _)| *id == person.id) {
            c.fail(
                &format!("{p}.id"),
                format!("id {:?} is already used by people[{first}]", person.id),
                "give every person a unique id",
            );
        }
        ids.push((&person.id, i));
        if person.role == Role::Target {
            if let Some(first) = target {
                c.fail(
                    &format!("{p}.role"),
                    format!("a second target: people[{first}] is the target already"),
                    "make one person the target and the others \"bystander\"",
                );
            }
            target = Some(i);
        }
        c.pose(&format!("{p}.start"), &person.start);
        c.positive(
            &format!("{p}.radius_m"),
            person.radius_m,
            "the person's radius",
        );
        c.at_most(
            &format!("{p}.radius_m"),
            person.radius_m,
            MAX_BODY_RADIUS_M,
            "the person's radius",
            BODY_WHY,
        );
        for (k, leg) in person.route.iter().enumerate() {
            let at = format!("{p}.route[{k}].{}", leg.kind());
            match *leg {
                Leg::WalkTo { to, .. } => c.point(&format!("{at}.to"), to),
                Leg::Arc { radius_m, .. } => {
                    c.length_at_most_extent(&format!("{at}.radius_m"), radius_m, "the arc radius")
                }
                Leg::StepBack { distance_m, .. } => {
                    c.length_at_most_extent(&format!("{at}.distance_m"), distance_m, "the distance")
                }
                Leg::Stop { duration_s } | Leg::Turn { duration_s, .. } => c.at_most(
                    &format!("{at}.duration_s"),
                    duration_s,
                    MAX_DURATION_S,
                    "the duration",
                    DURATION_WHY,
                ),
                Leg::SpeedChange { over_s, .. } => c.at_most(
                    &format!("{at}.over_s"),
                    over_s,
                    MAX_DURATION_S,
                    "the duration",
                    DURATION_WHY,
                ),
            }
        }
        let mut route = Route::compile(person.start, &[]).expect("an empty route compiles");
        match person.motion {
            MotionKind::Script => match Route::compile(person.start, &person.route) {
                Ok(r) => route = r,
                Err(e) => c.fail(
                    &format!("{p}.route[{}].{}", e.leg, e.field),
                    e.message,
                    e.help,
                ),
            },
            MotionKind::Keyboard if !person.route.is_empty() => c.fail(
                &format!("{p}.route"),
                "a keyboard-driven person has no route",
                "remove route, or set motion = \"script\"",
            ),
            MotionKind::Keyboard => {}
            MotionKind::Crowd => {
                for (k, leg) in person.route.iter().enumerate() {
                    if !matches!(leg, Leg::WalkTo { .. } | Leg::Stop { .. }) {
                        c.fail(
                            &format!("{p}.route[{k}].{}", leg.kind()),
                            format!("a crowd person cannot {} on cue", leg.kind()),
                            "crowd routes take walk_to goals and stop pauses only",
                        );
                    }
                }
                if let Some(v) = person.desired_speed_mps {
                    c.positive(&format!("{p}.desired_speed_mps"), v, "the preferred speed");
                }
            }
        }
        routes.push(route);
    }
    (routes, target)
}
