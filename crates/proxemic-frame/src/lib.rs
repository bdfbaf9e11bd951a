//! Frames: plain shapes in world metres ([`Frame`]), the [`Camera`] that maps them to pixels,
//! and the colours everything is drawn in. Both the simulation (which builds frames) and the
//! renderer (which draws them) depend on this crate; it depends on nothing.
//!
//! Frames: the world frame is right-handed (x right, y up, metres); the pixel frame has its
//! origin at the top-left corner of the image, x right, y down, in pixels.

#![warn(missing_docs)]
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
    /// Indigo (Paul Tol's), outside the eight: Hall's personal and social rings, so that
    /// they do not read as the target's blue.
    pub const INDIGO: Rgba = Rgba::rgb8(68, 51, 136);
    /// Sand (Paul Tol's muted scheme), outside the eight: the o-space of a standing conversation (an
    /// F-formation), a meaning no other colour has in a frame.
    pub const SAND: Rgba = Rgba::rgb8(221, 204, 119);
    /// Olive (Paul Tol's muted scheme), outside the eight: the tracker's line of sight to
    /// the target, which no other mark of a frame uses.
    pub const SIGHT: Rgba = Rgba::rgb8(153, 153, 51);
    /// Purple (Paul Tol's muted scheme): the target's pose where the tracker last saw it.
    pub const LAST_SEEN: Rgba = Rgba::rgb8(170, 68, 153);
    /// Green (Paul Tol's muted scheme): the tracker's prediction of a target it has lost, and
    /// how long it has been lost.
    pub const PREDICTION: Rgba = Rgba::rgb8(17, 119, 51);
    /// Robot `index`'s colour: orange for `[robot]`, then brown, grey and wine, none of
    /// which means anything else in a frame (the intimate zone is vermilion, the threshold
    /// sky blue, the heading marks yellow).
    pub fn robot(index: usize) -> Rgba {
        [
            ORANGE,
            Rgba::rgb8(140, 81, 10),
            Rgba::rgb8(120, 120, 120),
            Rgba::rgb8(136, 34, 85),
        ][index % 4]
    }
    /// The background: a light grey so white-ish fills still show.
    pub const BACKGROUND: Rgba = Rgba::rgb8(245, 245, 242);
    /// Walls and boxes.
    pub const WALL: Rgba = Rgba::rgb8(60, 60, 60);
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
    /// A stroke from the centre to the rim, drawn over the disc (a body's heading).
    pub mark: Option<RimMark>,
}

/// A round-capped stroke from a disc's centre to its outline's middle, drawn with the disc
/// (so a person costs the renderer one shape, not a disc and a line).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RimMark {
    /// Direction from the centre, a unit vector in the world frame.
    pub direction_in_world: [f64; 2],
    /// Width, pixels.
    pub width_px: f32,
    /// Colour.
    pub color: Rgba,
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

/// A polyline drawn as one joined strip (a trace): its segments meet in mitred joints
/// instead of overlapping, so a translucent one has an even tone, and its alpha is given
/// per point, blending linearly along each segment (a trace fades with age). Its ends are
/// flat.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polyline {
    /// The points in the world frame, metres, in drawing order.
    pub points_in_world_m: Vec<[f64; 2]>,
    /// The alpha at each point (0..=1), one per point; it multiplies `color`'s alpha.
    pub alphas: Vec<f32>,
    /// Colour.
    pub color: Rgba,
    /// Width, pixels.
    pub width_px: f64,
}

/// Everything one image shows, in world metres, in drawing order: all discs first, then all
/// polylines, then all lines (three draws on the GPU, whatever the number of shapes).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Discs and rings, drawn in order.
    pub discs: Vec<Disc>,
    /// Polylines (traces), drawn in order over the discs.
    pub polylines: Vec<Polyline>,
    /// Lines, drawn in order over the discs and polylines.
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
    /// A title line across the top of the image (a lesson's or a figure's title).
    pub title: Option<String>,
    /// A caption line across the bottom of the image (a lesson's timed caption).
    pub caption: Option<String>,
    /// Text labels beside points of the scene (the labels layer), in priority order: the
    /// renderer places each in the first free spot round its anchors and drops one that has
    /// none (see `proxemic_render::overlay`).
    pub labels: Vec<Label>,
    /// Areas no label may cover: the robots' footprints (drawn or not), named people and
    /// obstacles.
    pub keep_clear: Vec<KeepClear>,
    /// The legend box (colour -> meaning); none when empty. The renderer puts it in a
    /// corner where it covers neither the arena nor any shape, where there is one.
    pub legend: Vec<LegendEntry>,
    /// Text size as a multiple of the default, 2.1 % of the image (or overlay area) height
    /// (`--font-scale`); `None` is 1.
    pub font_scale: Option<f64>,
}

