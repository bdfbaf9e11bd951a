//! The wgpu part: a [`Renderer`] that draws a [`Frame`] into any `&wgpu::TextureView`, so a
//! window's surface and an offscreen texture share one path. All discs go in one draw, all
//! polylines (traces) in one indexed triangle list and all lines in one draw; discs and lines are
//! signed-distance quads and strips carry their distance across, all antialiased in the
//! fragment shader (see `shapes.wgsl`). A quad is six vertices of a triangle list, each
//! carrying its shape's record, not an instance: Mesa's CPU rasterisers run the whole
//! vertex pipeline once per instance, which cost about 5 us per shape. The overlay ([`crate::overlay`]: backing boxes,
//! strokes, text) follows in the same pass: boxes and strokes as lines, then every glyph in a
//! last draw of quads that reads the glyph atlas ([`crate::text`]).

use crate::overlay::{self, TextRun};
use crate::text::GlyphAtlas;
use bytemuck::{Pod, Zeroable};
use proxemic_frame::{Camera, Frame, Rgba, View};

/// One disc or ring as the shader reads it (each vertex of its quad carries one).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct DiscInstance {
    /// Centre in the pixel frame (origin top-left, y down).
    pub center_px: [f32; 2],
    /// Radius to the middle of the outline, pixels.
    pub radius_px: f32,
    /// Outline width, pixels.
    pub stroke_px: f32,
    /// Fill colour, straight alpha, in the target's encoding.
    pub fill: [f32; 4],
    /// Outline colour, straight alpha, in the target's encoding.
    pub stroke: [f32; 4],
    /// Number of dashes (0 = solid).
    pub dashes: f32,
    /// The end of the rim mark relative to the centre, pixels (the mark starts at the centre).
    pub mark_px: [f32; 2],
    /// Half the rim mark's width, pixels (0 = no mark).
    pub mark_half_width_px: f32,
    /// The rim mark's colour, straight alpha, in the target's encoding.
    pub mark: [f32; 4],
}

/// One line as the shader reads it.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct LineInstance {
    /// Start in the pixel frame.
    pub from_px: [f32; 2],
    /// End in the pixel frame.
    pub to_px: [f32; 2],
    /// Half the width, pixels.
    pub half_width_px: f32,
    /// 1 for round caps, 0 for flat ends.
    pub round: f32,
    /// Colour, straight alpha, in the target's encoding.
    pub color: [f32; 4],
}

/// One vertex of a polyline's strip: a corner on one side of a point.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct StripVertex {
    /// Position in the pixel frame.
    pub pos_px: [f32; 2],
    /// Distance from the polyline's middle across it, pixels (signed, at the strip's edge).
    pub across_px: f32,
    /// Half the width, pixels.
    pub half_width_px: f32,
    /// Colour, straight alpha, in the target's encoding.
    pub color: [f32; 4],
}

/// One glyph as the shader reads it: a quad of exactly its atlas entry's size.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct GlyphInstance {
    /// Top-left corner in the pixel frame, whole pixels.
    pub origin_px: [f32; 2],
    /// Size, pixels.
    pub size_px: [f32; 2],
    /// Top-left texel of the glyph in the atlas.
    pub atlas_px: [f32; 2],
    /// Colour, straight alpha, in the target's encoding.
    pub color: [f32; 4],
}

/// The instances of one image: what [`Renderer::encode`] uploads.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Instances {
    /// Discs, in drawing order.
    pub discs: Vec<DiscInstance>,
    /// Every polyline's strip, in drawing order (over the discs): the vertices...
    pub strip: Vec<StripVertex>,
    /// ...and three indices into them per triangle (one triangle list for all polylines).
    pub strip_indices: Vec<u32>,
    /// Lines, in drawing order (over the discs): the scene's, then the overlay's boxes and
    /// strokes.
    pub lines: Vec<LineInstance>,
    /// The overlay's text, drawn last (the renderer turns it into [`GlyphInstance`]s).
    pub text: Vec<TextRun>,
}

fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A colour in the target's encoding: sRGB targets expect linear values in the shader.
fn encode(c: Rgba, linear: bool) -> [f32; 4] {
    let [r, g, b, a] = c.0;
    if linear {
        [srgb_to_linear(r), srgb_to_linear(g), srgb_to_linear(b), a]
    } else {
        [r, g, b, a]
    }
}

/// How far a simplified polyline may stray from the points it drops, pixels: a quarter
/// pixel moves an antialiased edge by less than a quarter of its ramp.
const SIMPLIFY_PX: f64 = 0.25;
/// How far the alpha blended between kept points may stray from a dropped point's own.
const SIMPLIFY_ALPHA: f32 = 1.0 / 64.0;
/// At most this many points are dropped in a row (bounds the cost of a long straight run).
const SIMPLIFY_RUN: usize = 64;

/// Drops the points of `points` that the segment between their kept neighbours passes
/// within [`SIMPLIFY_PX`] of, with an alpha within [`SIMPLIFY_ALPHA`] of theirs (greedy:
/// each kept point's segment is stretched over as many as stay close). A crowd's traces
/// sampled every few pixels become a few segments each: on a CPU rasteriser the cost of a
/// strip is per triangle.
fn simplify(points: &[([f64; 2], [f32; 4])]) -> Vec<([f64; 2], [f32; 4])> {
    let n = points.len();
    if n <= 2 {
        return points.to_vec();
    }
    // Whether every point strictly between `a` and `b` lies close to the segment a-b.
    let close = |a: usize, b: usize| {
        let (pa, pb) = (points[a].0, points[b].0);
        let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
        let len2 = dx * dx + dy * dy;
        (a + 1..b).all(|k| {
            let q = points[k].0;
            let t = (((q[0] - pa[0]) * dx + (q[1] - pa[1]) * dy) / len2).clamp(0.0, 1.0);
            let (ex, ey) = (pa[0] + t * dx - q[0], pa[1] + t * dy - q[1]);
            let alpha = points[a].1[3] + (points[b].1[3] - points[a].1[3]) * t as f32;
            ex * ex + ey * ey <= SIMPLIFY_PX * SIMPLIFY_PX
                && (alpha - points[k].1[3]).abs() <= SIMPLIFY_ALPHA
        })
    };
    let mut out = vec![points[0]];
    let mut anchor = 0;
    for b in 2..n {
        if b - anchor > SIMPLIFY_RUN || !close(anchor, b) {
            anchor = b - 1;
            out.push(points[anchor]);
        }
    }
    out.push(points[n - 1]);
    out
}

/// Miter joints longer than this many half widths are cut short (a polyline turning back
/// on itself would otherwise spike).
const MITER_LIMIT: f64 = 4.0;

