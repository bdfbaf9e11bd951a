//! Text: the one shipped font (DejaVu Sans, a Latin and Greek subset in `assets/fonts/`, its
//! licence beside it), line layout in whole pixels, and the glyph atlas the GPU samples.
//!
//! Every glyph is rasterised on the CPU (ab_glyph) at a whole-pixel origin and drawn as a
//! quad of exactly its size at a whole-pixel position, the shader reading the atlas texel
//! for texel: no filtering, so text looks the same on every rasteriser and run.

use ab_glyph::{Font, FontRef, GlyphId, PxScale, ScaleFont};
use std::collections::HashMap;
use std::sync::LazyLock;

/// The font file, embedded so that no run depends on the file system or on system fonts.
pub const FONT_TTF: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");

static FONT: LazyLock<FontRef<'static>> = LazyLock::new(|| {
    // The file is part of the build; a broken one is a build defect, caught by every test.
    FontRef::try_from_slice(FONT_TTF).expect("assets/fonts/DejaVuSans.ttf is a valid font")
});

/// Sizes are kept in quarter pixels, so a glyph's atlas entry has an exact key.
fn size_key(size_px: f32) -> u32 {
    (size_px * 4.0).round().max(4.0) as u32
}

fn scale(size_px: f32) -> PxScale {
    PxScale::from(size_key(size_px) as f32 / 4.0)
}

/// One glyph of a laid-out line: which glyph and its pen position, whole pixels from the
/// line's left end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedGlyph {
    /// The font's glyph.
    pub id: GlyphId,
    /// Pen position from the line's start, pixels (whole).
    pub x_px: i32,
}

/// A laid-out line of text.
#[derive(Debug, Clone, PartialEq)]
pub struct LineLayout {
    /// The glyphs, left to right.
    pub glyphs: Vec<PlacedGlyph>,
    /// Advance width of the line, pixels.
    pub width_px: f64,
}

/// Vertical metrics of the font at a size, pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// From the top of a line box to the baseline (whole pixels).
    pub ascent_px: f64,
    /// Height of one line box (whole pixels).
    pub line_height_px: f64,
}

/// The font's metrics at `size_px`.
pub fn metrics(size_px: f32) -> Metrics {
    let f = FONT.as_scaled(scale(size_px));
    Metrics {
        ascent_px: f.ascent().ceil() as f64,
        line_height_px: (f.ascent() - f.descent()).ceil() as f64,
    }
}

/// Lays out one line at `size_px`: glyph advances and kerning, each pen position rounded to a
/// whole pixel so a glyph looks the same wherever it stands. Characters the font lacks show
/// as its missing-glyph box.
pub fn layout_line(text: &str, size_px: f32) -> LineLayout {
    let f = FONT.as_scaled(scale(size_px));
    let mut glyphs = Vec::with_capacity(text.len());
    let mut pen = 0.0f32;
    let mut previous: Option<GlyphId> = None;
    for c in text.chars() {
        let id = f.glyph_id(c);
        if let Some(p) = previous {
            pen += f.kern(p, id);
        }
        glyphs.push(PlacedGlyph {
            id,
            x_px: pen.round() as i32,
        });
        pen += f.h_advance(id);
        previous = Some(id);
    }
    LineLayout {
        glyphs,
        width_px: pen.ceil() as f64,
    }
}

/// The width of `text` on one line at `size_px`, pixels.
pub fn width_px(text: &str, size_px: f32) -> f64 {
    layout_line(text, size_px).width_px
}

