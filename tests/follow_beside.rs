//! Following beside: with alpha_d = pi/2 the followers that take a bearing setpoint (the
//! paper's impedance follower, the improved one and the potential field) keep rho_d to the
//! person's left, heading as the person does, and the metrics measure the bearing error
//! against that place, not against straight behind.

mod common;

use common::*;
use proxemic::control::{ImpedancePlusSpec, PotentialFieldSpec};
use proxemic::math::{Pose2, wrap_angle};
use proxemic::sim::Sim;
use proxemic::world::{ControllerKind, PlantKind, WorldSpec};
use std::f64::consts::PI;

/// Beside the person on their left.
const LEFT_RAD: f64 = PI / 2.0;

/// Starts near the person at (3, 3) walking +x at 0.8 m/s: in place beside them, and behind
/// them, from where the follower must come round to their left.
const STARTS: [Pose2; 2] = [Pose2::new(3.0, 4.0, 0.0), Pose2::new(1.5, 3.0, 0.0)];

/// The settling band of the metrics (|rho - rho_d| < 0.05 m, |beta| < 0.05 rad), and the
/// same 0.05 rad on the bearing: 5 cm along the rho_d = 1 m circle.
const BAND_M: f64 = 0.05;
const BAND_RAD: f64 = 0.05;

/// straight_follow (the person walks 18 m along +x for 20 s) with `kind` keeping the place
/// alpha_d = pi/2, from `start`, on `plant`.
fn beside_world(kind: ControllerKind, start: Pose2, plant: PlantKind) -> WorldSpec {
    let mut spec = shipped_spec("straight_follow");
    spec.plant = plant;
    spec.robot.start = start;
    spec.controller.kind = kind;
    spec.controller.impedance = None;
    match kind {
        ControllerKind::Impedance => impedance_mut(&mut spec).alpha_d_rad = LEFT_RAD,
        ControllerKind::ImpedancePlus => {
            spec.controller.impedance_plus = Some(ImpedancePlusSpec {
                alpha_d_rad: LEFT_RAD,
                ..Default::default()
            })
        }
        ControllerKind::PotentialField => {
            spec.controller.potential_field = Some(PotentialFieldSpec {
                alpha_d_rad: LEFT_RAD,
                ..Default::default()
            })
        }
        other => panic!("{other:?} keeps no bearing"),
    }
    spec
}

fn check(kind: ControllerKind, plant: PlantKind) {
    for start in STARTS {
        let spec = beside_world(kind, start, plant);
        let samples = run_world(world_from_spec(&spec));
        let end_s = samples.last().unwrap().time_s;
        // The last 2 s (the hold of the settling rule) lie in the band.
        let tail: Vec<_> = samples.iter().filter(|s| s.time_s >= end_s - 2.0).collect();
        for s in &tail {
            let alpha_error = wrap_angle(s.alpha_rad - LEFT_RAD);
            assert!(
                (s.rho_m - 1.0).abs() < BAND_M
                    && alpha_error.abs() < BAND_RAD
                    && s.beta_rad.abs() < BAND_RAD,
                "{kind:?} on {plant:?} from {start:?} at {:.2} s: rho {:.3} m, alpha off {alpha_error:.3} rad, beta {:.3} rad",
                s.time_s,
                s.rho_m,
                s.beta_rad
            );
        }
        assert!(
            min_rho_m(&samples) >= 0.45,
            "{kind:?} from {start:?} entered the intimate zone"
        );
        // The metrics measure the bearing against the place kept.
        let mut sim = Sim::new(world_from_spec(&spec));
        let m = run_with_metrics(&mut sim, 1.0);
        let f = m.following.as_ref().unwrap();
        let settled = f
            .alpha_error_rms_rad
            .unwrap_or_else(|| panic!("{kind:?} on {plant:?} from {start:?}: never settled"));
        assert!(settled < BAND_RAD, "{kind:?}: alpha error {settled} rad");
    }
}

#[test]
fn the_papers_follower_keeps_beside_on_both_plants() {
    check(ControllerKind::Impedance, PlantKind::Model);
    check(ControllerKind::Impedance, PlantKind::Physics);
}

#[test]
fn the_improved_follower_keeps_beside() {
    check(ControllerKind::ImpedancePlus, PlantKind::Physics);
}

#[test]
fn the_potential_field_keeps_beside() {
    check(ControllerKind::PotentialField, PlantKind::Physics);
}

#[test]
fn behind_by_default_and_a_bearing_outside_a_half_turn_is_refused() {
    let spec = shipped_spec("straight_follow");
    assert_eq!(spec.controller.alpha_d_rad(), PI);
    let mut bad = beside_world(ControllerKind::Impedance, STARTS[0], PlantKind::Model);
    impedance_mut(&mut bad).alpha_d_rad = 4.0;
    let text = toml::to_string(&bad).unwrap();
    let e = proxemic::world::World::from_source("bad.toml", &text)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("controller.impedance.alpha_d_rad") && e.contains("[-pi, pi]"),
        "{e}"
    );
}
