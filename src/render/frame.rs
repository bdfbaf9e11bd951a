//! `&Sim` -> [`Frame`]: plain shapes in world metres, and the [`Camera`] that maps them to
//! pixels. Nothing here touches the GPU, so frames can be built and checked without one.
//!
//! Frames: the world frame is right-handed (x right, y up, metres); the pixel frame has its
//! origin at the top-left corner of the image, x right, y down, in pixels.

use crate::sim::Sim;
use crate::world::{Footprint, Role};
use std::collections::VecDeque;

/// An RGBA colour, sRGB-encoded, straight (not premultiplied) alpha, each channel in 0..=1.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Rgba(pub [f32; 4]);

impl Rgba {
    /// Fully transparent.
    pub const NONE: Rgba = Rgba([0.0, 0.0, 0.0, 0.0]);

    /// An opaque colour from 8-bit sRGB channels.
    pub const fn rgb8(r: u8, g: u8, b: u8) -> Rgba {
        Rgba([r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 1.0])
    }

    /// The same colour with alpha `a` (0..=1).
    pub const fn with_alpha(self, a: f32) -> Rgba {
        let [r, g, b, _] = self.0;
        Rgba([r, g, b, a])
    }
}

/// The Okabe-Ito palette: eight colours that stay distinct under the common forms of colour
/// blindness, so zones, people and the robot can be told apart by everyone.
pub mod palette {
    use super::Rgba;
    /// Black.
    pub const BLACK: Rgba = Rgba::rgb8(0, 0, 0);
    /// Orange.
    pub const ORANGE: Rgba = Rgba::rgb8(230, 159, 0);
    /// Sky blue.
    pub const SKY_BLUE: Rgba = Rgba::rgb8(86, 180, 233);
    /// Bluish green.
    pub const BLUISH_GREEN: Rgba = Rgba::rgb8(0, 158, 115);
    /// Yellow.
    pub const YELLOW: Rgba = Rgba::rgb8(240, 228, 66);
    /// Blue.
    pub const BLUE: Rgba = Rgba::rgb8(0, 114, 178);
    /// Vermillion.
    pub const VERMILLION: Rgba = Rgba::rgb8(213, 94, 0);
    /// Reddish purple.
    pub const REDDISH_PURPLE: Rgba = Rgba::rgb8(204, 121, 167);
    /// Robot `index`'s colour: orange for `[robot]`, then the others in turn.
    pub fn robot(index: usize) -> Rgba {
        [ORANGE, VERMILLION, SKY_BLUE, YELLOW][index % 4]
    }
    /// The background: a light grey so white-ish fills still show.
    pub const BACKGROUND: Rgba = Rgba::rgb8(245, 245, 242);
    /// Walls and boxes.
    pub const WALL: Rgba = Rgba::rgb8(60, 60, 60);
}

/// Proxemic radii drawn round the target, metres.
pub mod zones {
    /// Intimate zone radius.
    pub const INTIMATE_M: f64 = 0.45;
    /// The follower's threshold distance rho_d.
    pub const THRESHOLD_M: f64 = 1.0;
    /// Personal zone radius.
    pub const PERSONAL_M: f64 = 1.2;
    /// Social zone radius.
    pub const SOCIAL_M: f64 = 3.6;
    /// Safe range d_s kept round each obstacle.
    pub const OBSTACLE_SAFE_M: f64 = 0.6;
}

/// A filled disc with a stroked outline (a ring when the fill is transparent).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre in the world frame, metres.
    pub center_in_world_m: [f64; 2],
    /// Radius to the middle of the outline, metres.
    pub radius_m: f64,
    /// Fill colour inside the radius.
    pub fill: Rgba,
    /// Outline colour.
    pub stroke: Rgba,
    /// Outline width in pixels (outlines stay legible at every zoom).
    pub stroke_px: f32,
    /// Number of dashes round the outline; 0 draws it solid.
    pub dashes: u32,
}

