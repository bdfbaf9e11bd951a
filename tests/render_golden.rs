//! Golden images: fixed moments of the shipped worlds rendered offscreen at 640x360 match the
//! PNGs committed in `tests/snapshots/` within a tolerance. On a mismatch the test writes
//! `<name>-actual.png` and `<name>-diff.png` next to the golden (both git-ignored); run with
//! `UPDATE_SNAPSHOTS=1` to rewrite the goldens after a deliberate change. Without a GPU
//! adapter the test fails and says what to install (Mesa's software drivers suffice).

use proxemic::render::{Camera, Image, Layers, Offscreen};
use proxemic::runner::simulate_to;
use proxemic::view::{Traces, build_frame};
use proxemic::world::World;
use std::path::{Path, PathBuf};

/// Pixels whose largest channel difference exceeds this count as different.
const PIXEL_THRESHOLD: u8 = 24;
/// At most this fraction of pixels may differ (antialiasing on another rasteriser).
///
/// Text adds no variance of its own: its glyphs are rasterised on the CPU (ab_glyph, the same
/// coverage on every machine), placed at whole pixels and read texel for texel without
/// filtering, so a Mesa upgrade can only move the blend of a glyph's coverage by a rounding
/// step (1/255), far under `PIXEL_THRESHOLD`. What differs between rasterisers stays the
/// shapes' edges (their coverage comes from the fragment shader's float maths), a ring one
/// pixel wide round every disc and line. At 320x180 half a percent of the image was allowed
/// for it; at twice the side those edge pixels are half the fraction (perimeter over area),
/// hence 0.25%, which a label moved to another spot (about 0.45% of the image) or a shape
/// moved by a few pixels exceeds (see the test below).
const MAX_DIFFERENT_FRACTION: f64 = 0.0025;
/// And the mean absolute channel difference must stay below this (0..255).
const MAX_MEAN_DIFFERENCE: f64 = 1.0;

/// Large enough that labels and the legend fit beside the scene at their smallest size
/// (11 px text).
const SIZE_PX: [u32; 2] = [640, 360];

/// `(world file, time shown in seconds)`.
const MOMENTS: [(&str, f64); 6] = [
    ("straight", 6.0),
    ("s_curve", 12.0),
    ("stop_and_step_back", 8.0),
    ("u_turn", 9.0),
    // A crowd (groups are drawn like named people) and two robots side by side.
    ("plaza", 8.0),
    ("s_curve_two_robots", 12.0),
];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

struct Comparison {
    different_fraction: f64,
    mean_difference: f64,
    diff: Image,
}

fn compare(actual: &Image, golden: &Image) -> Comparison {
    let mut different = 0usize;
    let mut total = 0u64;
    let mut diff = Vec::with_capacity(actual.rgba.len());
    for (a, g) in actual.rgba.chunks_exact(4).zip(golden.rgba.chunks_exact(4)) {
        let d: Vec<u8> = (0..4).map(|i| a[i].abs_diff(g[i])).collect();
        total += d.iter().map(|&x| x as u64).sum::<u64>();
        let worst = *d.iter().max().unwrap();
        if worst > PIXEL_THRESHOLD {
            different += 1;
        }
        // Differences amplified 4x in red on a faded copy of the golden, opaque.
        let faded = |c: u8| 192 + c / 4;
        diff.extend_from_slice(&[
            (worst as u32 * 4).min(255) as u8,
            faded(g[1]) * u8::from(worst <= PIXEL_THRESHOLD),
            faded(g[2]) * u8::from(worst <= PIXEL_THRESHOLD),
            255,
        ]);
    }
    let pixels = actual.rgba.len() / 4;
    Comparison {
        different_fraction: different as f64 / pixels as f64,
        mean_difference: total as f64 / actual.rgba.len() as f64,
        diff: Image {
            size_px: actual.size_px,
            rgba: diff,
        },
    }
}

