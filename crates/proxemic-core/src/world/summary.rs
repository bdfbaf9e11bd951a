//! The one-screen description that `proxemic check` prints.

use super::{Footprint, MotionKind, World};
use std::fmt::Write;

/// A short human-readable summary of a validated world.
pub fn describe(world: &World) -> String {
    let s = &world.spec;
    let mut o = String::new();
    let _ = writeln!(o, "{} ({}): ok", world.name(), world.file.display());
    if !s.description.is_empty() {
        let _ = writeln!(o, "  {}", s.description.trim());
    }
    let steps_per_tick = 1.0 / (s.run.control_hz * s.run.dt_s);
    let _ = writeln!(
        o,
        "  run: {} s, dt {:.6} s ({:.0} Hz), control {} Hz ({:.2} steps per tick{}), seed {}, plant {}",
        s.run.duration_s,
        s.run.dt_s,
        1.0 / s.run.dt_s,
        s.run.control_hz,
        steps_per_tick,
        if (steps_per_tick - steps_per_tick.round()).abs() > 1e-9 {
            ", ticks on the nearest step"
        } else {
            ""
        },
        s.run.seed,
        s.plant.as_str()
    );
    let _ = writeln!(
        o,
        "  arena: {} wall(s), {} box(es), {} circular obstacle(s)",
        s.arena.walls.len(),
        s.arena.boxes.len(),
        s.arena.obstacles.len()
    );
    for (i, (p, route)) in s.people.iter().zip(&world.routes).enumerate() {
        let motion = match p.motion {
            MotionKind::Script if route.segments().is_empty() => "stands still".to_string(),
            MotionKind::Script => format!(
                "{} leg(s), ends at ({:.2}, {:.2}) at t = {:.2} s",
                route.segments().len(),
                route.sample(route.end_s()).pose.x_m,
                route.sample(route.end_s()).pose.y_m,
                route.end_s()
            ),
            MotionKind::Keyboard => "keyboard".into(),
            MotionKind::Crowd => "crowd".into(),
            MotionKind::Replay => match &world.tracks[i] {
                Some(t) => format!(
                    "replays {} ({} samples, to t = {:.2} s)",
                    p.replay
                        .as_ref()
                        .map_or(String::new(), |r| r.file.display().to_string()),
                    t.times_s.len(),
                    t.end_s()
                ),
                None => "replay".into(),
            },
        };
        let start = route.sample(0.0).pose;
        let _ = writeln!(
            o,
            "  person {:<10} {:<9} from ({:.2}, {:.2}, {:.2} rad), r {:.2} m: {motion}",
            p.id,
            format!("{:?}", p.role).to_lowercase(),
            start.x_m,
            start.y_m,
            start.theta_rad,
            p.radius_m
        );
    }
    for (f, space) in s.formations.iter().zip(s.o_spaces()) {
        let _ = writeln!(
            o,
            "  formation {:<7} {}: o-space at ({:.2}, {:.2}), r {:.2} m",
            f.id,
            f.members.join(", "),
            space.center_in_world_m[0],
            space.center_in_world_m[1],
            space.radius_m
        );
    }
    let r = &s.robot;
    let footprint = match r.footprint {
        Footprint::Disc { radius_m } => format!("disc r {radius_m} m"),
        Footprint::Box {
            half_length_m,
            half_width_m,
        } => format!("box {}x{} m", 2.0 * half_length_m, 2.0 * half_width_m),
    };
    let _ = writeln!(
        o,
        "  robot: from ({:.2}, {:.2}, {:.2} rad), {} kg, I {} kg m^2, {footprint}, r {} m, L {} m, d {} m",
        r.start.x_m,
        r.start.y_m,
        r.start.theta_rad,
        r.mass_kg,
        r.inertia_kgm2,
        r.wheel_radius_m,
        r.track_width_m,
        r.centroid_offset_m
    );
    let _ = writeln!(
        o,
        "         motors {} N m, {} rad/s ({:.2} m/s top speed), lateral grip {:.0} N, psi {}/{}/{}/{}",
        r.max_wheel_torque_nm,
        r.max_wheel_speed_radps,
        r.max_wheel_speed_radps * r.wheel_radius_m,
        r.lateral_friction_limit_n,
        r.model.psi1,
        r.model.psi2,
        r.model.psi3,
        r.model.psi4
    );
    let _ = write!(o, "  controller: ");
    describe_controller(&mut o, &s.controller);
    for r in &s.robots {
        let _ = write!(
            o,
            "\n  robot {:?}{}: from ({:.2}, {:.2}, {:.2} rad), controller ",
            r.id,
            if r.ghost { " (ghost)" } else { "" },
            r.start.x_m,
            r.start.y_m,
            r.start.theta_rad
        );
        describe_controller(&mut o, &r.controller);
    }
    let cr = &s.crowd;
    if !cr.groups.is_empty() || !cr.flows.is_empty() {
        let walkers: u32 = cr.groups.iter().map(|g| g.count).sum();
        let _ = write!(
            o,
            "\n  crowd: {} group(s) of {walkers} walker(s), {} flow(s); social force v0 {} m/s",
            cr.groups.len(),
            cr.flows.len(),
            cr.model.desired_speed_mps
        );
    }
    if let Some(lesson) = &s.lesson {
        let _ = write!(
            o,
            "\n  lesson: {:?}: {} caption(s), {} pause(s), {} change(s) to try, {} question(s)",
            lesson.title,
            lesson.captions.len(),
            lesson.pauses.len(),
            lesson.try_this.len(),
            lesson.questions.len()
        );
    }
    let l = &s.sensing.lidar;
    let t = &s.sensing.tracker;
    let _ = write!(
        o,
        "\n  sensing: tracker {}; lidar {}",
        match t.rate_hz {
            Some(hz) => format!(
                "{hz} Hz, {} s late, noise {} m",
                t.latency_s, t.position_noise_m
            ),
            None => "exact".into(),
        },
        if l.enabled {
            format!(
                "{} beams, {} m range{}",
                l.beams,
                l.range_m,
                l.rate_hz.map_or(String::new(), |r| format!(", {r} Hz"))
            )
        } else {
            "off".into()
        }
    );
    o
}

