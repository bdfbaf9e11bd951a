//! `motion = "replay"`: people walking recorded trajectories (CSV, ETH/UCY text, JuPedSim's
//! SQLite), read from small files the tests write beside their world file.

use proxemic::sim::Sim;
use proxemic::world::{MotionKind, World};
use std::path::Path;

/// Writes `files` (name, contents) and `world.toml` into a fresh folder and loads the world.
fn world_with(dir: &Path, world: &str, files: &[(&str, &str)]) -> Result<World, String> {
    for (name, text) in files {
        std::fs::write(dir.join(name), text).unwrap();
    }
    let path = dir.join("world.toml");
    std::fs::write(&path, world).unwrap();
    World::load(&path).map_err(|e| e.to_string())
}

/// One physics step, with the controller's tick when one is due (as the runner steps).
fn step(sim: &mut Sim) {
    sim.tick_if_due();
    sim.advance();
}

const ROBOT: &str = r#"
[robot]
start = { x_m = -5.0, y_m = -5.0, theta_rad = 0.0 }
footprint = { disc = { radius_m = 0.3 } }

[controller]
kind = "open_loop"
[controller.open_loop]
v_mps = 0.0
w_radps = 0.0
"#;

/// Two walkers: `a` along +x at 1 m/s, `b` along +y, with samples every 0.5 s.
fn two_walkers_csv() -> String {
    let mut s = String::from("# a comment line\ntime_s,id,x_m,y_m\n");
    for k in 0..=8 {
        let t = 0.5 * k as f64;
        s.push_str(&format!("{t},a,{},0\n", t));
        s.push_str(&format!("{},b,3,{}\n", t + 1.0, 0.5 * t));
    }
    s
}