/// Breaks `text` into lines no wider than `max_width_px` at word boundaries (a word wider
/// than the limit gets a line of its own).
pub fn wrap(text: &str, size_px: f32, max_width_px: f64) -> Vec<String> {
    let mut lines = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        let candidate = if line.is_empty() {
            word.to_string()
        } else {
            format!("{line} {word}")
        };
        if !line.is_empty() && width_px(&candidate, size_px) > max_width_px {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        } else {
            line = candidate;
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Where a glyph's coverage lies in the atlas.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AtlasEntry {
    /// Top-left texel in the atlas.
    pub origin_px: [u32; 2],
    /// Size, pixels (0 for a blank glyph such as a space).
    pub size_px: [u32; 2],
    /// Offset of the coverage's top-left from the glyph's pen position on the baseline.
    pub offset_px: [i32; 2],
}

/// A rectangle of the atlas: top-left texel and size, texels.
pub type AtlasRect = ([u32; 2], [u32; 2]);

/// A square single-channel atlas of rasterised glyphs, packed in shelves. The CPU copy is
/// the truth; [`GlyphAtlas::take_dirty`] says which rectangles the GPU copy lacks.
pub struct GlyphAtlas {
    side_px: u32,
    pixels: Vec<u8>,
    entries: HashMap<(GlyphId, u32), AtlasEntry>,
    shelf_x: u32,
    shelf_y: u32,
    shelf_h: u32,
    dirty: Vec<AtlasRect>,
}

impl GlyphAtlas {
    /// An empty atlas `side_px` texels square.
    pub fn new(side_px: u32) -> GlyphAtlas {
        GlyphAtlas {
            side_px,
            pixels: vec![0; (side_px * side_px) as usize],
            entries: HashMap::new(),
            shelf_x: 0,
            shelf_y: 0,
            shelf_h: 0,
            dirty: Vec::new(),
        }
    }

    /// The side length, texels.
    pub fn side_px(&self) -> u32 {
        self.side_px
    }

    /// Forgets every glyph (when the atlas is full); the next frame rasterises afresh.
    pub fn clear(&mut self) {
        self.pixels.fill(0);
        self.entries.clear();
        (self.shelf_x, self.shelf_y, self.shelf_h) = (0, 0, 0);
        self.dirty = vec![([0, 0], [self.side_px, self.side_px])];
    }

    /// The entry of glyph `id` at `size_px`, rasterising it on first use; `None` when the
    /// atlas is full.
    pub fn entry(&mut self, id: GlyphId, size_px: f32) -> Option<AtlasEntry> {
        let key = (id, size_key(size_px));
        if let Some(e) = self.entries.get(&key) {
            return Some(*e);
        }
        let glyph = id.with_scale_and_position(scale(size_px), ab_glyph::point(0.0, 0.0));
        let Some(outline) = FONT.outline_glyph(glyph) else {
            let blank = AtlasEntry {
                origin_px: [0, 0],
                size_px: [0, 0],
                offset_px: [0, 0],
            };
            self.entries.insert(key, blank);
            return Some(blank);
        };
        let bounds = outline.px_bounds();
        let (w, h) = (bounds.width() as u32, bounds.height() as u32);
        // One empty texel between glyphs keeps neighbours out of each other's quads.
        if self.shelf_x + w + 1 > self.side_px {
            self.shelf_y += self.shelf_h + 1;
            (self.shelf_x, self.shelf_h) = (0, 0);
        }
        if self.shelf_y + h + 1 > self.side_px || w + 1 > self.side_px {
            return None;
        }
        let origin_px = [self.shelf_x, self.shelf_y];
        let side = self.side_px as usize;
        outline.draw(|x, y, coverage| {
            let i = (origin_px[1] + y) as usize * side + (origin_px[0] + x) as usize;
            self.pixels[i] = (coverage.clamp(0.0, 1.0) * 255.0).round() as u8;
        });
        self.shelf_x += w + 1;
        self.shelf_h = self.shelf_h.max(h);
        let e = AtlasEntry {
            origin_px,
            size_px: [w, h],
            offset_px: [bounds.min.x as i32, bounds.min.y as i32],
        };
        self.entries.insert(key, e);
        self.dirty.push((origin_px, [w, h]));
        Some(e)
    }

    /// The rectangles (origin, size) changed since the last call, with the atlas texels.
    pub fn take_dirty(&mut self) -> (Vec<AtlasRect>, &[u8]) {
        (std::mem::take(&mut self.dirty), &self.pixels)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_font_covers_the_labels_alphabet() {
        // Every character the labels, legend and stamps use has a glyph of its own.
        for c in "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789 .,:;=_-+()/%"
            .chars()
            .chain("ρθωΔ→≈".chars())
        {
            assert_ne!(FONT.glyph_id(c), GlyphId(0), "{c:?}");
        }
    }

    #[test]
    fn lines_widen_with_text_and_size_and_wrap_at_words() {
        let w = width_px("intimate 0.45 m", 12.0);
        assert!(w > 12.0 * 0.4 * 15.0 && w < 12.0 * 15.0, "{w}");
        assert!(width_px("intimate 0.45 m", 24.0) > 1.9 * w);
        assert!(width_px("intimate 0.45 m!", 12.0) > w);
        let lines = wrap(
            "one two three four five six",
            12.0,
            width_px("three four", 12.0),
        );
        assert_eq!(lines, ["one two", "three four", "five six"]);
        assert_eq!(wrap("unbreakable", 12.0, 1.0), ["unbreakable"]);
        let m = metrics(12.0);
        assert!(m.ascent_px < m.line_height_px && m.line_height_px <= 16.0);
    }

    #[test]
    fn the_atlas_rasterises_each_glyph_once_and_reports_it_dirty() {
        let mut atlas = GlyphAtlas::new(64);
        let id = FONT.glyph_id('A');
        let a = atlas.entry(id, 12.0).unwrap();
        assert!(a.size_px[0] > 3 && a.size_px[1] > 5, "{a:?}");
        // Above the baseline: the coverage starts one cap height up.
        assert!(a.offset_px[1] < -5);
        assert_eq!(atlas.entry(id, 12.0), Some(a));
        let (dirty, pixels) = atlas.take_dirty();
        assert_eq!(dirty, vec![(a.origin_px, a.size_px)]);
        assert!(pixels.iter().any(|&p| p > 128));
        assert!(atlas.take_dirty().0.is_empty());
        // A full atlas says so instead of overwriting.
        let mut tiny = GlyphAtlas::new(8);
        assert_eq!(tiny.entry(id, 40.0), None);
    }
}