/// A text label beside a point of the scene.
#[derive(Debug, Clone, PartialEq)]
pub struct Label {
    /// The text, one line.
    pub text: String,
    /// Text colour (drawn on a light backing box, so a dark one reads best).
    pub color: Rgba,
    /// Points the label may sit beside, most preferred first, world metres (several points
    /// round a ring, say, so a crowded side can be avoided).
    pub anchors_in_world_m: Vec<[f64; 2]>,
    /// How far the label keeps from its anchor, metres (a body's radius, so that a label
    /// beside a person does not cover the person).
    pub clearance_m: f64,
}

/// A disc no label may overlap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeepClear {
    /// Centre in the world frame, metres.
    pub center_in_world_m: [f64; 2],
    /// Radius, metres.
    pub radius_m: f64,
}

/// How a legend entry shows its colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Swatch {
    /// A filled square (bodies, zones).
    #[default]
    Fill,
    /// A square outline (rings).
    Ring,
    /// A short thick line (paths, arrows).
    Line,
}

/// One row of the legend: a colour swatch and what it means.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// The colour as the scene draws it.
    pub color: Rgba,
    /// How the swatch is drawn.
    pub swatch: Swatch,
    /// What the colour means.
    pub text: String,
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
    /// Paths of the robot and the people (the core's `view::Traces`).
    pub traces: bool,
    /// Shortest trace segment drawn, metres: samples closer than this to the previous drawn
    /// point are merged, which keeps crowds' traces cheap (the newest sample is always kept).
    pub trace_segment_m: f64,
    /// The simulation time stamp.
    pub time_stamp: bool,
    /// The scale bar.
    pub scale_bar: bool,
    /// Text labels: zones with their radii, person and robot ids, the force in newtons, the
    /// d_s rings.
    pub labels: bool,
    /// The legend box (colour -> meaning) of what the frame shows.
    pub legend: bool,
    /// With a line-of-sight tracker: the line of sight to the target (one colour clear,
    /// another blocked), the last-seen pose and the prediction, and a "lost" label.
    pub perception: bool,
    /// Each standing conversation's o-space (`[[formations]]`), a faint disc with a ring.
    pub o_spaces: bool,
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
            labels: true,
            legend: true,
            perception: true,
            o_spaces: true,
        }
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

    /// The inverse of [`View::px_from_world`]: the world point (metres) under a pixel-frame
    /// point (origin top-left, y down), for picking what the pointer is on.
    pub fn world_from_px(&self, p_in_px: [f64; 2]) -> [f64; 2] {
        let [cx, cy] = self.center_in_world_m;
        [
            cx + (p_in_px[0] - self.size_px[0] as f64 / 2.0) / self.px_per_m,
            cy - (p_in_px[1] - self.size_px[1] as f64 / 2.0) / self.px_per_m,
        ]
    }
}

#[cfg(test)]
mod view_tests {
    use super::*;

    #[test]
    fn world_from_px_inverts_px_from_world() {
        let view = View {
            center_in_world_m: [3.0, -1.5],
            px_per_m: 37.5,
            size_px: [1280, 800],
        };
        // The image centre shows the view centre; +y in the world is up the image.
        assert_eq!(view.px_from_world([3.0, -1.5]), [640.0, 400.0]);
        assert_eq!(view.world_from_px([640.0, 400.0 - 37.5]), [3.0, -0.5]);
        for p in [[0.0, 0.0], [-12.25, 7.5], [100.0, -33.0]] {
            let back = view.world_from_px(view.px_from_world(p));
            // Round trip through one multiply and one divide: a few ulps of the coordinates.
            for k in 0..2 {
                assert!(
                    (back[k] - p[k]).abs() < 1e-12 * (1.0 + p[k].abs()),
                    "{p:?} -> {back:?}"
                );
            }
        }
    }
}
