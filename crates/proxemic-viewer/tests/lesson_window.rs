//! Lesson mode in a real window under Xvfb: lessons/03 opens in lesson mode, `UiCommand`s
//! step it through its captions, and the window's screenshot shows the lesson panel.
//! CI must install `xvfb` and `xauth`; without `xvfb-run` this test fails, it does not skip.
//!
//! A test without libtest's harness: winit opens its event loop only on the main thread. The
//! test runs itself again under `xvfb-run` with [`CHILD`] set; that run opens the window.

use proxemic_core::world::World;
use proxemic_render::Image;
use proxemic_viewer::session::{Session, UiCommand};
use proxemic_viewer::{ViewOptions, window};
use std::path::{Path, PathBuf};
use std::process::Command;

/// Set (to the screenshot's path) in the run under Xvfb.
const CHILD: &str = "PROXEMIC_LESSON_WINDOW_PNG";
const LESSON: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../lessons/03_social_repulsion.toml"
);
/// The frame the screenshot is taken after: the script is done well before it.
const SHOT_FRAME: u64 = 30;
/// egui's dark panel fill (`Visuals::dark().panel_fill`).
const PANEL: [u8; 3] = [27, 27, 27];

fn main() {
    match std::env::var_os(CHILD) {
        Some(png) => child(Path::new(&png)),
        None => parent(),
    }
}

/// Opens the lesson, steps through its captions by commands and writes the screenshot.
fn child(png: &Path) {
    let session = Session::new(World::load(LESSON).unwrap());
    assert!(session.lesson().is_some());
    let captions = session.lesson().unwrap().lesson.spec().captions.clone();
    // Every caption in turn, two frames apart, then back one and forward again.
    let mut script: Vec<(u64, UiCommand)> = (1..captions.len())
        .map(|i| (2 * i as u64, UiCommand::NextCaption))
        .collect();
    let n = captions.len() as u64;
    script.push((2 * n, UiCommand::PreviousCaption));
    script.push((2 * n + 2, UiCommand::NextCaption));
    // Pause there, so the screenshot shows the last caption's time.
    script.push((2 * n + 3, UiCommand::Pause));
    let options = ViewOptions {
        size_px: [1280, 800],
        screenshot_after_frames: Some(SHOT_FRAME),
        screenshot_path: png.to_path_buf(),
        exit_after_screenshot: true,
        worlds_dir: None,
        hide_panels: false,
        panels_every_frame: false,
    };
    let report = window::run_scripted(options, session, script).unwrap();
    assert_eq!(report.frames, SHOT_FRAME);
    assert_eq!(report.screenshot.as_deref(), Some(png));
    // At the last caption's time (the first physics step at or after it; a frame's worth
    // more at most, for the frame that applied Next before Pause stopped the clock).
    let last_s = captions.last().unwrap().at_s;
    assert!(
        report.sim_time_s >= last_s && report.sim_time_s < last_s + 0.2,
        "t = {} s, the last caption is at {last_s} s",
        report.sim_time_s
    );
    println!("lesson window: t = {:.3} s", report.sim_time_s);
}

fn parent() {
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
    let png: PathBuf = dir.path().join("lesson.png");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(std::env::current_exe().unwrap())
        .env(CHILD, &png)
        .env("XDG_RUNTIME_DIR", dir.path())
        .output()
        .expect("xvfb-run starts");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success(),
        "the window run failed:\n{stdout}\n{stderr}"
    );
    assert!(stdout.contains("lesson window: t ="), "{stdout}");
    assert!(png.exists(), "no screenshot at {}", png.display());
    let img = Image::load_png(&png).unwrap();
    assert_eq!(img.size_px, [1280, 800]);
    // Not uniform: many colours.
    let mut colours: Vec<[u8; 4]> = img
        .rgba
        .chunks_exact(4)
        .map(|p| [p[0], p[1], p[2], p[3]])
        .collect();
    colours.sort();
    colours.dedup();
    assert!(colours.len() > 50, "only {} colours", colours.len());
    // The lesson's side panel (300 points on the right, below the caption bar) is egui's
    // panel fill with text on it.
    let right = [990, 60, 1270, 580];
    let panel = fraction(&img, right, |p| near(p, PANEL, 3));
    assert!(panel > 0.4, "lesson panel fill fraction {panel}");
    let text = fraction(&img, right, |p| p[0] > 150 && p[1] > 150 && p[2] > 150);
    assert!(
        text > 0.005,
        "text pixel fraction {text} in the lesson panel"
    );
    println!("lesson_window: ok ({} colours)", colours.len());
}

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
