//! `proxemic render RUN_DIR` draws a recorded run afterwards: simulated again from its world,
//! seed and (for external robots) recorded commands, so a built-in controller's frames are
//! those `proxemic run --frames` drew while it ran, byte for byte.

use std::process::Command;

fn proxemic(args: &[&str]) -> std::process::Output {
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn a_rendered_run_has_the_frames_the_run_drew() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let again = dir.path().join("again");
    let (run_s, again_s) = (run.to_str().unwrap(), again.to_str().unwrap());
    proxemic(&[
        "run",
        "worlds/crowd_follow.toml",
        "--out",
        run_s,
        "--duration",
        "1",
        "--seed",
        "4",
        "--frames",
        "20",
        "--size",
        "160x120",
    ]);
    let out = proxemic(&[
        "render", run_s, "--out", again_s, "--frames", "20", "--size", "160x120",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    // A built-in controller's run comes back exactly: the only difference is the trace's
    // rounding of positions to 6 decimals, at most sqrt(2) * 5e-7 m.
    let within: f64 = stdout
        .split("within ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no drift in {stdout}"));
    assert!(within <= 2f64.sqrt() * 5e-7 + 1e-12, "{stdout}");
    let names = |d: &std::path::Path| {
        let mut v: Vec<_> = std::fs::read_dir(d.join("frames"))
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        v.sort();
        v
    };
    let frames = names(&run);
    assert_eq!(frames.len(), 3, "ticks 0, 20 and 40 of 50");
    assert_eq!(frames, names(&again));
    for f in &frames {
        assert!(
            std::fs::read(run.join("frames").join(f)).unwrap()
                == std::fs::read(again.join("frames").join(f)).unwrap(),
            "{f:?} differs"
        );
    }
}

#[test]
fn render_refuses_a_folder_without_a_run_and_a_changed_world() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["render"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not a run folder"));
    // A run whose world file changed afterwards cannot be drawn as it ran.
    let world = dir.path().join("w.toml");
    std::fs::copy("worlds/straight_follow.toml", &world).unwrap();
    let run = dir.path().join("run");
    proxemic(&[
        "run",
        world.to_str().unwrap(),
        "--out",
        run.to_str().unwrap(),
        "--duration",
        "0.2",
    ]);
    let text = std::fs::read_to_string(&world).unwrap();
    std::fs::write(&world, format!("{text}\n# edited\n")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["render"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("changed since the run"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
