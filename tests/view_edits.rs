//! Hands on the scene, without a window: dragging people, robots and obstacles, adding and
//! deleting obstacles by `UiCommand`s; "save world as" writes a world file that `proxemic
//! check` accepts and `proxemic run` runs from the edited layout, and replaying the commands
//! gives the same world and run.

use proxemic::app::session::{Body, Session, UiCommand};
use proxemic::record::{RunOptions, run_headless};
use proxemic::sim::Sim;
use proxemic::world::{Leg, World};
use std::path::{Path, PathBuf};
use std::process::Command;

const DURATION_S: f64 = 2.0;

/// s_curve.toml (a target, a robot, three obstacles) cut to `DURATION_S`, in `dir`.
fn short_s_curve(dir: &Path) -> PathBuf {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/worlds/s_curve.toml");
    let mut doc: toml::Table = toml::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    doc["run"].as_table_mut().unwrap()["duration_s"] = toml::Value::Float(DURATION_S);
    let file = dir.join("s_curve.toml");
    std::fs::write(&file, toml::to_string(&doc).unwrap()).unwrap();
    file
}

/// The edits every test makes: the target, the robot and an obstacle dragged, an obstacle
/// added and another deleted.
fn edits() -> Vec<UiCommand> {
    vec![
        UiCommand::MoveBody(Body::Person(0), [2.5, 5.0]),
        UiCommand::MoveBody(Body::Robot(0), [1.0, 5.5]),
        UiCommand::MoveBody(Body::Obstacle(2), [15.0, 3.0]),
        UiCommand::AddObstacle {
            center_in_world_m: [10.0, 2.0],
            radius_m: 0.45,
        },
        UiCommand::RemoveObstacle(0),
    ]
}

fn position(p: &proxemic::math::Pose2) -> [f64; 2] {
    [p.x_m, p.y_m]
}

/// Rapier keeps body positions in f32: a start of about 10 m comes back within a few ulps.
const F32_M: f64 = 1e-5;

fn near(a: [f64; 2], b: [f64; 2], tol: f64) -> bool {
    (a[0] - b[0]).abs() <= tol && (a[1] - b[1]).abs() <= tol
}

#[test]
fn edits_save_a_world_that_loads_with_the_edited_layout() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_s_curve(dir.path());
    let original = World::load(&file).unwrap();
    let mut s = Session::new(World::load(&file).unwrap());
    // Mid-run: an edit starts the run again from the edited layout.
    s.advance_real(0.05);
    assert!(s.sim().step_index() > 0);
    for c in edits() {
        s.apply(c);
        assert_eq!(s.message, None);
    }
    assert_eq!(s.sim().step_index(), 0);
    let saved = dir.path().join("out/edited.toml");
    s.apply(UiCommand::SaveWorldAs(saved.clone()));
    assert!(
        s.message.as_deref().unwrap().starts_with("saved the world"),
        "{:?}",
        s.message
    );

    let world = World::load(&saved).unwrap_or_else(|e| panic!("{e}"));
    let spec = &world.spec;
    // The target starts where it was dropped and its route moved with it: s_curve's first
    // leg walks from (2, 4) to (6, 4), so after the move by (0.5, 1) it ends at (6.5, 5).
    assert_eq!(
        position(
            spec.people[0]
                .start
                .as_ref()
                .expect("a scripted person has a start")
        ),
        [2.5, 5.0]
    );
    assert_eq!(
        spec.people[0].route[0],
        match &original.spec.people[0].route[0] {
            Leg::WalkTo { to, speed_mps } => Leg::WalkTo {
                to: [to[0] + 0.5, to[1] + 1.0],
                speed_mps: *speed_mps,
            },
            other => panic!("s_curve starts with {other:?}"),
        }
    );
    assert_eq!(position(&spec.robot.start), [1.0, 5.5]);
    assert_eq!(
        spec.robot.start.theta_rad,
        original.spec.robot.start.theta_rad
    );
    // Obstacle 0 deleted: the old 1, the moved old 2, then the added one.
    let obstacles: Vec<([f64; 2], f64)> = spec
        .arena
        .obstacles
        .iter()
        .map(|o| (o.center, o.radius_m))
        .collect();
    let old = &original.spec.arena.obstacles;
    assert_eq!(
        obstacles,
        vec![
            (old[1].center, old[1].radius_m),
            ([15.0, 3.0], old[2].radius_m),
            ([10.0, 2.0], 0.45)
        ]
    );
    // The simulation of the saved file starts where the session's edited one does.
    let sim = Sim::new(world);
    assert!(near(
        position(&sim.people()[0].motion.pose),
        [2.5, 5.0],
        F32_M
    ));
    assert!(near(position(&sim.robot_state().pose), [1.0, 5.5], F32_M));
    assert_eq!(sim.people()[0].motion, s.sim().people()[0].motion);
    assert_eq!(sim.robot_state(), s.sim().robot_state());
}

