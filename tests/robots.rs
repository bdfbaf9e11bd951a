//! Several robots in one world: each with its own controller, trace and metrics; solid robots
//! collide and see each other, ghosts pass through each other unseen.

mod common;

use common::*;
use proxemic::record::{RunOptions, run_headless};
use proxemic::sim::Sim;
use proxemic::world::World;
use std::process::Command;

/// Two robots on the x axis, 3 m apart and facing each other, both driven open loop at
/// 0.5 m/s; `ghost` is the second robot's flag.
fn facing_pair(ghost: bool, duration_s: f64) -> String {
    format!(
        r#"
plant = "physics"
[run]
duration_s = {duration_s}

[robot]
start = {{ x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }}

[controller]
kind = "open_loop"
open_loop = {{ v_mps = 0.5, w_radps = 0.0 }}

[[robots]]
id = "oncoming"
start = {{ x_m = 3.0, y_m = 0.0, theta_rad = 3.141592653589793 }}
ghost = {ghost}

[robots.controller]
kind = "open_loop"
open_loop = {{ v_mps = 0.5, w_radps = 0.0 }}
"#
    )
}

#[test]
fn solid_robots_collide_and_do_not_pass_through_each_other() {
    // Closing at 1 m/s, the 0.6 m of footprints meet after (3 - 0.6) / 1 = 2.4 s (less the
    // drives' spin-up); by 8 s two ghosts would be 5 m past each other.
    let mut sim = Sim::new(world("pair", &facing_pair(false, 8.0)));
    let mut min_gap_m = f64::INFINITY;
    run_to_end(&mut sim, |sim| {
        let (a, b) = (sim.robot_state_of(0).pose, sim.robot_state_of(1).pose);
        min_gap_m = min_gap_m.min(b.x_m - a.x_m);
    });
    let (a, b) = (sim.robot_state_of(0).pose, sim.robot_state_of(1).pose);
    assert!(b.x_m > a.x_m, "they passed through: {a:?} {b:?}");
    // Centre to centre at least two radii, less the contact tolerance and a solver's
    // penetration of a few millimetres.
    assert!(min_gap_m > 0.6 - 0.02, "closest centres {min_gap_m} m");
    assert!(
        sim.contacts_of(0).count("robot") >= 1,
        "{:?}",
        sim.contacts()
    );
    assert!(sim.contacts_of(1).count("robot") >= 1);
    assert_eq!(sim.contacts_of(0).count("wall"), 0);
}

#[test]
fn ghosts_pass_through_each_other_as_if_alone() {
    let mut pair = Sim::new(world("ghosts", &facing_pair(true, 8.0)));
    run_to_end(&mut pair, |_| {});
    assert_eq!(pair.contacts_of(0).total(), 0);
    assert_eq!(pair.contacts_of(1).total(), 0);
    // The same first robot alone ends exactly where it ends beside the ghost.
    let alone = open_loop_world(
        "",
        "open_loop = { v_mps = 0.5, w_radps = 0.0 }",
        "duration_s = 8.0",
    );
    let mut alone = Sim::new(world("alone", &alone));
    run_to_end(&mut alone, |_| {});
    assert_eq!(pair.robot_state_of(0), alone.robot_state());
    // And the ghost drove the mirror image: 0.5 m/s for 8 s less the spin-up, past the other.
    let (a, b) = (pair.robot_state_of(0).pose, pair.robot_state_of(1).pose);
    assert!(b.x_m < a.x_m - 4.0, "{a:?} {b:?}");
    assert!(((3.0 - b.x_m) - a.x_m).abs() < 1e-3, "{a:?} {b:?}");
}

#[test]
fn a_lidar_sees_solid_robots_but_not_ghosts() {
    for ghost in [false, true] {
        let sim = Sim::new(world("pair", &facing_pair(ghost, 1.0)));
        let scan = sim.lidar_scan_for(0).expect("the lidar is on by default");
        // The other robot is the only thing in range: a 0.3 m disc centred 3 m ahead.
        let seen: Vec<_> = scan
            .obstacles
            .iter()
            .filter(|o| {
                let [x, y] = o.center_in_world_m;
                (x - 3.0).hypot(y) < 0.1
            })
            .collect();
        assert_eq!(seen.len(), usize::from(!ghost), "ghost = {ghost}: {scan:?}");
        let back = sim.lidar_scan_for(1).unwrap();
        assert_eq!(back.obstacles.len(), usize::from(!ghost), "ghost = {ghost}");
    }
}

