//! Recorded headless runs: the files, their columns, determinism, and interruption.

use proxemic::record::{RunOptions, run_headless};
use proxemic::world::World;
use std::process::Command;
use std::sync::atomic::AtomicBool;

#[test]
fn the_same_world_and_seed_give_a_byte_identical_trace() {
    let dir = tempfile::tempdir().unwrap();
    for world in ["worlds/s_curve.toml", "worlds/u_turn.toml"] {
        let mut traces = Vec::new();
        for run in 0..2 {
            let out = dir.path().join(format!("run{run}"));
            let w = World::load(world).unwrap();
            let report = run_headless(w, &out, RunOptions::default()).unwrap();
            traces.push(std::fs::read(report.trace).unwrap());
        }
        assert!(traces[0].len() > 10_000);
        assert!(
            traces[0] == traces[1],
            "{world}: traces differ between runs"
        );
    }
}

#[test]
fn run_writes_a_trace_row_per_tick_and_a_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("straight");
    let status = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["run", "worlds/straight.toml", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    let stdout = String::from_utf8_lossy(&status.stdout);
    assert!(
        stdout.contains("real time") && stdout.contains("collisions"),
        "{stdout}"
    );

    let mut reader = csv::Reader::from_path(out.join("trace.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    for col in [
        "time_s",
        "robot_x_m",
        "robot_theta_rad",
        "v_ref",
        "w_ref",
        "torque_left_nm",
        "target_x_m",
        "rho_m",
        "alpha_rad",
        "beta_rad",
        "zone",
        "interaction_force_x_n",
    ] {
        assert!(header.iter().any(|h| h == col), "missing column {col}");
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    // 20 s at 50 Hz, both ends included.
    assert_eq!(rows.len(), 1001);
    let idx = |name: &str| header.iter().position(|h| h == name).unwrap();
    let last_t: f64 = rows.last().unwrap()[idx("time_s")].parse().unwrap();
    assert!((last_t - 20.0).abs() < 1e-6);
    // The follower starts 1.5 m behind and closes to rho_d = 1 m: the gap never leaves the
    // personal and social zones, and the follower's columns are filled.
    for r in &rows {
        let rho: f64 = r[idx("rho_m")].parse().unwrap();
        assert!(rho > 0.45 && rho < 1.6, "rho {rho}");
        assert!(["personal", "social"].contains(&&r[idx("zone")]));
        assert!(!r[idx("interaction_force_x_n")].is_empty());
    }
    assert_eq!(&rows.last().unwrap()[idx("zone")], "personal");

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["world"]["name"], "straight");
    assert_eq!(summary["world"]["sha256"].as_str().unwrap().len(), 64);
    assert_eq!(summary["seed"], 1);
    assert_eq!(summary["interrupted"], false);
    assert_eq!(summary["trace_rows"], 1001);
    assert!(summary["real_time_factor"].as_f64().unwrap() > 0.0);
    let zones = &summary["metrics"]["target_zone_time"];
    let total: f64 = ["intimate_s", "personal_s", "social_s", "public_s"]
        .iter()
        .map(|z| zones[z].as_f64().unwrap())
        .sum();
    assert!((total - 20.0).abs() < 1e-6);
    assert!(!out.join("trace.csv.partial").exists());
}

#[test]
fn a_stopped_run_leaves_a_valid_trace_and_says_so() {
    let dir = tempfile::tempdir().unwrap();
    let stop = AtomicBool::new(true);
    let w = World::load("worlds/straight.toml").unwrap();
    let report = run_headless(
        w,
        dir.path(),
        RunOptions {
            progress: false,
            stop: Some(&stop),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert!(report.summary.interrupted);
    assert_eq!(report.summary.trace_rows, 1);
    let text = std::fs::read_to_string(&report.trace).unwrap();
    assert_eq!(text.lines().count(), 2);
}

#[cfg(unix)]
#[test]
fn ctrl_c_on_a_long_run_flushes_the_trace_and_marks_the_summary() {
    use std::time::{Duration, Instant};
    let dir = tempfile::tempdir().unwrap();
    let child = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args([
            "run",
            "worlds/straight.toml",
            "--duration",
            "20000", // long enough to interrupt; within the 24 h bound and a few hundred MB
            "--out",
        ])
        .arg(dir.path())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until the run is under way (the partial trace exists), then interrupt it.
    let started = Instant::now();
    while !dir.path().join("trace.csv.partial").exists() {
        assert!(
            started.elapsed() < Duration::from_secs(60),
            "the run never started"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    std::thread::sleep(Duration::from_millis(300));
    let kill = Command::new("sh")
        .args(["-c", &format!("kill -INT {}", child.id())])
        .status()
        .unwrap();
    assert!(kill.success());
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "exit {:?}", out.status);
    assert!(String::from_utf8_lossy(&out.stdout).contains("INTERRUPTED"));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["interrupted"], true);
    let covered = summary["duration_s"].as_f64().unwrap();
    assert!(covered > 0.0 && covered < 100000.0);
    // Every row is complete: the file parses and has the summary's row count.
    let mut reader = csv::Reader::from_path(dir.path().join("trace.csv")).unwrap();
    let mut rows = 0u64;
    for record in reader.records() {
        record.expect("a complete row");
        rows += 1;
    }
    assert_eq!(rows, summary["trace_rows"].as_u64().unwrap());
}