/// A straight stroke between two points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Start in the world frame, metres.
    pub from_in_world_m: [f64; 2],
    /// End in the world frame, metres.
    pub to_in_world_m: [f64; 2],
    /// Width: in metres when `width_in_m`, else in pixels.
    pub width: f64,
    /// Whether `width` is in metres (walls, boxes) rather than pixels (marks, traces).
    pub width_in_m: bool,
    /// Colour.
    pub color: Rgba,
    /// Round caps (a capsule) instead of flat ends.
    pub round: bool,
}

/// Everything one image shows, in world metres, in drawing order: all discs first, then all
/// lines (two draws on the GPU, whatever the number of shapes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Discs and rings, drawn in order.
    pub discs: Vec<Disc>,
    /// Lines, drawn in order over the discs.
    pub lines: Vec<Line>,
    /// Simulation time shown as a stamp in the top-left corner, seconds.
    pub time_s: Option<f64>,
    /// Whether to draw a scale bar in the bottom-left corner.
    pub scale_bar: bool,
    /// The part of the image the stamp and scale bar go in, `[x0, y0, x1, y1]` in pixels
    /// (the viewer's scene area between its panels); the whole image when `None`.
    pub overlay_rect_px: Option<[f64; 4]>,
    /// The area the `Fit` camera frames: `[min_x, min_y, max_x, max_y]` in the world, metres.
    pub bounds_in_world_m: [f64; 4],
    /// Robot position in the world, metres (the `Follow` camera centres on it).
    pub robot_in_world_m: [f64; 2],
    /// Background colour.
    pub background: Rgba,
}

impl Frame {
    /// Adds an arrow from `from` to `to` (world metres), `width_px` wide, with barbs `head_m`
    /// long (at most half the arrow).
    pub fn arrow(&mut self, from: [f64; 2], to: [f64; 2], width_px: f64, head_m: f64, color: Rgba) {
        let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
        let len = dx.hypot(dy);
        if len < 1e-9 {
            return;
        }
        let line = |a: [f64; 2], b: [f64; 2]| Line {
            from_in_world_m: a,
            to_in_world_m: b,
            width: width_px,
            width_in_m: false,
            color,
            round: true,
        };
        self.lines.push(line(from, to));
        let head = head_m.min(0.5 * len);
        let (ux, uy) = (dx / len, dy / len);
        // The two barbs sit at +-150 degrees from the shaft direction.
        let (c, s) = (0.866_025_403_784_438_6, 0.5);
        for side in [1.0, -1.0] {
            let bx = -ux * c - side * uy * s;
            let by = -uy * c + side * ux * s;
            self.lines
                .push(line(to, [to[0] + head * bx, to[1] + head * by]));
        }
    }
}

/// Which parts of the scene a frame shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layers {
    /// Walls and boxes.
    pub walls: bool,
    /// Circular obstacles.
    pub obstacles: bool,
    /// Each obstacle's safe range d_s as a dashed circle.
    pub obstacle_safe_range: bool,
    /// People as discs with a heading mark.
    pub people: bool,
    /// The target's intimate zone and threshold rho_d, filled translucent.
    pub target_zones: bool,
    /// The target's personal and social rings.
    pub proxemic_rings: bool,
    /// The robot's footprint, heading and wheels.
    pub robot: bool,
    /// The controller's interaction force F_i as an arrow at the robot.
    pub forces: bool,
    /// Newtons per metre of arrow length.
    pub force_n_per_m: f64,
    /// Paths of the robot and the people from [`Traces`].
    pub traces: bool,
    /// Shortest trace segment drawn, metres: samples closer than this to the previous drawn
    /// point are merged, which keeps crowds' traces cheap (the newest sample is always kept).
    pub trace_segment_m: f64,
    /// The simulation time stamp.
    pub time_stamp: bool,
    /// The scale bar.
    pub scale_bar: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            walls: true,
            obstacles: true,
            obstacle_safe_range: true,
            people: true,
            target_zones: true,
            proxemic_rings: true,
            robot: true,
            forces: true,
            force_n_per_m: 50.0,
            traces: true,
            trace_segment_m: 0.1,
            time_stamp: true,
            scale_bar: true,
        }
    }
}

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