/// Appends the strip of the polyline through `points_px` (with a straight-alpha colour per
/// point) to `out`: two vertices per point, one each side, mitred at the joints so that no
/// two segments overlap; and two triangles per segment to `indices`. Polylines share one
/// triangle list without joining triangles (in a triangle strip they would be triangles of
/// no area, which a CPU rasteriser still sets up: two thirds of a crowd's). Points within
/// 1/100 pixel of the previous one are merged into it, and the rest simplified (`simplify`).
pub fn push_strip(
    out: &mut Vec<StripVertex>,
    indices: &mut Vec<u32>,
    points_px: &[([f64; 2], [f32; 4])],
    half_width_px: f64,
) {
    let mut kept: Vec<([f64; 2], [f32; 4])> = Vec::with_capacity(points_px.len());
    for &(p, c) in points_px {
        match kept.last_mut() {
            Some((q, qc)) if (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) < 1e-4 => {
                (*q, *qc) = (p, c)
            }
            _ => kept.push((p, c)),
        }
    }
    if kept.len() < 2 {
        return;
    }
    let kept = simplify(&kept);
    let unit = |a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let len = dx.hypot(dy);
        [dx / len, dy / len]
    };
    // The antialiasing ramp reaches half a pixel beyond the edge, as in `line_vs`.
    let ext = half_width_px.max(0.5) + 0.5;
    let first = out.len();
    let n = kept.len();
    for i in 0..n {
        let (p, color) = kept[i];
        let d_in = (i > 0).then(|| unit(kept[i - 1].0, p));
        let d_out = (i + 1 < n).then(|| unit(p, kept[i + 1].0));
        // The joint's normal bisects the segments' normals; its offset grows as 1/cos of
        // half the turn so that both segments keep their width.
        let (normal, scale) = match (d_in, d_out) {
            (Some(a), Some(b)) => {
                let (tx, ty) = (a[0] + b[0], a[1] + b[1]);
                let len = tx.hypot(ty);
                if len < 1e-6 {
                    ([-a[1], a[0]], 1.0)
                } else {
                    let m = [-ty / len, tx / len];
                    let cos = m[0] * -a[1] + m[1] * a[0];
                    (m, (1.0 / cos.max(1.0 / MITER_LIMIT)))
                }
            }
            (Some(d), None) | (None, Some(d)) => ([-d[1], d[0]], 1.0),
            (None, None) => unreachable!("a strip has at least two points"),
        };
        for side in [1.0, -1.0] {
            let off = side * ext * scale;
            out.push(StripVertex {
                pos_px: [
                    (p[0] + normal[0] * off) as f32,
                    (p[1] + normal[1] * off) as f32,
                ],
                across_px: (side * ext) as f32,
                half_width_px: half_width_px as f32,
                color,
            });
        }
    }
    for i in 0..n - 1 {
        let k = (first + 2 * i) as u32;
        indices.extend_from_slice(&[k, k + 1, k + 2, k + 2, k + 1, k + 3]);
    }
}

/// Maps `frame` through `view` into pixel-space instances, adding the overlay (title,
/// caption, time stamp, scale bar, legend, labels; see [`overlay::layout`]) in screen space.
/// `linear` converts colours for an sRGB target.
pub fn instances(frame: &Frame, view: &View, linear: bool) -> Instances {
    instances_with(frame, view, &overlay::layout(frame, view), linear)
}

/// [`instances`] with the overlay laid out already.
fn instances_with(frame: &Frame, view: &View, o: &overlay::Overlay, linear: bool) -> Instances {
    let px = |p: [f64; 2]| {
        let q = view.px_from_world(p);
        [q[0] as f32, q[1] as f32]
    };
    let mut out = Instances {
        discs: Vec::with_capacity(frame.discs.len()),
        strip: Vec::new(),
        strip_indices: Vec::new(),
        lines: Vec::with_capacity(frame.lines.len() + o.boxes.len() + o.strokes.len()),
        text: Vec::new(),
    };
    for d in &frame.discs {
        let center_px = px(d.center_in_world_m);
        let (mark_px, mark_half_width_px, mark) = match &d.mark {
            Some(m) => {
                let [dx, dy] = m.direction_in_world;
                let c = d.center_in_world_m;
                let end = px([c[0] + dx * d.radius_m, c[1] + dy * d.radius_m]);
                (
                    [end[0] - center_px[0], end[1] - center_px[1]],
                    m.width_px / 2.0,
                    encode(m.color, linear),
                )
            }
            None => ([0.0; 2], 0.0, [0.0; 4]),
        };
        out.discs.push(DiscInstance {
            center_px,
            radius_px: (d.radius_m * view.px_per_m) as f32,
            stroke_px: d.stroke_px,
            fill: encode(d.fill, linear),
            stroke: encode(d.stroke, linear),
            dashes: d.dashes as f32,
            mark_px,
            mark_half_width_px,
            mark,
        });
    }
    let mut points: Vec<([f64; 2], [f32; 4])> = Vec::new();
    for p in &frame.polylines {
        points.clear();
        points.extend(p.points_in_world_m.iter().zip(&p.alphas).map(|(&at, &a)| {
            let c = p.color.with_alpha(p.color.0[3] * a);
            (view.px_from_world(at), encode(c, linear))
        }));
        push_strip(
            &mut out.strip,
            &mut out.strip_indices,
            &points,
            p.width_px / 2.0,
        );
    }
    for l in &frame.lines {
        let width_px = if l.width_in_m {
            l.width * view.px_per_m
        } else {
            l.width
        };
        out.lines.push(LineInstance {
            from_px: px(l.from_in_world_m),
            to_px: px(l.to_in_world_m),
            half_width_px: (width_px / 2.0) as f32,
            round: if l.round { 1.0 } else { 0.0 },
            color: encode(l.color, linear),
        });
    }
    let f32s = |p: [f64; 2]| [p[0] as f32, p[1] as f32];
    // A box is a flat-ended line along its middle row, as thick as the box is tall.
    for (_, [x0, y0, x1, y1]) in &o.boxes {
        let mid = (y0 + y1) / 2.0;
        out.lines.push(LineInstance {
            from_px: f32s([*x0, mid]),
            to_px: f32s([*x1, mid]),
            half_width_px: ((y1 - y0) / 2.0) as f32,
            round: 0.0,
            color: encode(overlay::BACKING, linear),
        });
    }
    for s in &o.strokes {
        out.lines.push(LineInstance {
            from_px: f32s(s.from_px),
            to_px: f32s(s.to_px),
            half_width_px: s.half_width_px as f32,
            round: 0.0,
            color: encode(s.color, linear),
        });
    }
    out.text = o
        .runs
        .iter()
        .map(|r| TextRun {
            color: Rgba(encode(r.color, linear)),
            ..r.clone()
        })
        .collect();
    out
}

