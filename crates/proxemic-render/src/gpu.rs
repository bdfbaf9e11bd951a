//! The wgpu part: a [`Renderer`] that draws a [`Frame`] into any `&wgpu::TextureView`, so a
//! window's surface and an offscreen texture share one path. All discs go in one instanced
//! draw and all lines in another; shapes are signed-distance quads antialiased in the
//! fragment shader (see `shapes.wgsl`).

use bytemuck::{Pod, Zeroable};
use proxemic_frame::{Camera, Disc, Frame, Rgba, View, palette};

/// One disc or ring as the shader reads it (a per-instance vertex buffer entry).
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

/// The instances of one image: what [`Renderer::encode`] uploads.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Instances {
    /// Discs, in drawing order.
    pub discs: Vec<DiscInstance>,
    /// Lines, in drawing order (over the discs).
    pub lines: Vec<LineInstance>,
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

/// Maps `frame` through `view` into pixel-space instances, adding the overlays (time stamp,
/// scale bar) in screen space. `linear` converts colours for an sRGB target.
pub fn instances(frame: &Frame, view: &View, linear: bool) -> Instances {
    let px = |p: [f64; 2]| {
        let q = view.px_from_world(p);
        [q[0] as f32, q[1] as f32]
    };
    let mut out = Instances {
        discs: Vec::with_capacity(frame.discs.len() + 8),
        lines: Vec::with_capacity(frame.lines.len() + 64),
    };
    let disc = |d: &Disc, out: &mut Instances, center_px: [f32; 2], radius_px: f32| {
        out.discs.push(DiscInstance {
            center_px,
            radius_px,
            stroke_px: d.stroke_px,
            fill: encode(d.fill, linear),
            stroke: encode(d.stroke, linear),
            dashes: d.dashes as f32,
        });
    };
    for d in &frame.discs {
        disc(
            d,
            &mut out,
            px(d.center_in_world_m),
            (d.radius_m * view.px_per_m) as f32,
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
    let ink = palette::BLACK;
    let [ox0, oy0, ox1, oy1] =
        frame
            .overlay_rect_px
            .unwrap_or([0.0, 0.0, view.size_px[0] as f64, view.size_px[1] as f64]);
    let h_px = oy1 - oy0;
    // Glyphs scale with the image so goldens and large frames look alike.
    let glyph_h_px = (h_px / 24.0).clamp(7.0, 28.0);
    let margin_px = glyph_h_px * 0.6;
    if let Some(t) = frame.time_s {
        let text = format!("{t:.2} s");
        seven_segment(
            &mut out,
            &text,
            [ox0 + margin_px, oy0 + margin_px],
            glyph_h_px,
            ink,
            linear,
        );
    }
    if frame.scale_bar && view.px_per_m > 0.0 {
        let length_m = nice_length_m((ox1 - ox0) / 6.0 / view.px_per_m);
        let bar_px = length_m * view.px_per_m;
        let y = oy1 - margin_px;
        let x0 = ox0 + margin_px;
        let stroke = |a: [f64; 2], b: [f64; 2], out: &mut Instances| {
            out.lines.push(LineInstance {
                from_px: [a[0] as f32, a[1] as f32],
                to_px: [b[0] as f32, b[1] as f32],
                half_width_px: 1.0,
                round: 0.0,
                color: encode(ink, linear),
            });
        };
        stroke([x0, y], [x0 + bar_px, y], &mut out);
        let tick = glyph_h_px * 0.4;
        stroke([x0, y + 1.0], [x0, y - tick], &mut out);
        stroke([x0 + bar_px, y + 1.0], [x0 + bar_px, y - tick], &mut out);
        let label = format!("{} m", format_length_m(length_m));
        let label_x = x0 + bar_px + glyph_h_px * 0.4;
        seven_segment(
            &mut out,
            &label,
            [label_x, y - glyph_h_px],
            glyph_h_px,
            ink,
            linear,
        );
    }
    out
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

fn format_length_m(length_m: f64) -> String {
    if length_m >= 1.0 {
        format!("{length_m:.0}")
    } else {
        let s = format!("{length_m:.3}");
        s.trim_end_matches('0').to_string()
    }
}

/// Draws digits, `.`, `-`, ` `, `m` and `s` as seven-segment glyphs with the top-left at `origin_px`: a
/// time stamp and scale label with no font to ship.
fn seven_segment(
    out: &mut Instances,
    text: &str,
    origin_px: [f64; 2],
    height_px: f64,
    color: Rgba,
    linear: bool,
) {
    // Segment bits: a (top), b (top right), c (bottom right), d (bottom), e (bottom left),
    // f (top left), g (middle).
    const DIGITS: [u8; 10] = [0x3F, 0x06, 0x5B, 0x4F, 0x66, 0x6D, 0x7D, 0x07, 0x7F, 0x6F];
    let w = height_px * 0.5;
    let half = height_px / 2.0;
    let half_width_px = (height_px / 14.0).max(0.75) as f32;
    let color = encode(color, linear);
    let mut x = origin_px[0];
    let y = origin_px[1];
    for ch in text.chars() {
        let bits = match ch {
            '0'..='9' => DIGITS[ch as usize - '0' as usize],
            '-' => 0x40,
            '.' => {
                out.discs.push(DiscInstance {
                    center_px: [(x + w * 0.1) as f32, (y + height_px) as f32],
                    radius_px: half_width_px * 1.3,
                    stroke_px: 0.0,
                    fill: color,
                    stroke: color,
                    dashes: 0.0,
                });
                x += w * 0.6;
                continue;
            }
            ' ' => {
                x += w;
                continue;
            }
            _ => 0,
        };
        let mut stroke = |a: [f64; 2], b: [f64; 2]| {
            out.lines.push(LineInstance {
                from_px: [(x + a[0]) as f32, (y + a[1]) as f32],
                to_px: [(x + b[0]) as f32, (y + b[1]) as f32],
                half_width_px,
                round: 1.0,
                color,
            });
        };
        match ch {
            // Lower-case units in the lower half: `m` as three legs under a bar, `s` as a
            // half-height 5.
            'm' => {
                stroke([0.0, half], [w, half]);
                for k in [0.0, 0.5, 1.0] {
                    stroke([k * w, half], [k * w, height_px]);
                }
            }
            's' => {
                let q = half + half / 2.0;
                stroke([w, half], [0.0, half]);
                stroke([0.0, half], [0.0, q]);
                stroke([0.0, q], [w, q]);
                stroke([w, q], [w, height_px]);
                stroke([w, height_px], [0.0, height_px]);
            }
            _ => {
                let segments: [([f64; 2], [f64; 2]); 7] = [
                    ([0.0, 0.0], [w, 0.0]),
                    ([w, 0.0], [w, half]),
                    ([w, half], [w, height_px]),
                    ([0.0, height_px], [w, height_px]),
                    ([0.0, half], [0.0, height_px]),
                    ([0.0, 0.0], [0.0, half]),
                    ([0.0, half], [w, half]),
                ];
                for (i, (a, b)) in segments.iter().enumerate() {
                    if bits & (1 << i) != 0 {
                        stroke(*a, *b);
                    }
                }
            }
        }
        x += w * 1.5;
    }
}

/// The uniform block of `shapes.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct Globals {
    size_px: [f32; 2],
    _pad: [f32; 2],
}

/// A growable per-instance vertex buffer.
struct InstanceBuffer {
    buffer: wgpu::Buffer,
    capacity: usize,
    label: &'static str,
}

impl InstanceBuffer {
    fn new(device: &wgpu::Device, label: &'static str, stride: usize, capacity: usize) -> Self {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (stride * capacity) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            buffer,
            capacity,
            label,
        }
    }

    fn upload<T: Pod>(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, items: &[T]) {
        if items.len() > self.capacity {
            // Grow by powers of two so a growing crowd reallocates rarely.
            *self = Self::new(
                device,
                self.label,
                size_of::<T>(),
                items.len().next_power_of_two(),
            );
        }
        if !items.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(items));
        }
    }
}