fn check(name: &str, actual: &Image, dir: &Path) -> Result<(), String> {
    let golden_path = dir.join(format!("{name}.png"));
    let actual_path = dir.join(format!("{name}-actual.png"));
    let diff_path = dir.join(format!("{name}-diff.png"));
    if std::env::var("UPDATE_SNAPSHOTS").is_ok_and(|v| v == "1") {
        actual.save_png(&golden_path).map_err(|e| e.to_string())?;
        let _ = std::fs::remove_file(&actual_path);
        let _ = std::fs::remove_file(&diff_path);
        return Ok(());
    }
    let golden = match Image::load_png(&golden_path) {
        Ok(g) => g,
        Err(e) => {
            actual.save_png(&actual_path).map_err(|e| e.to_string())?;
            return Err(format!(
                "{name}: no golden ({e}); wrote {}; run with UPDATE_SNAPSHOTS=1 to accept it",
                actual_path.display()
            ));
        }
    };
    if golden.size_px != actual.size_px {
        actual.save_png(&actual_path).map_err(|e| e.to_string())?;
        return Err(format!(
            "{name}: golden is {:?} px, actual {:?} px",
            golden.size_px, actual.size_px
        ));
    }
    let c = compare(actual, &golden);
    if c.different_fraction > MAX_DIFFERENT_FRACTION || c.mean_difference > MAX_MEAN_DIFFERENCE {
        actual.save_png(&actual_path).map_err(|e| e.to_string())?;
        c.diff.save_png(&diff_path).map_err(|e| e.to_string())?;
        return Err(format!(
            "{name}: {:.3}% of pixels differ by more than {PIXEL_THRESHOLD} (limit {:.3}%), \
             mean difference {:.3} (limit {MAX_MEAN_DIFFERENCE}); see {} and {}",
            100.0 * c.different_fraction,
            100.0 * MAX_DIFFERENT_FRACTION,
            c.mean_difference,
            actual_path.display(),
            diff_path.display()
        ));
    }
    let _ = std::fs::remove_file(&actual_path);
    let _ = std::fs::remove_file(&diff_path);
    Ok(())
}

#[test]
fn shipped_worlds_match_their_golden_images() {
    let mut offscreen = Offscreen::new(SIZE_PX)
        .unwrap_or_else(|e| panic!("golden-image tests need an adapter: {e}"));
    let dir = root().join("tests/snapshots");
    let mut failures = Vec::new();
    for (name, at_s) in MOMENTS {
        let world = World::load(root().join("worlds").join(format!("{name}.toml"))).unwrap();
        let mut traces = Traces::default();
        let sim = simulate_to(world, at_s, &mut [&mut traces]).unwrap();
        let frame = build_frame(&sim, &Layers::default(), Some(&traces));
        let image = offscreen.render(&frame, &Camera::default()).unwrap();
        if let Err(e) = check(name, &image, &dir) {
            failures.push(e);
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn the_comparison_catches_a_moved_shape() {
    // Guards the guard: a frame with one disc moved by 10 px must fail the tolerance.
    use proxemic::render::frame::palette;
    use proxemic::render::{Disc, Frame};
    let mut offscreen = Offscreen::new(SIZE_PX)
        .unwrap_or_else(|e| panic!("golden-image tests need an adapter: {e}"));
    let camera = Camera::Fixed {
        center_in_world_m: [0.0, 0.0],
        px_per_m: 10.0,
    };
    let frame_at = |x_m: f64| Frame {
        discs: vec![Disc {
            center_in_world_m: [x_m, 0.0],
            radius_m: 3.0,
            fill: palette::BLUE,
            stroke: palette::BLACK,
            stroke_px: 1.0,
            dashes: 0,
            mark: None,
        }],
        background: palette::BACKGROUND,
        ..Frame::default()
    };
    let a = offscreen.render(&frame_at(0.0), &camera).unwrap();
    let same = offscreen.render(&frame_at(0.0), &camera).unwrap();
    let moved = offscreen.render(&frame_at(1.0), &camera).unwrap();
    assert_eq!(compare(&same, &a).different_fraction, 0.0);
    assert!(compare(&moved, &a).different_fraction > MAX_DIFFERENT_FRACTION);

    // And a label moved to another spot (its anchor 2 m = 20 px away) fails it too,
    // while the same label drawn twice matches exactly.
    use proxemic::render::Label;
    let labelled = |x_m: f64| Frame {
        labels: vec![Label {
            text: "threshold rho_d = 1.00 m".into(),
            color: palette::BLACK,
            anchors_in_world_m: vec![[x_m, 0.0]],
            clearance_m: 0.0,
        }],
        ..frame_at(0.0)
    };
    let a = offscreen.render(&labelled(0.0), &camera).unwrap();
    let same = offscreen.render(&labelled(0.0), &camera).unwrap();
    let moved = offscreen.render(&labelled(2.0), &camera).unwrap();
    assert_eq!(compare(&same, &a).different_fraction, 0.0);
    assert!(compare(&moved, &a).different_fraction > MAX_DIFFERENT_FRACTION);
}