#[test]
fn proxemic_check_accepts_the_saved_world_and_run_reproduces_the_edited_session() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_s_curve(dir.path());
    let mut s = Session::new(World::load(&file).unwrap());
    for c in edits() {
        s.apply(c);
    }
    let saved = dir.path().join("edited.toml");
    s.apply(UiCommand::SaveWorldAs(saved.clone()));
    let check = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .arg("check")
        .arg(&saved)
        .output()
        .unwrap();
    assert!(
        check.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&check.stdout),
        String::from_utf8_lossy(&check.stderr)
    );

    // The session, recorded from the edit to its end, is the run of the saved file.
    s.apply(UiCommand::StartRecording(dir.path().join("view")));
    while !s.sim().finished() {
        s.step();
    }
    s.apply(UiCommand::StopRecording);
    let headless = run_headless(
        World::load(&saved).unwrap(),
        &dir.path().join("run"),
        RunOptions::default(),
    )
    .unwrap();
    let read = |p: &Path| std::fs::read_to_string(p).unwrap();
    let trace = read(&headless.trace);
    assert!(trace.lines().count() > 20, "a row per control tick");
    assert_eq!(read(&dir.path().join("view/trace.csv")), trace);
    // And the edit mattered: the unedited world runs otherwise.
    let plain = run_headless(
        World::load(&file).unwrap(),
        &dir.path().join("plain"),
        RunOptions::default(),
    )
    .unwrap();
    assert_ne!(read(&plain.trace), trace);
}

#[test]
fn replaying_the_commands_reproduces_the_edits() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_s_curve(dir.path());
    // Edits interleaved with running, as a user makes them.
    let mut commands = vec![UiCommand::SetSpeed(4.0)];
    for c in edits() {
        commands.push(c);
        commands.push(UiCommand::Step);
    }
    let replay = || {
        let mut s = Session::new(World::load(&file).unwrap());
        for c in commands.clone() {
            s.apply(c);
        }
        for _ in 0..50 {
            s.step();
        }
        s
    };
    let (a, b) = (replay(), replay());
    assert_eq!(a.world_text().unwrap(), b.world_text().unwrap());
    assert_eq!(a.world().spec.arena.obstacles.len(), 3);
    assert_eq!(a.sim().step_index(), b.sim().step_index());
    assert_eq!(a.sim().robot_state(), b.sim().robot_state());
    assert_eq!(a.sim().people()[0].motion, b.sim().people()[0].motion);
}

#[test]
fn a_refused_edit_says_why_and_keeps_the_world() {
    let dir = tempfile::tempdir().unwrap();
    let file = short_s_curve(dir.path());
    let mut s = Session::new(World::load(&file).unwrap());
    let before = s.world_text().unwrap();
    s.apply(UiCommand::AddObstacle {
        center_in_world_m: [10.0, 2.0],
        radius_m: -0.5,
    });
    let msg = s.message.clone().unwrap();
    assert!(
        msg.contains("edit refused") && msg.contains("radius_m"),
        "{msg}"
    );
    assert_eq!(s.world_text().unwrap(), before);
    s.apply(UiCommand::RemoveObstacle(7));
    assert!(s.message.as_deref().unwrap().contains("no obstacle 7"));
    s.apply(UiCommand::MoveBody(Body::Robot(3), [1.0, 1.0]));
    assert!(s.message.as_deref().unwrap().contains("no robot 3"));
    s.apply(UiCommand::MoveBody(Body::Person(0), [f64::NAN, 1.0]));
    assert!(s.message.as_deref().unwrap().contains("cannot move"));
    assert_eq!(s.world_text().unwrap(), before);
}

#[test]
fn hover_picks_the_body_under_the_pointer_and_says_its_speed_and_distance() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = Session::new(World::load(short_s_curve(dir.path())).unwrap());
    s.advance_real(0.1);
    let target = s.sim().people()[0].motion.pose;
    let r = s.sim().people()[0].radius_m;
    // Anywhere on the disc picks it; just outside picks nothing there.
    assert_eq!(
        s.body_at([target.x_m + 0.9 * r, target.y_m]),
        Some(Body::Person(0))
    );
    let robot = s.sim().robot_state().pose;
    assert_eq!(s.body_at([robot.x_m, robot.y_m]), Some(Body::Robot(0)));
    let o = s.world().spec.arena.obstacles[1].clone();
    assert_eq!(s.body_at(o.center), Some(Body::Obstacle(1)));
    assert_eq!(
        s.body_at([o.center[0] + 1.01 * o.radius_m, o.center[1]]),
        None
    );

    let info = s.body_info(Body::Robot(0)).unwrap();
    assert_eq!(info.id, "robot");
    assert_eq!(info.speed_mps, s.sim().robot_state().v_mps.abs());
    let d = (robot.x_m - target.x_m).hypot(robot.y_m - target.y_m);
    assert!((info.distance_to_target_m.unwrap() - d).abs() < 1e-12);
    let person = s.body_info(Body::Person(0)).unwrap();
    let v = s.sim().people()[0].motion.velocity_mps;
    assert!((person.speed_mps - v[0].hypot(v[1])).abs() < 1e-12);
    // The target walks at 0.8 m/s on its first leg.
    assert!(
        (person.speed_mps - 0.8).abs() < 1e-6,
        "{}",
        person.speed_mps
    );
    assert_eq!(person.distance_to_target_m, None);
    assert_eq!(s.body_info(Body::Obstacle(1)).unwrap().speed_mps, 0.0);
}
