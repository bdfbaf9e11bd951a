// Signed-distance shapes: one quad per shape (six vertices of a triangle list, each carrying
// the shape's record), the shape's coverage computed per pixel from its distance field, so edges are antialiased
// without MSAA. All positions arrive in pixels (origin top-left, y down); colours are
// straight alpha and leave the fragment stage premultiplied.

struct Globals {
    size_px: vec2<f32>,
    _pad: vec2<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;

fn clip_from_px(p_px: vec2<f32>) -> vec4<f32> {
    return vec4<f32>(
        p_px.x / globals.size_px.x * 2.0 - 1.0,
        1.0 - p_px.y / globals.size_px.y * 2.0,
        0.0,
        1.0,
    );
}

// The strip corner (0..3) of vertex `vi` of a quad's two triangles: 0 1 2, then 2 1 3, the
// triangles a 4-vertex strip makes.
fn quad_corner(vi: u32) -> u32 {
    let k = vi % 6u;
    if (k < 3u) {
        return k;
    }
    if (k == 5u) {
        return 3u;
    }
    return 5u - k;
}

// Strip corners (-1,-1), (1,-1), (-1,1), (1,1) of the quad's vertex `vi`.
fn corner(vi: u32) -> vec2<f32> {
    let i = quad_corner(vi);
    return vec2<f32>(f32(i & 1u) * 2.0 - 1.0, f32(i >> 1u) * 2.0 - 1.0);
}

const TAU: f32 = 6.283185307179586;

struct DiscIn {
    @location(0) center_px: vec2<f32>,
    @location(1) radius_px: f32,
    @location(2) stroke_px: f32,
    @location(3) fill: vec4<f32>,
    @location(4) stroke: vec4<f32>,
    @location(5) dashes: f32,
    @location(6) mark_px: vec2<f32>,
    @location(7) mark_half_width_px: f32,
    @location(8) mark: vec4<f32>,
};

// A shape's own values are `flat`: every vertex of its quad carries the same ones, so the
// provoking vertex (whose rules differ between GL and Vulkan) cannot matter, and a CPU
// rasteriser sets up no interpolation for them.
struct DiscOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) local_px: vec2<f32>,
    @location(1) @interpolate(flat) params: vec3<f32>,
    @location(2) @interpolate(flat) fill: vec4<f32>,
    @location(3) @interpolate(flat) stroke: vec4<f32>,
    // The rim mark's end (relative to the centre) and half width, pixels.
    @location(4) @interpolate(flat) mark_params: vec3<f32>,
    @location(5) @interpolate(flat) mark: vec4<f32>,
};

@vertex
fn disc_vs(@builtin(vertex_index) vi: u32, d: DiscIn) -> DiscOut {
    // Coverage ramps reach half a pixel beyond the outline (see `disc_rgba`): pixels whose
    // centres lie further out would be shaded for nothing.
    var extent = d.radius_px + max(0.5 * d.stroke_px, 0.5) + 0.5;
    if (d.mark_half_width_px > 0.0) {
        // The mark's round cap may reach past the outline.
        extent = max(extent, length(d.mark_px) + max(d.mark_half_width_px, 0.5) + 0.5);
    }
    let local = corner(vi) * extent;
    var out: DiscOut;
    out.pos = clip_from_px(d.center_px + local);
    out.local_px = local;
    out.params = vec3<f32>(d.radius_px, d.stroke_px, d.dashes);
    out.fill = d.fill;
    out.stroke = d.stroke;
    out.mark_params = vec3<f32>(d.mark_px, d.mark_half_width_px);
    out.mark = d.mark;
    return out;
}

// The colour of a disc at `in`, premultiplied; `dashed` breaks the outline into
// `params.z` dashes. Solid discs (nearly all) have their own entry point, without the
// dashes' arctangent: Mesa's CPU rasterisers run both sides of a branch on every pixel.
fn disc_rgba(in: DiscOut, dashed: bool) -> vec4<f32> {
    let dist = length(in.local_px);
    let radius = in.params.x;
    let stroke_px = in.params.y;
    let dashes = in.params.z;
    let fill_cov = clamp(radius - dist + 0.5, 0.0, 1.0);
    // Strokes thinner than a pixel are drawn one pixel wide and dimmed instead.
    let half_w = max(0.5 * stroke_px, 0.5);
    var stroke_cov = clamp(half_w - abs(dist - radius) + 0.5, 0.0, 1.0) * min(stroke_px, 1.0);
    if (dashed) {
        let period_px = TAU * radius / dashes;
        let turns = atan2(in.local_px.y, in.local_px.x) / TAU + 0.5;
        let t = fract(turns * dashes) * period_px;
        stroke_cov = stroke_cov * clamp(min(t, 0.5 * period_px - t) + 0.5, 0.0, 1.0);
    }
    let sa = in.stroke.a * stroke_cov;
    let fa = in.fill.a * fill_cov;
    let rgb = in.stroke.rgb * sa + in.fill.rgb * fa * (1.0 - sa);
    let disc = vec4<f32>(rgb, sa + fa * (1.0 - sa));
    // The rim mark over it: a round-capped segment from the centre, as `line_fs` draws one
    // (no mark: half width 0 dims it to nothing).
    let end = in.mark_params.xy;
    let mark_hw = in.mark_params.z;
    let t = clamp(dot(in.local_px, end) / max(dot(end, end), 1e-6), 0.0, 1.0);
    let mark_dist = length(in.local_px - end * t);
    let mark_cov = clamp(max(mark_hw, 0.5) - mark_dist + 0.5, 0.0, 1.0) * min(2.0 * mark_hw, 1.0);
    let ma = in.mark.a * mark_cov;
    return vec4<f32>(in.mark.rgb * ma, ma) + disc * (1.0 - ma);
}

