//! Checks a parsed world: the `Checker` that collects problems with their spans, and the
//! order in which the tables are checked. Each table's checks live beside its type.

use super::error::{Problem, SpannedDoc};
use super::route::Route;
use super::{WorldSpec, arena, controller, crowd, people, robot, run, sensing};

/// Collects problems with their spans.
pub(super) struct Checker<'a, 'i> {
    doc: &'a SpannedDoc<'i>,
    problems: Vec<Problem>,
}

impl Checker<'_, '_> {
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

    pub(super) fn point(&mut self, path: &str, p: [f64; 2]) {
        for (i, v) in p.iter().enumerate() {
            self.finite(&format!("{path}[{i}]"), *v);
        }
    }

    pub(super) fn pose(&mut self, path: &str, p: &crate::math::Pose2) {
        self.finite(&format!("{path}.x_m"), p.x_m);
        self.finite(&format!("{path}.y_m"), p.y_m);
        self.finite(&format!("{path}.theta_rad"), p.theta_rad);
    }
}

/// Checks every table of `spec`; returns each person's compiled route and every problem, in
/// the order of their place in the file.
pub(super) fn validate(spec: &WorldSpec, doc: &SpannedDoc<'_>) -> (Vec<Route>, Vec<Problem>) {
    let mut c = Checker {
        doc,
        problems: Vec::new(),
    };
    run::check(&mut c, &spec.run);
    arena::check(&mut c, &spec.arena);
    let (routes, target) = people::check(&mut c, &spec.people);
    crowd::check(&mut c, &spec.crowd);
    sensing::check(&mut c, &spec.sensing);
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

    // A stable sort: problems at one place keep the order in which they were found.
    c.problems.sort_by_key(|p| p.span.start);
    (routes, c.problems)
}

/// Whether `id` can name a trace column or file: letters, digits and `_`, not empty.
pub(super) fn usable_id(id: &str) -> bool {
    !id.is_empty() && id.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}
