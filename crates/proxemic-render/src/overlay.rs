//! The frame's text and screen-space furniture, laid out in pixels without a GPU: the title
//! band across the top, the caption band across the bottom, the time stamp (top left), the
//! scale bar (bottom left), the legend (top right) and the labels, each on a light backing
//! box. [`layout`] gives what the renderer draws; tests read its rectangles.
//!
//! Label placement ([`place`]): labels are taken in the frame's order (its priority). Each
//! tries the eight spots round each of its anchors (right, above right, above, above left,
//! left, below left, below, below right, at the label's clearance from the anchor) and takes
//! the first spot that lies inside the free area and overlaps neither a box already placed
//! (furniture or an earlier label) nor a keep-clear disc (a robot). A label with no free spot
//! is dropped, not drawn over something: the legend still names its colour.

use crate::text;
use proxemic_frame::{Frame, Rgba, Swatch, View, palette};

/// A rectangle in the pixel frame: `[x0, y0, x1, y1]`, x0 <= x1, y0 <= y1.
pub type RectPx = [f64; 4];

/// What a backing box holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Item {
    /// The title band.
    Title,
    /// The caption band.
    Caption,
    /// The time stamp.
    TimeStamp,
    /// The scale bar and its length.
    ScaleBar,
    /// The legend.
    Legend,
    /// `frame.labels[i]`.
    Label(usize),
}

/// One line of text to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct TextRun {
    /// The text.
    pub text: String,
    /// The left end of its baseline, whole pixels.
    pub origin_px: [f64; 2],
    /// Font size, pixels.
    pub size_px: f32,
    /// Colour.
    pub color: Rgba,
}

/// A straight flat-ended stroke in pixels (the scale bar, legend swatches).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// Start, pixels.
    pub from_px: [f64; 2],
    /// End, pixels.
    pub to_px: [f64; 2],
    /// Half the width, pixels.
    pub half_width_px: f64,
    /// Colour.
    pub color: Rgba,
}

/// Everything drawn over the scene, in drawing order: boxes, then strokes, then text.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Overlay {
    /// Backing boxes and what each holds.
    pub boxes: Vec<(Item, RectPx)>,
    /// Strokes over the boxes.
    pub strokes: Vec<Stroke>,
    /// Lines of text over both.
    pub runs: Vec<TextRun>,
    /// Indices of `frame.labels` that found no free spot.
    pub dropped_labels: Vec<usize>,
}

/// The colour of backing boxes: near-white, translucent enough to hint at what is beneath.
pub const BACKING: Rgba = Rgba([1.0, 1.0, 1.0, 0.85]);

/// The body text size for an overlay area `height_px` tall: 1/30 of it from 11 to 20 px,
/// and never under 2.1 % of it (23 px at 1080, 45 px at 2160), so that a projected image
/// reads from the back of a room.
pub fn text_size_px(height_px: f64) -> f32 {
    scaled_text_size_px(height_px, 1.0)
}

/// [`text_size_px`] times `scale` (`Frame::font_scale`), 8 px at the least.
pub fn scaled_text_size_px(height_px: f64, scale: f64) -> f32 {
    let base = (height_px / 30.0).clamp(11.0, 20.0).max(0.021 * height_px);
    (base * scale).max(8.0).round() as f32
}

/// A label waiting for a spot: its box size and where it may go, in pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct LabelBox {
    /// `[width, height]` of the backing box, pixels.
    pub size_px: [f64; 2],
    /// Anchor points, most preferred first.
    pub anchors_px: Vec<[f64; 2]>,
    /// Distance kept from the anchor, pixels.
    pub clearance_px: f64,
}

/// Whether two rectangles share interior (touching edges do not overlap).
pub fn overlaps(a: &RectPx, b: &RectPx) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Whether a rectangle reaches inside a disc.
pub fn overlaps_disc(r: &RectPx, center_px: [f64; 2], radius_px: f64) -> bool {
    let x = center_px[0].clamp(r[0], r[2]);
    let y = center_px[1].clamp(r[1], r[3]);
    (x - center_px[0]).hypot(y - center_px[1]) < radius_px
}

