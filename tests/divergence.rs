//! Divergence is an outcome: a run whose state leaves physics (a non-finite pose, velocity or
//! command, or a robot faster than its hardware could go, see `runner::divergence::speed_bounds`) stops there, says when, who and what,
//! keeps its trace up to the last finite tick, and `proxemic run` exits with 3. Sweeps record
//! the row as `diverged` and go on; the viewer pauses and shows the message.

use proxemic::app::session::{Session, UiCommand};
use proxemic::control::{Command as Reference, Controller, Observation, Output};
use proxemic::record::{RunOptions, run_headless};
use proxemic::runner::Outcome;
use proxemic::runner::divergence::{AgentKind, Quantity, speed_bounds};
use proxemic::world::{ControllerKind, World};
use std::path::Path;
use std::process::{Command, Output as ProcessOutput};

/// The paper's law at 20 Hz without limits on the model plant, from an off-line start.
const DIVERGING: &str = "tests/diverging_worlds/straight_follow_20hz_unlimited.toml";

fn proxemic(args: &[&str]) -> ProcessOutput {
    Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
}

/// A CSV file's header and rows, as strings.
fn table(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|x| x.unwrap().iter().map(String::from).collect())
        .collect();
    (header, rows)
}

/// The `time_s` column of a trace, checking that every field of every row is finite.
fn finite_trace_times(path: &Path) -> Vec<f64> {
    let mut r = csv::Reader::from_path(path).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(String::from).collect();
    let zone = header.iter().position(|h| h == "zone");
    r.records()
        .map(|row| {
            let row = row.unwrap();
            for (k, field) in row.iter().enumerate() {
                if Some(k) == zone || field.is_empty() {
                    continue;
                }
                let x: f64 = field.parse().unwrap();
                assert!(x.is_finite(), "{} = {field} in a kept row", header[k]);
            }
            row[0].parse().unwrap()
        })
        .collect()
}

#[test]
fn the_unlimited_law_at_20_hz_diverges_and_run_exits_3_with_the_robot_and_time() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = proxemic(&["run", DIVERGING, "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(3), "{stdout}");
    assert!(stdout.contains("DIVERGED at t = "), "{stdout}");
    assert!(stdout.contains("robot \"robot\""), "{stdout}");
    assert!(stdout.contains("control_hz"), "the hint: {stdout}");
    // No zone or collision lines that would read as a healthy run.
    assert!(!stdout.contains("collisions:"), "{stdout}");
    assert!(!stdout.contains("time in the target's zones"), "{stdout}");

    let s = json(&out.join("summary.json"));
    assert_eq!(s["outcome"], "diverged");
    assert_eq!(s["interrupted"], false);
    let at_s = s["diverged_at_s"].as_f64().unwrap();
    let d = &s["divergence"];
    assert_eq!(d["at_s"].as_f64(), Some(at_s));
    assert_eq!(d["agent"], "robot");
    assert_eq!(d["id"], "robot");
    assert!(d["hint"].as_str().unwrap().contains("max_turn_rate_radps"));
    // The sampled loop amplifies the start's lateral error by a growing factor every tick:
    // it leaves physics after a few ticks, long before the 1.5 s the law settles in at 200 Hz.
    let period_s = 1.0 / 20.0;
    assert!(at_s > period_s && at_s < 1.5, "diverged at {at_s} s");
    // The metrics cover the time before the divergence only.
    assert_eq!(s["duration_s"].as_f64(), Some(at_s));

    // Beyond the bound, or not finite: what blew up is a robot speed or turn rate here.
    let world = World::load(DIVERGING).unwrap();
    let (v_max, w_max) = speed_bounds(
        &(&world.spec.robot).into(),
        world.spec.plant,
        world.spec.run.dt_s,
    );
    let value = d["value"].as_f64();
    match d["quantity"].as_str().unwrap() {
        "v_mps" => assert!(value.is_none_or(|v| v.abs() > v_max), "{d}"),
        "w_radps" => assert!(value.is_none_or(|w| w.abs() > w_max), "{d}"),
        other => panic!("{other}: expected the robot's speed or turn rate to blow up"),
    }

    // The trace keeps every tick before the divergence, all of them finite.
    let times = finite_trace_times(&out.join("trace.csv"));
    assert_eq!(times.len() as u64, s["trace_rows"].as_u64().unwrap());
    let last = *times.last().unwrap();
    assert!(
        last <= at_s && last > at_s - period_s - 1e-6,
        "last row at {last} s, diverged at {at_s} s"
    );
}

#[test]
fn a_run_that_completes_says_so_and_exits_0() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = proxemic(&[
        "run",
        "worlds/straight_follow_20hz.toml",
        "--out",
        out.to_str().unwrap(),
        "--duration",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(0));
    let s = json(&out.join("summary.json"));
    assert_eq!(s["outcome"], "completed");
    assert!(s.get("diverged_at_s").is_none() && s.get("divergence").is_none());
}

/// The follower of `straight_follow` until `from_s`, then a NaN forward reference.
struct NanAfter {
    from_s: f64,
}

impl Controller for NanAfter {
    fn name(&self) -> &'static str {
        "nan_after"
    }
    fn tick(&mut self, obs: &Observation) -> Output {
        let v_ref = if obs.time_s >= self.from_s {
            f64::NAN
        } else {
            0.5
        };
        Output {
            command: Reference { v_ref, w_ref: 0.0 },
            ..Output::default()
        }
    }
}

