//! World files: the serde schema, its defaults, validation, and errors that point at the text.
//!
//! A world file is TOML in SI units (see README.md for the format). Loading parses with serde
//! (`deny_unknown_fields`), then checks that the values make sense; every problem names the
//! file, line, column and field path, and says what would be valid.

mod error;
pub mod route;
mod schema;
pub mod summary;

pub use error::{Problem, WorldError, line_column, render_report};
pub use route::{PersonMotion, Route, RouteError};
pub use schema::*;

use error::SpannedDoc;
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A validated world together with where it came from.
#[derive(Debug, Clone)]
pub struct World {
    /// The validated description.
    pub spec: WorldSpec,
    /// The file it was read from (or a name for text given directly).
    pub file: PathBuf,
    /// Hex SHA-256 of the source bytes, for provenance in run summaries.
    pub sha256: String,
    /// The compiled route of every person, in `spec.people` order (empty for non-scripted people).
    pub routes: Vec<Route>,
}

impl World {
    /// The world's name: `name` in the file, else the file stem.
    pub fn name(&self) -> String {
        self.spec.name.clone().unwrap_or_else(|| {
            self.file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "world".into())
        })
    }

    /// Index of the target person in `spec.people`, if there is one.
    pub fn target_index(&self) -> Option<usize> {
        self.spec.people.iter().position(|p| p.role == Role::Target)
    }

    /// Reads and validates a world file.
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| WorldError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        World::from_source(path, &text)
    }

    /// Parses and validates world text; `file` names it in errors.
    pub fn from_source(file: impl AsRef<Path>, text: &str) -> Result<World, WorldError> {
        let file = file.as_ref().to_path_buf();
        let doc = SpannedDoc::parse(text);
        let invalid = |problems: Vec<Problem>| WorldError::Invalid {
            file: file.clone(),
            source_text: Arc::from(text),
            problems,
        };
        let spec: WorldSpec = toml::from_str(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let message = e.message().trim().to_string();
            let help = help_for_serde_message(&message);
            invalid(vec![doc.problem(doc.path_at(&span), span, message, help)])
        })?;
        let (routes, problems) = validate(&spec, &doc);
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        let sha256 = Sha256::digest(text.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        Ok(World {
            spec,
            file,
            sha256,
            routes,
        })
    }
}

fn help_for_serde_message(message: &str) -> Option<String> {
    if message.contains("unknown field") || message.contains("unknown variant") {
        Some("check the spelling against the world format in README.md".into())
    } else if message.contains("missing field") {
        Some("add the field; README.md lists what each table needs".into())
    } else if message.contains("invalid type") {
        Some("numbers need no quotes; points are written [x, y]".into())
    } else {
        None
    }
}

/// Collects problems with their spans.
struct Checker<'a, 'i> {
    doc: &'a SpannedDoc<'i>,
    problems: Vec<Problem>,
}

impl Checker<'_, '_> {
    fn fail(&mut self, path: &str, message: impl Into<String>, help: impl Into<String>) {
        let span = self.doc.span_of(path);
        self.problems
            .push(self.doc.problem(path, span, message, Some(help.into())));
    }