/// The uniform block of `shapes.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Globals {
    size_px: [f32; 2],
    _pad: [f32; 2],
}

/// A growable vertex (or index) buffer.
struct InstanceBuffer {
    buffer: wgpu::Buffer,
    capacity: usize,
    label: &'static str,
    usage: wgpu::BufferUsages,
}

impl InstanceBuffer {
    fn new(device: &wgpu::Device, label: &'static str, stride: usize, capacity: usize) -> Self {
        Self::with_usage(device, label, stride, capacity, wgpu::BufferUsages::VERTEX)
    }

    fn with_usage(
        device: &wgpu::Device,
        label: &'static str,
        stride: usize,
        capacity: usize,
        usage: wgpu::BufferUsages,
    ) -> Self {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (stride * capacity) as u64,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            buffer,
            capacity,
            label,
            usage,
        }
    }

    /// Uploads each of `items` [`QUAD_VERTICES`] times, the vertices of its quad.
    fn upload_quads<T: Pod>(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, items: &[T]) {
        let vertices: Vec<T> = items
            .iter()
            .flat_map(|&item| [item; QUAD_VERTICES as usize])
            .collect();
        self.upload(device, queue, &vertices);
    }

    fn upload<T: Pod>(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, items: &[T]) {
        if items.len() > self.capacity {
            // Grow by powers of two so a growing crowd reallocates rarely.
            *self = Self::with_usage(
                device,
                self.label,
                size_of::<T>(),
                items.len().next_power_of_two(),
                self.usage,
            );
        }
        if !items.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(items));
        }
    }
}

/// Vertices of a quad: two triangles of a triangle list (`quad_corner` in the shader).
const QUAD_VERTICES: u32 = 6;

/// Side of the glyph atlas, texels: room for a few thousand glyphs of label sizes.
const ATLAS_SIDE_PX: u32 = 1024;