#[test]
fn a_whole_csv_file_becomes_a_crowd_with_stable_ids_and_the_samples_are_walked_through() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "[run]\nduration_s = 6.0\ndt_s = 0.01\ncontrol_hz = 50\n\
         [[people]]\nid = \"walk\"\nmotion = \"replay\"\nreplay = {{ file = \"walks.csv\" }}\n{ROBOT}"
    );
    let world = world_with(dir.path(), &text, &[("walks.csv", &two_walkers_csv())]).unwrap();
    let ids: Vec<&str> = world.spec.people.iter().map(|p| p.id.as_str()).collect();
    assert_eq!(ids, ["walk_a", "walk_b"]);
    assert!(
        world
            .spec
            .people
            .iter()
            .all(|p| p.motion == MotionKind::Replay)
    );
    let mut sim = Sim::new(world);
    // `b`'s first sample is at file time 1 s: the file's earliest (a's 0 s) plays at t = 0,
    // so b stands at (3, 0) until t = 1 s.
    assert_eq!(sim.people()[1].motion.pose.position(), [3.0, 0.0]);
    while !sim.finished() {
        step(&mut sim);
        let t = sim.time_s();
        // At every sample time the person is at the sample (the curve interpolates).
        let k = (t / 0.5).round();
        if (t - 0.5 * k).abs() < 1e-9 && k <= 8.0 {
            let a = sim.people()[0].motion.pose;
            assert!(
                (a.x_m - 0.5 * k).abs() < 1e-9 && a.y_m.abs() < 1e-12,
                "t {t}: {a:?}"
            );
        }
        // Mid-walk `a` moves at the recorded 1 m/s and faces +x (its velocity).
        if (1.0..3.0).contains(&t) {
            let a = &sim.people()[0].motion;
            assert!((a.speed_mps - 1.0).abs() < 1e-9, "t {t}: {}", a.speed_mps);
            assert!(a.pose.theta_rad.abs() < 1e-9);
        }
    }
    // After its last sample (t = 4 s) `a` stands at it; b's ends at t = 5 s.
    let a = &sim.people()[0].motion;
    assert_eq!((a.pose.position(), a.speed_mps), ([4.0, 0.0], 0.0));
    let b = &sim.people()[1].motion;
    assert_eq!(b.pose.position(), [3.0, 2.0]);
    assert!((b.pose.theta_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
}

#[test]
fn a_replayed_target_is_followed_and_does_not_react_to_the_robot_it_meets() {
    let dir = tempfile::tempdir().unwrap();
    // The target walks +x at 0.8 m/s; a bystander walks straight through where the robot
    // stands still, at 1 m/s.
    let mut csv = String::from("time_s,id,x_m,y_m\n");
    for k in 0..=20 {
        let t = 0.5 * k as f64;
        csv.push_str(&format!("{t},1,{},0\n", 1.0 + 0.8 * t));
        csv.push_str(&format!("{t},2,{},5\n", 10.0 - t));
    }
    let text = String::from(
        "[run]\nduration_s = 10.0\ndt_s = 0.01\ncontrol_hz = 50\n\
         [[people]]\nid = \"t\"\nrole = \"target\"\nmotion = \"replay\"\n\
         replay = { file = \"w.csv\", track = \"1\" }\n\
         [[people]]\nid = \"b\"\nmotion = \"replay\"\nreplay = { file = \"w.csv\", track = \"2\" }\n\
         [robot]\nstart = { x_m = 5.0, y_m = 5.0, theta_rad = 0.0 }\n\
         footprint = { disc = { radius_m = 0.3 } }\n\
         [controller]\nkind = \"open_loop\"\n\
         [controller.open_loop]\nv_mps = 0.0\nw_radps = 0.0\n",
    );
    let world = world_with(dir.path(), &text, &[("w.csv", &csv)]).unwrap();
    assert_eq!(world.target_index(), Some(0));
    let track = world.tracks[1].clone().unwrap();
    let mut sim = Sim::new(world);
    let mut worst_m: f64 = 0.0;
    while !sim.finished() {
        step(&mut sim);
        // Wherever the robot is, the bystander is exactly where the recording puts them.
        let (p, _) = track.position_velocity(sim.time_s());
        let q = sim.people()[1].motion.pose.position();
        worst_m = worst_m.max((p[0] - q[0]).hypot(p[1] - q[1]));
    }
    assert!(
        worst_m < 1e-9,
        "the bystander strayed {worst_m} m from the recording"
    );
    // Walking through the standing robot, they touched it once: a counted collision.
    assert_eq!(sim.contacts().count("person"), 1, "{:?}", sim.contacts());
}

#[test]
fn eth_ucy_frames_play_at_the_frame_rate_with_the_offset_and_scale() {
    let dir = tempfile::tempdir().unwrap();
    // Frames 10 apart at 25 Hz: 0.4 s; positions in centimetres, y first (swap_xy).
    let eth = "100 7 0 0\n110 7 40 0\n120 7 80 0\n130 7 120 0\n";
    let text = format!(
        "[run]\nduration_s = 2.0\ndt_s = 0.01\ncontrol_hz = 50\n\
         [[people]]\nid = \"e\"\nmotion = \"replay\"\n\
         replay = {{ file = \"e.txt\", frame_rate_hz = 25.0, scale = 0.01, offset_m = [2.0, 1.0], swap_xy = true }}\n{ROBOT}"
    );
    let world = world_with(dir.path(), &text, &[("e.txt", eth)]).unwrap();
    assert_eq!(world.spec.people[0].id, "e_7");
    let mut sim = Sim::new(world);
    // Heading along the first displacement, +y after the swap.
    assert!((sim.people()[0].motion.pose.theta_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    for _ in 0..80 {
        step(&mut sim);
    }
    // t = 0.8 s is frame 120: y = 80 cm after the swap, plus the offset.
    let p = sim.people()[0].motion.pose.position();
    assert!(
        (p[0] - 2.0).abs() < 1e-9 && (p[1] - 1.8).abs() < 1e-9,
        "{p:?}"
    );
}

#[test]
fn a_jupedsim_sqlite_file_replays_at_its_fps() {
    let dir = tempfile::tempdir().unwrap();
    let db_path = dir.path().join("run.sqlite");
    {
        // The tables JuPedSim's SqliteTrajectoryWriter writes (version 2), with two agents.
        let db = rusqlite::Connection::open(&db_path).unwrap();
        db.execute_batch(
            "CREATE TABLE trajectory_data (frame INTEGER NOT NULL, id INTEGER NOT NULL, \
             pos_x REAL NOT NULL, pos_y REAL NOT NULL, ori_x REAL NOT NULL, ori_y REAL NOT NULL);
             CREATE TABLE metadata(key TEXT NOT NULL UNIQUE PRIMARY KEY, value TEXT NOT NULL);
             INSERT INTO metadata VALUES ('version', '2'), ('fps', '10.0');",
        )
        .unwrap();
        for frame in 0..30i64 {
            for id in [1i64, 2] {
                let x = 0.12 * frame as f64;
                db.execute(
                    "INSERT INTO trajectory_data VALUES (?1, ?2, ?3, ?4, 1.0, 0.0)",
                    rusqlite::params![frame, id, x, id as f64],
                )
                .unwrap();
            }
        }
    }
    let text = format!(
        "[run]\nduration_s = 2.0\ndt_s = 0.01\ncontrol_hz = 50\n\
         [[people]]\nid = \"j\"\nmotion = \"replay\"\nreplay = {{ file = \"run.sqlite\" }}\n{ROBOT}"
    );
    let world = world_with(dir.path(), &text, &[]).unwrap();
    let ids: Vec<&str> = world.spec.people.iter().map(|p| p.id.as_str()).collect();
    assert_eq!(ids, ["j_1", "j_2"]);
    let mut sim = Sim::new(world);
    for _ in 0..150 {
        step(&mut sim);
    }
    // t = 1.5 s is frame 15 at 10 fps: x = 1.8 m, and mid-walk the speed is 1.2 m/s.
    let m = &sim.people()[1].motion;
    assert!((m.pose.x_m - 1.8).abs() < 1e-9 && (m.pose.y_m - 2.0).abs() < 1e-12);
    assert!((m.speed_mps - 1.2).abs() < 1e-9);
}

#[test]
fn a_bad_trajectory_file_is_reported_where_the_world_names_it_and_where_it_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let entry = "[[people]]\nid = \"w\"\nmotion = \"replay\"\nreplay = { file = \"w.csv\" }\n";
    let text = format!("{entry}{ROBOT}");
    let bad_time = "time_s,id,x_m,y_m\n0,a,0,0\n1,a,1,0\n0.5,a,2,0\n";
    let e = world_with(dir.path(), &text, &[("w.csv", bad_time)]).unwrap_err();
    // The world file's place (line 4, the file's value) and the trajectory file's (line 4).
    assert!(e.contains("world.toml:4:19: people[0].replay.file"), "{e}");
    assert!(
        e.contains("w.csv:4:1: id \"a\": time 0.5 s is not after"),
        "{e}"
    );
    let nan = "time_s,id,x_m,y_m\n0,a,0,0\n1,a,nan,0\n";
    let e = world_with(dir.path(), &text, &[("w.csv", nan)]).unwrap_err();
    assert!(e.contains("w.csv:3:5: x_m is NaN"), "{e}");
    let no_column = "time_s,id,x\n0,a,0\n";
    let e = world_with(dir.path(), &text, &[("w.csv", no_column)]).unwrap_err();
    assert!(
        e.contains("w.csv:1:1: the header has no column \"x_m\""),
        "{e}"
    );
    std::fs::remove_file(dir.path().join("w.csv")).unwrap();
    let e = world_with(dir.path(), &text, &[]).unwrap_err();
    assert!(e.contains("cannot read the trajectory file"), "{e}");

    let ok = "time_s,id,x_m,y_m\n0,a,0,0\n1,a,1,0\n";
    let unknown = format!(
        "[[people]]\nid = \"w\"\nmotion = \"replay\"\nreplay = {{ file = \"w.csv\", track = \"zed\" }}\n{ROBOT}"
    );
    let e = world_with(dir.path(), &unknown, &[("w.csv", ok)]).unwrap_err();
    assert!(
        e.contains("people[0].replay.track: w.csv has no id \"zed\"; it holds 1 id(s): a"),
        "{e}"
    );
    let target = format!(
        "[[people]]\nid = \"w\"\nrole = \"target\"\nmotion = \"replay\"\nreplay = {{ file = \"w.csv\" }}\n{ROBOT}"
    );
    let e = world_with(dir.path(), &target, &[("w.csv", ok)]).unwrap_err();
    assert!(
        e.contains("a whole file of people cannot be the target"),
        "{e}"
    );
    let with_start = format!(
        "[[people]]\nid = \"w\"\nmotion = \"replay\"\nstart = {{ x_m = 0.0, y_m = 0.0, theta_rad = 0.0 }}\n\
         replay = {{ file = \"w.csv\" }}\n{ROBOT}"
    );
    let e = world_with(dir.path(), &with_start, &[("w.csv", ok)]).unwrap_err();
    assert!(
        e.contains("people[0].start: a replayed person starts where"),
        "{e}"
    );
    let no_start = format!("[[people]]\nid = \"s\"\n{ROBOT}");
    let e = world_with(dir.path(), &no_start, &[]).unwrap_err();
    assert!(e.contains("people[0]: missing field `start`"), "{e}");
    let eth_rate = format!(
        "[[people]]\nid = \"w\"\nmotion = \"replay\"\nreplay = {{ file = \"e.txt\" }}\n{ROBOT}"
    );
    let e = world_with(dir.path(), &eth_rate, &[("e.txt", "1 1 0 0\n")]).unwrap_err();
    assert!(e.contains("frame rate is needed"), "{e}");
}

#[test]
fn a_replayed_crowd_survives_a_checkpoint_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        "[run]\nduration_s = 4.0\ndt_s = 0.01\ncontrol_hz = 50\n\
         [[people]]\nid = \"walk\"\nmotion = \"replay\"\nreplay = {{ file = \"walks.csv\" }}\n{ROBOT}"
    );
    let world = world_with(dir.path(), &text, &[("walks.csv", &two_walkers_csv())]).unwrap();
    let mut sim = Sim::new(world.clone());
    for _ in 0..123 {
        step(&mut sim);
    }
    let saved = sim.save_state().unwrap();
    let mut restored = Sim::restore(world, Default::default(), &saved).unwrap();
    while !sim.finished() {
        step(&mut sim);
        step(&mut restored);
        for (a, b) in sim.people().iter().zip(restored.people()) {
            assert_eq!(a.motion, b.motion);
        }
    }
}