@fragment
fn disc_fs(in: DiscOut) -> @location(0) vec4<f32> {
    return disc_rgba(in, false);
}

@fragment
fn dashed_disc_fs(in: DiscOut) -> @location(0) vec4<f32> {
    return disc_rgba(in, true);
}

struct LineIn {
    @location(0) from_px: vec2<f32>,
    @location(1) to_px: vec2<f32>,
    @location(2) half_width_px: f32,
    @location(3) round: f32,
    @location(4) color: vec4<f32>,
};

struct LineOut {
    @builtin(position) pos: vec4<f32>,
    // x along the segment from its start, y across it, pixels.
    @location(0) local_px: vec2<f32>,
    @location(1) @interpolate(flat) params: vec3<f32>,
    @location(2) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn line_vs(@builtin(vertex_index) vi: u32, l: LineIn) -> LineOut {
    let dir = l.to_px - l.from_px;
    let len = length(dir);
    var u = vec2<f32>(1.0, 0.0);
    if (len > 1e-6) {
        u = dir / len;
    }
    let n = vec2<f32>(-u.y, u.x);
    // The coverage ramp reaches half a pixel beyond the edge and the ends.
    let ext = max(l.half_width_px, 0.5) + 0.5;
    let c = corner(vi);
    let along = select(-ext, len + ext, c.x > 0.0);
    let across = c.y * ext;
    var out: LineOut;
    out.pos = clip_from_px(l.from_px + u * along + n * across);
    out.local_px = vec2<f32>(along, across);
    out.params = vec3<f32>(len, l.half_width_px, l.round);
    out.color = l.color;
    return out;
}

@fragment
fn line_fs(in: LineOut) -> @location(0) vec4<f32> {
    let len = in.params.x;
    let half_w = max(in.params.y, 0.5);
    // Lines thinner than a pixel are drawn one pixel wide and dimmed instead.
    let dim = min(2.0 * in.params.y, 1.0);
    let x = in.local_px.x;
    let y = in.local_px.y;
    var cov: f32;
    if (in.params.z > 0.5) {
        let dx = max(max(-x, x - len), 0.0);
        cov = clamp(half_w - length(vec2<f32>(dx, y)) + 0.5, 0.0, 1.0);
    } else {
        cov = clamp(half_w - abs(y) + 0.5, 0.0, 1.0) * clamp(min(x, len - x) + 0.5, 0.0, 1.0);
    }
    let a = in.color.a * cov * dim;
    return vec4<f32>(in.color.rgb * a, a);
}

// Polylines: one indexed triangle list for all of them, two vertices per point (one each
// side, mitred at joints), each carrying its signed distance across the polyline. Coverage falls off across the strip as a line's does.
struct StripIn {
    @location(0) pos_px: vec2<f32>,
    @location(1) across_px: f32,
    @location(2) half_width_px: f32,
    @location(3) color: vec4<f32>,
};

struct StripOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) across_px: f32,
    @location(1) half_width_px: f32,
    @location(2) color: vec4<f32>,
};

@vertex
fn strip_vs(v: StripIn) -> StripOut {
    var out: StripOut;
    out.pos = clip_from_px(v.pos_px);
    out.across_px = v.across_px;
    out.half_width_px = v.half_width_px;
    out.color = v.color;
    return out;
}

@fragment
fn strip_fs(in: StripOut) -> @location(0) vec4<f32> {
    let half_w = max(in.half_width_px, 0.5);
    // Thinner than a pixel: one pixel wide and dimmed, as lines are.
    let dim = min(2.0 * in.half_width_px, 1.0);
    let cov = clamp(half_w - abs(in.across_px) + 0.5, 0.0, 1.0);
    let a = in.color.a * cov * dim;
    return vec4<f32>(in.color.rgb * a, a);
}

// Glyphs: a quad of exactly the glyph's atlas size at a whole-pixel position. Each pixel
// reads its own atlas texel (no sampler, no filtering), so text is the same on every
// rasteriser; the atlas holds coverage, 0..1.
@group(1) @binding(0) var atlas: texture_2d<f32>;

struct GlyphIn {
    @location(0) origin_px: vec2<f32>,
    @location(1) size_px: vec2<f32>,
    @location(2) atlas_px: vec2<f32>,
    @location(3) color: vec4<f32>,
};

struct GlyphOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) atlas_px: vec2<f32>,
    @location(1) @interpolate(flat) color: vec4<f32>,
};

@vertex
fn glyph_vs(@builtin(vertex_index) vi: u32, g: GlyphIn) -> GlyphOut {
    let c = (corner(vi) + vec2<f32>(1.0, 1.0)) * 0.5;
    var out: GlyphOut;
    out.pos = clip_from_px(g.origin_px + c * g.size_px);
    out.atlas_px = g.atlas_px + c * g.size_px;
    out.color = g.color;
    return out;
}

@fragment
fn glyph_fs(in: GlyphOut) -> @location(0) vec4<f32> {
    // Pixel centres fall half a texel into each texel: floor picks that texel.
    let coverage = textureLoad(atlas, vec2<i32>(floor(in.atlas_px)), 0).r;
    let a = in.color.a * coverage;
    return vec4<f32>(in.color.rgb * a, a);
}
