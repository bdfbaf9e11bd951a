//! Checks a parsed world: the `Checker` that collects problems with their spans, and the
//! order in which the tables are checked. Each table's checks live beside its type.

use super::error::{Problem, SpannedDoc};
use super::people::People;
use super::trajectory::FileSource;
use super::{
    WorldSpec, arena, controller, crowd, formations, lesson, limits, people, robot, run, sensing,
};

/// Collects problems with their spans.
pub(super) struct Checker<'a, 'i> {
    doc: &'a SpannedDoc<'i>,
    problems: Vec<Problem>,
}

impl Checker<'_, '_> {
    /// How many problems have been found so far.
    pub(super) fn problem_count(&self) -> usize {
        self.problems.len()
    }

    pub(super) fn fail(&mut self, path: &str, message: impl Into<String>, help: impl Into<String>) {
        let span = self.doc.span_of(path);
        self.problems
            .push(self.doc.problem(path, span, message, Some(help.into())));
    }

    pub(super) fn finite(&mut self, path: &str, value: f64) -> bool {
        if value.is_finite() {
            return true;
        }
        self.fail(
            path,
            format!("{value} is not a finite number"),
            "give a finite number",
        );
        false
    }

    pub(super) fn positive(&mut self, path: &str, value: f64, what: &str) {
        if self.finite(path, value) && value <= 0.0 {
            self.fail(
                path,
                format!("{what} must be greater than 0, got {value}"),
                "give a positive value",
            );
        }
    }

    pub(super) fn non_negative(&mut self, path: &str, value: f64, what: &str) {
        if self.finite(path, value) && value < 0.0 {
            self.fail(
                path,
                format!("{what} must be 0 or more, got {value}"),
                "give 0 (off) or a positive value",
            );
        }
    }

    /// A finite value no larger than `max`; `why` says where the bound comes from.
    pub(super) fn at_most(&mut self, path: &str, value: f64, max: f64, what: &str, why: &str) {
        if value.is_finite() && value > max {
            self.fail(
                path,
                format!("{what} must be at most {max}, got {}", show(value)),
                format!("at most {max}: {why}"),
            );
        }
    }

    /// A count no larger than `max`; `why` says where the bound comes from.
    pub(super) fn count_at_most(
        &mut self,
        path: &str,
        value: u64,
        max: u64,
        what: &str,
        why: &str,
    ) {
        if value > max {
            self.fail(
                path,
                format!("{what} must be at most {max}, got {value}"),
                format!("at most {max}: {why}"),
            );
        }
    }

    /// A finite coordinate within the world's extent.
    pub(super) fn coordinate(&mut self, path: &str, v: f64) {
        if self.finite(path, v) && v.abs() > limits::EXTENT_M {
            self.fail(
                path,
                format!("{} m is outside the world's extent", show(v)),
                format!(
                    "coordinates lie within +-{} m (10 km): {}",
                    limits::EXTENT_M,
                    limits::EXTENT_WHY
                ),
            );
        }
    }

    /// A length (a size, a distance) that is finite and no longer than the world is wide.
    pub(super) fn length_at_most_extent(&mut self, path: &str, v: f64, what: &str) {
        let max = 2.0 * limits::EXTENT_M;
        self.at_most(path, v, max, what, "the world is 20 km across");
    }

    pub(super) fn point(&mut self, path: &str, p: [f64; 2]) {
        for (i, v) in p.iter().enumerate() {
            self.coordinate(&format!("{path}[{i}]"), *v);
        }
    }

    pub(super) fn pose(&mut self, path: &str, p: &crate::math::Pose2) {
        self.coordinate(&format!("{path}.x_m"), p.x_m);
        self.coordinate(&format!("{path}.y_m"), p.y_m);
        self.finite(&format!("{path}.theta_rad"), p.theta_rad);
    }
}

/// The problems `check` finds with a checker on `doc`, in the order of their place in it.
pub(super) fn problems_of(
    doc: &SpannedDoc<'_>,
    check: impl FnOnce(&mut Checker<'_, '_>),
) -> Vec<Problem> {
    let mut c = Checker {
        doc,
        problems: Vec::new(),
    };
    check(&mut c);
    c.problems.sort_by_key(|p| p.span.start);
    c.problems
}

/// Checks every table of `spec` (trajectory files read from `files`); returns the people
/// (whole-file replays expanded) with their routes and tracks, and every problem, in the order
/// of their place in the file.
pub(super) fn validate(
    spec: &WorldSpec,
    doc: &SpannedDoc<'_>,
    files: &FileSource,
) -> (People, Vec<Problem>) {
    let mut c = Checker {
        doc,
        problems: Vec::new(),
    };
    run::check(&mut c, &spec.run);
    arena::check(&mut c, &spec.arena);
    let people = people::check(&mut c, &spec.people, files);
    let target = people.target;
    let starts: Vec<([f64; 2], f64)> = people
        .specs
        .iter()
        .zip(&people.routes)
        .map(|(p, r)| (r.sample(0.0).pose.position(), p.radius_m))
        .collect();
    crowd::check(&mut c, spec, starts);
    formations::check(&mut c, spec, &people.specs);
    sensing::check(&mut c, &spec.sensing, spec.run.dt_s);
    robot::check_robot(&mut c, &spec.robot);

    // Controllers, whose open-loop targets must be within the wheels' top speed.
    let r = &spec.robot;
    let top_speed_mps = r.max_wheel_speed_radps * r.wheel_radius_m;
    controller::check(
        &mut c,
        "controller",
        &spec.controller,
        top_speed_mps,
        target.is_some(),
    );
    robot::check_robots(&mut c, spec, top_speed_mps, target.is_some());
    if let Some(l) = &spec.lesson {
        lesson::check(&mut c, spec, l);
        // Each change is tried on the file's text as a sweep would; only a world that is
        // valid itself can be changed, and one given without its text (a checkpoint's)
        // was checked when it was read.
        let text = doc.source();
        if c.problem_count() == 0 && !text.is_empty() {
            lesson::check_variants(&mut c, text, l);
        }
    }

    // A stable sort: problems at one place keep the order in which they were found.
    c.problems.sort_by_key(|p| p.span.start);
    (people, c.problems)
}

/// Whether `id` can name a trace column or file: letters, digits and `_`, not empty.
pub(super) fn usable_id(id: &str) -> bool {
    !id.is_empty() && id.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// A number as a person reads it: in scientific notation when huge (`1e308`, not 309 digits).
pub(super) fn show(v: f64) -> String {
    if v.abs() >= 1e9 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}
