//! `run.mcap`: a headless run's Foxglove recording, read back with the `mcap` crate.

use proxemic::record::foxglove::MCAP_FILE;
use proxemic::record::{RecordError, RunOptions, resume_headless, run_headless, run_headless_with};
use proxemic::runner::{Observer, ObserverError};
use proxemic::sim::Sim;
use proxemic::world::World;
use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};

/// The shipped corridor (a target, a flow of walkers, walls), cut to `duration_s`.
fn corridor(duration_s: f64) -> World {
    let mut world = World::load("worlds/corridor_crowd.toml").unwrap();
    world.spec.run.duration_s = duration_s;
    world
}

/// Every message of an MCAP file: `(topic, schema name, log time in ns, JSON)`.
fn messages(path: &Path) -> Vec<(String, String, u64, serde_json::Value)> {
    let bytes = std::fs::read(path).unwrap();
    mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| {
            let m = m.unwrap();
            let schema = m.channel.schema.as_ref().map(|s| s.name.clone()).unwrap();
            (
                m.channel.topic.clone(),
                schema,
                m.log_time,
                serde_json::from_slice(&m.data).unwrap(),
            )
        })
        .collect()
}

fn last_csv_row(path: &Path) -> BTreeMap<String, String> {
    let mut reader = csv::Reader::from_path(path).unwrap();
    let header = reader.headers().unwrap().clone();
    let last = reader.records().last().unwrap().unwrap();
    header
        .iter()
        .zip(last.iter())
        .map(|(h, v)| (h.to_string(), v.to_string()))
        .collect()
}

#[test]
fn a_run_writes_one_scene_transform_and_trace_row_per_tick_ending_where_the_trace_ends() {
    let dir = tempfile::tempdir().unwrap();
    let options = RunOptions {
        mcap: true,
        ..RunOptions::default()
    };
    let report = run_headless(corridor(3.0), dir.path(), options).unwrap();
    let path = report.mcap.clone().unwrap();
    assert_eq!(path, dir.path().join(MCAP_FILE));
    assert!(!dir.path().join("run.mcap.partial").exists());
    let all = messages(&path);
    let rows = report.summary.trace_rows;
    let mut count: BTreeMap<&str, u64> = BTreeMap::new();
    for (topic, schema, _, _) in &all {
        let expected = match topic.as_str() {
            "/scene" => "foxglove.SceneUpdate",
            "/tf" => "foxglove.FrameTransforms",
            "/trace/robot" => "proxemic.TraceRow",
            other => panic!("unexpected topic {other}"),
        };
        assert_eq!(schema, expected);
        *count.entry(topic).or_default() += 1;
    }
    for topic in ["/scene", "/tf", "/trace/robot"] {
        assert_eq!(count[topic], rows, "{topic}: one message per trace row");
    }

    // Stamped with simulation time: the trace's time_s column, in ns.
    let traces: Vec<_> = all.iter().filter(|m| m.0 == "/trace/robot").collect();
    for (_, _, t_ns, row) in &traces {
        let t_s = row["time_s"].as_f64().unwrap();
        assert!(
            (*t_ns as f64 * 1e-9 - t_s).abs() < 1e-6,
            "{t_ns} ns vs {t_s} s"
        );
    }

    // The last robot pose of /tf is the trace's last row (written to 6 decimals).
    let csv = last_csv_row(&report.trace);
    let (_, _, _, tf) = all.iter().rev().find(|m| m.0 == "/tf").unwrap();
    let robot = tf["transforms"]
        .as_array()
        .unwrap()
        .iter()
        .find(|t| t["child_frame_id"] == "robot_robot")
        .unwrap();
    for (axis, column) in [("x", "robot_x_m"), ("y", "robot_y_m")] {
        let want: f64 = csv[column].parse().unwrap();
        let got = robot["translation"][axis].as_f64().unwrap();
        assert!((got - want).abs() <= 5e-7, "{column}: {got} vs {want}");
    }
    let theta: f64 = csv["robot_theta_rad"].parse().unwrap();
    let z = robot["rotation"]["z"].as_f64().unwrap();
    assert!((z - (0.5 * theta).sin()).abs() < 1e-6);
    // The last trace message is the CSV's last row, field by field.
    let (_, _, _, last) = traces.last().unwrap();
    for (column, field) in &csv {
        match field.parse::<f64>() {
            Ok(v) => assert_eq!(last[column].as_f64(), Some(v), "{column}"),
            Err(_) if field.is_empty() => assert!(last[column].is_null(), "{column}"),
            Err(_) => assert_eq!(last[column].as_str(), Some(field.as_str()), "{column}"),
        }
    }

    // The scene holds the entities of every kind, and the target's two zones.
    let (_, _, _, scene) = all.iter().rev().find(|m| m.0 == "/scene").unwrap();
    let entities = scene["entities"].as_array().unwrap();
    let ids: Vec<&str> = entities.iter().map(|e| e["id"].as_str().unwrap()).collect();
    assert_eq!(
        ids,
        ["walls", "obstacles", "zones", "people", "robots", "forces"]
    );
    let by_id = |id: &str| entities.iter().find(|e| e["id"] == id).unwrap();
    assert_eq!(
        by_id("walls")["lines"][0]["points"]
            .as_array()
            .unwrap()
            .len(),
        8
    );
    let zones = by_id("zones")["cylinders"].as_array().unwrap();
    assert_eq!(zones.len(), 2, "rho_d and the intimate zone");
    assert!(!by_id("people")["cylinders"].as_array().unwrap().is_empty());
    assert_eq!(by_id("robots")["cylinders"].as_array().unwrap().len(), 1);
    // Where the trace has an interaction force, the scene of that tick has its arrow, along it.
    let scenes: Vec<_> = all.iter().filter(|m| m.0 == "/scene").collect();
    let mut arrows_checked = 0;
    for ((_, _, _, scene), (_, _, _, row)) in scenes.iter().zip(&traces) {
        let force = [&row["interaction_force_x_n"], &row["interaction_force_y_n"]];
        let (Some(fx), Some(fy)) = (force[0].as_f64(), force[1].as_f64()) else {
            continue;
        };
        let forces = scene["entities"]
            .as_array()
            .unwrap()
            .iter()
            .find(|e| e["id"] == "forces")
            .unwrap();
        let arrows = forces["arrows"].as_array().unwrap();
        if fx.hypot(fy) < 1e-3 {
            continue;
        }
        assert_eq!(arrows.len(), 1);
        let q = &arrows[0]["pose"]["orientation"];
        let angle = 2.0 * q["z"].as_f64().unwrap().atan2(q["w"].as_f64().unwrap());
        // The trace's 6 decimals of the force bound the angle's error.
        assert!((angle - fy.atan2(fx)).abs() < 1e-3, "{angle} vs {fx}, {fy}");
        arrows_checked += 1;
    }
    assert!(arrows_checked > 0, "the follower pulled at some tick");
}