/// Gap between a label and its anchor's clearance circle, pixels.
const GAP_PX: f64 = 2.0;

/// Places `labels` greedily (see the module's rule): the spot of each, `None` for a dropped
/// one. `blocked` are boxes already on the image, `keep_clear` discs (centre, radius in
/// pixels) and `area` the rectangle labels must stay inside.
pub fn place(
    labels: &[LabelBox],
    blocked: &[RectPx],
    keep_clear: &[([f64; 2], f64)],
    area: RectPx,
) -> Vec<Option<RectPx>> {
    const D: f64 = std::f64::consts::FRAC_1_SQRT_2;
    const DIRECTIONS: [[f64; 2]; 8] = [
        [1.0, 0.0],
        [D, -D],
        [0.0, -1.0],
        [-D, -D],
        [-1.0, 0.0],
        [-D, D],
        [0.0, 1.0],
        [D, D],
    ];
    let mut grid = Grid::new(area);
    for r in blocked {
        grid.insert(Shape::Rect(*r));
    }
    for &(c, rad) in keep_clear {
        grid.insert(Shape::Disc(c, rad));
    }
    let mut out = Vec::with_capacity(labels.len());
    for label in labels {
        let [w, h] = label.size_px;
        let spot = label.anchors_px.iter().find_map(|p| {
            DIRECTIONS.iter().find_map(|&[dx, dy]| {
                let d = label.clearance_px + GAP_PX;
                let q = [p[0] + d * dx, p[1] + d * dy];
                let side = |q: f64, u: f64, len: f64| {
                    if u > 0.1 {
                        q
                    } else if u < -0.1 {
                        q - len
                    } else {
                        q - len / 2.0
                    }
                };
                // Whole pixels, so the text in the box is crisp.
                let x0 = side(q[0], dx, w).round();
                let y0 = side(q[1], dy, h).round();
                let r = [x0, y0, x0 + w, y0 + h];
                let inside =
                    r[0] >= area[0] && r[1] >= area[1] && r[2] <= area[2] && r[3] <= area[3];
                (inside && !grid.hits(&r)).then_some(r)
            })
        });
        if let Some(r) = spot {
            grid.insert(Shape::Rect(r));
        }
        out.push(spot);
    }
    out
}

/// Something a label may not overlap.
#[derive(Debug, Clone, Copy)]
enum Shape {
    Rect(RectPx),
    Disc([f64; 2], f64),
}

impl Shape {
    fn bounds(&self) -> RectPx {
        match *self {
            Shape::Rect(r) => r,
            Shape::Disc([x, y], r) => [x - r, y - r, x + r, y + r],
        }
    }

    fn hit_by(&self, r: &RectPx) -> bool {
        match *self {
            Shape::Rect(s) => overlaps(r, &s),
            Shape::Disc(c, rad) => overlaps_disc(r, c, rad),
        }
    }
}

/// Shapes bucketed in square cells over the area, so a candidate spot is checked against
/// its neighbours only (a crowd of a thousand named people stays cheap).
struct Grid {
    origin: [f64; 2],
    columns: usize,
    rows: usize,
    shapes: Vec<Shape>,
    cells: Vec<Vec<u32>>,
}

/// Side of a grid cell, pixels: a few label heights.
const CELL_PX: f64 = 48.0;

impl Grid {
    fn new(area: RectPx) -> Grid {
        let columns = ((area[2] - area[0]) / CELL_PX).ceil().max(1.0) as usize;
        let rows = ((area[3] - area[1]) / CELL_PX).ceil().max(1.0) as usize;
        Grid {
            origin: [area[0], area[1]],
            columns,
            rows,
            shapes: Vec::new(),
            cells: vec![Vec::new(); columns * rows],
        }
    }

