//! `proxemic compare` runs one world per controller, prints one table, writes compare.csv with
//! a row per controller (equal to that controller's own summary) and one image of all paths.

use std::process::Command;

#[test]
fn compare_runs_each_controller_and_writes_a_table_a_csv_and_an_image() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args([
            "compare",
            "worlds/straight.toml",
            "--controllers",
            "impedance,pid,potential_field",
            "--duration",
            "6",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "impedance",
        "pid",
        "potential_field",
        "settling time",
        "intimate-zone entries",
    ] {
        assert!(stdout.contains(needle), "{needle} missing from\n{stdout}");
    }
    let mut reader = csv::Reader::from_path(dir.path().join("compare.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let names: Vec<&str> = rows.iter().map(|r| &r[0]).collect();
    assert_eq!(names, ["impedance", "pid", "potential_field"]);
    // Each row is that controller's own run.
    let col = header
        .iter()
        .position(|h| h == "following.min_rho_m")
        .unwrap();
    for r in &rows {
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.path().join(&r[0]).join("summary.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(summary["controller"], r[0].to_string());
        let min_rho = summary["metrics"]["following"]["min_rho_m"]
            .as_f64()
            .unwrap();
        assert_eq!(r[col].parse::<f64>().unwrap(), min_rho);
    }
    // The controllers really differ.
    assert!(rows[0][col] != rows[1][col] || rows[1][col] != rows[2][col]);
    let png = std::fs::read(dir.path().join("compare.png")).expect("compare.png");
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn compare_names_the_known_controllers_when_given_an_unknown_one() {
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args([
            "compare",
            "worlds/straight.toml",
            "--controllers",
            "impedence",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("unknown controller \"impedence\"") && stderr.contains("potential_field"),
        "{stderr}"
    );
}

fn run_compare(args: &[&str], out: &std::path::Path) -> std::process::Output {
    let output = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .arg("compare")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// The target's (x, y) column text of a run's trace, row by row.
fn target_path(dir: &std::path::Path) -> Vec<(String, String)> {
    let mut reader = csv::Reader::from_path(dir.join("trace.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let ix = header.iter().position(|h| h == "target_x_m").unwrap();
    let iy = header.iter().position(|h| h == "target_y_m").unwrap();
    reader
        .records()
        .map(|r| {
            let r = r.unwrap();
            (r[ix].to_string(), r[iy].to_string())
        })
        .collect()
}

#[test]
fn compare_on_several_seeds_reports_each_run_and_the_mean_with_its_interval() {
    let dir = tempfile::tempdir().unwrap();
    let out = run_compare(
        &[
            "worlds/crowd_follow.toml",
            "--controllers",
            "impedance,pid",
            "--duration",
            "4",
            "--seeds",
            "3",
            "--seed",
            "5",
        ],
        dir.path(),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains("3 seeds from 5") && stdout.contains("+-"),
        "{stdout}"
    );
    let mut reader = csv::Reader::from_path(dir.path().join("compare.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    let keys: Vec<(String, String)> = rows
        .iter()
        .map(|r| (r[0].to_string(), r[1].to_string()))
        .collect();
    let expected: Vec<(String, String)> = ["impedance", "pid"]
        .iter()
        .flat_map(|k| (5..8).map(move |s| (k.to_string(), s.to_string())))
        .collect();
    assert_eq!(keys, expected);
    // Each row is its own run, in its own folder, with that seed.
    for r in &rows {
        let summary: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(
                dir.path()
                    .join(&r[0])
                    .join(format!("seed-{}", &r[1]))
                    .join("summary.json"),
            )
            .unwrap(),
        )
        .unwrap();
        assert_eq!(summary["seed"].to_string(), r[1].to_string());
    }
    // The summary's mean and interval are those of the rows: mean +- t(0.975, 2) s / sqrt 3.
    let col = header
        .iter()
        .position(|h| h == "following.min_rho_m")
        .unwrap();
    let values: Vec<f64> = rows[..3].iter().map(|r| r[col].parse().unwrap()).collect();
    let mean = values.iter().sum::<f64>() / 3.0;
    let s = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
    let half = 4.303 * s / 3f64.sqrt();
    let mut summary = csv::Reader::from_path(dir.path().join("compare_summary.csv")).unwrap();
    let row = summary
        .records()
        .map(|r| r.unwrap())
        .find(|r| &r[0] == "impedance" && &r[1] == "following.min_rho_m")
        .expect("a summary row");
    assert_eq!(&row[2], "3");
    let got: Vec<f64> = (3..6).map(|i| row[i].parse().unwrap()).collect();
    for (g, e) in got.iter().zip([mean, mean - half, mean + half]) {
        assert!((g - e).abs() < 1e-9, "{got:?} against {mean} +- {half}");
    }
}

#[test]
fn a_fixed_target_walks_the_same_path_for_every_controller() {
    // In crowd_follow the target walks with the crowd model and reacts to the robot: each
    // controller meets its own target walk, unless the walk is fixed.
    let free = tempfile::tempdir().unwrap();
    let args = [
        "worlds/crowd_follow.toml",
        "--controllers",
        "impedance,pid",
        "--duration",
        "8",
    ];
    let out = run_compare(&args, free.path());
    assert!(String::from_utf8_lossy(&out.stdout).contains("one panel each"));
    assert_ne!(
        target_path(&free.path().join("impedance")),
        target_path(&free.path().join("pid"))
    );
    let fixed = tempfile::tempdir().unwrap();
    let with_fixed: Vec<&str> = args.iter().copied().chain(["--fixed-target"]).collect();
    run_compare(&with_fixed, fixed.path());
    // The replayed walk passes through every recorded sample, and the samples are the
    // reference run's rows: the same text in every trace.
    let reference = target_path(&fixed.path().join("reference"));
    assert_eq!(target_path(&fixed.path().join("impedance")), reference);
    assert_eq!(target_path(&fixed.path().join("pid")), reference);
    assert!(fixed.path().join("reference/target_walk.csv").exists());
    let png = std::fs::read(fixed.path().join("compare.png")).expect("compare.png");
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn compare_explains_that_external_controllers_run_from_python() {
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args([
            "compare",
            "worlds/straight.toml",
            "--controllers",
            "pid,external",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("driven from Python") && !stderr.contains("external,"),
        "{stderr}"
    );
}