#[test]
fn a_non_finite_command_stops_the_run_at_its_tick_before_its_row_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let mut world = World::load("worlds/straight_follow.toml").unwrap();
    world.spec.controller.kind = ControllerKind::External;
    world.spec.controller.impedance = None;
    let control_hz = world.spec.run.control_hz;
    let options = RunOptions {
        controllers: [(
            "robot".to_string(),
            Box::new(NanAfter { from_s: 1.0 }) as Box<dyn Controller>,
        )]
        .into(),
        ..RunOptions::default()
    };
    let report = run_headless(world, dir.path(), options).unwrap();
    let s = &report.summary;
    assert_eq!(s.outcome, Outcome::Diverged);
    let d = s.divergence.as_ref().unwrap();
    assert_eq!((d.agent, d.id.as_str()), (AgentKind::Robot, "robot"));
    assert_eq!(d.quantity, Quantity::VRef);
    assert!(d.value.is_nan());
    // Ticks fall on the nearest physics step: the first at or after 1 s is within a step.
    assert!((d.at_s - 1.0).abs() < 0.5 * 1.0 / 240.0 + 1e-9, "{d}");
    // Rows at 0, 1/control_hz, ... up to the tick before.
    let times = finite_trace_times(&report.trace);
    assert_eq!(times.len(), (1.0 * control_hz).round() as usize);
    assert_eq!(s.trace_rows as usize, times.len());
    let json = json(&report.summary_path);
    assert_eq!(json["divergence"]["value"], "NaN");
    assert_eq!(json["divergence"]["quantity"], "v_ref");
}

#[test]
fn a_sweep_records_the_diverged_row_and_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sweep.csv");
    // On the physics plant the motors limit the law and it settles; on the model plant it
    // diverges.
    let o = proxemic(&[
        "sweep",
        DIVERGING,
        "--set",
        "plant=physics,model",
        "--set",
        "run.duration_s=4",
        "--out",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("1 diverged"), "{stdout}");
    // The diverged job is listed once, with its time.
    assert_eq!(stdout.matches("diverged at t = ").count(), 1, "{stdout}");
    let (header, rows) = table(&csv);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0][col("status")], "ok");
    assert_eq!(rows[0][col("outcome")], "completed");
    assert_eq!(rows[0][col("diverged_at_s")], "");
    assert_eq!(rows[1][col("status")], "diverged");
    assert_eq!(rows[1][col("outcome")], "diverged");
    assert!(rows[1][col("error")].contains("robot \"robot\""));
    // The same time as the single run of that world.
    let mut world = World::load(DIVERGING).unwrap();
    world.spec.run.duration_s = 4.0;
    let single = run_headless(world, &dir.path().join("single"), RunOptions::default()).unwrap();
    let at_s: f64 = rows[1][col("diverged_at_s")].parse().unwrap();
    assert_eq!(Some(at_s), single.summary.diverged_at_s);
    // Its metrics are those of the time before.
    assert_eq!(
        rows[1][col("duration_s")],
        single.summary.duration_s.to_string()
    );
}

#[test]
fn compare_records_the_diverged_controller_and_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("cmp");
    let o = proxemic(&[
        "compare",
        DIVERGING,
        "--controllers",
        "impedance,pid",
        "--duration",
        "3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("diverged at"), "{stdout}");
    let (header, rows) = table(&out.join("compare.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert_eq!(rows[0][col("controller")], "impedance");
    assert_eq!(rows[0][col("outcome")], "diverged");
    assert!(!rows[0][col("diverged_at_s")].is_empty());
    assert_eq!(rows[1][col("outcome")], "completed");
}

#[test]
fn the_viewer_pauses_on_a_divergence_and_shows_it() {
    let mut s = Session::new(World::load(DIVERGING).unwrap());
    s.apply(UiCommand::Resume);
    let mut steps = 0;
    while !s.paused() {
        s.step();
        steps += 1;
        assert!(steps < 10_000, "never diverged");
    }
    let message = s.message.clone().unwrap();
    assert!(
        message.contains("diverged at") && message.contains("\"robot\""),
        "{message}"
    );
    let t = s.sim().time_s();
    assert_eq!(s.divergence().map(|d| d.at_s), Some(t));
    // Nothing more is stepped, playing or not.
    s.apply(UiCommand::Resume);
    assert_eq!(s.advance_real(0.05), 0);
    s.step();
    assert_eq!(s.sim().time_s(), t);
    // A restart runs again from t = 0.
    s.apply(UiCommand::Restart);
    assert_eq!(s.divergence(), None);
}
