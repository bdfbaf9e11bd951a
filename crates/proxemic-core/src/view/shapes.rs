//! The shapes of a frame, layer by layer, in drawing order: walls and boxes, the formations'
//! o-spaces, the target's zones and rings, obstacles (with their safe ranges), traces, people, robots, force arrows,
//! and the discs no label may cover.

use super::{Traces, distinct_desc};
use crate::proxemics;
use crate::sim::Sim;
use crate::world::{Footprint, RobotSpec, Role, WorldSpec};
use proxemic_frame::{Disc, Frame, KeepClear, Layers, Line, Polyline, Rgba, RimMark, palette};
use std::collections::VecDeque;

/// The arena's walls and boxes.
pub(super) fn push_walls(frame: &mut Frame, spec: &WorldSpec) {
    for w in &spec.arena.walls {
        frame.lines.push(Line {
            from_in_world_m: w.from,
            to_in_world_m: w.to,
            // Thin walls get a visible 3 px stroke; thick ones their true thickness.
            width: if w.thickness_m > 0.0 {
                w.thickness_m
            } else {
                3.0
            },
            width_in_m: w.thickness_m > 0.0,
            color: palette::WALL,
            round: w.thickness_m <= 0.0,
        });
    }
    for b in &spec.arena.boxes {
        // A box is a flat-capped stroke along its x axis, as wide as the box.
        let (s, c) = b.angle_rad.sin_cos();
        let [hx, hy] = b.half_extents_m;
        frame.lines.push(Line {
            from_in_world_m: [b.center[0] - hx * c, b.center[1] - hx * s],
            to_in_world_m: [b.center[0] + hx * c, b.center[1] + hx * s],
            width: 2.0 * hy,
            width_in_m: true,
            color: palette::WALL,
            round: false,
        });
    }
}

/// Each formation's o-space (`[[formations]]`): a faint sand disc with a solid ring, under
/// everything but the walls, so that the people standing round it and the robot crossing it
/// stay on top.
pub(super) fn push_o_spaces(frame: &mut Frame, spec: &WorldSpec) {
    for o in spec.o_spaces() {
        frame.discs.push(Disc {
            center_in_world_m: o.center_in_world_m,
            radius_m: o.radius_m,
            fill: palette::SAND.with_alpha(0.2),
            stroke: palette::SAND,
            stroke_px: 1.5,
            dashes: 0,
            mark: None,
        });
    }
}

/// Round the target (when there is one): the social and personal rings, and each robot's
/// threshold rho_d with the intimate zone, as `layers` asks.
pub(super) fn push_target_zones(frame: &mut Frame, sim: &Sim, layers: &Layers) {
    let Some(i) = sim.target_index() else {
        return;
    };
    let spec = &sim.world().spec;
    let c = sim.people()[i].motion.pose.position();
    if layers.proxemic_rings {
        for r in [proxemics::SOCIAL_M, proxemics::PERSONAL_M] {
            frame.discs.push(Disc {
                center_in_world_m: c,
                radius_m: r,
                fill: Rgba::NONE,
                stroke: palette::INDIGO.with_alpha(0.6),
                stroke_px: 1.5,
                dashes: 0,
                mark: None,
            });
        }
    }
    if layers.target_zones {
        // Each robot's own threshold rho_d (once per distinct value), largest first.
        for rho_d_m in
            distinct_desc((0..sim.robot_count()).map(|i| spec.controller_of(i).rho_d_m()))
        {
            frame.discs.push(Disc {
                center_in_world_m: c,
                radius_m: rho_d_m,
                fill: palette::SKY_BLUE.with_alpha(0.25),
                stroke: palette::SKY_BLUE,
                stroke_px: 1.5,
                dashes: 0,
                mark: None,
            });
        }
        frame.discs.push(Disc {
            center_in_world_m: c,
            radius_m: proxemics::INTIMATE_M,
            fill: palette::VERMILLION.with_alpha(0.3),
            stroke: palette::VERMILLION,
            stroke_px: 1.5,
            dashes: 0,
            mark: None,
        });
    }
}

/// The obstacles, each after the dashed safe range d_s of every robot whose controller
/// keeps one (when `safe_range` is asked for).
pub(super) fn push_obstacles(frame: &mut Frame, sim: &Sim, safe_range: bool) {
    let spec = &sim.world().spec;
    let safe_ranges_m =
        distinct_desc((0..sim.robot_count()).filter_map(|i| spec.controller_of(i).safe_range_m()));
    for o in &spec.arena.obstacles {
        if safe_range {
            for d_s_m in &safe_ranges_m {
                frame.discs.push(Disc {
                    center_in_world_m: o.center,
                    radius_m: o.radius_m + d_s_m,
                    fill: Rgba::NONE,
                    stroke: palette::WALL.with_alpha(0.8),
                    stroke_px: 1.5,
                    dashes: 24,
                    mark: None,
                });
            }
        }
        frame.discs.push(Disc {
            center_in_world_m: o.center,
            radius_m: o.radius_m,
            fill: palette::WALL.with_alpha(0.85),
            stroke: palette::WALL,
            stroke_px: 1.0,
            dashes: 0,
            mark: None,
        });
    }
}