/// Draws frames with two pipelines (discs, lines) into textures of one format.
pub struct Renderer {
    format: wgpu::TextureFormat,
    disc_pipeline: wgpu::RenderPipeline,
    line_pipeline: wgpu::RenderPipeline,
    globals: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    discs: InstanceBuffer,
    lines: InstanceBuffer,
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
        let disc_attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32, 2 => Float32, 3 => Float32x4, 4 => Float32x4, 5 => Float32
        ];
        let line_attributes = wgpu::vertex_attr_array![
            0 => Float32x2, 1 => Float32x2, 2 => Float32, 3 => Float32, 4 => Float32x4
        ];
        let pipeline = |label, vs, fs, stride: usize, attributes: &[wgpu::VertexAttribute]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(vs),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: stride as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleStrip,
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
            "disc_vs",
            "disc_fs",
            size_of::<DiscInstance>(),
            &disc_attributes,
        );
        let line_pipeline = pipeline(
            "proxemic lines",
            "line_vs",
            "line_fs",
            size_of::<LineInstance>(),
            &line_attributes,
        );
        Renderer {
            format,
            disc_pipeline,
            line_pipeline,
            globals,
            bind_group,
            discs: InstanceBuffer::new(
                device,
                "proxemic disc instances",
                size_of::<DiscInstance>(),
                256,
            ),
            lines: InstanceBuffer::new(
                device,
                "proxemic line instances",
                size_of::<LineInstance>(),
                1024,
            ),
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
        let linear = self.format.is_srgb();
        let view = View::new(camera, frame, size_px);
        let inst = instances(frame, &view, linear);
        let globals = Globals {
            size_px: [size_px[0] as f32, size_px[1] as f32],
            _pad: [0.0; 2],
        };
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(&globals));
        self.discs.upload(device, queue, &inst.discs);
        self.lines.upload(device, queue, &inst.lines);
        let [r, g, b, a] = encode(frame.background, linear);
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
        pass.set_bind_group(0, &self.bind_group, &[]);
        if !inst.discs.is_empty() {
            pass.set_pipeline(&self.disc_pipeline);
            pass.set_vertex_buffer(0, self.discs.buffer.slice(..));
            pass.draw(0..4, 0..inst.discs.len() as u32);
        }
        if !inst.lines.is_empty() {
            pass.set_pipeline(&self.line_pipeline);
            pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
            pass.draw(0..4, 0..inst.lines.len() as u32);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proxemic_frame::Line;

    #[test]
    fn nice_lengths_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_length_m(3.7), 2.0);
        assert_eq!(nice_length_m(5.0), 5.0);
        assert_eq!(nice_length_m(0.9), 0.5);
        assert!((nice_length_m(0.15) - 0.1).abs() < 1e-12);
        assert_eq!(nice_length_m(19.0), 10.0);
        assert_eq!(format_length_m(0.5), "0.5");
        assert_eq!(format_length_m(2.0), "2");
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
        // Time "1.50 s": 1, 5, 0 and s take 2 + 5 + 6 + 5 segments and the point is a disc.
        // Scale bar: 200 px / 6 / 40 px/m = 0.83 m rounds down to 0.5 m = 20 px, a bar and
        // two ticks, labelled "0.5 m" (6 + 5 + 4 segments and a point).
        assert_eq!(inst.discs.len(), 3);
        let overlay = &inst.lines[1..];
        assert_eq!(overlay.len(), 18 + 3 + 15);
        let bar = overlay[18];
        assert!((bar.to_px[0] - bar.from_px[0] - 20.0).abs() < 1e-4);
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
            for p in [l.from_px, l.to_px] {
                let (x, y) = (p[0] as f64, p[1] as f64);
                assert!(
                    x >= rect[0] && x <= rect[2] && y >= rect[1] && y <= rect[3],
                    "{p:?}"
                );
            }
        }
    }
}
