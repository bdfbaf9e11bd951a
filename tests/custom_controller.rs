//! A controller from outside the crates: `examples/custom_controller.rs` ports the `pid`
//! baseline onto the public `Controller` trait and runs it on a robot marked
//! `kind = "external"`. Through the same zero-order hold and wheels it must give the very
//! trace `kind = "pid"` gives; a run that is not handed its controller fails and says why.

#[path = "../examples/custom_controller.rs"]
#[allow(dead_code)]
mod custom_controller;

use custom_controller::{Gains, PortedPid, external};
use proxemic::control::Controller;
use proxemic::experiment::with_controller;
use proxemic::record::{RecordError, RunOptions, run_headless};
use proxemic::sim::SimError;
use proxemic::world::{ControllerKind, World};
use std::process::Command;

#[test]
fn the_ported_pid_gives_the_built_in_pids_trace_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["straight_follow", "s_curve"] {
        let world = World::load(format!("worlds/{name}.toml")).unwrap();
        let built_in = run_headless(
            with_controller(&world, ControllerKind::Pid),
            &dir.path().join(format!("{name}-pid")),
            RunOptions::default(),
        )
        .unwrap();
        let world = external(&world);
        let ported = PortedPid::new(Gains::default(), world.spec.robot.model);
        let options = RunOptions {
            controllers: [("robot".to_string(), Box::new(ported) as Box<dyn Controller>)].into(),
            ..RunOptions::default()
        };
        let external =
            run_headless(world, &dir.path().join(format!("{name}-ext")), options).unwrap();
        let a = std::fs::read(&built_in.trace).unwrap();
        let b = std::fs::read(&external.trace).unwrap();
        assert!(a.len() > 10_000, "{name}: a trace of a few rows only");
        assert!(
            a == b,
            "{name}: the ported pid's trace differs from kind = \"pid\"'s"
        );
        assert_eq!(external.summary.controller, "external");
    }
}

#[test]
fn the_ported_pid_checkpoints_and_resumes_to_the_same_trace() {
    let dir = tempfile::tempdir().unwrap();
    let world = external(&World::load("worlds/straight_follow.toml").unwrap());
    let pid = || {
        let c = PortedPid::new(Gains::default(), world.spec.robot.model);
        [("robot".to_string(), Box::new(c) as Box<dyn Controller>)].into()
    };
    let run = dir.path().join("run");
    let options = RunOptions {
        controllers: pid(),
        checkpoint_every_s: Some(7.0),
        ..RunOptions::default()
    };
    let whole = run_headless(world.clone(), &run, options).unwrap();
    let checkpoint = run.join(proxemic::record::CHECKPOINT_FILE);
    let resumed = proxemic::record::resume_headless(
        &checkpoint,
        &dir.path().join("resumed"),
        RunOptions {
            controllers: pid(),
            ..RunOptions::default()
        },
    )
    .unwrap();
    assert!(resumed.summary.resumed_from.unwrap().at_s > 0.0);
    assert!(std::fs::read(&whole.trace).unwrap() == std::fs::read(&resumed.trace).unwrap());
}

#[test]
fn an_external_robot_without_a_controller_is_an_error_that_names_it() {
    let world = external(&World::load("worlds/straight_follow.toml").unwrap());
    let dir = tempfile::tempdir().unwrap();
    match run_headless(world.clone(), dir.path(), RunOptions::default()) {
        Err(RecordError::Sim(SimError::MissingController { id })) => assert_eq!(id, "robot"),
        Err(other) => panic!("wrong error: {other}"),
        Ok(_) => panic!("ran without a controller"),
    }
    // A controller for a robot the world does not have is refused too.
    let stray = PortedPid::new(Gains::default(), world.spec.robot.model);
    let options = RunOptions {
        controllers: [
            (
                "robot".to_string(),
                Box::new(PortedPid::new(Gains::default(), world.spec.robot.model))
                    as Box<dyn Controller>,
            ),
            (
                "robot-9".to_string(),
                Box::new(stray) as Box<dyn Controller>,
            ),
        ]
        .into(),
        ..RunOptions::default()
    };
    let err = run_headless(world, dir.path(), options).expect_err("refused");
    assert!(err.to_string().contains("\"robot-9\""), "{err}");
}

#[test]
fn the_command_line_refuses_an_external_world_with_a_clear_message() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string("worlds/straight.toml").unwrap();
    let world = dir.path().join("external.toml");
    // Everything up to [controller], then a controller the program must supply.
    let head = &text[..text
        .find("[controller]")
        .expect("straight.toml has a [controller]")];
    std::fs::write(&world, format!("{head}[controller]\nkind = \"external\"\n")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .arg("run")
        .arg(&world)
        .arg("--out")
        .arg(dir.path().join("out"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("kind = \"external\"") && stderr.contains("\"robot\""),
        "{stderr}"
    );
}