/// Every robot's and person's trace, in their colours, cut into segments of `segment_m`.
pub(super) fn push_traces(frame: &mut Frame, sim: &Sim, traces: &Traces, segment_m: f64) {
    let style = TraceStyle {
        now_s: sim.time_s(),
        max_age_s: traces.max_age_s,
        segment_m,
    };
    push_trace(frame, &traces.robot, &style, palette::robot(0));
    for (k, trace) in traces.other_robots.iter().enumerate() {
        push_trace(frame, trace, &style, palette::robot(k + 1));
    }
    for (i, trace) in traces.people.iter().enumerate() {
        let is_target = sim.people().get(i).is_some_and(|p| p.role == Role::Target);
        let color = if is_target {
            palette::BLUE
        } else {
            palette::REDDISH_PURPLE
        };
        push_trace(frame, trace, &style, color);
    }
}

/// Named people, then the crowd's groups and flows (bystanders all), each a disc with its
/// heading mark.
pub(super) fn push_people(frame: &mut Frame, sim: &Sim) {
    for person in sim.people().iter().chain(sim.crowd()) {
        let pose = person.motion.pose;
        let fill = if person.role == Role::Target {
            palette::BLUE
        } else {
            palette::REDDISH_PURPLE
        };
        // The heading mark goes with the disc: one shape per person to draw.
        frame.discs.push(Disc {
            center_in_world_m: pose.position(),
            radius_m: person.radius_m,
            fill,
            stroke: palette::BLACK,
            stroke_px: 1.0,
            dashes: 0,
            mark: Some(RimMark {
                direction_in_world: pose.heading_in_world(),
                width_px: 2.0,
                color: palette::YELLOW,
            }),
        });
    }
}

/// Each robot's interaction force as an arrow, `n_per_m` newtons per metre of arrow.
pub(super) fn push_forces(frame: &mut Frame, sim: &Sim, n_per_m: f64) {
    for i in 0..sim.robot_count() {
        if let Some([fx, fy]) = sim.output_of(i).diagnostics.interaction_force_n {
            let from = sim.robot_state_of(i).pose.position();
            let to = super::force_arrow_tip(from, [fx, fy], n_per_m);
            frame.arrow(from, to, 2.5, 0.15, palette::BLUISH_GREEN);
        }
    }
}

/// Robots, named people and obstacles stay readable: no label covers them (people and
/// obstacles only when their layers are shown).
pub(super) fn push_keep_clear(frame: &mut Frame, sim: &Sim, layers: &Layers) {
    let spec = &sim.world().spec;
    for i in 0..sim.robot_count() {
        frame.keep_clear.push(KeepClear {
            center_in_world_m: sim.robot_state_of(i).pose.position(),
            radius_m: spec.robot.footprint.bounding_radius_m(),
        });
    }
    if layers.people {
        for p in sim.people() {
            frame.keep_clear.push(KeepClear {
                center_in_world_m: p.motion.pose.position(),
                radius_m: p.radius_m,
            });
        }
    }
    if layers.obstacles {
        for o in &spec.arena.obstacles {
            frame.keep_clear.push(KeepClear {
                center_in_world_m: o.center,
                radius_m: o.radius_m,
            });
        }
    }
}

/// How traces are turned into segments.
pub(super) struct TraceStyle {
    now_s: f64,
    max_age_s: f64,
    segment_m: f64,
}

/// A trace as one polyline through samples at least `segment_m` apart (the newest sample
/// always kept), its alpha falling linearly with each point's age.
pub(super) fn push_trace(
    frame: &mut Frame,
    trace: &VecDeque<(f64, [f64; 2])>,
    style: &TraceStyle,
    color: Rgba,
) {
    if trace.len() < 2 {
        return;
    }
    let alpha = |t: f64| {
        let fresh = (1.0 - (style.now_s - t) / style.max_age_s.max(1e-9)).clamp(0.0, 1.0);
        (0.8 * fresh) as f32
    };
    let mut line = Polyline {
        points_in_world_m: Vec::with_capacity(trace.len()),
        alphas: Vec::with_capacity(trace.len()),
        color,
        width_px: 2.0,
    };
    let last = trace.len() - 1;
    let mut kept = [f64::NAN; 2];
    for (i, &(t, p)) in trace.iter().enumerate() {
        let (dx, dy) = (p[0] - kept[0], p[1] - kept[1]);
        let far_enough = dx * dx + dy * dy >= style.segment_m * style.segment_m;
        if i == 0 || i == last || far_enough {
            line.points_in_world_m.push(p);
            line.alphas.push(alpha(t));
            kept = p;
        }
    }
    frame.polylines.push(line);
}

/// Robot `index`: footprint, a heading mark, and the two wheels on the axle (d behind the
/// centroid). A ghost's footprint is translucent.
pub(super) fn push_robot(frame: &mut Frame, sim: &Sim, index: usize) {
    let fill = if sim.world().spec.robot_is_ghost(index) {
        palette::robot(index).with_alpha(0.5)
    } else {
        palette::robot(index)
    };
    push_robot_at(
        frame,
        &sim.world().spec.robot,
        sim.robot_state_of(index).pose,
        fill,
    );
}

