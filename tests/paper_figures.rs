//! Figs. 7-9 of the paper on the shipped worlds as they are (physics plant, 50 Hz, the
//! faithful follower with the spec's limits, obstacles sensed by the lidar).

mod common;

use common::*;
use proxemic::world::ControllerKind;

fn rms_beta_after(run: &MetricsRun, from_s: f64) -> f64 {
    let late: Vec<&Sample> = run.samples.iter().filter(|s| s.time_s > from_s).collect();
    (late.iter().map(|s| s.beta_rad.powi(2)).sum::<f64>() / late.len() as f64).sqrt()
}

#[test]
fn fig7_s_curve_with_and_without_the_compensator() {
    let on = shipped_run("s_curve", ControllerKind::Impedance, |_| {});
    let off = shipped_run("s_curve", ControllerKind::Impedance, |w| {
        w.spec.controller.impedance.as_mut().unwrap().compensator = false;
    });
    println!(
        "{}\n{}\nrms beta after 3 s: on {:.4}, off {:.4}",
        on.describe("compensator on"),
        off.describe("compensator off"),
        rms_beta_after(&on, 3.0),
        rms_beta_after(&off, 3.0)
    );
}

#[test]
fn fig8_and_fig9_zone_entries() {
    for world in ["stop_and_step_back", "u_turn"] {
        let r = shipped_run(world, ControllerKind::Impedance, |_| {});
        println!("{}", r.describe(world));
    }
}