/// One controller's name and main parameters, on the current line.
fn describe_controller(o: &mut String, c: &super::ControllerSpec) {
    let _ = write!(o, "{}", c.kind.as_str());
    match c.kind {
        super::ControllerKind::Impedance => {
            let p = c.impedance.clone().unwrap_or_default();
            let on = |b: bool| if b { "on" } else { "off" };
            let limit = |v: Option<f64>, unit: &str| {
                v.map_or("none".to_string(), |v| format!("{v} {unit}"))
            };
            let _ = write!(
                o,
                ", rho_d {} m, i/b/k {}/{}/{}, repulsion {} (gamma {} N, n {}), compensator {} (K_w {}), \
                 avoidance {} (d_s {} m, k0 {}), limits |v| {}, |w| {}",
                p.rho_d_m,
                p.inertia_kg,
                p.damping_nspm,
                p.stiffness_npm,
                on(p.repulsion),
                p.repulsion_gain_n,
                p.repulsion_exponent,
                on(p.compensator),
                p.heading_gain_per_s,
                on(p.avoidance),
                p.safe_distance_m,
                p.avoidance_gain_per_s2,
                limit(p.max_speed_mps, "m/s"),
                limit(p.max_turn_rate_radps, "rad/s"),
            );
        }
        super::ControllerKind::Pid => {
            let p = c.pid.unwrap_or_default();
            let _ = write!(
                o,
                ", rho_d {} m, max {} m/s, {} rad/s",
                p.desired_distance_m, p.max_speed_mps, p.max_turn_rate_radps
            );
        }
        super::ControllerKind::PotentialField => {
            let p = c.potential_field.unwrap_or_default();
            let _ = write!(
                o,
                ", rho_d {} m, max {} m/s, {} rad/s",
                p.desired_distance_m, p.max_speed_mps, p.max_turn_rate_radps
            );
        }
        super::ControllerKind::ImpedancePlus => {
            let p = c.impedance_plus.unwrap_or_default();
            let _ = write!(
                o,
                ", rho_d {} m, i/b/k {}/{}/{}, gamma {} N, max {} m/s",
                p.rho_d_m,
                p.inertia_kg,
                p.damping_nspm,
                p.stiffness_npm,
                p.repulsion_gain_n,
                p.max_speed_mps
            );
        }
        super::ControllerKind::OpenLoop | super::ControllerKind::External => {}
    }
}