    fn finite(&mut self, path: &str, value: f64) -> bool {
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

    fn positive(&mut self, path: &str, value: f64, what: &str) {
        if self.finite(path, value) && value <= 0.0 {
            self.fail(
                path,
                format!("{what} must be greater than 0, got {value}"),
                "give a positive value",
            );
        }
    }

    fn non_negative(&mut self, path: &str, value: f64, what: &str) {
        if self.finite(path, value) && value < 0.0 {
            self.fail(
                path,
                format!("{what} must be 0 or more, got {value}"),
                "give 0 (off) or a positive value",
            );
        }
    }

    fn point(&mut self, path: &str, p: [f64; 2]) {
        for (i, v) in p.iter().enumerate() {
            self.finite(&format!("{path}[{i}]"), *v);
        }
    }

    fn pose(&mut self, path: &str, p: &crate::math::Pose2) {
        self.finite(&format!("{path}.x_m"), p.x_m);
        self.finite(&format!("{path}.y_m"), p.y_m);
        self.finite(&format!("{path}.theta_rad"), p.theta_rad);
    }
}

fn validate(spec: &WorldSpec, doc: &SpannedDoc<'_>) -> (Vec<Route>, Vec<Problem>) {
    let mut c = Checker {
        doc,
        problems: Vec::new(),
    };

    // Run settings.
    let run = &spec.run;
    c.positive("run.dt_s", run.dt_s, "the physics time step");
    if run.dt_s.is_finite() && run.dt_s > 0.05 {
        c.fail(
            "run.dt_s",
            format!("a time step of {} s is too coarse for contacts", run.dt_s),
            "use 0.05 s or less; the default is 1/240 s",
        );
    }
    c.positive("run.control_hz", run.control_hz, "the control rate");
    if run.control_hz > 0.0 && run.dt_s > 0.0 && 1.0 / run.control_hz < run.dt_s * (1.0 - 1e-9) {
        c.fail(
            "run.control_hz",
            format!(
                "the control period 1/{} s is shorter than the physics step {} s",
                run.control_hz, run.dt_s
            ),
            format!("use at most {:.0} Hz, or a smaller dt_s", 1.0 / run.dt_s),
        );
    }
    c.positive("run.duration_s", run.duration_s, "the duration");

    // Arena.
    for (i, w) in spec.arena.walls.iter().enumerate() {
        let p = format!("arena.walls[{i}]");
        c.point(&format!("{p}.from"), w.from);
        c.point(&format!("{p}.to"), w.to);
        if (w.from[0] - w.to[0]).hypot(w.from[1] - w.to[1]) < 1e-6 {
            c.fail(
                &format!("{p}.to"),
                "the wall has no length: from and to are the same point",
                "give two different end points",
            );
        }
        if !(w.thickness_m.is_finite() && w.thickness_m >= 0.0) {
            c.fail(
                &format!("{p}.thickness_m"),
                format!("thickness must be 0 or more, got {}", w.thickness_m),
                "0 gives a thin segment",
            );
        }
    }
    for (i, b) in spec.arena.boxes.iter().enumerate() {
        let p = format!("arena.boxes[{i}]");
        c.point(&format!("{p}.center"), b.center);
        for (k, h) in b.half_extents_m.iter().enumerate() {
            c.positive(&format!("{p}.half_extents_m[{k}]"), *h, "a half extent");
        }
        c.finite(&format!("{p}.angle_rad"), b.angle_rad);
    }
    for (i, o) in spec.arena.obstacles.iter().enumerate() {
        let p = format!("arena.obstacles[{i}]");
        c.point(&format!("{p}.center"), o.center);
        c.positive(&format!("{p}.radius_m"), o.radius_m, "the obstacle radius");
    }

    // People.
    let mut routes = Vec::with_capacity(spec.people.len());
    let mut ids: Vec<(&str, usize)> = Vec::new();
    let mut target: Option<usize> = None;
    for (i, person) in spec.people.iter().enumerate() {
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

    validate_crowd(&mut c, spec);

    // Sensing.
    let t = &spec.sensing.tracker;
    if let Some(rate) = t.rate_hz {
        c.positive("sensing.tracker.rate_hz", rate, "the tracker rate");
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
    let l = &spec.sensing.lidar;
    if let Some(rate) = l.rate_hz {
        c.positive("sensing.lidar.rate_hz", rate, "the scan rate");
    }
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

    // Robot.
    let r = &spec.robot;
    c.pose("robot.start", &r.start);
    c.positive("robot.mass_kg", r.mass_kg, "the mass");
    c.positive(
        "robot.inertia_kgm2",
        r.inertia_kgm2,
        "the moment of inertia",
    );
    match r.footprint {
        Footprint::Disc { radius_m } => {
            c.positive("robot.footprint.disc.radius_m", radius_m, "the radius")
        }
        Footprint::Box {
            half_length_m,
            half_width_m,
        } => {
            c.positive(
                "robot.footprint.box.half_length_m",
                half_length_m,
                "a half length",
            );
            c.positive(
                "robot.footprint.box.half_width_m",
                half_width_m,
                "a half width",
            );
        }
    }
    c.positive("robot.wheel_radius_m", r.wheel_radius_m, "the wheel radius");
    c.positive("robot.track_width_m", r.track_width_m, "the track width");
    c.positive(
        "robot.centroid_offset_m",
        r.centroid_offset_m,
        "the centroid offset d (the law divides by it)",
    );
    if r.centroid_offset_m.is_finite()
        && r.centroid_offset_m > 0.0
        && r.centroid_offset_m >= r.footprint.bounding_radius_m()
    {
        c.fail(
            "robot.centroid_offset_m",
            format!(
                "d = {} m puts the centroid outside the footprint",
                r.centroid_offset_m
            ),
            "d is a few centimetres (Table I: 0.04)",
        );
    }
    c.positive(
        "robot.max_wheel_torque_nm",
        r.max_wheel_torque_nm,
        "the torque limit",
    );
    c.positive(
        "robot.max_wheel_speed_radps",
        r.max_wheel_speed_radps,
        "the wheel-speed limit",
    );
    c.positive(
        "robot.lateral_friction_limit_n",
        r.lateral_friction_limit_n,
        "the lateral friction limit",
    );
    for (name, v) in [
        ("psi1", r.model.psi1),
        ("psi2", r.model.psi2),
        ("psi3", r.model.psi3),
        ("psi4", r.model.psi4),
    ] {
        c.positive(&format!("robot.model.{name}"), v, "a model parameter");
    }

    // Controllers.
    let top_speed_mps = r.max_wheel_speed_radps * r.wheel_radius_m;
    validate_controller(
        &mut c,
        "controller",
        &spec.controller,
        top_speed_mps,
        target.is_some(),
    );
    validate_robots(&mut c, spec, top_speed_mps, target.is_some());

    c.problems.sort_by_key(|p| p.span.start);
    (routes, c.problems)
}

/// Whether `id` can name a trace column or file: letters, digits and `_`, not empty.
fn usable_id(id: &str) -> bool {
    !id.is_empty() && id.chars().all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// Checks `[[robots]]`: ids, start poses, and each robot's controller.
fn validate_robots(c: &mut Checker, spec: &WorldSpec, top_speed_mps: f64, has_target: bool) {
    let footprint_m = spec.robot.footprint.bounding_radius_m();
    for (i, extra) in spec.robots.iter().enumerate() {
        let p = format!("robots[{i}]");
        if !usable_id(&extra.id) {
            c.fail(
                &format!("{p}.id"),
                format!("id {:?} is not usable in a file name", extra.id),
                "use letters, digits and _ only, for example \"robot_2\"",
            );
        }
        if let Some(first) = (0..=i).find(|&k| spec.robot_id(k) == extra.id) {
            let other = match first {
                0 => "[robot]".to_string(),
                k => format!("robots[{}]", k - 1),
            };
            c.fail(
                &format!("{p}.id"),
                format!("id {:?} is already used by {other}", extra.id),
                "give every robot a unique id (\"robot\" is [robot]'s)",
            );
        }
        c.pose(&format!("{p}.start"), &extra.start);
        // Two solid robots that start overlapping would be thrown apart by the contact solver.
        let here = extra.start.position();
        for k in 0..=i {
            if extra.ghost || spec.robot_is_ghost(k) {
                continue;
            }
            let there = spec.robot_start(k).position();
            let gap_m = (here[0] - there[0]).hypot(here[1] - there[1]) - 2.0 * footprint_m;
            if gap_m < 0.0 {
                c.fail(
                    &format!("{p}.start"),
                    format!(
                        "it starts overlapping robot {:?} ({:.2} m too close for two footprints)",
                        spec.robot_id(k),
                        -gap_m
                    ),
                    "move it, or set ghost = true so that robots pass through each other",
                );
            }
        }
        validate_controller(
            c,
            &format!("{p}.controller"),
            &extra.controller,
            top_speed_mps,
            has_target,
        );
    }
}

/// Checks one controller section; `at` is its field path (`controller`, `robots[1].controller`).
fn validate_controller(
    c: &mut Checker,
    at: &str,
    ctrl: &ControllerSpec,
    top_speed_mps: f64,
    has_target: bool,
) {
    match ctrl.kind {
        ControllerKind::OpenLoop => match &ctrl.open_loop {
            None => c.fail(
                at,
                "kind = \"open_loop\" needs its targets",
                "add [controller.open_loop] with v_mps and w_radps, or a schedule",
            ),
            Some(ol) => {
                let constant = ol.v_mps.is_some() || ol.w_radps.is_some();
                if constant && !ol.schedule.is_empty() {
                    c.fail(
                        &format!("{at}.open_loop.schedule"),
                        "both constant targets and a schedule are given",
                        "keep either v_mps/w_radps or schedule",
                    );
                }
                if !constant && ol.schedule.is_empty() {
                    c.fail(
                        &format!("{at}.open_loop"),
                        "no targets given",
                        "add v_mps and w_radps, or a schedule of { at_s, v_mps, w_radps }",
                    );
                }
                let check_v = |c: &mut Checker, path: &str, v: f64| {
                    // A broken wheel radius or speed limit is reported on its own line.
                    let known = top_speed_mps.is_finite() && top_speed_mps > 0.0;
                    if c.finite(path, v) && known && v.abs() > top_speed_mps {
                        c.fail(
                            path,
                            format!(
                                "{v} m/s is beyond the top speed the wheels allow, {top_speed_mps:.2} m/s"
                            ),
                            "lower it, or raise robot.max_wheel_speed_radps",
                        );
                    }
                };
                if let Some(v) = ol.v_mps {
                    check_v(c, &format!("{at}.open_loop.v_mps"), v);
                }
                if let Some(w) = ol.w_radps {
                    c.finite(&format!("{at}.open_loop.w_radps"), w);
                }
                let mut last = f64::NEG_INFINITY;
                for (i, sp) in ol.schedule.iter().enumerate() {
                    let p = format!("{at}.open_loop.schedule[{i}]");
                    if c.finite(&format!("{p}.at_s"), sp.at_s) && (sp.at_s < 0.0 || sp.at_s <= last)
                    {
                        c.fail(
                            &format!("{p}.at_s"),
                            format!("at_s = {} does not come after the previous entry", sp.at_s),
                            "schedule times start at 0 or later and increase",
                        );
                    }
                    last = sp.at_s;
                    check_v(c, &format!("{p}.v_mps"), sp.v_mps);
                    c.finite(&format!("{p}.w_radps"), sp.w_radps);
                }
            }
        },
        ControllerKind::External => {
            let e = ctrl.external.unwrap_or_default();
            c.positive(
                &format!("{at}.external.desired_distance_m"),
                e.desired_distance_m,
                "desired_distance_m",
            );
        }
        ControllerKind::Pid => {
            let p = ctrl.pid.unwrap_or_default();
            for (name, v) in [
                ("desired_distance_m", p.desired_distance_m),
                ("max_speed_mps", p.max_speed_mps),
                ("max_turn_rate_radps", p.max_turn_rate_radps),
                ("response_time_s", p.response_time_s),
            ] {
                c.positive(&format!("{at}.pid.{name}"), v, name);
            }
            for (name, v) in [
                ("kp_distance", p.kp_distance),
                ("ki_distance", p.ki_distance),
                ("kd_distance", p.kd_distance),
                ("kp_bearing", p.kp_bearing),
                ("ki_bearing", p.ki_bearing),
                ("kd_bearing", p.kd_bearing),
                ("max_reverse_mps", p.max_reverse_mps),
                ("integral_limit", p.integral_limit),
            ] {
                let path = format!("{at}.pid.{name}");
                if c.finite(&path, v) && v < 0.0 {
                    c.fail(
                        &path,
                        format!("{name} must be 0 or more, got {v}"),
                        "gains and limits are not negative",
                    );
                }
            }
        }
        ControllerKind::PotentialField => {
            let p = ctrl.potential_field.unwrap_or_default();
            for (name, v) in [
                ("desired_distance_m", p.desired_distance_m),
                ("attraction_per_s", p.attraction_per_s),
                ("obstacle_range_m", p.obstacle_range_m),
                ("person_range_m", p.person_range_m),
                ("heading_gain_per_s", p.heading_gain_per_s),
                ("max_speed_mps", p.max_speed_mps),
                ("max_turn_rate_radps", p.max_turn_rate_radps),
                ("response_time_s", p.response_time_s),
            ] {
                c.positive(&format!("{at}.potential_field.{name}"), v, name);
            }
            for (name, v) in [
                ("obstacle_gain", p.obstacle_gain),
                ("person_gain", p.person_gain),
            ] {
                let path = format!("{at}.potential_field.{name}");
                if c.finite(&path, v) && v < 0.0 {
                    c.fail(
                        &path,
                        format!("{name} must be 0 or more, got {v}"),
                        "0 switches the term off",
                    );
                }
            }
        }
        ControllerKind::Impedance => {
            if !has_target {
                c.fail(
                    &format!("{at}.kind"),
                    "kind = \"impedance\" follows a person, and no person has role = \"target\"",
                    "give one person role = \"target\"",
                );
            }
            if let Some(imp) = &ctrl.impedance {
                check_impedance(c, at, imp);
            }
        }
        ControllerKind::ImpedancePlus => {
            if !has_target {
                c.fail(
                    &format!("{at}.kind"),
                    "kind = \"impedance_plus\" follows a person, and no person has role = \"target\"",
                    "give one person role = \"target\"",
                );
            }
            if let Some(plus) = &ctrl.impedance_plus {
                check_impedance_plus(c, at, plus);
            }
        }
    }
    if ctrl.kind != ControllerKind::Impedance && ctrl.impedance.is_some() {
        c.fail(
            &format!("{at}.impedance"),
            format!(
                "[controller.impedance] is given but kind = {:?}, which ignores it",
                ctrl.kind.as_str()
            ),
            "remove the table, or set kind = \"impedance\"",
        );
    }
    for (kind, given) in [
        (ControllerKind::Pid, ctrl.pid.is_some()),
        (
            ControllerKind::PotentialField,
            ctrl.potential_field.is_some(),
        ),
        (ControllerKind::ImpedancePlus, ctrl.impedance_plus.is_some()),
        (ControllerKind::External, ctrl.external.is_some()),
    ] {
        if given && ctrl.kind != kind {
            c.fail(
                &format!("{at}.{}", kind.as_str()),
                format!(
                    "[controller.{}] is given but kind = {:?}, which ignores it",
                    kind.as_str(),
                    ctrl.kind.as_str()
                ),
                format!("remove the table, or set kind = \"{}\"", kind.as_str()),
            );
        }
    }
    if ctrl.kind != ControllerKind::OpenLoop && ctrl.open_loop.is_some() {
        c.fail(
            &format!("{at}.open_loop"),
            format!(
                "[controller.open_loop] is given but kind = {:?}, which ignores it",
                ctrl.kind.as_str()
            ),
            "remove the table, or set kind = \"open_loop\"",
        );
    }
}

fn validate_crowd(c: &mut Checker, spec: &WorldSpec) {
    let crowd = &spec.crowd;
    let m = &crowd.model;
    for (name, v) in [
        ("desired_speed_mps", m.desired_speed_mps),
        ("max_speed_factor", m.max_speed_factor),
        ("relaxation_time_s", m.relaxation_time_s),
        ("person_range_m", m.person_range_m),
        ("step_time_s", m.step_time_s),
        ("wall_range_m", m.wall_range_m),
        ("fov_half_angle_rad", m.fov_half_angle_rad),
        ("goal_tolerance_m", m.goal_tolerance_m),
        ("mass_kg", m.mass_kg),
    ] {
        c.positive(&format!("crowd.model.{name}"), v, name);
    }
    for (name, v) in [
        ("desired_speed_sd_mps", m.desired_speed_sd_mps),
        ("person_strength_m2ps2", m.person_strength_m2ps2),
        ("wall_strength_m2ps2", m.wall_strength_m2ps2),
        ("robot_strength_m2ps2", m.robot_strength_m2ps2),
        ("out_of_view_weight", m.out_of_view_weight),
    ] {
        let path = format!("crowd.model.{name}");
        if c.finite(&path, v) && v < 0.0 {
            c.fail(
                &path,
                format!("{name} must be 0 or more, got {v}"),
                "give 0 or a positive value",
            );
        }
    }
    let region = |c: &mut Checker, path: &str, r: &Region| {
        c.point(&format!("{path}.min"), r.min);
        c.point(&format!("{path}.max"), r.max);
        if !(r.min[0] < r.max[0] && r.min[1] < r.max[1]) {
            c.fail(
                &format!("{path}.max"),
                "the region is empty: max must exceed min in x and y",
                "write min = [x_low, y_low], max = [x_high, y_high]",
            );
        }
    };
    let ids = crowd
        .groups
        .iter()
        .enumerate()
        .map(|(i, g)| (format!("crowd.groups[{i}].id"), &g.id))
        .chain(
            crowd
                .flows
                .iter()
                .enumerate()
                .map(|(i, f)| (format!("crowd.flows[{i}].id"), &f.id)),
        );
    let mut seen: Vec<&String> = Vec::new();
    for (path, id) in ids {
        let ok = usable_id(id);
        if !ok {
            c.fail(
                &path,
                format!("id {id:?} is not usable in member ids"),
                "use letters, digits and _",
            );
        }
        if seen.contains(&id) {
            c.fail(
                &path,
                format!("id {id:?} is used by another group or flow"),
                "give each a unique id",
            );
        }
        seen.push(id);
    }
    for (i, g) in crowd.groups.iter().enumerate() {
        let p = format!("crowd.groups[{i}]");
        if g.count == 0 {
            c.fail(
                &format!("{p}.count"),
                "a group of nobody",
                "give count >= 1",
            );
        }
        region(c, &format!("{p}.region"), &g.region);
        if let Some(goal) = &g.goal_region {
            region(c, &format!("{p}.goal_region"), goal);
        }
        c.positive(&format!("{p}.radius_m"), g.radius_m, "the radius");
    }
    for (i, f) in crowd.flows.iter().enumerate() {
        let p = format!("crowd.flows[{i}]");
        region(c, &format!("{p}.from"), &f.from);
        region(c, &format!("{p}.to"), &f.to);
        c.positive(&format!("{p}.rate_per_s"), f.rate_per_s, "the arrival rate");
        if f.max_alive == 0 {
            c.fail(
                &format!("{p}.max_alive"),
                "a flow that may hold nobody",
                "give max_alive >= 1",
            );
        }
        c.positive(&format!("{p}.radius_m"), f.radius_m, "the radius");
    }
}

/// Checks the values of `[controller.impedance]`.
fn check_impedance(c: &mut Checker, at: &str, imp: &ImpedanceSpec) {
    let p = |field: &str| format!("{at}.impedance.{field}");
    // rho_d is both the following distance and the edge of the repulsion zone; at or inside
    // the intimate zone (0.45 m, Hall) the follower would be told to intrude by design.
    if c.finite(&p("rho_d_m"), imp.rho_d_m) && imp.rho_d_m <= INTIMATE_ZONE_M {
        c.fail(
            &p("rho_d_m"),
            format!(
                "rho_d = {} m lies inside the intimate zone (< {INTIMATE_ZONE_M} m)",
                imp.rho_d_m
            ),
            "use more than 0.45 m; Table I uses 1.0 m",
        );
    }
    c.positive(&p("inertia_kg"), imp.inertia_kg, "the impedance inertia i");
    c.positive(
        &p("damping_nspm"),
        imp.damping_nspm,
        "the impedance damping b",
    );
    c.positive(
        &p("stiffness_npm"),
        imp.stiffness_npm,
        "the impedance stiffness k",
    );
    c.non_negative(
        &p("repulsion_gain_n"),
        imp.repulsion_gain_n,
        "the repulsion gain gamma",
    );
    c.positive(
        &p("repulsion_exponent"),
        imp.repulsion_exponent,
        "the repulsion exponent n",
    );
    c.non_negative(
        &p("heading_gain_per_s"),
        imp.heading_gain_per_s,
        "the compensator gain K_w",
    );
    for (i, v) in imp.compensator_threshold_m.iter().enumerate() {
        c.positive(
            &format!("{}[{i}]", p("compensator_threshold_m")),
            *v,
            "a compensator threshold",
        );
    }
    c.positive(
        &p("safe_distance_m"),
        imp.safe_distance_m,
        "the safe distance d_s",
    );
    c.non_negative(
        &p("avoidance_gain_per_s2"),
        imp.avoidance_gain_per_s2,
        "the avoidance gain k0",
    );
    c.non_negative(
        &p("avoidance_angle_decay_per_rad"),
        imp.avoidance_angle_decay_per_rad,
        "the avoidance decay c1",
    );
    c.non_negative(
        &p("avoidance_distance_decay_per_m"),
        imp.avoidance_distance_decay_per_m,
        "the avoidance decay c2",
    );
    c.non_negative(
        &p("person_accel_filter_s"),
        imp.person_accel_filter_s,
        "the filter time constant",
    );
    for (field, value, what) in [
        ("max_speed_mps", imp.max_speed_mps, "a speed limit"),
        (
            "max_turn_rate_radps",
            imp.max_turn_rate_radps,
            "a turn-rate limit",
        ),
        (
            "max_accel_mps2",
            imp.max_accel_mps2,
            "an acceleration limit",
        ),
        (
            "max_angular_accel_radps2",
            imp.max_angular_accel_radps2,
            "an angular acceleration limit",
        ),
    ] {
        if let Some(v) = value {
            c.positive(&p(field), v, what);
        }
    }
}

/// Checks the values of `[controller.impedance_plus]`.
fn check_impedance_plus(c: &mut Checker, at: &str, plus: &ImpedancePlusSpec) {
    let p = |field: &str| format!("{at}.impedance_plus.{field}");
    if c.finite(&p("rho_d_m"), plus.rho_d_m) && plus.rho_d_m <= INTIMATE_ZONE_M {
        c.fail(
            &p("rho_d_m"),
            format!(
                "rho_d = {} m lies inside the intimate zone (< {INTIMATE_ZONE_M} m)",
                plus.rho_d_m
            ),
            "use more than 0.45 m; Table I uses 1.0 m",
        );
    }
    for (field, value) in [
        ("inertia_kg", plus.inertia_kg),
        ("damping_nspm", plus.damping_nspm),
        ("stiffness_npm", plus.stiffness_npm),
        ("repulsion_exponent", plus.repulsion_exponent),
        ("obstacle_range_m", plus.obstacle_range_m),
        ("tracking_gain_per_s", plus.tracking_gain_per_s),
        ("direction_gain_per_s", plus.direction_gain_per_s),
        ("blend_speed_mps", plus.blend_speed_mps),
        ("barrier_rate_per_s", plus.barrier_rate_per_s),
        ("max_speed_mps", plus.max_speed_mps),
        ("max_reverse_mps", plus.max_reverse_mps),
        ("max_turn_rate_radps", plus.max_turn_rate_radps),
        ("max_accel_mps2", plus.max_accel_mps2),
        ("max_angular_accel_radps2", plus.max_angular_accel_radps2),
        ("catch_up_accel_mps2", plus.catch_up_accel_mps2),
        ("max_brake_mps2", plus.max_brake_mps2),
        ("max_lead_m", plus.max_lead_m),
        ("response_time_s", plus.response_time_s),
    ] {
        c.positive(&p(field), value, field);
    }
    for (field, value) in [
        ("repulsion_gain_n", plus.repulsion_gain_n),
        ("obstacle_gain_n", plus.obstacle_gain_n),
        (
            "obstacle_angle_decay_per_rad",
            plus.obstacle_angle_decay_per_rad,
        ),
        ("heading_gain_per_s", plus.heading_gain_per_s),
        ("min_obstacle_gap_m", plus.min_obstacle_gap_m),
    ] {
        c.non_negative(&p(field), value, field);
    }
    // The barrier's bound must lie outside the intimate zone and inside the following
    // distance, or it would either allow intrusion or forbid the follow point itself.
    if c.finite(&p("min_person_distance_m"), plus.min_person_distance_m)
        && (plus.min_person_distance_m < INTIMATE_ZONE_M
            || plus.min_person_distance_m >= plus.rho_d_m)
    {
        c.fail(
            &p("min_person_distance_m"),
            format!(
                "min_person_distance_m = {} m is not between the intimate zone ({INTIMATE_ZONE_M} m) and rho_d ({} m)",
                plus.min_person_distance_m, plus.rho_d_m
            ),
            "use a value in [0.45, rho_d); the default is 0.65 m",
        );
    }
}

use crate::proxemics::INTIMATE_M as INTIMATE_ZONE_M;

/// Every `*.toml` file in a folder, sorted by name.
pub fn world_files(dir: impl AsRef<Path>) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    Ok(files)
}
