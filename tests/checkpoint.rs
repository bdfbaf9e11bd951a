//! Checkpoints: a sim saved mid-run and restored steps on bit for bit as the uninterrupted
//! run does, for every shipped world (physics and model plants, crowds and flows, two robots,
//! the lidar).

use proxemic::runner::{OnTick, Runner};
use proxemic::sim::{ExternalControllers, Sim};
use proxemic::world::{World, world_files};

/// Every number the state shows at a tick: each robot's odometry and command, each person's
/// and crowd member's motion, as bits.
fn fingerprint(sim: &Sim) -> Vec<u64> {
    let mut v = vec![sim.time_s().to_bits()];
    for i in 0..sim.robot_count() {
        let s = sim.robot_state_of(i);
        let c = sim.output_of(i).command;
        v.extend(
            [s.pose.x_m, s.pose.y_m, s.pose.theta_rad, s.v_mps, s.w_radps]
                .iter()
                .chain(&[c.v_ref, c.w_ref])
                .map(|x| x.to_bits()),
        );
        v.push(sim.contacts_of(i).total());
    }
    for p in sim.people().iter().chain(sim.crowd()) {
        let m = &p.motion;
        v.extend(
            [m.pose.x_m, m.pose.y_m, m.pose.theta_rad]
                .iter()
                .chain(&m.velocity_mps)
                .map(|x| x.to_bits()),
        );
    }
    v
}

/// The fingerprints of every tick after `from_step` of a run stepped by `runner`.
fn ticks_from<S: std::borrow::BorrowMut<Sim>>(runner: &mut Runner<S>) -> Vec<Vec<u64>> {
    let mut out = Vec::new();
    runner
        .run_to_end(&mut [&mut OnTick(|s: &Sim| out.push(fingerprint(s)))], None)
        .unwrap();
    out
}

fn check_world(world: &World, cut_fraction: f64) {
    let sim = Sim::new(world.clone());
    let total = (world.spec.run.duration_s / world.spec.run.dt_s).round() as u64;
    // Off the control grid on purpose: the held command must survive the checkpoint too.
    let cut = ((total as f64 * cut_fraction) as u64) | 1;

    let mut whole = Runner::new(sim);
    for _ in 0..cut {
        whole.step(&mut []).unwrap();
    }
    let saved = whole.sim().save_state().unwrap();
    let after_whole = ticks_from(&mut whole);

    let restored = Sim::restore(world.clone(), ExternalControllers::new(), &saved).unwrap();
    assert_eq!(restored.step_index(), cut);
    // Saving the restored sim gives the same bytes: nothing was lost or added on the way.
    assert_eq!(
        restored.save_state().unwrap(),
        saved,
        "{}: the restored state saves differently",
        world.name()
    );
    let after_restore = ticks_from(&mut Runner::resume(restored));
    assert_eq!(after_whole.len(), after_restore.len(), "{}", world.name());
    for (k, (a, b)) in after_whole.iter().zip(&after_restore).enumerate() {
        assert_eq!(
            a,
            b,
            "{}: tick {k} after the checkpoint differs",
            world.name()
        );
    }
}

#[test]
fn every_shipped_world_resumes_bit_for_bit() {
    for file in world_files("worlds").unwrap() {
        let world = World::load(&file).unwrap();
        check_world(&world, 0.4);
    }
}

#[test]
fn a_line_of_sight_tracker_resumes_bit_for_bit() {
    // A crowd hides the target and may be taken for them; detections are drawn, samples late.
    let mut world = World::load("worlds/crowd_follow.toml").unwrap();
    let t = &mut world.spec.sensing.tracker;
    t.line_of_sight = true;
    t.association = proxemic::world::Association::Nearest;
    t.detection_probability = 0.8;
    t.rate_hz = Some(15.0);
    t.latency_s = 0.1;
    t.fov_rad = 3.0;
    for cut in [0.3, 0.7] {
        check_world(&world, cut);
    }
}

// ---- Recorded runs: `run --checkpoint-every`, `proxemic resume`, `sweep --resume` ----