    /// The cells `r` touches (clamped to the grid: shapes beyond it sit in its edge cells).
    fn cells_of(&self, r: &RectPx) -> impl Iterator<Item = usize> + use<> {
        let cell =
            |v: f64, o: f64, n: usize| (((v - o) / CELL_PX).floor().max(0.0) as usize).min(n - 1);
        let (c0, c1) = (
            cell(r[0], self.origin[0], self.columns),
            cell(r[2], self.origin[0], self.columns),
        );
        let (r0, r1) = (
            cell(r[1], self.origin[1], self.rows),
            cell(r[3], self.origin[1], self.rows),
        );
        let columns = self.columns;
        (r0..=r1).flat_map(move |row| (c0..=c1).map(move |col| row * columns + col))
    }

    fn insert(&mut self, shape: Shape) {
        let index = self.shapes.len() as u32;
        self.shapes.push(shape);
        for c in self.cells_of(&shape.bounds()).collect::<Vec<_>>() {
            self.cells[c].push(index);
        }
    }

    fn hits(&self, r: &RectPx) -> bool {
        self.cells_of(r).any(|c| {
            self.cells[c]
                .iter()
                .any(|&i| self.shapes[i as usize].hit_by(r))
        })
    }
}

/// The largest 1, 2 or 5 times a power of ten that is at most `max_m` (at least 1 mm).
pub fn nice_length_m(max_m: f64) -> f64 {
    let max_m = max_m.max(1e-3);
    let decade = 10f64.powf(max_m.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|k| k * decade)
        .find(|&l| l <= max_m * (1.0 + 1e-9))
        .unwrap_or(decade)
}

/// A length for the scale bar: whole metres plain, fractions without trailing zeros.
pub fn format_length_m(length_m: f64) -> String {
    if length_m >= 1.0 {
        format!("{length_m:.0}")
    } else {
        let s = format!("{length_m:.3}");
        s.trim_end_matches('0').to_string()
    }
}

/// Builds text lines into a box whose top-left is `at`.
struct Block {
    size_px: f32,
    pad_px: f64,
    ascent_px: f64,
    line_px: f64,
}

impl Block {
    fn new(size_px: f32) -> Block {
        let m = text::metrics(size_px);
        Block {
            size_px,
            pad_px: (size_px as f64 * 0.3).round().max(2.0),
            ascent_px: m.ascent_px,
            line_px: m.line_height_px,
        }
    }

    fn height_px(&self, lines: usize) -> f64 {
        lines as f64 * self.line_px + 2.0 * self.pad_px
    }

    /// The run of line `i` of a box at `[x0, y0]` with its text starting at `x_px`.
    fn run(&self, text: &str, x_px: f64, y0: f64, i: usize, color: Rgba) -> TextRun {
        TextRun {
            text: text.to_string(),
            origin_px: [
                x_px.round(),
                (y0 + self.pad_px + i as f64 * self.line_px + self.ascent_px).round(),
            ],
            size_px: self.size_px,
            color,
        }
    }
}

/// A band across `[x0, x1]` holding `text` wrapped to fit, centred; shrunk (down to 11 px)
/// until it takes at most two lines. Returns the band's height.
fn band(
    out: &mut Overlay,
    item: Item,
    text: &str,
    size_px: f32,
    x0: f64,
    x1: f64,
    top_or_bottom: Result<f64, f64>,
) -> f64 {
    let mut size = size_px;
    let (block, lines) = loop {
        let block = Block::new(size);
        let lines = text::wrap(text, size, x1 - x0 - 2.0 * block.pad_px);
        let fits = lines.len() <= 2
            && lines
                .iter()
                .all(|l| text::width_px(l, size) <= x1 - x0 - 2.0 * block.pad_px);
        if fits || size <= 11.0 {
            break (block, lines);
        }
        size -= 1.0;
    };
    let h = block.height_px(lines.len());
    let y0 = match top_or_bottom {
        Ok(top) => top,
        Err(bottom) => bottom - h,
    };
    out.boxes.push((item, [x0, y0, x1, y0 + h]));
    for (i, line) in lines.iter().enumerate() {
        let w = text::width_px(line, size);
        out.runs
            .push(block.run(line, (x0 + x1 - w) / 2.0, y0, i, palette::BLACK));
    }
    h
}

