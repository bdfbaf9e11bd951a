//! `[controller]` (and each `[[robots]]` entry's `controller`): the checks of which controller
//! drives a robot and of each controller's parameter table. The types (`ControllerSpec`, the
//! kinds, the parameter tables) live in `crate::control`, beside the controllers that are
//! built from them; their checks live here, because `control` knows nothing of world files,
//! field paths or spans.

use super::validate::Checker;
use crate::proxemics::INTIMATE_M as INTIMATE_ZONE_M;

// The controller section and its parameter tables, re-exported so that the whole schema reads
// as `world::*`.
pub use crate::control::{
    ControllerKind, ControllerSpec, ExternalSpec, ImpedancePlusSpec, ImpedanceSpec, OpenLoopSpec,
    PidSpec, PotentialFieldSpec, Setpoint,
};

/// Checks one controller section; `at` is its field path (`controller`, `robots[1].controller`).
pub(super) fn check(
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
            check_alpha_d(
                c,
                &format!("{at}.potential_field.alpha_d_rad"),
                p.alpha_d_rad,
            );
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
                ("face_person_below_mps", p.face_person_below_mps),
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

/// Checks a desired relative bearing alpha_d: a finite angle in [-pi, pi].
fn check_alpha_d(c: &mut Checker, path: &str, alpha_d_rad: f64) {
    use std::f64::consts::PI;
    if c.finite(path, alpha_d_rad) && alpha_d_rad.abs() > PI {
        c.fail(
            path,
            format!("alpha_d = {alpha_d_rad} rad lies outside [-pi, pi]"),
            "give the bearing from the person's heading in [-pi, pi]: pi behind, pi/2 on their left, -pi/2 on their right",
        );
    }
}

/// Checks the values of `[controller.impedance]`.
fn check_impedance(c: &mut Checker, at: &str, imp: &ImpedanceSpec) {
    let p = |field: &str| format!("{at}.impedance.{field}");
    check_alpha_d(c, &p("alpha_d_rad"), imp.alpha_d_rad);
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
    check_alpha_d(c, &p("alpha_d_rad"), plus.alpha_d_rad);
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