/// Draws frames with five pipelines (solid and dashed discs, strips, lines, glyphs) into
/// textures of one format.
pub struct Renderer {
    format: wgpu::TextureFormat,
    disc_pipeline: wgpu::RenderPipeline,
    dashed_disc_pipeline: wgpu::RenderPipeline,
    strip_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    glyph_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    atlas: GlyphAtlas,
    atlas_texture: wgpu::Texture,
    atlas_bind_group: wgpu::BindGroup,
    discs: InstanceBuffer,
    strip: InstanceBuffer,
    strip_indices: InstanceBuffer,
    lines: InstanceBuffer,
    glyphs: InstanceBuffer,
    /// Discs, strip indices, lines and glyphs uploaded by the latest [`Renderer::prepare`].
    counts: [u32; 4],
    /// The uploaded discs as runs of solid or dashed ones, in drawing order: `(first, end,
    /// dashed)`, disc indices.
    disc_runs: Vec<(u32, u32, bool)>,
}

/// The discs of `discs` as runs of consecutive solid or dashed ones, `(first, end, dashed)`:
/// each run is one draw with its pipeline, so drawing order stays the list's.
fn disc_runs(discs: &[DiscInstance], runs: &mut Vec<(u32, u32, bool)>) {
    runs.clear();
    for (i, d) in discs.iter().enumerate() {
        let (i, dashed) = (i as u32, d.dashes > 0.0);
        match runs.last_mut() {
            Some((_, end, run_dashed)) if *run_dashed == dashed => *end = i + 1,
            _ => runs.push((i, i + 1, dashed)),
        }
    }
}