/// The arena's rectangle in the pixel frame (`frame.bounds_in_world_m` seen through `view`).
pub fn arena_rect_px(frame: &Frame, view: &View) -> RectPx {
    let [x0, y0, x1, y1] = frame.bounds_in_world_m;
    let a = view.px_from_world([x0, y0]);
    let b = view.px_from_world([x1, y1]);
    [
        a[0].min(b[0]),
        a[1].min(b[1]),
        a[0].max(b[0]),
        a[1].max(b[1]),
    ]
}

/// The bounding boxes of `frame`'s shapes in pixels: a disc's square, a line's, and a trace's
/// in runs of a few segments (so that a long trace does not box the whole scene).
pub fn shape_boxes(frame: &Frame, view: &View) -> Vec<RectPx> {
    let bbox = |points: &mut dyn Iterator<Item = [f64; 2]>, half: f64| -> Option<RectPx> {
        let mut r: Option<RectPx> = None;
        for p in points {
            let q = view.px_from_world(p);
            r = Some(match r {
                None => [q[0], q[1], q[0], q[1]],
                Some(r) => [
                    r[0].min(q[0]),
                    r[1].min(q[1]),
                    r[2].max(q[0]),
                    r[3].max(q[1]),
                ],
            });
        }
        r.map(|r| [r[0] - half, r[1] - half, r[2] + half, r[3] + half])
    };
    let mut out = Vec::new();
    for d in &frame.discs {
        let c = view.px_from_world(d.center_in_world_m);
        let r = d.radius_m * view.px_per_m + d.stroke_px as f64;
        out.push([c[0] - r, c[1] - r, c[0] + r, c[1] + r]);
    }
    for l in &frame.lines {
        let half = if l.width_in_m {
            l.width * view.px_per_m / 2.0
        } else {
            l.width / 2.0
        };
        out.extend(bbox(
            &mut [l.from_in_world_m, l.to_in_world_m].into_iter(),
            half,
        ));
    }
    for p in &frame.polylines {
        let half = p.width_px / 2.0;
        for run in p.points_in_world_m.windows(5).step_by(4) {
            out.extend(bbox(&mut run.iter().copied(), half));
        }
        if p.points_in_world_m.len() < 5 {
            out.extend(bbox(&mut p.points_in_world_m.iter().copied(), half));
        }
    }
    out
}

/// How many of `boxes` (from [`shape_boxes`]) reach into `r`.
pub fn shapes_under(boxes: &[RectPx], r: &RectPx) -> usize {
    boxes.iter().filter(|b| overlaps(b, r)).count()
}

/// Where the legend of `size_px` goes inside `area` (margins off), clear of the furniture in
/// `blocked`: the first corner (top right, top left, bottom right, bottom left) outside the
/// arena; else the spot nearest a corner, in that order, over no shape (the legend steps in
/// from each corner 8 pixels at a time); else the clear corner over the fewest shapes.
pub fn legend_spot(
    frame: &Frame,
    view: &View,
    size_px: [f64; 2],
    area: RectPx,
    blocked: &[RectPx],
) -> RectPx {
    let [w, h] = size_px;
    let [ax0, ay0, ax1, ay1] = area;
    // A corner's rectangle moved `dx`, `dy` pixels in from it.
    let at = |corner: usize, dx: f64, dy: f64| -> RectPx {
        let (x0, y0) = match corner {
            0 => (ax1 - w - dx, ay0 + dy),
            1 => (ax0 + dx, ay0 + dy),
            2 => (ax1 - w - dx, ay1 - h - dy),
            _ => (ax0 + dx, ay1 - h - dy),
        };
        [x0, y0, x0 + w, y0 + h]
    };
    let inside = |r: &RectPx| r[0] >= ax0 && r[1] >= ay0 && r[2] <= ax1 && r[3] <= ay1;
    let free = |r: &RectPx| inside(r) && !blocked.iter().any(|b| overlaps(b, r));
    let corners: Vec<RectPx> = (0..4).map(|c| at(c, 0.0, 0.0)).collect();
    let arena = arena_rect_px(frame, view);
    if let Some(c) = corners.iter().find(|c| free(c) && !overlaps(&arena, c)) {
        return *c;
    }
    let boxes = shape_boxes(frame, view);
    // Steps of 8 pixels across the whole area: spots near a corner first.
    let step = 8.0;
    let (nx, ny) = (
        ((ax1 - ax0 - w) / step).max(0.0) as usize + 1,
        ((ay1 - ay0 - h) / step).max(0.0) as usize + 1,
    );
    let mut offsets: Vec<(f64, f64)> = (0..nx)
        .flat_map(|i| (0..ny).map(move |j| (i as f64 * step, j as f64 * step)))
        .collect();
    offsets.sort_by(|a, b| (a.0 + a.1).total_cmp(&(b.0 + b.1)));
    for &(dx, dy) in &offsets {
        for corner in 0..4 {
            let r = at(corner, dx, dy);
            if free(&r) && shapes_under(&boxes, &r) == 0 {
                return r;
            }
        }
    }
    corners
        .iter()
        .filter(|c| free(c))
        .min_by_key(|c| shapes_under(&boxes, c))
        .copied()
        .unwrap_or(corners[0])
}

