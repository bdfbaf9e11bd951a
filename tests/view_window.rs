//! A real window under Xvfb: `proxemic view --screenshot-after 120 --exit` writes a PNG read
//! back from the window's surface, with egui's panels where they belong, the arena in the
//! scene region, and text drawn. CI must install `xvfb` and `xauth`; without `xvfb-run` this
//! test fails, it does not skip.

use proxemic::render::Image;
use std::process::Command;

/// egui's dark panel fill (`Visuals::dark().panel_fill`).
const PANEL: [u8; 3] = [27, 27, 27];
/// The arena background (`render::frame::palette::BACKGROUND`).
const ARENA: [u8; 3] = [245, 245, 242];

fn near(p: [u8; 4], c: [u8; 3], tol: i32) -> bool {
    (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= tol)
}

/// Fraction of pixels in `[x0, x1) x [y0, y1)` that `pred` accepts.
fn fraction(img: &Image, [x0, y0, x1, y1]: [u32; 4], pred: impl Fn([u8; 4]) -> bool) -> f64 {
    let mut hits = 0u64;
    for y in y0..y1 {
        for x in x0..x1 {
            hits += pred(img.pixel(x, y)) as u64;
        }
    }
    hits as f64 / ((x1 - x0) * (y1 - y0)) as f64
}

/// Runs `proxemic view straight.toml --screenshot-after 120 --exit` with `extra` arguments
/// under Xvfb and returns the screenshot.
fn screenshot(extra: &[&str]) -> Image {
    let xvfb = Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .expect("sh runs");
    assert!(
        xvfb.status.success(),
        "xvfb-run is missing: install the apt packages `xvfb xauth` (CI must); this test needs \
         a real X server"
    );
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("view.png");
    let world = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/straight.toml");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_proxemic"))
        .args([
            "view",
            world,
            "--screenshot-after",
            "120",
            "--exit",
            "--screenshot",
        ])
        .arg(&png)
        .args(extra)
        .env("XDG_RUNTIME_DIR", dir.path())
        .output()
        .expect("xvfb-run starts");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "view failed:\n{stdout}\n{stderr}");
    assert!(stdout.contains("120 frames"), "{stdout}");
    Image::load_png(&png).unwrap()
}

#[test]
fn the_window_shows_panels_scene_and_text() {
    let img = screenshot(&[]);
    assert_eq!(img.size_px, [1280, 800]);

    // Not blank: many colours.
    let mut colours: Vec<[u8; 4]> = img
        .rgba
        .chunks_exact(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .collect();
    colours.sort();
    colours.dedup();
    assert!(colours.len() > 50, "only {} colours", colours.len());

    // The left panel (330 points wide, below the caption) is egui's dark panel fill...
    let left = [10, 60, 320, 580];
    let panel = fraction(&img, left, |p| near(p, PANEL, 3));
    assert!(panel > 0.5, "left panel fill fraction {panel}");
    // ...with text on it (light glyph pixels, from egui's default fonts).
    let text = fraction(&img, left, |p| p[0] > 150 && p[1] > 150 && p[2] > 150);
    assert!(text > 0.005, "text pixel fraction {text} in the left panel");
    // The bottom panel holds the plots.
    let bottom = fraction(&img, [340, 620, 1270, 790], |p| near(p, PANEL, 3));
    assert!(bottom > 0.2, "bottom panel fill fraction {bottom}");
    // The scene region between the panels is the arena's background, not a panel.
    let scene = [350, 80, 1270, 600];
    let arena = fraction(&img, scene, |p| near(p, ARENA, 3));
    assert!(
        arena > 0.4,
        "arena background fraction {arena} in the scene region"
    );
    assert!(fraction(&img, scene, |p| near(p, PANEL, 3)) < 0.05);
    // And the scene is drawn there: the target (blue) and the robot are visible.
    let blue = fraction(&img, scene, |p| near(p, [0, 114, 178], 20));
    assert!(blue > 0.0, "no target-blue pixels in the scene");
}

#[test]
fn hidden_panels_leave_the_window_to_the_scene() {
    let img = screenshot(&["--hide-panels"]);
    assert_eq!(img.size_px, [1280, 800]);
    // Where the left and bottom panels were, the arena's background now shows.
    for region in [[10, 60, 320, 580], [340, 620, 1270, 790]] {
        let panel = fraction(&img, region, |p| near(p, PANEL, 3));
        assert!(panel < 0.05, "panel fill fraction {panel} in {region:?}");
        let arena = fraction(&img, region, |p| near(p, ARENA, 3));
        assert!(arena > 0.3, "arena fraction {arena} in {region:?}");
    }
}
