//! The rendering command line: `run --frames/--animation` writes PNG frames and a GIF next to
//! the usual trace and summary, `snapshot` writes one PNG, and without any GPU backend a
//! headless run still works while asking for frames fails with an error that says what to
//! install.

use std::path::Path;
use std::process::Command;

fn proxemic() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_proxemic"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

fn png_size(path: &Path) -> [u32; 2] {
    proxemic::render::Image::load_png(path)
        .unwrap_or_else(|e| panic!("{e}"))
        .size_px
}

#[test]
fn run_writes_frames_every_n_ticks_and_an_animation() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let status = proxemic()
        .args([
            "run",
            "worlds/straight.toml",
            "--duration",
            "1",
            "--frames",
            "10",
        ])
        .args(["--animation", "--size", "160x90", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    assert!(out.join("trace.csv").is_file() && out.join("summary.json").is_file());
    // 1 s at 50 Hz is 51 ticks (t = 0 and t = 1 s included): frames at ticks 0, 10, .., 50.
    let mut frames: Vec<_> = std::fs::read_dir(out.join("frames"))
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    frames.sort();
    assert_eq!(frames.len(), 6, "{frames:?}");
    assert_eq!(frames[0], "frame_000000.png");
    assert_eq!(png_size(&out.join("frames").join(&frames[5])), [160, 90]);
    let gif = std::fs::read(out.join("animation.gif")).unwrap();
    assert!(gif.starts_with(b"GIF89a"));
    // The logical screen size sits right after the signature, little-endian.
    assert_eq!(u16::from_le_bytes([gif[6], gif[7]]), 160);
    assert_eq!(u16::from_le_bytes([gif[8], gif[9]]), 90);
    let frame_count = gif.windows(2).filter(|w| w == &[0x21, 0xF9]).count();
    assert!(frame_count >= 6, "{frame_count} graphic control blocks");
}

#[test]
fn snapshot_writes_one_png_of_the_asked_size() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("s.png");
    let status = proxemic()
        .args([
            "snapshot",
            "worlds/s_curve.toml",
            "--at",
            "3",
            "--size",
            "200x100",
            "--out",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    assert_eq!(png_size(&png), [200, 100]);
    assert!(String::from_utf8_lossy(&status.stdout).contains("t = 3.000 s"));
}

#[test]
fn without_a_backend_frames_fail_clearly_and_plain_runs_still_work() {
    let dir = tempfile::tempdir().unwrap();
    // An empty WGPU_BACKEND enables no backend at all: the machine looks GPU-less.
    let plain = proxemic()
        .env("WGPU_BACKEND", "")
        .args(["run", "worlds/straight.toml", "--duration", "0.5", "--out"])
        .arg(dir.path().join("plain"))
        .output()
        .unwrap();
    assert!(
        plain.status.success(),
        "{}",
        String::from_utf8_lossy(&plain.stderr)
    );
    assert!(dir.path().join("plain/summary.json").is_file());

    let framed = proxemic()
        .env("WGPU_BACKEND", "")
        .args([
            "run",
            "worlds/straight.toml",
            "--duration",
            "0.5",
            "--frames",
            "5",
        ])
        .arg("--out")
        .arg(dir.path().join("framed"))
        .output()
        .unwrap();
    assert!(!framed.status.success());
    let stderr = String::from_utf8_lossy(&framed.stderr);
    // miette wraps the message to the terminal: compare with the frame and spaces removed.
    let flat: String = stderr.split_whitespace().filter(|t| *t != "│").collect();
    assert!(flat.contains("noGPUadapter"), "{stderr}");
    assert!(flat.contains("mesa-vulkan-drivers"), "{stderr}");
}

#[test]
fn headless_rendering_without_a_runtime_dir_prints_no_driver_noise() {
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("shot.png");
    for runtime_dir in [None, Some("/nonexistent/runtime")] {
        let mut cmd = proxemic();
        cmd.args([
            "snapshot",
            "worlds/straight.toml",
            "--at",
            "0.5",
            "--size",
            "64x36",
        ]);
        cmd.arg("--out").arg(&png).env_remove("RUST_LOG");
        match runtime_dir {
            None => cmd.env_remove("XDG_RUNTIME_DIR"),
            Some(d) => cmd.env("XDG_RUNTIME_DIR", d),
        };
        let out = cmd.output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{stderr}");
        // Mesa's "error: XDG_RUNTIME_DIR is invalid" and wgpu's probe of an absent GL driver
        // read as failures; the frame was rendered.
        assert!(
            !stderr.contains("XDG_RUNTIME_DIR") && !stderr.to_lowercase().contains("error"),
            "{stderr}"
        );
        assert_eq!(png_size(&png), [64, 36]);
    }
}

/// The height in pixel rows of the time stamp's text in the top left corner of `path`: the
/// first run of consecutive rows from the top with dark pixels (every channel under 128) in
/// the left quarter. The stamp is the first thing there; the wall below it is a later run.
fn stamp_ink_rows(path: &Path) -> u32 {
    let image = proxemic::render::Image::load_png(path).unwrap_or_else(|e| panic!("{e}"));
    let [w, h] = image.size_px;
    let dark = |y: u32| (0..w / 4).any(|x| image.pixel(x, y)[..3].iter().all(|&c| c < 128));
    let first = (0..h / 2)
        .find(|&y| dark(y))
        .unwrap_or_else(|| panic!("no ink in the top left of {}", path.display()));
    (first..h).take_while(|&y| dark(y)).count() as u32
}

#[test]
fn font_scale_makes_the_text_of_snapshot_run_and_render_bigger() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let ok = |out: std::process::Output| {
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    // The text is 12 px at 360 px high (1/30 of it); twice that at --font-scale 2. A glyph's
    // ink rounds to whole pixels at each size, so the ratio holds to about a pixel of each.
    let grew = |small: u32, big: u32, what: &str| {
        let ratio = big as f64 / small as f64;
        assert!(
            (1.6..=2.4).contains(&ratio),
            "{what}: ink {small} px tall, {big} px at --font-scale 2"
        );
    };
    let snapshot = |scale: &str, png: &Path| {
        ok(proxemic()
            .args(["snapshot", "worlds/straight.toml", "--at", "1"])
            .args([
                "--size",
                "640x360",
                "--no-labels",
                "--font-scale",
                scale,
                "--out",
            ])
            .arg(png)
            .output()
            .unwrap());
        stamp_ink_rows(png)
    };
    let (one, two) = (
        snapshot("1", &d.join("1.png")),
        snapshot("2", &d.join("2.png")),
    );
    grew(one, two, "snapshot");
    // `run --frames` and `render --frames` of that run, at both scales.
    // The first frame of `command` (`run WORLD ...` or `render RUN_DIR`) at `scale`.
    let first_frame = |command: &[&std::ffi::OsStr], scale: &str, out: &Path| {
        ok(proxemic()
            .args(command)
            .args(["--frames", "100", "--size", "640x360", "--no-labels"])
            .args(["--font-scale", scale])
            .arg("--out")
            .arg(out)
            .output()
            .unwrap());
        stamp_ink_rows(&out.join("frames/frame_000000.png"))
    };
    let run_args = ["run", "worlds/straight.toml", "--duration", "0.2"].map(std::ffi::OsStr::new);
    let run = |scale: &str, out: &Path| first_frame(&run_args, scale, out);
    grew(run("1", &d.join("r1")), run("2", &d.join("r2")), "run");
    let recorded = d.join("r1");
    let render_args = [std::ffi::OsStr::new("render"), recorded.as_os_str()];
    let render = |scale: &str, out: &Path| first_frame(&render_args, scale, out);
    grew(
        render("1", &d.join("p1")),
        render("2", &d.join("p2")),
        "render",
    );
    // Out of range is a usage error that says the range.
    let bad = proxemic()
        .args([
            "snapshot",
            "worlds/straight.toml",
            "--font-scale",
            "9",
            "--out",
        ])
        .arg(d.join("x.png"))
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("from 0.5 to 4"));
}
