//! The viewer's UiCommands, replayed without a window, give the same trace as the equivalent
//! world file run headless (`proxemic run`).

use proxemic::app::session::{Limit, Param, Session, Switch, UiCommand};
use proxemic::record::{RunOptions, run_headless};
use proxemic::world::World;
use std::path::{Path, PathBuf};

const WORLD: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/straight.toml");
const DURATION_S: f64 = 3.0;

/// straight.toml cut to `DURATION_S`, with `edit` applied to its `[controller.impedance]`.
fn edited_world(dir: &Path, edit: impl FnOnce(&mut toml::Table)) -> PathBuf {
    let text = std::fs::read_to_string(WORLD).unwrap();
    let mut doc: toml::Table = toml::from_str(&text).unwrap();
    doc["run"].as_table_mut().unwrap()["duration_s"] = toml::Value::Float(DURATION_S);
    edit(
        doc["controller"].as_table_mut().unwrap()["impedance"]
            .as_table_mut()
            .unwrap(),
    );
    let path = dir.join("edited.toml");
    std::fs::write(&path, toml::to_string(&doc).unwrap()).unwrap();
    path
}

fn headless_trace(world: &Path, out: &Path) -> String {
    let world = World::load(world).unwrap_or_else(|e| panic!("{e}"));
    let report = run_headless(world, out, RunOptions::default()).unwrap();
    std::fs::read_to_string(report.trace).unwrap()
}

/// Loads straight.toml in a session, applies `commands` before starting, records, and steps
/// as many physics steps as `DURATION_S` takes.
fn session_trace(commands: Vec<UiCommand>, out: &Path) -> (String, Session) {
    let mut s = Session::new(World::load(WORLD).unwrap());
    for c in commands {
        s.apply(c);
    }
    assert_eq!(s.message, None);
    s.apply(UiCommand::StartRecording(out.to_path_buf()));
    let steps = (DURATION_S / s.sim().dt_s()).round() as u64;
    for _ in 0..steps {
        s.step();
    }
    s.apply(UiCommand::StopRecording);
    (std::fs::read_to_string(out.join("trace.csv")).unwrap(), s)
}