use proxemic::record::{CHECKPOINT_FILE, RunOptions, resume_headless, run_headless};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_proxemic"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Runs `cmd`, which must succeed, and returns its standard output.
fn succeed(cmd: &mut Command) -> String {
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The `metrics` of a run's summary.json (wall times differ between runs; metrics may not).
fn metrics(dir: &Path) -> serde_json::Value {
    let s: serde_json::Value = serde_json::from_slice(&read(&dir.join("summary.json"))).unwrap();
    let mut m = s["metrics"].clone();
    if let Some(robots) = s.get("robots") {
        m["robots"] = robots.clone();
    }
    m
}

/// `a` and `b` hold the same trace, crowd and metrics.
fn assert_same_run(a: &Path, b: &Path, files: &[&str]) {
    for f in files {
        assert!(
            read(&a.join(f)) == read(&b.join(f)),
            "{f} differs between {} and {}",
            a.display(),
            b.display()
        );
    }
    assert_eq!(metrics(a), metrics(b));
}

fn world_for(file: &str, duration_s: f64) -> World {
    let mut w = World::load(file).unwrap();
    w.spec.run.duration_s = duration_s;
    w
}

#[test]
fn a_resumed_recording_equals_the_uninterrupted_one_in_another_folder_and_in_its_own() {
    let dir = tempfile::tempdir().unwrap();
    // Two robots (two traces) and a crowd with flows (crowd.csv).
    for (file, files) in [
        (
            "worlds/s_curve_two_robots.toml",
            &["trace.csv", "trace_robot_2.csv"][..],
        ),
        (
            "worlds/corridor_crowd.toml",
            &["trace.csv", "crowd.csv"][..],
        ),
    ] {
        let world = world_for(file, 12.0);
        let stem = Path::new(file).file_stem().unwrap().to_string_lossy();
        let full = dir.path().join(format!("{stem}-full"));
        run_headless(world.clone(), &full, RunOptions::default()).unwrap();
        let with_checkpoints = dir.path().join(format!("{stem}-ck"));
        let options = RunOptions {
            checkpoint_every_s: Some(5.0),
            ..RunOptions::default()
        };
        let report = run_headless(world, &with_checkpoints, options).unwrap();
        // Checkpointing changes nothing of the run itself.
        assert_same_run(&full, &with_checkpoints, files);
        let checkpoint = with_checkpoints.join(CHECKPOINT_FILE);
        assert_eq!(
            report.summary.checkpoint.as_deref(),
            Some(checkpoint.display().to_string().as_str())
        );
        // The last checkpoint is at 10 s; resuming it elsewhere redoes 10-12 s.
        let elsewhere = dir.path().join(format!("{stem}-elsewhere"));
        let resumed = resume_headless(&checkpoint, &elsewhere, RunOptions::default()).unwrap();
        assert_eq!(resumed.summary.resumed_from.as_ref().unwrap().at_s, 10.0);
        assert_same_run(&full, &elsewhere, files);
        // And in its own folder, over the finished files.
        resume_headless(&checkpoint, &with_checkpoints, RunOptions::default()).unwrap();
        assert_same_run(&full, &with_checkpoints, files);
    }
}

/// Waits until `path` exists (or the child ends); false if it ended first.
fn wait_for(path: &Path, child: &mut std::process::Child) -> bool {
    let deadline = Instant::now() + Duration::from_secs(120);
    while Instant::now() < deadline {
        if path.exists() {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return path.exists();
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    panic!("{} did not appear within two minutes", path.display());
}

#[test]
fn a_run_killed_with_sigkill_resumes_to_the_same_bytes() {
    let dir = tempfile::tempdir().unwrap();
    let full = dir.path().join("full");
    let killed = dir.path().join("killed");
    let world = "worlds/corridor_crowd.toml";
    let status = bin()
        .args(["run", world, "--duration", "150", "--out"])
        .arg(&full)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());

    let mut child = bin()
        .args([
            "run",
            world,
            "--duration",
            "150",
            "--checkpoint-every",
            "10",
            "--out",
        ])
        .arg(&killed)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let checkpoint = killed.join(CHECKPOINT_FILE);
    let alive = wait_for(&checkpoint, &mut child);
    // SIGKILL: no handler runs, the files stay as the kill left them.
    child.kill().unwrap();
    child.wait().unwrap();
    if alive {
        assert!(
            killed.join("trace.csv.partial").exists(),
            "a killed run keeps its partial trace"
        );
    }
    let stdout = succeed(
        bin()
            .arg("resume")
            .arg(&checkpoint)
            .arg("--out")
            .arg(&killed),
    );
    assert!(stdout.contains("resumed at t = "));
    assert_same_run(&full, &killed, &["trace.csv", "crowd.csv"]);
    assert!(!killed.join("trace.csv.partial").exists());
}

#[test]
fn a_damaged_or_foreign_checkpoint_is_refused_with_its_path() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let options = RunOptions {
        checkpoint_every_s: Some(1.0),
        ..RunOptions::default()
    };
    run_headless(world_for("worlds/straight.toml", 2.5), &run, options).unwrap();
    let checkpoint = run.join(CHECKPOINT_FILE);
    let bytes = read(&checkpoint);
    let cut = dir.path().join("cut.bin");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let foreign = dir.path().join("foreign.bin");
    std::fs::write(&foreign, b"not a checkpoint at all").unwrap();
    // One bit flipped in the middle of the simulation state.
    let flipped = dir.path().join("flipped.bin");
    let mut changed = bytes.clone();
    let middle = changed.len() / 2;
    changed[middle] ^= 0x10;
    std::fs::write(&flipped, changed).unwrap();
    for (file, says) in [
        (&cut, "is damaged"),
        (&flipped, "its SHA-256 does not match"),
        (&foreign, "is not a proxemic checkpoint"),
    ] {
        let out = bin()
            .arg("resume")
            .arg(file)
            .arg("--out")
            .arg(dir.path().join("x"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1));
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(says) && err.contains(&*file.to_string_lossy()),
            "{err}"
        );
    }
    // A trace that is not the one the checkpoint was written with is refused, not extended.
    std::fs::write(run.join("trace.csv"), "time_s\n").unwrap();
    let err = resume_headless(&checkpoint, &run, RunOptions::default()).unwrap_err();
    assert!(
        err.to_string()
            .contains("not the file the checkpoint was written with"),
        "{err}"
    );
}

