//! `&Sim` -> [`Frame`]: the shapes of one moment of a simulation, in world metres, and the
//! [`Traces`] of recent paths. Nothing here touches the GPU, so frames can be built and checked
//! without one; the renderer (another crate) draws them.

mod labels;
mod shapes;

pub use labels::{LABELLED_PEOPLE_MAX, person_label};
pub use shapes::push_robot_at;

use crate::sim::Sim;
use proxemic_frame::{Frame, KeepClear, Layers, LegendEntry, Line, Rgba, Swatch, palette};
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

/// Builds the frame of `sim` now: the layers asked for, with `traces` when given, in drawing
/// order (each step is in `view/shapes.rs` or `view/labels.rs`).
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
        shapes::push_walls(&mut frame, spec);
    }
    if layers.o_spaces {
        shapes::push_o_spaces(&mut frame, spec);
    }
    if layers.target_zones || layers.proxemic_rings {
        shapes::push_target_zones(&mut frame, sim, layers);
    }
    if layers.obstacles {
        shapes::push_obstacles(&mut frame, sim, layers.obstacle_safe_range);
    }
    if let (true, Some(traces)) = (layers.traces, traces) {
        shapes::push_traces(&mut frame, sim, traces, layers.trace_segment_m);
    }
    if layers.people {
        shapes::push_people(&mut frame, sim);
    }
    if layers.robot {
        for i in 0..sim.robot_count() {
            shapes::push_robot(&mut frame, sim, i);
        }
    }
    if layers.forces && layers.force_n_per_m > 0.0 {
        shapes::push_forces(&mut frame, sim, layers.force_n_per_m);
    }
    shapes::push_keep_clear(&mut frame, sim, layers);
    if layers.labels {
        labels::push_labels(&mut frame, sim, layers);
    }
    // After the labels layer, which sets the labels: "lost" is the perception layer's.
    if layers.perception {
        shapes::push_perception(&mut frame, sim);
    }
    if layers.legend {
        labels::push_legend(&mut frame, sim, layers);
    }
    frame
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

#[cfg(test)]
mod tests;
