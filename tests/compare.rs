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