#[test]
fn a_killed_sweep_resumes_and_its_csv_equals_an_uninterrupted_sweeps() {
    let dir = tempfile::tempdir().unwrap();
    let grid = [
        "sweep",
        "worlds/straight.toml",
        "--set",
        "seed=1..6",
        "--set",
        "run.duration_s=4",
        "--jobs",
        "1",
    ];
    let whole = dir.path().join("whole.csv");
    let status = bin()
        .args(grid)
        .arg("--out")
        .arg(&whole)
        .stdout(Stdio::null())
        .status()
        .unwrap();
    assert!(status.success());

    let killed = dir.path().join("killed.csv");
    let journal = dir.path().join("killed.csv.jobs");
    let mut child = bin()
        .args(grid)
        .arg("--out")
        .arg(&killed)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Kill once the journal holds its head and at least one finished job.
    let deadline = Instant::now() + Duration::from_secs(120);
    while std::fs::read_to_string(&journal)
        .map(|t| t.lines().count() < 2)
        .unwrap_or(true)
        && child.try_wait().unwrap().is_none()
    {
        assert!(Instant::now() < deadline, "no job finished in two minutes");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    if journal.exists() {
        // A line torn by the kill is dropped and its job runs again.
        let mut text = std::fs::read_to_string(&journal).unwrap();
        text.push_str("{\"job\":5,\"lead\":[\"5\",\"o");
        std::fs::write(&journal, text).unwrap();
        // Without --resume the journal is not overwritten.
        let out = bin().args(grid).arg("--out").arg(&killed).output().unwrap();
        assert!(!out.status.success());
        assert!(String::from_utf8_lossy(&out.stderr).contains("--resume"));
    }
    succeed(bin().args(grid).arg("--out").arg(&killed).arg("--resume"));
    assert_eq!(read(&whole), read(&killed));
    assert!(
        !journal.exists(),
        "the journal is removed once the CSV is written"
    );
}

#[test]
fn a_journal_of_another_sweep_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("s.csv");
    let journal = proxemic::experiment::Journal::path_for(&out);
    std::fs::write(
        &journal,
        "{\"proxemic_sweep_journal\":1,\"sweep\":{\"world_sha256\":\"00\",\"set\":[],\"shard\":\"0/1\"}}\n",
    )
    .unwrap();
    let o = bin()
        .args([
            "sweep",
            "worlds/straight.toml",
            "--set",
            "seed=1..2",
            "--resume",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("the journal of another sweep"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(journal.exists(), "a refused journal is kept");
}