/// Draws a robot of the hardware `spec` (its footprint, wheels and heading) at `pose` (its
/// centroid) in `fill`: a robot of the simulation, or one read back from a trace.
pub fn push_robot_at(frame: &mut Frame, spec: &RobotSpec, pose: crate::math::Pose2, fill: Rgba) {
    let [hx, hy] = pose.heading_in_world();
    let (lx, ly) = (-hy, hx);
    let at = |along: f64, left: f64| {
        [
            pose.x_m + along * hx + left * lx,
            pose.y_m + along * hy + left * ly,
        ]
    };
    let front_m = match spec.footprint {
        Footprint::Disc { radius_m } => {
            frame.discs.push(Disc {
                center_in_world_m: pose.position(),
                radius_m,
                fill,
                stroke: palette::BLACK,
                stroke_px: 1.5,
                dashes: 0,
                mark: None,
            });
            radius_m
        }
        Footprint::Box {
            half_length_m,
            half_width_m,
        } => {
            frame.lines.push(Line {
                from_in_world_m: at(-half_length_m, 0.0),
                to_in_world_m: at(half_length_m, 0.0),
                width: 2.0 * half_width_m,
                width_in_m: true,
                color: fill,
                round: false,
            });
            half_length_m
        }
    };
    // Wheels: short thick strokes along the heading, at +-L/2 across the axle.
    let axle = -spec.centroid_offset_m;
    for side in [1.0, -1.0] {
        let across = side * spec.track_width_m / 2.0;
        frame.lines.push(Line {
            from_in_world_m: at(axle - spec.wheel_radius_m, across),
            to_in_world_m: at(axle + spec.wheel_radius_m, across),
            width: 0.08,
            width_in_m: true,
            color: palette::BLACK,
            round: false,
        });
    }
    frame.lines.push(Line {
        from_in_world_m: pose.position(),
        to_in_world_m: at(front_m, 0.0),
        width: 3.0,
        width_in_m: false,
        color: palette::BLACK,
        round: true,
    });
}

/// With a line-of-sight tracker (nothing otherwise): the line of sight from the sensor to the
/// target, solid while the target counts as visible and dashed while hidden; the last-seen
/// pose as a dashed ring; while unseen, the prediction the controller follows as a dashed
/// ring joined to it, and a "lost" label. Each in a colour of its own ([`palette::SIGHT`],
/// [`palette::LAST_SEEN`], [`palette::PREDICTION`]), which the legend names.
pub(super) fn push_perception(frame: &mut Frame, sim: &Sim) {
    let (Some(sight), Some(t)) = (sim.sight(), sim.target_index()) else {
        return;
    };
    let target = &sim.people()[t];
    let from = sim.sight_origin_in_world_m();
    let to = target.motion.pose.position();
    let segment = |a: [f64; 2], b: [f64; 2]| Line {
        from_in_world_m: a,
        to_in_world_m: b,
        width: 2.0,
        width_in_m: false,
        color: palette::SIGHT,
        round: true,
    };
    if sight.target_in_sight {
        frame.lines.push(segment(from, to));
    } else {
        // Dashes of SIGHT_DASH_M with gaps as long: a colour of its own is the line, the
        // dashes say it is blocked.
        let length = (to[0] - from[0]).hypot(to[1] - from[1]);
        let dashes = (length / (2.0 * SIGHT_DASH_M)).ceil().max(1.0) as usize;
        let at = |f: f64| {
            [
                from[0] + f * (to[0] - from[0]),
                from[1] + f * (to[1] - from[1]),
            ]
        };
        for i in 0..dashes {
            let f0 = i as f64 / dashes as f64;
            let f1 = f0 + 0.5 / dashes as f64;
            frame.lines.push(segment(at(f0), at(f1)));
        }
    }
    let ring = |center: [f64; 2], color: Rgba| Disc {
        center_in_world_m: center,
        radius_m: target.radius_m,
        fill: Rgba::NONE,
        stroke: color,
        stroke_px: 2.0,
        dashes: 12,
        mark: None,
    };
    let Some((_, seen)) = sight.last_seen else {
        return;
    };
    frame.discs.push(ring(seen.position(), palette::LAST_SEEN));
    if !sight.visible
        && let Some(predicted) = sim.observe().target
    {
        let p = predicted.pose.position();
        frame.discs.push(ring(p, palette::PREDICTION));
        frame.lines.push(Line {
            from_in_world_m: seen.position(),
            to_in_world_m: p,
            width: 1.5,
            width_in_m: false,
            color: palette::PREDICTION,
            round: true,
        });
        frame.labels.push(proxemic_frame::Label {
            text: format!("lost {:.1} s", predicted.age_s),
            color: palette::PREDICTION,
            anchors_in_world_m: vec![p],
            clearance_m: target.radius_m,
        });
    }
}

/// The length of a dash (and of a gap) of a blocked line of sight, m.
const SIGHT_DASH_M: f64 = 0.15;
