//! `&Sim` -> [`Frame`]: the shapes of one moment of a simulation, in world metres, and the
//! [`Traces`] of recent paths. Nothing here touches the GPU, so frames can be built and checked
//! without one; the renderer (another crate) draws them.

use crate::proxemics;
use crate::sim::Sim;
use crate::world::{Footprint, Role};
use proxemic_frame::{Disc, Frame, Layers, Line, Rgba, palette};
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
                });
            }
            frame.discs.push(Disc {
                center_in_world_m: c,
                radius_m: proxemics::INTIMATE_M,
                fill: palette::VERMILLION.with_alpha(0.3),
                stroke: palette::VERMILLION,
                stroke_px: 1.5,
                dashes: 0,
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
            frame.discs.push(Disc {
                center_in_world_m: pose.position(),
                radius_m: person.radius_m,
                fill,
                stroke: palette::BLACK,
                stroke_px: 1.0,
                dashes: 0,
            });
            let [hx, hy] = pose.heading_in_world();
            frame.lines.push(Line {
                from_in_world_m: pose.position(),
                to_in_world_m: [
                    pose.x_m + hx * person.radius_m,
                    pose.y_m + hy * person.radius_m,
                ],
                width: 2.0,
                width_in_m: false,
                color: palette::YELLOW,
                round: true,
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
    frame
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

/// A trace as a run of segments at least `segment_m` long whose alpha falls linearly with age.
fn push_trace(
    frame: &mut Frame,
    trace: &VecDeque<(f64, [f64; 2])>,
    style: &TraceStyle,
    color: Rgba,
) {
    let Some(&(mut t0, mut a)) = trace.front() else {
        return;
    };
    let last = trace.len() - 1;
    for (i, &(t, b)) in trace.iter().enumerate().skip(1) {
        let long_enough = (b[0] - a[0]).hypot(b[1] - a[1]) >= style.segment_m;
        if !long_enough && i != last {
            continue;
        }
        let fresh = (1.0 - (style.now_s - t0) / style.max_age_s.max(1e-9)).clamp(0.0, 1.0);
        frame.lines.push(Line {
            from_in_world_m: a,
            to_in_world_m: b,
            width: 2.0,
            width_in_m: false,
            color: color.with_alpha((0.8 * fresh) as f32),
            round: true,
        });
        (t0, a) = (t, b);
    }
}

/// Robot `index`: footprint, a heading mark, and the two wheels on the axle (d behind the
/// centroid). A ghost's footprint is translucent.
fn push_robot(frame: &mut Frame, sim: &Sim, index: usize) {
    let spec = &sim.world().spec.robot;
    let pose = sim.robot_state_of(index).pose;
    let [hx, hy] = pose.heading_in_world();
    let (lx, ly) = (-hy, hx);
    let at = |along: f64, left: f64| {
        [
            pose.x_m + along * hx + left * lx,
            pose.y_m + along * hy + left * ly,
        ]
    };
    let fill = if sim.world().spec.robot_is_ghost(index) {
        palette::robot(index).with_alpha(0.5)
    } else {
        palette::robot(index)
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
mod tests {
    use super::*;
    use crate::runner::Runner;
    use crate::world::World;
    use proxemic_frame::{Camera, View};

    const WORLD: &str = r#"
[arena]
walls = [{ from = [0, 0], to = [10, 0] }, { from = [10, 0], to = [10, 5] }]
obstacles = [{ center = [5, 2], radius_m = 0.3 }]

[[people]]
id = "t"
role = "target"
start = { x_m = 3.0, y_m = 2.0 }
route = [{ walk_to = { to = [8.0, 2.0], speed_mps = 1.0 } }]

[robot]
start = { x_m = 1.0, y_m = 2.0 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.5 }
"#;

    fn sim() -> Sim {
        Sim::new(World::from_source("test.toml", WORLD).unwrap())
    }

    #[test]
    fn fit_camera_frames_the_walls_with_the_margin() {
        let frame = build_frame(&sim(), &Layers::default(), None);
        assert_eq!(frame.bounds_in_world_m, [0.0, 0.0, 10.0, 5.0]);
        let view = View::new(&Camera::Fit { margin_m: 1.0 }, &frame, [240, 100]);
        // 12 m across 240 px (20 px/m) vs 7 m down 100 px (14.3 px/m): height limits.
        assert!((view.px_per_m - 100.0 / 7.0).abs() < 1e-9);
        let p = view.px_from_world([5.0, 2.5]);
        assert!((p[0] - 120.0).abs() < 1e-9 && (p[1] - 50.0).abs() < 1e-9);
        // y up in the world is y down in the image.
        assert!(view.px_from_world([5.0, 3.5])[1] < 50.0);
    }

    #[test]
    fn follow_camera_puts_the_robot_at_the_image_centre() {
        let frame = build_frame(&sim(), &Layers::default(), None);
        let view = View::new(&Camera::Follow { px_per_m: 80.0 }, &frame, [320, 180]);
        assert_eq!(view.px_from_world([1.0, 2.0]), [160.0, 90.0]);
        assert_eq!(view.px_from_world([2.0, 2.0]), [240.0, 90.0]);
    }

    #[test]
    fn every_robot_is_drawn_in_its_own_colour_and_a_ghost_translucent() {
        let text = format!(
            "{WORLD}
[[robots]]
id = \"second\"
start = {{ x_m = 1.0, y_m = 4.0 }}
ghost = true
[robots.controller]
kind = \"open_loop\"
open_loop = {{ v_mps = 0.5 }}
"
        );
        let mut s = Sim::new(World::from_source("two.toml", &text).unwrap());
        let mut traces = Traces::default();
        let mut runner = Runner::new(&mut s);
        for _ in 0..240 {
            runner.step(&mut [&mut traces]).unwrap();
        }
        let frame = build_frame(&s, &Layers::default(), Some(&traces));
        let robot_disc = |i: usize| {
            let at = s.robot_state_of(i).pose.position();
            frame
                .discs
                .iter()
                .find(|d| d.center_in_world_m == at && d.radius_m == 0.3)
                .copied()
        };
        let (first, second) = (robot_disc(0).unwrap(), robot_disc(1).unwrap());
        assert_eq!(first.fill, palette::robot(0));
        assert_eq!(second.fill, palette::robot(1).with_alpha(0.5));
        assert_ne!(palette::robot(0), palette::robot(1));
        // Each robot leaves a trace in its colour.
        assert_eq!(traces.other_robots.len(), 1);
        let drew = |c: Rgba| frame.lines.iter().any(|l| l.color.with_alpha(1.0) == c);
        assert!(drew(palette::robot(0)) && drew(palette::robot(1)));
    }

    #[test]
    fn zones_and_safe_ranges_are_each_robots_own() {
        let text = WORLD.replace(
            "[controller]\nkind = \"open_loop\"\nopen_loop = { v_mps = 0.5 }",
            "[controller]\nkind = \"impedance\"\nimpedance = { rho_d_m = 1.4, safe_distance_m = 0.8 }",
        ) + "
[[robots]]
id = \"second\"
start = { x_m = 1.0, y_m = 4.0 }
ghost = true
[robots.controller]
kind = \"pid\"
pid = { desired_distance_m = 0.9 }
";
        let s = Sim::new(World::from_source("own.toml", &text).unwrap());
        let frame = build_frame(&s, &Layers::default(), None);
        let target = s.people()[0].motion.pose.position();
        let rings_round = |at: [f64; 2]| -> Vec<f64> {
            frame
                .discs
                .iter()
                .filter(|d| d.center_in_world_m == at)
                .map(|d| d.radius_m)
                .collect()
        };
        let round_target = rings_round(target);
        for r in [1.4, 0.9, proxemics::INTIMATE_M] {
            assert!(round_target.contains(&r), "no {r} m ring: {round_target:?}");
        }
        assert!(!round_target.contains(&proxemics::DEFAULT_RHO_D_M));
        // Only the impedance robot keeps a safe range: one dashed ring at 0.3 + 0.8 m.
        let dashed: Vec<f64> = frame
            .discs
            .iter()
            .filter(|d| d.center_in_world_m == [5.0, 2.0] && d.dashes > 0)
            .map(|d| d.radius_m)
            .collect();
        assert_eq!(dashed.len(), 1);
        assert!((dashed[0] - 1.1).abs() < 1e-12, "{dashed:?}");
    }

    #[test]
    fn crowd_members_are_drawn_as_bystanders() {
        let text = format!(
            "{WORLD}
[[crowd.groups]]
id = \"g\"
count = 5
region = {{ min = [6.0, 1.0], max = [9.0, 4.0] }}
"
        );
        let s = Sim::new(World::from_source("crowd.toml", &text).unwrap());
        assert_eq!(s.crowd().len(), 5);
        let frame = build_frame(&s, &Layers::default(), None);
        for member in s.crowd() {
            let at = member.motion.pose.position();
            let disc = frame
                .discs
                .iter()
                .find(|d| d.center_in_world_m == at && d.radius_m == member.radius_m)
                .unwrap_or_else(|| panic!("{} is not drawn", member.id));
            assert_eq!(disc.fill, palette::REDDISH_PURPLE);
        }
    }

    #[test]
    fn layers_switch_their_shapes_off() {
        let s = sim();
        let all = build_frame(&s, &Layers::default(), None);
        // Social, personal, threshold, intimate, obstacle, person, robot (open_loop keeps no
        // safe range round obstacles, so none is drawn).
        assert_eq!(all.discs.len(), 7);
        let none = Layers {
            walls: false,
            obstacles: false,
            obstacle_safe_range: false,
            people: false,
            target_zones: false,
            proxemic_rings: false,
            robot: false,
            forces: false,
            force_n_per_m: 50.0,
            traces: false,
            trace_segment_m: 0.1,
            time_stamp: false,
            scale_bar: false,
        };
        let empty = build_frame(&s, &none, None);
        assert!(empty.discs.is_empty() && empty.lines.is_empty());
        assert_eq!(empty.time_s, None);
    }

    #[test]
    fn traces_fade_and_forget_old_samples() {
        let mut s = sim();
        let mut traces = Traces::new(1.0);
        Runner::new(&mut s)
            .run_until(2.0, &mut [&mut traces])
            .unwrap();
        let (oldest, newest) = (traces.people[0][0].0, traces.people[0].back().unwrap().0);
        assert!(newest - oldest <= 1.0 + 1e-9 && newest - oldest > 0.9);
        let layers = Layers {
            people: false,
            robot: false,
            walls: false,
            ..Layers::default()
        };
        let frame = build_frame(&s, &layers, Some(&traces));
        let alphas: Vec<f32> = frame.lines.iter().map(|l| l.color.0[3]).collect();
        // The robot (0.5 m/s) and the person (1 m/s) walk 0.5 m and 1 m in the last second:
        // about 5 and 10 segments of at least 0.1 m.
        assert!(
            (13..=17).contains(&alphas.len()),
            "{} segments",
            alphas.len()
        );
        // Only the segment that joins each trace's newest sample may be shorter.
        let short = frame
            .lines
            .iter()
            .filter(|l| {
                let [a, b] = [l.from_in_world_m, l.to_in_world_m];
                (a[0] - b[0]).hypot(a[1] - b[1]) < 0.1 - 1e-9
            })
            .count();
        assert!(short <= 2, "{short} short segments");
        // Oldest first within each trace, so the robot trace's alpha rises along it.
        assert!(alphas[0] < alphas[3]);
        // The newest sample is always joined, so each trace ends where its owner last was.
        let robot_end = frame
            .lines
            .iter()
            .map(|l| l.to_in_world_m)
            .find(|p| *p == traces.robot.back().unwrap().1);
        assert!(robot_end.is_some());
    }

    #[test]
    fn force_arrows_scale_with_newtons_per_metre() {
        let tip = force_arrow_tip([1.0, 2.0], [30.0, -40.0], 50.0);
        assert!((tip[0] - 1.6).abs() < 1e-12 && (tip[1] - 1.2).abs() < 1e-12);
    }

    #[test]
    fn arrows_have_a_shaft_and_two_barbs_of_the_head_length() {
        let mut f = Frame::default();
        f.arrow([0.0, 0.0], [2.0, 0.0], 2.0, 0.2, palette::BLACK);
        assert_eq!(f.lines.len(), 3);
        for barb in &f.lines[1..] {
            let [x, y] = barb.to_in_world_m;
            assert!(((x - 2.0).hypot(y) - 0.2).abs() < 1e-9);
            assert!(x < 2.0);
        }
    }
}
