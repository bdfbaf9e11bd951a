//! `&Sim` -> [`Frame`]: the shapes of one moment of a simulation, in world metres, and the
//! [`Traces`] of recent paths. Nothing here touches the GPU, so frames can be built and checked
//! without one; the renderer (another crate) draws them.

use crate::proxemics;
use crate::sim::Sim;
use crate::sim::people::Person;
use crate::world::{Footprint, RobotSpec, Role};
use proxemic_frame::{
    Disc, Frame, KeepClear, Label, Layers, LegendEntry, Line, Polyline, Rgba, RimMark, Swatch,
    palette,
};
use std::collections::VecDeque;

/// Recent paths of the robot and every person, for fading traces. The caller records once
/// per control tick (or as often as it likes); samples older than `max_age_s` are dropped.
#[derive(Debug, Clone, PartialEq)]
pub struct Traces {
    /// How long a sample stays visible, seconds.
    pub max_age_s: f64,
    /// Samples closer than this to the previous one are skipped, metres (keeps long stops cheap).
    pub min_spacing_m: f64,
    /// `(time_s, position in the world, metres)` of `[robot]`, oldest first.
    pub robot: VecDeque<(f64, [f64; 2])>,
    /// The same for each of the `[[robots]]`, in world-file order.
    pub other_robots: Vec<VecDeque<(f64, [f64; 2])>>,
    /// The same for each person, in world-file order.
    pub people: Vec<VecDeque<(f64, [f64; 2])>>,
}

impl Default for Traces {
    fn default() -> Self {
        Self::new(10.0)
    }
}

impl Traces {
    /// Empty traces that keep `max_age_s` seconds of history.
    pub fn new(max_age_s: f64) -> Self {
        Self {
            max_age_s,
            min_spacing_m: 0.02,
            robot: VecDeque::new(),
            other_robots: Vec::new(),
            people: Vec::new(),
        }
    }

    /// Appends the current positions of `sim` and drops samples that are too old.
    pub fn record(&mut self, sim: &Sim) {
        let now = sim.time_s();
        let robot = sim.robot_state().pose.position();
        push_sample(
            &mut self.robot,
            now,
            robot,
            self.max_age_s,
            self.min_spacing_m,
        );
        self.other_robots
            .resize_with(sim.robot_count() - 1, VecDeque::new);
        for (k, trace) in self.other_robots.iter_mut().enumerate() {
            let p = sim.robot_state_of(k + 1).pose.position();
            push_sample(trace, now, p, self.max_age_s, self.min_spacing_m);
        }
        self.people.resize_with(sim.people().len(), VecDeque::new);
        for (trace, person) in self.people.iter_mut().zip(sim.people()) {
            let p = person.motion.pose.position();
            push_sample(trace, now, p, self.max_age_s, self.min_spacing_m);
        }
    }
}

/// The distinct values of `values`, largest first (so smaller rings are drawn over larger).
fn distinct_desc(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = values.collect();
    v.sort_by(|a, b| b.total_cmp(a));
    v.dedup();
    v
}

/// Traces sample every control tick.
impl crate::runner::Observer for Traces {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), crate::runner::ObserverError> {
        self.record(sim);
        Ok(())
    }
}

fn push_sample(
    trace: &mut VecDeque<(f64, [f64; 2])>,
    now_s: f64,
    pos: [f64; 2],
    max_age_s: f64,
    min_spacing_m: f64,
) {
    let far_enough = trace
        .back()
        .is_none_or(|(_, q)| (q[0] - pos[0]).hypot(q[1] - pos[1]) >= min_spacing_m);
    if far_enough {
        trace.push_back((now_s, pos));
    }
    while trace.front().is_some_and(|(t, _)| now_s - t > max_age_s) {
        trace.pop_front();
    }
}

