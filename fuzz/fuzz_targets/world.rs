//! Fuzz target `world`: bytes -> UTF-8 -> parse -> validate -> build -> one simulated second.
//!
//! What counts as a crash: any panic, and any of the checks below failing. A world that
//! loads must build and simulate without panicking (a divergence is a legitimate outcome:
//! the runner stops and says why); a world that fails to load must say where, inside the
//! text, and its report must render.

#![no_main]

use libfuzzer_sys::fuzz_target;
use proxemic_core::runner::Runner;
use proxemic_core::sim::Sim;
use proxemic_core::world::{World, WorldError, line_column, render_report};

/// Physics steps times bodies (people, walkers and robots, plus lidar beams per step) that
/// one input may simulate. One simulated second of the shipped plaza is about 33 000; the
/// bounds in `world::limits` allow 100 000 walkers (about 3 minutes of wall time per
/// simulated second, by design), so a big world is simulated for fewer steps rather than
/// stalling the fuzzer. Every world still builds and takes at least one step.
const WORK_BUDGET: f64 = 400_000.0;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match World::from_source("fuzz.toml", text) {
        Ok(world) => simulate(world),
        Err(err) => check_error(text, &err),
    }
});

fn simulate(world: World) {
    // External controllers are supplied by a program, which a fuzzer does not have.
    if !world.spec.external_robots().is_empty() {
        return;
    }
    let _ = proxemic_core::world::summary::describe(&world);
    let lidar = &world.spec.sensing.lidar;
    let beams_per_step = if lidar.enabled {
        let hz = lidar.rate_hz.unwrap_or(world.spec.run.control_hz);
        lidar.beams as f64 * (hz * world.spec.run.dt_s).min(1.0)
    } else {
        0.0
    };
    let robots = world.spec.robot_count() as f64;
    let mut runner = Runner::new(Sim::new(world));
    let mut work = 0.0;
    loop {
        let sim = runner.sim();
        if sim.time_s() >= 1.0 - 1e-9 || work > WORK_BUDGET {
            break;
        }
        work += 1.0 + robots + beams_per_step + (sim.people().len() + sim.crowd().len()) as f64;
        if !runner.step(&mut []).expect("no observers to fail") {
            break;
        }
    }
    if runner.divergence().is_none() {
        let sim = runner.sim();
        for i in 0..sim.robot_count() {
            let s = sim.robot_state_of(i);
            assert!(
                s.pose.x_m.is_finite() && s.pose.y_m.is_finite() && s.v_mps.is_finite(),
                "robot {i} left physics without a divergence: {s:?}"
            );
        }
    }
}

fn check_error(text: &str, err: &WorldError) {
    let problems = err.problems();
    assert!(
        !problems.is_empty(),
        "an invalid world with no problem: {err:?}"
    );
    for p in problems {
        assert!(
            p.span.start <= p.span.end && p.span.end <= text.len(),
            "span outside the text: {p:?}"
        );
        assert!(
            text.is_char_boundary(p.span.start) && text.is_char_boundary(p.span.end),
            "span inside a character: {p:?}"
        );
        assert_eq!(
            (p.line, p.column),
            line_column(text, p.span.start),
            "line:column is not the span's: {p:?}"
        );
        assert!(!p.message.is_empty(), "a problem without a message: {p:?}");
    }
    let plain = err.to_string();
    let first = &problems[0];
    assert!(
        plain.contains(&format!("fuzz.toml:{}:{}", first.line, first.column)),
        "the message does not name the place: {plain}"
    );
    let report = render_report(err);
    assert!(!report.is_empty());
}
