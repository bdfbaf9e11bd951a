//! The `impedance` controller in world files: Table I defaults, validation that points at the
//! field, and the trace columns of its diagnostics.

use proxemic::record::{RunOptions, run_headless};
use proxemic::world::{ControllerKind, ImpedanceSpec, World, world_files};

const BASE: &str = r#"
[[people]]
id = "target"
role = "target"
start = { x_m = 3.0, y_m = 3.0 }
route = [ { walk_to = { to = [10.0, 3.0], speed_mps = 0.8 } } ]

[robot]
start = { x_m = 1.5, y_m = 3.0 }

[controller]
kind = "impedance"
"#;

fn problems(text: &str) -> Vec<proxemic::world::Problem> {
    match World::from_source("t.toml", text) {
        Ok(_) => Vec::new(),
        Err(e) => e.problems().to_vec(),
    }
}

#[test]
fn defaults_are_table_1_with_every_part_on_and_no_limits() {
    let d = ImpedanceSpec::default();
    assert_eq!(
        (d.rho_d_m, d.inertia_kg, d.damping_nspm, d.stiffness_npm),
        (1.0, 0.008, 0.05, 0.2)
    );
    assert_eq!(
        (d.heading_gain_per_s, d.compensator_threshold_m),
        (1.5, [0.1, 0.1])
    );
    assert_eq!(
        (
            d.safe_distance_m,
            d.avoidance_gain_per_s2,
            d.avoidance_angle_decay_per_rad,
            d.avoidance_distance_decay_per_m
        ),
        (0.6, 60.0, 0.42, 0.10)
    );
    assert_eq!((d.repulsion_gain_n, d.repulsion_exponent), (1.0, 4.0));
    assert!(d.repulsion && d.compensator && d.avoidance);
    assert_eq!(
        (
            d.max_speed_mps,
            d.max_turn_rate_radps,
            d.max_accel_mps2,
            d.max_angular_accel_radps2
        ),
        (None, None, None, None)
    );
    // No table and an empty table both mean the defaults.
    let w = World::from_source("t.toml", BASE).unwrap();
    assert_eq!(w.spec.controller.kind, ControllerKind::Impedance);
    assert_eq!(w.spec.controller.impedance, None);
    let w = World::from_source("t.toml", &format!("{BASE}\n[controller.impedance]\n")).unwrap();
    assert_eq!(w.spec.controller.impedance, Some(ImpedanceSpec::default()));
}

#[test]
fn bad_values_are_reported_at_their_field() {
    let text = format!(
        "{BASE}\n[controller.impedance]\nrho_d_m = 0.4\ndamping_nspm = -1.0\ncompensator_threshold_m = [0.1, 0.0]\nmax_speed_mps = 0.0\n"
    );
    let found = problems(&text);
    let line_of = |needle: &str| text.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
    for (path, needle) in [
        ("controller.impedance.rho_d_m", "rho_d_m"),
        ("controller.impedance.damping_nspm", "damping_nspm"),
        (
            "controller.impedance.compensator_threshold_m[1]",
            "compensator_threshold_m",
        ),
        ("controller.impedance.max_speed_mps", "max_speed_mps"),
    ] {
        let p = found
            .iter()
            .find(|p| p.path == path)
            .unwrap_or_else(|| panic!("no problem at {path}: {found:#?}"));
        assert_eq!(p.line, line_of(needle), "{path}: {p:?}");
    }
    assert_eq!(found.len(), 4, "{found:#?}");
    assert!(
        found[0].message.contains("intimate zone"),
        "{}",
        found[0].message
    );
}

#[test]
fn unknown_fields_and_misplaced_tables_are_refused() {
    let typo = problems(&format!("{BASE}\n[controller.impedance]\nrho_d = 1.0\n"));
    assert_eq!(typo.len(), 1);
    assert!(typo[0].message.contains("unknown field"), "{typo:?}");

    let no_target = problems(&BASE.replace("role = \"target\"", "role = \"bystander\""));
    assert!(
        no_target.iter().any(|p| p.path == "controller.kind"),
        "{no_target:#?}"
    );

    let open_loop = BASE.replace(
        "kind = \"impedance\"",
        "kind = \"open_loop\"\nopen_loop = { v_mps = 0.5 }\nimpedance = { rho_d_m = 1.2 }",
    );
    let misplaced = problems(&open_loop);
    assert_eq!(misplaced.len(), 1, "{misplaced:#?}");
    assert_eq!(misplaced[0].path, "controller.impedance");
}

#[test]
fn every_shipped_world_is_valid() {
    let dir = format!("{}/worlds", env!("CARGO_MANIFEST_DIR"));
    let files = world_files(&dir).unwrap();
    for name in [
        "straight",
        "s_curve",
        "stop_and_step_back",
        "u_turn",
        "straight_follow",
        "head_on",
    ] {
        assert!(
            files.iter().any(|f| f.file_stem().unwrap() == name),
            "{name}.toml is missing"
        );
    }
    for f in files {
        World::load(&f).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn the_trace_carries_the_follower_diagnostics() {
    let mut text = std::fs::read_to_string(format!(
        "{}/worlds/straight_follow.toml",
        env!("CARGO_MANIFEST_DIR")
    ))
    .unwrap();
    text = text.replace("duration_s = 20.0", "duration_s = 3.0");
    let world = World::from_source("straight_follow.toml", &text).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let report = run_headless(world, dir.path(), RunOptions::default()).unwrap();
    let mut reader = csv::Reader::from_path(&report.trace).unwrap();
    let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
    let tail = [
        "interaction_force_x_n",
        "interaction_force_y_n",
        "compensator_ref",
        "avoidance_ref",
        "repulsion_n",
        "compensator_active",
        "error_x_in_robot_m",
        "error_y_in_robot_m",
        "command_x_mps2",
        "command_y_mps2",
    ];
    assert_eq!(&header[header.len() - tail.len()..], tail.as_slice());
    assert_eq!(report.summary.controller, "impedance");
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert_eq!(rows.len() as u64, report.summary.trace_rows);
    let mut active = 0;
    for r in &rows {
        for name in tail {
            assert!(!r[col(name)].is_empty(), "{name} empty at t = {}", &r[0]);
        }
        match &r[col("compensator_active")] {
            "1" => active += 1,
            "0" => {}
            other => panic!("compensator_active = {other}"),
        }
    }
    // Started 1.9 m off its place, the robot is outside delta at first and inside by 3 s.
    assert_eq!(&rows[0][col("compensator_active")], "0");
    assert_eq!(&rows[rows.len() - 1][col("compensator_active")], "1");
    assert!(active > 0);
    // Started outside the threshold zone, with no repulsion at the first tick.
    let rho0: f64 = rows[0][col("rho_m")].parse().unwrap();
    let f0: f64 = rows[0][col("repulsion_n")].parse().unwrap();
    assert!(rho0 > 1.0 && f0 == 0.0);
}