#[test]
fn the_same_world_and_seed_write_the_same_bytes() {
    let bytes = || {
        let dir = tempfile::tempdir().unwrap();
        let options = RunOptions {
            mcap: true,
            ..RunOptions::default()
        };
        run_headless(corridor(1.0), dir.path(), options).unwrap();
        std::fs::read(dir.path().join(MCAP_FILE)).unwrap()
    };
    assert_eq!(bytes(), bytes());
}

/// Stops the run once simulated time reaches `at_s`, as Ctrl-C would.
struct StopAt<'a> {
    at_s: f64,
    flag: &'a AtomicBool,
}

impl Observer for StopAt<'_> {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        if sim.time_s() >= self.at_s {
            self.flag.store(true, Ordering::Relaxed);
        }
        Ok(())
    }
}

#[test]
fn a_stopped_run_keeps_a_complete_mcap_up_to_the_stop_and_resume_does_not_continue_it() {
    let dir = tempfile::tempdir().unwrap();
    let flag = AtomicBool::new(false);
    let mut stop = StopAt {
        at_s: 1.0,
        flag: &flag,
    };
    let options = RunOptions {
        mcap: true,
        stop: Some(&flag),
        checkpoint_every_s: Some(10.0),
        ..RunOptions::default()
    };
    let report = run_headless_with(corridor(3.0), dir.path(), options, &mut [&mut stop]).unwrap();
    let path = dir.path().join(MCAP_FILE);
    let before = std::fs::read(&path).unwrap();
    let all = messages(&path);
    let last_ns = all.iter().map(|m| m.2).max().unwrap();
    let stop_s = report.summary.duration_s;
    assert!(stop_s < 3.0);
    assert!(
        last_ns as f64 * 1e-9 <= stop_s + 1e-9,
        "nothing after the stop"
    );

    // Asking a resume to continue it is refused, clearly.
    let checkpoint = dir.path().join("checkpoint.bin");
    let with_mcap = RunOptions {
        mcap: true,
        ..RunOptions::default()
    };
    let e = resume_headless(&checkpoint, dir.path(), with_mcap).unwrap_err();
    assert!(matches!(e, RecordError::McapNotResumable), "{e}");
    assert!(e.to_string().contains("run.mcap cannot be continued"));
    // A plain resume finishes the traces and leaves the stopped run's recording as it was.
    let resumed = resume_headless(&checkpoint, dir.path(), RunOptions::default()).unwrap();
    assert!(resumed.summary.duration_s > stop_s);
    assert!(resumed.mcap.is_none());
    assert_eq!(std::fs::read(&path).unwrap(), before);
}

#[test]
fn a_line_of_sight_world_adds_its_perception_entities_and_others_do_not() {
    let ids = |world: World| {
        let dir = tempfile::tempdir().unwrap();
        let options = RunOptions {
            mcap: true,
            ..RunOptions::default()
        };
        let report = run_headless(world, dir.path(), options).unwrap();
        let scenes: Vec<serde_json::Value> = messages(&report.mcap.unwrap())
            .into_iter()
            .filter(|(topic, ..)| topic == "/scene")
            .map(|(.., v)| v)
            .collect();
        let entity_ids = |v: &serde_json::Value| -> Vec<String> {
            v["entities"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| e["id"].as_str().unwrap().to_string())
                .collect()
        };
        let lost_texts = scenes
            .iter()
            .flat_map(|v| v["entities"].as_array().unwrap().clone())
            .filter(|e| e["id"] == "lost")
            .map(|e| e["texts"].as_array().unwrap().len())
            .sum::<usize>();
        (entity_ids(&scenes[0]), lost_texts)
    };
    let (plain, _) = ids(corridor(0.5));
    assert!(!plain.iter().any(|id| id == "line_of_sight"), "{plain:?}");
    // The corner hides the target from about 7 s on.
    let mut corner = World::load("worlds/corner_follow.toml").unwrap();
    corner.spec.run.duration_s = 9.0;
    let (sighted, lost) = ids(corner);
    for id in ["line_of_sight", "last_seen", "prediction", "lost"] {
        assert!(
            sighted.iter().any(|s| s == id),
            "{id} missing from {sighted:?}"
        );
    }
    assert!(lost > 0, "no tick showed the person lost");
}