/// Builds the frame of `sim` now: the layers asked for, with `traces` when given.
pub fn build_frame(sim: &Sim, layers: &Layers, traces: Option<&Traces>) -> Frame {
    let spec = &sim.world().spec;
    let robot = sim.robot_state();
    let mut frame = Frame {
        time_s: layers.time_stamp.then(|| sim.time_s()),
        scale_bar: layers.scale_bar,
        robot_in_world_m: robot.pose.position(),
        background: palette::BACKGROUND,
        bounds_in_world_m: arena_bounds(sim),
        ..Frame::default()
    };

    if layers.walls {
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

    if let (Some(i), true) = (
        sim.target_index(),
        layers.target_zones || layers.proxemic_rings,
    ) {
        let c = sim.people()[i].motion.pose.position();
        if layers.proxemic_rings {
            for r in [proxemics::SOCIAL_M, proxemics::PERSONAL_M] {
                frame.discs.push(Disc {
                    center_in_world_m: c,
                    radius_m: r,
                    fill: Rgba::NONE,
                    stroke: palette::BLUE.with_alpha(0.6),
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

    if layers.obstacles {
        // The safe range d_s of every robot whose controller keeps one.
        let safe_ranges_m = distinct_desc(
            (0..sim.robot_count()).filter_map(|i| spec.controller_of(i).safe_range_m()),
        );
        for o in &spec.arena.obstacles {
            if layers.obstacle_safe_range {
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

    if let (true, Some(traces)) = (layers.traces, traces) {
        let now = sim.time_s();
        let style = TraceStyle {
            now_s: now,
            max_age_s: traces.max_age_s,
            segment_m: layers.trace_segment_m,
        };
        push_trace(&mut frame, &traces.robot, &style, palette::robot(0));
        for (k, trace) in traces.other_robots.iter().enumerate() {
            push_trace(&mut frame, trace, &style, palette::robot(k + 1));
        }
        for (i, trace) in traces.people.iter().enumerate() {
            let is_target = sim.people().get(i).is_some_and(|p| p.role == Role::Target);
            let color = if is_target {
                palette::BLUE
            } else {
                palette::REDDISH_PURPLE
            };
            push_trace(&mut frame, trace, &style, color);
        }
    }

    if layers.people {
        // Named people, then the crowd's groups and flows (bystanders all).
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

    if layers.robot {
        for i in 0..sim.robot_count() {
            push_robot(&mut frame, sim, i);
        }
    }

    if layers.forces && layers.force_n_per_m > 0.0 {
        for i in 0..sim.robot_count() {
            if let Some([fx, fy]) = sim.output_of(i).diagnostics.interaction_force_n {
                let from = sim.robot_state_of(i).pose.position();
                let to = force_arrow_tip(from, [fx, fy], layers.force_n_per_m);
                frame.arrow(from, to, 2.5, 0.15, palette::BLUISH_GREEN);
            }
        }
    }
    // Robots, named people and obstacles stay readable: no label covers them.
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
    if layers.labels {
        push_labels(&mut frame, sim, layers);
    }
    if layers.legend {
        push_legend(&mut frame, sim, layers);
    }
    frame
}

/// Dark enough on the labels' white boxes: the force arrow's bluish green, darkened.
const FORCE_INK: Rgba = Rgba::rgb8(0, 110, 80);

/// `n` points round a circle, starting at `start_deg` (counter-clockwise from +x) and going
/// round in eighths: the anchors of a ring's label.
fn ring_anchors(center: [f64; 2], radius_m: f64, start_deg: f64) -> Vec<[f64; 2]> {
    (0..8)
        .map(|k| {
            let a = (start_deg + 45.0 * k as f64).to_radians();
            [
                center[0] + radius_m * a.cos(),
                center[1] + radius_m * a.sin(),
            ]
        })
        .collect()
}

/// The anchors of a body's label: its rim, then a ring 0.5 m further out (for when its
/// neighbours crowd the rim); the body itself is kept clear, so the label sits beside it.
fn body_anchors(center: [f64; 2], radius_m: f64) -> Vec<[f64; 2]> {
    let mut anchors = ring_anchors(center, radius_m, 0.0);
    anchors.extend(ring_anchors(center, radius_m + 0.5, 0.0));
    anchors
}

/// The most named people (`[[people]]`) a frame labels each with its id. A world with more
/// (a crowd written out person by person) labels only its target, and a lesson also the
/// person its caption highlights: a label per person of a thousand would bury the scene,
/// and placing them cost more than drawing the frame. Crowd groups are never labelled;
/// robots always are.
pub const LABELLED_PEOPLE_MAX: usize = 12;

/// The id label of `person`, beside its body.
pub fn person_label(person: &Person) -> Label {
    Label {
        text: person.id.clone(),
        color: palette::BLACK,
        anchors_in_world_m: body_anchors(person.motion.pose.position(), person.radius_m),
        clearance_m: 0.0,
    }
}

/// The labels layer, most important first (the renderer drops from the end of the list
/// when space runs out): robot ids, people's ids (all of them, or only the target's beyond
/// [`LABELLED_PEOPLE_MAX`]), force values, the target's threshold and
/// intimate zone, the personal and social rings, the obstacles' d_s rings.
fn push_labels(frame: &mut Frame, sim: &Sim, layers: &Layers) {
    let spec = &sim.world().spec;
    let label = |text: String, color: Rgba, anchors: Vec<[f64; 2]>, clearance_m: f64| Label {
        text,
        color,
        anchors_in_world_m: anchors,
        clearance_m,
    };
    let mut labels = Vec::new();
    if layers.robot {
        for i in 0..sim.robot_count() {
            labels.push(label(
                sim.robot_id(i).to_string(),
                palette::BLACK,
                body_anchors(
                    sim.robot_state_of(i).pose.position(),
                    spec.robot.footprint.bounding_radius_m(),
                ),
                0.0,
            ));
        }
    }
    if layers.people {
        let all = sim.people().len() <= LABELLED_PEOPLE_MAX;
        for p in sim.people() {
            if all || p.role == Role::Target {
                labels.push(person_label(p));
            }
        }
    }
    if layers.forces && layers.force_n_per_m > 0.0 {
        for i in 0..sim.robot_count() {
            if let Some([fx, fy]) = sim.output_of(i).diagnostics.interaction_force_n {
                let from = sim.robot_state_of(i).pose.position();
                let tip = force_arrow_tip(from, [fx, fy], layers.force_n_per_m);
                // At the arrow's tip, else round the robot from the arrow's side on (a short
                // arrow's tip lies inside the robot's keep-clear disc).
                let reach_m = (tip[0] - from[0])
                    .hypot(tip[1] - from[1])
                    .max(spec.robot.footprint.bounding_radius_m());
                let mut anchors = vec![tip];
                anchors.extend(ring_anchors(from, reach_m, fy.atan2(fx).to_degrees()));
                labels.push(label(
                    format!("F_i {:.1} N", fx.hypot(fy)),
                    FORCE_INK,
                    anchors,
                    0.0,
                ));
            }
        }
    }
    let target = sim
        .target_index()
        .map(|i| sim.people()[i].motion.pose.position());
    let mut rings = Vec::new();
    if let (Some(c), true) = (target, layers.target_zones) {
        for rho_d_m in
            distinct_desc((0..sim.robot_count()).map(|i| spec.controller_of(i).rho_d_m()))
        {
            rings.push((
                format!("threshold rho_d = {rho_d_m:.2} m"),
                palette::BLACK,
                ring_anchors(c, rho_d_m, 60.0),
            ));
        }
        rings.push((
            format!("intimate {:.2} m", proxemics::INTIMATE_M),
            palette::VERMILLION,
            ring_anchors(c, proxemics::INTIMATE_M, 120.0),
        ));
    }
    labels.extend(rings.drain(..).map(|(t, c, a)| label(t, c, a, 0.0)));
    if let (Some(c), true) = (target, layers.proxemic_rings) {
        for (name, r, start) in [
            ("personal", proxemics::PERSONAL_M, 30.0),
            ("social", proxemics::SOCIAL_M, 20.0),
        ] {
            labels.push(label(
                format!("{name} {r:.2} m"),
                palette::BLUE,
                ring_anchors(c, r, start),
                0.0,
            ));
        }
    }
    if layers.obstacles && layers.obstacle_safe_range {
        // One label per distinct d_s, on the obstacle nearest the robot (the one that
        // matters now).
        let robot = sim.robot_state().pose.position();
        let dist = |c: [f64; 2]| (c[0] - robot[0]).hypot(c[1] - robot[1]);
        let nearest = spec
            .arena
            .obstacles
            .iter()
            .min_by(|a, b| dist(a.center).total_cmp(&dist(b.center)));
        if let Some(o) = nearest {
            for d_s_m in distinct_desc(
                (0..sim.robot_count()).filter_map(|i| spec.controller_of(i).safe_range_m()),
            ) {
                labels.push(label(
                    format!("d_s {d_s_m:.2} m"),
                    palette::WALL,
                    ring_anchors(o.center, o.radius_m + d_s_m, 45.0),
                    0.0,
                ));
            }
        }
    }
    frame.labels = labels;
}

/// The legend: one row for each kind of thing the frame shows, in the colour it is drawn in.
fn push_legend(frame: &mut Frame, sim: &Sim, layers: &Layers) {
    let spec = &sim.world().spec;
    let mut rows = Vec::new();
    let mut row = |color: Rgba, swatch: Swatch, text: String| {
        rows.push(LegendEntry {
            color,
            swatch,
            text,
        })
    };
    if layers.robot {
        for i in 0..sim.robot_count() {
            row(
                palette::robot(i),
                Swatch::Fill,
                format!("{} ({})", sim.robot_id(i), sim.controller_name(i)),
            );
        }
    }
    if layers.people {
        if sim.target_index().is_some() {
            row(palette::BLUE, Swatch::Fill, "target".into());
        }
        let bystanders = sim.people().iter().chain(sim.crowd());
        if bystanders.into_iter().any(|p| p.role != Role::Target) {
            row(palette::REDDISH_PURPLE, Swatch::Fill, "bystander".into());
        }
    }
    if sim.target_index().is_some() && layers.target_zones {
        row(palette::VERMILLION, Swatch::Fill, "intimate zone".into());
        row(palette::SKY_BLUE, Swatch::Fill, "threshold rho_d".into());
    }
    if sim.target_index().is_some() && layers.proxemic_rings {
        row(palette::BLUE, Swatch::Ring, "personal, social".into());
    }
    let forces = layers.forces
        && layers.force_n_per_m > 0.0
        && (0..sim.robot_count())
            .any(|i| sim.output_of(i).diagnostics.interaction_force_n.is_some());
    if forces {
        row(palette::BLUISH_GREEN, Swatch::Line, "force F_i".into());
    }
    let safe_ranges =
        (0..sim.robot_count()).any(|i| spec.controller_of(i).safe_range_m().is_some());
    if layers.obstacles && !spec.arena.obstacles.is_empty() {
        row(palette::WALL, Swatch::Fill, "obstacle".into());
        if layers.obstacle_safe_range && safe_ranges {
            row(palette::WALL, Swatch::Ring, "safe range d_s".into());
        }
    }
    frame.legend = rows;
}

/// `compare.png`'s frame: `sim`'s world at its end (people, their `traces`, zones), without
/// its own robot, and each of `paths` (a colour, the controller's name, and a robot's poses,
/// oldest first, as a trace file holds them) drawn as a line with that robot at its last
/// finite pose in that colour; the legend names each colour's controller first.
pub fn compare_frame(
    sim: &Sim,
    traces: &Traces,
    paths: &[(Rgba, String, Vec<crate::math::Pose2>)],
) -> Frame {
    // The world's own robot is not one of the compared.
    let people_only = Traces {
        robot: VecDeque::new(),
        other_robots: Vec::new(),
        ..traces.clone()
    };
    let layers = Layers {
        robot: false,
        forces: false,
        ..Layers::default()
    };
    let mut frame = build_frame(sim, &layers, Some(&people_only));
    // The world's own robot is not drawn: nothing to keep clear of.
    frame.keep_clear.drain(..sim.robot_count());
    let controllers = paths.iter().map(|(color, name, _)| LegendEntry {
        color: *color,
        swatch: Swatch::Line,
        text: name.clone(),
    });
    frame.legend.splice(0..0, controllers);
    for (color, _, poses) in paths {
        let finite: Vec<&crate::math::Pose2> = poses
            .iter()
            .filter(|p| p.x_m.is_finite() && p.y_m.is_finite() && p.theta_rad.is_finite())
            .collect();
        let mut last: Option<[f64; 2]> = None;
        for p in &finite {
            let here = p.position();
            match last {
                // Segments of 5 cm or more keep long stops cheap.
                Some(q) if (here[0] - q[0]).hypot(here[1] - q[1]) >= 0.05 => {
                    frame.lines.push(Line {
                        from_in_world_m: q,
                        to_in_world_m: here,
                        width: 2.5,
                        width_in_m: false,
                        color: *color,
                        round: true,
                    });
                    last = Some(here);
                }
                Some(_) => {}
                None => last = Some(here),
            }
        }
    }
    // Each robot at its last finite pose (a diverged run's trace ends in its last finite row).
    for (color, _, poses) in paths {
        if let Some(p) = poses
            .iter()
            .rev()
            .find(|p| p.x_m.is_finite() && p.y_m.is_finite() && p.theta_rad.is_finite())
        {
            push_robot_at(&mut frame, &sim.world().spec.robot, *p, *color);
            frame.keep_clear.push(KeepClear {
                center_in_world_m: p.position(),
                radius_m: sim.world().spec.robot.footprint.bounding_radius_m(),
            });
        }
    }
    frame
}

/// X_d of robot `index` in the world, from its follower's body-frame position error
/// `R(theta)^T (X_d - X_r)` at the latest tick and its pose: X_r is the robot's centroid (its
/// pose is the centroid's already), so X_d = X_r + R(theta) e. Exact at a tick; between ticks
/// it moves with the robot, as the held error does. `None` when the controller reports none.
pub fn desired_position_in_world_m(sim: &Sim, index: usize) -> Option<[f64; 2]> {
    let [e_x, e_y] = sim.output_of(index).diagnostics.position_error_in_robot_m?;
    let pose = sim.robot_state_of(index).pose;
    let (s, c) = pose.theta_rad.sin_cos();
    Some([pose.x_m + c * e_x - s * e_y, pose.y_m + s * e_x + c * e_y])
}

/// Where an arrow for `force_n` (world frame, newtons) drawn from `from_in_world_m` ends, at
/// `n_per_m` newtons per metre of arrow.
pub fn force_arrow_tip(from_in_world_m: [f64; 2], force_n: [f64; 2], n_per_m: f64) -> [f64; 2] {
    [
        from_in_world_m[0] + force_n[0] / n_per_m,
        from_in_world_m[1] + force_n[1] / n_per_m,
    ]
}

/// The static arena's extent, or the people's and robot's positions when it has none.
fn arena_bounds(sim: &Sim) -> [f64; 4] {
    let arena = &sim.world().spec.arena;
    let mut b = [
        f64::INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NEG_INFINITY,
    ];
    fn add_to(b: &mut [f64; 4], p: [f64; 2], r: f64) {
        b[0] = b[0].min(p[0] - r);
        b[1] = b[1].min(p[1] - r);
        b[2] = b[2].max(p[0] + r);
        b[3] = b[3].max(p[1] + r);
    }
    let mut add = |p: [f64; 2], r: f64| add_to(&mut b, p, r);
    for w in &arena.walls {
        add(w.from, w.thickness_m / 2.0);
        add(w.to, w.thickness_m / 2.0);
    }
    for x in &arena.boxes {
        add(x.center, x.half_extents_m[0].hypot(x.half_extents_m[1]));
    }
    for o in &arena.obstacles {
        add(o.center, o.radius_m);
    }
    if !b[0].is_finite() {
        for p in sim.people() {
            add_to(&mut b, p.motion.pose.position(), p.radius_m);
        }
        for i in 0..sim.robot_count() {
            add_to(
                &mut b,
                sim.robot_state_of(i).pose.position(),
                sim.world().spec.robot.footprint.bounding_radius_m(),
            );
        }
    }
    b
}

/// How traces are turned into segments.
struct TraceStyle {
    now_s: f64,
    max_age_s: f64,
    segment_m: f64,
}

/// A trace as one polyline through samples at least `segment_m` apart (the newest sample
/// always kept), its alpha falling linearly with each point's age.
fn push_trace(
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
fn push_robot(frame: &mut Frame, sim: &Sim, index: usize) {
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

#[cfg(test)]
mod tests;