#[test]
fn parameters_set_before_starting_give_the_trace_of_a_world_file_with_them() {
    let dir = tempfile::tempdir().unwrap();
    let file = edited_world(dir.path(), |imp| {
        imp.insert("stiffness_npm".into(), toml::Value::Float(0.5));
        imp.insert("rho_d_m".into(), toml::Value::Float(1.4));
        imp.insert("compensator".into(), toml::Value::Boolean(false));
        imp.insert("max_speed_mps".into(), toml::Value::Float(1.0));
    });
    let expected = headless_trace(&file, &dir.path().join("headless"));
    let (got, session) = session_trace(
        vec![
            UiCommand::SetParam(Param::Stiffness, 0.5),
            UiCommand::SetParam(Param::RhoD, 1.4),
            UiCommand::SetSwitch(Switch::Compensator, false),
            UiCommand::SetLimit(Limit::Speed, Some(1.0)),
        ],
        &dir.path().join("view"),
    );
    let rows = expected.lines().count();
    assert!(rows > 50, "only {rows} trace lines");
    assert_eq!(got.lines().count(), rows);
    for (i, (g, e)) in got.lines().zip(expected.lines()).enumerate() {
        assert_eq!(g, e, "trace line {i} differs");
    }
    // The summary of the recording is there and counts the same rows.
    let summary: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("view/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(summary["trace_rows"].as_u64(), Some(rows as u64 - 1));
    assert_eq!(summary["controller"], "impedance");
    drop(session);

    // The parameters matter: the unedited world gives another trace.
    let plain = headless_trace(&edited_world(dir.path(), |_| {}), &dir.path().join("plain"));
    assert_ne!(plain, expected);
}

#[test]
fn the_control_rate_set_before_starting_gives_the_trace_of_a_world_file_with_it() {
    let dir = tempfile::tempdir().unwrap();
    let file = edited_world(dir.path(), |_| {});
    let text = std::fs::read_to_string(&file).unwrap();
    let mut doc: toml::Table = toml::from_str(&text).unwrap();
    doc["run"]
        .as_table_mut()
        .unwrap()
        .insert("control_hz".into(), toml::Value::Float(25.0));
    std::fs::write(&file, toml::to_string(&doc).unwrap()).unwrap();
    let expected = headless_trace(&file, &dir.path().join("headless"));
    let (got, _) = session_trace(
        vec![UiCommand::SetParam(Param::ControlHz, 25.0)],
        &dir.path().join("view"),
    );
    assert_eq!(got, expected);
}

#[test]
fn pause_step_and_restart_replay_the_same_run() {
    let dir = tempfile::tempdir().unwrap();
    let (first, _) = session_trace(vec![], &dir.path().join("a"));
    let mut s = Session::new(World::load(WORLD).unwrap());
    s.apply(UiCommand::SetSpeed(8.0));
    s.advance_real(0.05);
    s.apply(UiCommand::Pause);
    for _ in 0..10 {
        s.apply(UiCommand::Step);
    }
    assert!(s.sim().step_index() > 10);
    s.apply(UiCommand::Restart);
    assert_eq!(s.sim().step_index(), 0);
    s.apply(UiCommand::StartRecording(dir.path().join("b")));
    let steps = (DURATION_S / s.sim().dt_s()).round() as u64;
    for _ in 0..steps {
        s.apply(UiCommand::Step);
    }
    s.apply(UiCommand::StopRecording);
    let second = std::fs::read_to_string(dir.path().join("b/trace.csv")).unwrap();
    assert_eq!(first, second);
}

/// A shipped world cut to `duration_s`, run headless and recorded in a session from its
/// start to its end; returns the headless and the viewer's output folders.
fn run_and_record(world: &str, duration_s: f64, dir: &Path) -> (PathBuf, PathBuf) {
    let path = format!("{}/worlds/{world}.toml", env!("CARGO_MANIFEST_DIR"));
    let mut doc: toml::Table = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    doc["run"].as_table_mut().unwrap()["duration_s"] = toml::Value::Float(duration_s);
    let file = dir.join(format!("{world}.toml"));
    std::fs::write(&file, toml::to_string(&doc).unwrap()).unwrap();
    let headless = dir.join("headless");
    run_headless(
        World::load(&file).unwrap(),
        &headless,
        RunOptions::default(),
    )
    .unwrap();

    let mut s = Session::new(World::load(&file).unwrap());
    let view = dir.join("view");
    s.apply(UiCommand::StartRecording(view.clone()));
    while !s.sim().finished() {
        s.step();
    }
    s.apply(UiCommand::StopRecording);
    assert_eq!(s.message, None);
    (headless, view)
}

#[test]
fn a_recording_of_several_robots_writes_every_robots_trace_as_run_does() {
    let dir = tempfile::tempdir().unwrap();
    // The Fig. 7 pair.
    let (headless, view) = run_and_record("s_curve_two_robots", DURATION_S, dir.path());
    for name in ["trace.csv", "trace_robot_2.csv"] {
        let read = |d: &Path| std::fs::read_to_string(d.join(name)).unwrap();
        assert_eq!(read(&view), read(&headless), "{name}");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(view.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["robots"][0]["id"], "robot_2");
}

#[test]
fn a_recording_of_a_crowd_world_writes_crowd_csv_as_run_does() {
    let dir = tempfile::tempdir().unwrap();
    let (headless, view) = run_and_record("plaza", 1.0, dir.path());
    let read = |d: &Path| std::fs::read_to_string(d.join("crowd.csv")).unwrap();
    let crowd = read(&view);
    assert!(
        crowd.lines().count() > 60,
        "a row per walker per sampled tick"
    );
    assert_eq!(crowd, read(&headless));
}

#[test]
fn selecting_a_robot_shows_its_metrics_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    // The Fig. 7 pair, with Robot-2 on the PID baseline so the two differ from the start.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/worlds/s_curve_two_robots.toml"
    );
    let mut doc: toml::Table = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    doc["run"].as_table_mut().unwrap()["duration_s"] = toml::Value::Float(2.0);
    let robot_2 = &mut doc["robots"].as_array_mut().unwrap()[0];
    robot_2["controller"] = toml::Value::Table(toml::from_str("kind = \"pid\"").unwrap());
    let file = dir.path().join("pair.toml");
    std::fs::write(&file, toml::to_string(&doc).unwrap()).unwrap();
    let headless = run_headless(
        World::load(&file).unwrap(),
        &dir.path().join("headless"),
        RunOptions::default(),
    )
    .unwrap();

    let mut s = Session::new(World::load(&file).unwrap());
    while !s.sim().finished() {
        s.step();
    }
    assert_eq!(s.selected_robot(), 0);
    assert_eq!(s.metrics().motion, headless.summary.metrics.motion);
    s.apply(UiCommand::SelectRobot(1));
    assert_eq!((s.selected_robot(), &s.message), (1, &None));
    let robot_2 = &headless.summary.robots[0].metrics;
    assert_eq!(s.metrics().motion, robot_2.motion);
    assert_ne!(robot_2.motion, headless.summary.metrics.motion);
    let last = s.history().back().unwrap();
    assert_eq!(last.v_mps, s.sim().robot_state_of(1).v_mps);
    // A robot the world does not have is refused and says why.
    s.apply(UiCommand::SelectRobot(2));
    assert_eq!(s.selected_robot(), 1);
    assert!(s.message.as_deref().unwrap().contains("this world has 2"));
}