#[test]
fn robot_2_of_fig7_runs_beside_robot_1_with_its_own_trace_and_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let both = run_headless(
        World::load("worlds/s_curve_two_robots.toml").unwrap(),
        &dir.path().join("both"),
        RunOptions::default(),
    )
    .unwrap();
    let alone = run_headless(
        World::load("worlds/s_curve.toml").unwrap(),
        &dir.path().join("alone"),
        RunOptions::default(),
    )
    .unwrap();
    // Robot-1 beside a ghost drives exactly as it does alone.
    assert!(
        std::fs::read(&both.trace).unwrap() == std::fs::read(&alone.trace).unwrap(),
        "robot 1's trace changed when a ghost joined"
    );
    let s = &both.summary;
    assert_eq!(s.robots.len(), 1);
    let r2 = &s.robots[0];
    assert_eq!(
        (r2.id.as_str(), r2.controller, r2.ghost),
        ("robot_2", "impedance", true)
    );
    let trace2 = dir.path().join("both").join(&r2.trace);
    let text = std::fs::read_to_string(&trace2).unwrap();
    assert_eq!(
        text.lines().count() as u64,
        s.trace_rows + 1,
        "header and a row per tick"
    );
    let header = std::fs::read_to_string(&both.trace).unwrap();
    assert_eq!(
        text.lines().next(),
        header.lines().next(),
        "the same columns"
    );
    // The summary on disk carries robot 2 too.
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&both.summary_path).unwrap()).unwrap();
    assert_eq!(json["robots"][0]["id"], "robot_2");
    assert_eq!(json["robots"][0]["trace"], "trace_robot_2.csv");
    // Robot-2 beside Robot-1 drives exactly as it does alone, with the compensator off: side
    // by side is the same experiment as two runs.
    let mut spec = shipped_spec("s_curve");
    impedance_mut(&mut spec).compensator = false;
    let solo = run_headless(
        world_from_spec(&spec),
        &dir.path().join("solo"),
        RunOptions::default(),
    )
    .unwrap();
    assert!(
        text.as_bytes() == std::fs::read(&solo.trace).unwrap(),
        "robot 2's trace differs from the same robot alone"
    );
    // The same metrics too; only the list of collision partners grows by "robot".
    let json = |m: &proxemic::metrics::Metrics| serde_json::to_value(m).unwrap();
    let (side, alone) = (json(&r2.metrics), json(&solo.summary.metrics));
    for key in ["following", "motion", "min_distance", "target_zone_time"] {
        assert_eq!(side[key], alone[key], "{key}");
    }
    let robot_hits = &side["collisions"].as_array().unwrap()[4];
    assert_eq!(
        (robot_hits["with"].as_str(), robot_hits["count"].as_u64()),
        (Some("robot"), Some(0))
    );
}

#[test]
fn two_identical_ghosts_write_identical_traces() {
    let mut spec = shipped_spec("s_curve_two_robots");
    spec.robots[0].controller = spec.controller.clone();
    let dir = tempfile::tempdir().unwrap();
    let report = run_headless(world_from_spec(&spec), dir.path(), RunOptions::default()).unwrap();
    let one = std::fs::read(&report.trace).unwrap();
    let two = std::fs::read(dir.path().join("trace_robot_2.csv")).unwrap();
    assert!(
        one == two,
        "the same controller from the same start drove differently"
    );
}

#[test]
fn run_prints_every_robot() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["run", "worlds/s_curve_two_robots.toml", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("robot robot_2 (ghost) (impedance)"),
        "{stdout}"
    );
    assert!(dir.path().join("trace_robot_2.csv").is_file());
    let check = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["check", "worlds/s_curve_two_robots.toml"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&check.stdout);
    assert!(stdout.contains("robot \"robot_2\" (ghost)"), "{stdout}");
}

#[test]
fn on_the_model_plant_robots_follow_the_model_through_each_other_and_contacts_are_counted() {
    // Kinematic bodies do not push each other: model (2) moves both, and the overlap is
    // still counted as a contact, as the model plant counts every contact.
    let text = facing_pair(false, 8.0).replace("plant = \"physics\"", "plant = \"model\"");
    let mut sim = Sim::new(world("model pair", &text));
    run_to_end(&mut sim, |_| {});
    let (a, b) = (sim.robot_state_of(0).pose, sim.robot_state_of(1).pose);
    assert!(b.x_m < a.x_m - 4.0, "{a:?} {b:?}");
    assert_eq!(sim.contacts_of(0).count("robot"), 1);
    assert_eq!(sim.contacts_of(1).count("robot"), 1);
    let ghosts = facing_pair(true, 8.0).replace("plant = \"physics\"", "plant = \"model\"");
    let mut sim = Sim::new(world("model ghosts", &ghosts));
    run_to_end(&mut sim, |_| {});
    assert_eq!(sim.contacts_of(0).total(), 0);
}