/// Lays out `frame`'s overlay for `view`: bands, stamp, scale bar, the labels in the space
/// left, then the legend where it covers none of them ([`legend_spot`]).
pub fn layout(frame: &Frame, view: &View) -> Overlay {
    let mut out = Overlay::default();
    let [ox0, mut oy0, ox1, mut oy1] =
        frame
            .overlay_rect_px
            .unwrap_or([0.0, 0.0, view.size_px[0] as f64, view.size_px[1] as f64]);
    let size = scaled_text_size_px(oy1 - oy0, frame.font_scale.unwrap_or(1.0));
    let block = Block::new(size);
    let margin_px = (size as f64 * 0.5).round();
    if let Some(title) = frame.title.as_deref().filter(|t| !t.trim().is_empty()) {
        oy0 += band(
            &mut out,
            Item::Title,
            title,
            (size * 1.25).round(),
            ox0,
            ox1,
            Ok(oy0),
        );
    }
    if let Some(caption) = frame.caption.as_deref().filter(|t| !t.trim().is_empty()) {
        oy1 -= band(&mut out, Item::Caption, caption, size, ox0, ox1, Err(oy1));
    }
    let ink = palette::BLACK;
    if let Some(t) = frame.time_s {
        let text = format!("{t:.2} s");
        let (x0, y0) = (ox0 + margin_px, oy0 + margin_px);
        let w = text::width_px(&text, size) + 2.0 * block.pad_px;
        out.boxes
            .push((Item::TimeStamp, [x0, y0, x0 + w, y0 + block.height_px(1)]));
        out.runs
            .push(block.run(&text, x0 + block.pad_px, y0, 0, ink));
    }
    if frame.scale_bar && view.px_per_m > 0.0 {
        let length_m = nice_length_m((ox1 - ox0) / 6.0 / view.px_per_m);
        let bar_px = length_m * view.px_per_m;
        let label = format!("{} m", format_length_m(length_m));
        let label_w = text::width_px(&label, size);
        let h = block.height_px(1);
        let (x0, y1) = (ox0 + margin_px, oy1 - margin_px);
        let y0 = y1 - h;
        let w = block.pad_px * 3.0 + bar_px + label_w;
        out.boxes.push((Item::ScaleBar, [x0, y0, x0 + w, y1]));
        // The bar sits on the text's baseline, ticks rising a third of the line.
        let run = block.run(&label, x0 + 2.0 * block.pad_px + bar_px, y0, 0, ink);
        let base = run.origin_px[1];
        let bx = x0 + block.pad_px;
        let tick = (block.line_px / 3.0).round();
        for (from, to) in [
            ([bx, base], [bx + bar_px, base]),
            ([bx, base + 1.0], [bx, base - tick]),
            ([bx + bar_px, base + 1.0], [bx + bar_px, base - tick]),
        ] {
            out.strokes.push(Stroke {
                from_px: from,
                to_px: to,
                half_width_px: 1.0,
                color: ink,
            });
        }
        out.runs.push(run);
    }
    if !frame.labels.is_empty() {
        let boxes: Vec<LabelBox> = frame
            .labels
            .iter()
            .map(|l| LabelBox {
                size_px: [
                    text::width_px(&l.text, size) + 2.0 * block.pad_px,
                    block.height_px(1),
                ],
                anchors_px: l
                    .anchors_in_world_m
                    .iter()
                    .map(|&p| view.px_from_world(p))
                    .collect(),
                clearance_px: l.clearance_m * view.px_per_m,
            })
            .collect();
        let keep_clear: Vec<([f64; 2], f64)> = frame
            .keep_clear
            .iter()
            .map(|k| {
                (
                    view.px_from_world(k.center_in_world_m),
                    k.radius_m * view.px_per_m,
                )
            })
            .collect();
        let blocked: Vec<RectPx> = out.boxes.iter().map(|(_, r)| *r).collect();
        let spots = place(&boxes, &blocked, &keep_clear, [ox0, oy0, ox1, oy1]);
        for (i, (label, spot)) in frame.labels.iter().zip(spots).enumerate() {
            match spot {
                Some(r) => {
                    out.boxes.push((Item::Label(i), r));
                    out.runs.push(block.run(
                        &label.text,
                        r[0] + block.pad_px,
                        r[1],
                        0,
                        label.color,
                    ));
                }
                None => out.dropped_labels.push(i),
            }
        }
    }
    // The legend last, where no label went: a label never gives way to it.
    if !frame.legend.is_empty() {
        let swatch_px = (block.line_px * 0.7).round();
        let text_w = frame
            .legend
            .iter()
            .map(|e| text::width_px(&e.text, size))
            .fold(0.0, f64::max);
        let w = 3.0 * block.pad_px + swatch_px + text_w;
        let h = block.height_px(frame.legend.len());
        let blocked: Vec<RectPx> = out.boxes.iter().map(|(_, r)| *r).collect();
        let spot = legend_spot(
            frame,
            view,
            [w, h],
            [
                ox0 + margin_px,
                oy0 + margin_px,
                ox1 - margin_px,
                oy1 - margin_px,
            ],
            &blocked,
        );
        let [x0, y0, _, _] = spot;
        out.boxes.push((Item::Legend, spot));
        for (i, e) in frame.legend.iter().enumerate() {
            let run = block.run(
                &e.text,
                x0 + 2.0 * block.pad_px + swatch_px,
                y0,
                i,
                palette::BLACK,
            );
            let top = y0 + block.pad_px + i as f64 * block.line_px;
            let mid = (top + block.line_px / 2.0).round();
            let (sx0, sx1) = (x0 + block.pad_px, x0 + block.pad_px + swatch_px);
            let color = e.color.with_alpha(e.color.0[3].max(0.6));
            let mut stroke = |from_px, to_px, half_width_px| {
                out.strokes.push(Stroke {
                    from_px,
                    to_px,
                    half_width_px,
                    color,
                })
            };
            let half = swatch_px / 2.0;
            match e.swatch {
                Swatch::Fill => stroke([sx0, mid], [sx1, mid], half),
                Swatch::Line => stroke([sx0, mid], [sx1, mid], 1.5),
                Swatch::Ring => {
                    let (t, b) = (mid - half + 1.0, mid + half - 1.0);
                    stroke([sx0, t], [sx1, t], 1.0);
                    stroke([sx0, b], [sx1, b], 1.0);
                    stroke([sx0 + 1.0, t], [sx0 + 1.0, b], 1.0);
                    stroke([sx1 - 1.0, t], [sx1 - 1.0, b], 1.0);
                }
            }
            out.runs.push(run);
        }
    }
    out
}

#[cfg(test)]
mod tests;