/// How the view is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Camera {
    /// Frame the arena's bounds with a margin, metres.
    Fit {
        /// Space kept round the bounds, metres.
        margin_m: f64,
    },
    /// Centre on the robot at a fixed zoom.
    Follow {
        /// Zoom, pixels per metre.
        px_per_m: f64,
    },
    /// A fixed centre and zoom.
    Fixed {
        /// World point at the image centre, metres.
        center_in_world_m: [f64; 2],
        /// Zoom, pixels per metre.
        px_per_m: f64,
    },
}

impl Default for Camera {
    fn default() -> Self {
        Camera::Fit { margin_m: 0.5 }
    }
}

/// A resolved camera: where the image centre is and how many pixels a metre spans.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// World point at the image centre, metres.
    pub center_in_world_m: [f64; 2],
    /// Zoom, pixels per metre.
    pub px_per_m: f64,
    /// Image size `[width, height]`, pixels.
    pub size_px: [u32; 2],
}

impl View {
    /// Resolves `camera` for `frame` at an image of `size_px`.
    pub fn new(camera: &Camera, frame: &Frame, size_px: [u32; 2]) -> View {
        let [w, h] = [size_px[0].max(1) as f64, size_px[1].max(1) as f64];
        let (center_in_world_m, px_per_m) = match *camera {
            Camera::Fit { margin_m } => {
                let [x0, y0, x1, y1] = frame.bounds_in_world_m;
                let span_x = (x1 - x0 + 2.0 * margin_m).max(1e-3);
                let span_y = (y1 - y0 + 2.0 * margin_m).max(1e-3);
                (
                    [(x0 + x1) / 2.0, (y0 + y1) / 2.0],
                    (w / span_x).min(h / span_y),
                )
            }
            Camera::Follow { px_per_m } => (frame.robot_in_world_m, px_per_m),
            Camera::Fixed {
                center_in_world_m,
                px_per_m,
            } => (center_in_world_m, px_per_m),
        };
        View {
            center_in_world_m,
            px_per_m,
            size_px,
        }
    }

    /// Maps a world point (metres) to the pixel frame (origin top-left, y down). Pixel `(i, j)`
    /// covers `[i, i+1) x [j, j+1)`, so its centre is at `(i + 0.5, j + 0.5)`.
    pub fn px_from_world(&self, p_in_world_m: [f64; 2]) -> [f64; 2] {
        let [cx, cy] = self.center_in_world_m;
        [
            self.size_px[0] as f64 / 2.0 + (p_in_world_m[0] - cx) * self.px_per_m,
            self.size_px[1] as f64 / 2.0 - (p_in_world_m[1] - cy) * self.px_per_m,
        ]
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
            for r in [zones::SOCIAL_M, zones::PERSONAL_M] {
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
            frame.discs.push(Disc {
                center_in_world_m: c,
                radius_m: zones::THRESHOLD_M,
                fill: palette::SKY_BLUE.with_alpha(0.25),
                stroke: palette::SKY_BLUE,
                stroke_px: 1.5,
                dashes: 0,
            });
            frame.discs.push(Disc {
                center_in_world_m: c,
                radius_m: zones::INTIMATE_M,
                fill: palette::VERMILLION.with_alpha(0.3),
                stroke: palette::VERMILLION,
                stroke_px: 1.5,
                dashes: 0,
            });
        }
    }

    if layers.obstacles {
        for o in &spec.arena.obstacles {
            if layers.obstacle_safe_range {
                frame.discs.push(Disc {
                    center_in_world_m: o.center,
                    radius_m: o.radius_m + zones::OBSTACLE_SAFE_M,
                    fill: Rgba::NONE,
                    stroke: palette::WALL.with_alpha(0.8),
                    stroke_px: 1.5,
                    dashes: 24,
                });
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
    use crate::world::World;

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
        for _ in 0..240 {
            s.tick_if_due();
            s.advance();
            traces.record(&s);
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
        // Social, personal, threshold, intimate, safe range, obstacle, person, robot.
        assert_eq!(all.discs.len(), 8);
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
        while s.time_s() < 2.0 {
            if s.tick_if_due() {
                traces.record(&s);
            }
            s.advance();
        }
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