impl Renderer {
    /// Builds the pipelines for targets of `format` (an sRGB format gets linear colours).
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Renderer {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("proxemic shapes"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shapes.wgsl").into()),
        });
        let globals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("proxemic globals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("proxemic globals"),
            size: size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("proxemic globals"),
            layout: &globals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: globals.as_entire_binding(),
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("proxemic shapes"),
            bind_group_layouts: &[Some(&globals_layout)],
            immediate_size: 0,
        });
        let atlas_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("proxemic glyph atlas"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Texture {
                    sample_type: wgpu::TextureSampleType::Float { filterable: false },
                    view_dimension: wgpu::TextureViewDimension::D2,
                    multisampled: false,
                },
                count: None,
            }],
        });
        let glyph_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("proxemic glyphs"),
            bind_group_layouts: &[Some(&globals_layout), Some(&atlas_layout)],
            immediate_size: 0,
        });
        let atlas_texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("proxemic glyph atlas"),
            size: wgpu::Extent3d {
                width: ATLAS_SIDE_PX,
                height: ATLAS_SIDE_PX,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::R8Unorm,
            usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
            view_formats: &[],
        });
        let atlas_view = atlas_texture.create_view(&wgpu::TextureViewDescriptor::default());
        let atlas_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("proxemic glyph atlas"),
            layout: &atlas_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::TextureView(&atlas_view),
            }],
        });
        let disc_attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32, 2 => Float32, 3 => Float32x4, 4 => Float32x4, 5 => Float32,
            6 => Float32x2, 7 => Float32, 8 => Float32x4
        ];
        let strip_attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32, 2 => Float32, 3 => Float32x4
        ];
        let line_attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32, 3 => Float32, 4 => Float32x4
        ];
        let glyph_attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32x2, 3 => Float32x4
        ];
        let pipeline = |label,
                        layout: &wgpu::PipelineLayout,
                        vs,
                        fs,
                        stride: usize,
                        topology: wgpu::PrimitiveTopology,
                        attributes: &[wgpu::VertexAttribute]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: stride as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology,
                    ..Default::default()
                },
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let disc_pipeline = pipeline(
            "proxemic discs",
            &layout,
            "disc_vs",
            "disc_fs",
            size_of::<DiscInstance>(),
            wgpu::PrimitiveTopology::TriangleList,
            &disc_attributes,
        );
        let dashed_disc_pipeline = pipeline(
            "proxemic dashed discs",
            &layout,
            "disc_vs",
            "dashed_disc_fs",
            size_of::<DiscInstance>(),
            wgpu::PrimitiveTopology::TriangleList,
            &disc_attributes,
        );
        let strip_pipeline = pipeline(
            "proxemic strips",
            &layout,
            "strip_vs",
            "strip_fs",
            size_of::<StripVertex>(),
            wgpu::PrimitiveTopology::TriangleList,
            &strip_attributes,
        );
        let line_pipeline = pipeline(
            "proxemic lines",
            &layout,
            "line_vs",
            "line_fs",
            size_of::<LineInstance>(),
            wgpu::PrimitiveTopology::TriangleList,
            &line_attributes,
        );
        let glyph_pipeline = pipeline(
            "proxemic glyphs",
            &glyph_layout,
            "glyph_vs",
            "glyph_fs",
            size_of::<GlyphInstance>(),
            wgpu::PrimitiveTopology::TriangleList,
            &glyph_attributes,
        );
        Renderer {
            format,
            disc_pipeline,
            dashed_disc_pipeline,
            strip_pipeline,
            line_pipeline,
            glyph_pipeline,
            globals,
            bind_group,
            atlas: GlyphAtlas::new(ATLAS_SIDE_PX),
            atlas_texture,
            atlas_bind_group,
            discs: InstanceBuffer::new(
                device,
                "proxemic disc instances",
                size_of::<DiscInstance>(),
                256,
            ),
            strip: InstanceBuffer::new(
                device,
                "proxemic strip vertices",
                size_of::<StripVertex>(),
                1024,
            ),
            strip_indices: InstanceBuffer::with_usage(
                device,
                "proxemic strip indices",
                size_of::<u32>(),
                1024,
                wgpu::BufferUsages::INDEX,
            ),
            lines: InstanceBuffer::new(
                device,
                "proxemic line instances",
                size_of::<LineInstance>(),
                1024,
            ),
            glyphs: InstanceBuffer::new(
                device,
                "proxemic glyph instances",
                size_of::<GlyphInstance>(),
                512,
            ),
            counts: [0; 4],
            disc_runs: Vec::new(),
        }
    }

    /// The glyph quads of `runs`, rasterising glyphs the atlas lacks; a full atlas is
    /// cleared once and the frame's glyphs rasterised afresh.
    fn glyph_instances(&mut self, runs: &[TextRun]) -> Vec<GlyphInstance> {
        let mut cleared = false;
        'retry: loop {
            let mut out = Vec::new();
            for run in runs {
                let [x, y] = run.origin_px;
                for g in crate::text::layout_line(&run.text, run.size_px).glyphs {
                    let Some(e) = self.atlas.entry(g.id, run.size_px) else {
                        if cleared {
                            continue;
                        }
                        self.atlas.clear();
                        cleared = true;
                        continue 'retry;
                    };
                    if e.size_px[0] == 0 || e.size_px[1] == 0 {
                        continue;
                    }
                    out.push(GlyphInstance {
                        origin_px: [
                            (x as i32 + g.x_px + e.offset_px[0]) as f32,
                            (y as i32 + e.offset_px[1]) as f32,
                        ],
                        size_px: [e.size_px[0] as f32, e.size_px[1] as f32],
                        atlas_px: [e.origin_px[0] as f32, e.origin_px[1] as f32],
                        color: run.color.0,
                    });
                }
            }
            return out;
        }
    }

    /// Copies the atlas rectangles rasterised since the last frame to the GPU.
    fn upload_atlas(&mut self, queue: &wgpu::Queue) {
        let side = self.atlas.side_px();
        let (dirty, pixels) = self.atlas.take_dirty();
        for ([x, y], [w, h]) in dirty {
            if w == 0 || h == 0 {
                continue;
            }
            queue.write_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &self.atlas_texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                &pixels[(y * side + x) as usize..],
                wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(side),
                    rows_per_image: Some(h),
                },
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
            );
        }
    }

    /// The texture format this renderer draws into.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Uploads `frame` as seen by `camera` and records one render pass that clears `target`
    /// (of `size_px`, in this renderer's format) and draws the frame. The caller submits
    /// `encoder`; with one renderer, submit before encoding the next frame, because the
    /// instance buffers are rewritten.
    #[allow(clippy::too_many_arguments)]
    pub fn encode(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size_px: [u32; 2],
        frame: &Frame,
        camera: &Camera,
    ) {
        self.prepare(device, queue, size_px, frame, camera);
        let [r, g, b, a] = encode(frame.background, self.format.is_srgb());
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("proxemic frame"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: target,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color {
                        r: r as f64,
                        g: g as f64,
                        b: b as f64,
                        a: a as f64,
                    }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        self.draw(&mut pass);
    }

    /// The first half of [`Renderer::encode`], for a caller that owns the render pass (an
    /// egui paint callback): uploads `frame` as seen by `camera` on an area of `size_px`
    /// (the pass's viewport) and rasterises any new glyphs. Then [`Renderer::draw`].
    pub fn prepare(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        size_px: [u32; 2],
        frame: &Frame,
        camera: &Camera,
    ) {
        let linear = self.format.is_srgb();
        let view = View::new(camera, frame, size_px);
        let inst = instances(frame, &view, linear);
        let globals = Globals {
            size_px: [size_px[0] as f32, size_px[1] as f32],
            _pad: [0.0; 2],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        self.discs.upload_quads(device, queue, &inst.discs);
        disc_runs(&inst.discs, &mut self.disc_runs);
        self.strip.upload(device, queue, &inst.strip);
        self.strip_indices
            .upload(device, queue, &inst.strip_indices);
        self.lines.upload_quads(device, queue, &inst.lines);
        let glyphs = self.glyph_instances(&inst.text);
        self.upload_atlas(queue);
        self.glyphs.upload_quads(device, queue, &glyphs);
        self.counts = [
            inst.discs.len(),
            inst.strip_indices.len(),
            inst.lines.len(),
            glyphs.len(),
        ]
        .map(|n| n as u32);
    }

    /// The second half of [`Renderer::encode`]: draws what [`Renderer::prepare`] uploaded into
    /// `pass` (its target in this renderer's format), over what the pass holds (no clear:
    /// the frame's background is the caller's).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        let [discs, strip, lines, glyphs] = self.counts;
        pass.set_bind_group(0, &self.bind_group, &[]);
        if discs > 0 {
            pass.set_vertex_buffer(0, self.discs.buffer.slice(..));
            for &(first, end, dashed) in &self.disc_runs {
                pass.set_pipeline(if dashed {
                    &self.dashed_disc_pipeline
                } else {
                    &self.disc_pipeline
                });
                pass.draw(first * QUAD_VERTICES..end * QUAD_VERTICES, 0..1);
            }
        }
        if strip > 0 {
            pass.set_pipeline(&self.strip_pipeline);
            pass.set_vertex_buffer(0, self.strip.buffer.slice(..));
            pass.set_index_buffer(
                self.strip_indices.buffer.slice(..),
                wgpu::IndexFormat::Uint32,
            );
            pass.draw_indexed(0..strip, 0, 0..1);
        }
        if lines > 0 {
            pass.set_pipeline(&self.line_pipeline);
            pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
            pass.draw(0..lines * QUAD_VERTICES, 0..1);
        }
        if glyphs > 0 {
            pass.set_pipeline(&self.glyph_pipeline);
            pass.set_bind_group(1, &self.atlas_bind_group, &[]);
            pass.set_vertex_buffer(0, self.glyphs.buffer.slice(..));
            pass.draw(0..glyphs * QUAD_VERTICES, 0..1);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proxemic_frame::{Disc, Line, palette};

    #[test]
    fn strips_keep_their_width_round_a_corner_and_share_one_triangle_list() {
        let c = [1.0, 0.0, 0.0, 1.0];
        let (mut out, mut indices) = (Vec::new(), Vec::new());
        // A right angle: along +x, then +y (pixels), 2 px wide, so the strip's edges are 1.5 px
        // out (the coverage ramp ends half a pixel beyond the line's edge).
        push_strip(
            &mut out,
            &mut indices,
            &[([0.0, 0.0], c), ([10.0, 0.0], c), ([10.0, 10.0], c)],
            1.0,
        );
        assert_eq!(out.len(), 6);
        assert_eq!([out[0].pos_px, out[1].pos_px], [[0.0, 1.5], [0.0, -1.5]]);
        // The joint's corners lie on the bisector, at 1.5 px from both segments' middles.
        assert_eq!([out[2].pos_px, out[3].pos_px], [[8.5, 1.5], [11.5, -1.5]]);
        assert_eq!(out[4].pos_px, [8.5, 10.0]);
        assert!(out.iter().all(|v| v.across_px.abs() == 1.5));
        // Two triangles per segment, each side's corners paired along it.
        assert_eq!(indices, [0, 1, 2, 2, 1, 3, 2, 3, 4, 4, 3, 5]);
        // A second polyline adds its own triangles, none joining it to the first.
        push_strip(
            &mut out,
            &mut indices,
            &[([20.0, 0.0], c), ([30.0, 0.0], c)],
            1.0,
        );
        assert_eq!(out.len(), 6 + 4);
        assert_eq!(indices[12..], [6, 7, 8, 8, 7, 9]);
        // A polyline of one distinct point draws nothing.
        let before = (out.len(), indices.len());
        push_strip(
            &mut out,
            &mut indices,
            &[([0.0, 0.0], c), ([0.001, 0.0], c)],
            1.0,
        );
        assert_eq!((out.len(), indices.len()), before);
    }

    #[test]
    fn instances_map_world_metres_to_pixels_and_add_overlays() {
        let frame = Frame {
            discs: vec![Disc {
                center_in_world_m: [1.0, 1.0],
                radius_m: 0.5,
                fill: palette::BLUE,
                stroke: palette::BLACK,
                stroke_px: 1.0,
                dashes: 0,
                mark: None,
            }],
            lines: vec![Line {
                from_in_world_m: [0.0, 0.0],
                to_in_world_m: [2.0, 0.0],
                width: 0.1,
                width_in_m: true,
                color: palette::WALL,
                round: false,
            }],
            time_s: Some(1.5),
            scale_bar: true,
            ..Frame::default()
        };
        let camera = Camera::Fixed {
            center_in_world_m: [0.0, 0.0],
            px_per_m: 40.0,
        };
        let view = View::new(&camera, &frame, [200, 100]);
        let inst = instances(&frame, &view, false);
        assert_eq!(inst.discs[0].center_px, [140.0, 10.0]);
        assert_eq!(inst.discs[0].radius_px, 20.0);
        assert_eq!(inst.lines[0].from_px, [100.0, 50.0]);
        assert_eq!(inst.lines[0].half_width_px, 2.0);
        // The overlay: the stamp's and the scale bar's boxes, then the bar and its two ticks
        // (200 px / 6 / 40 px/m = 0.83 m rounds down to 0.5 m = 20 px), as lines over the
        // scene's one line; their text as two runs.
        assert_eq!(inst.discs.len(), 1);
        assert_eq!(inst.lines.len(), 1 + 2 + 3);
        let bar = inst.lines[3];
        assert!((bar.to_px[0] - bar.from_px[0] - 20.0).abs() < 1e-4);
        let texts: Vec<&str> = inst.text.iter().map(|r| r.text.as_str()).collect();
        assert_eq!(texts, ["1.50 s", "0.5 m"]);
        let srgb = instances(&frame, &view, true);
        assert!(srgb.discs[0].fill[2] < inst.discs[0].fill[2]);

        // Given the free area between a viewer's panels, the overlays stay inside it.
        let rect = [120.0, 10.0, 200.0, 90.0];
        let framed = Frame {
            overlay_rect_px: Some(rect),
            ..frame
        };
        let inside = instances(&framed, &view, false);
        for l in &inside.lines[1..] {
            let h = l.half_width_px;
            for p in [l.from_px, l.to_px] {
                let (x, y) = (p[0] as f64, p[1] as f64);
                let h = h as f64;
                assert!(
                    x >= rect[0] && x <= rect[2] && y - h >= rect[1] && y + h <= rect[3],
                    "{p:?}"
                );
            }
        }
    }
}
