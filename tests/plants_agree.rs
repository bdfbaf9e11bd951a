//! The physics plant (Rapier body pushed by wheel forces) and the model plant (RK4 on model
//! (2)) follow the same open-loop references along the same path.
//!
//! Tolerance, derived: the physics loop realises model (2) by one explicit Euler step per
//! physics step h, and Rapier integrates positions semi-implicitly. Each change of reference
//! shifts the Euler response by at most about one step in time, so it leaves a position
//! offset of at most v_max h and a heading offset of at most w_max h. A heading offset then
//! turns into a sideways error growing at v_max per radian over the remaining time T. With n
//! reference changes: pos_tol = n h v_max (1 + w_max T), heading_tol = n h w_max, plus f32
//! rounding of positions near 10 m (1e-6 m per step over the run, bounded by 1 mm).

mod common;

use common::*;
use proxemic::sim::Sim;
use proxemic::world::PlantKind;

const SCHEDULE: &str = r#"
[controller.open_loop]
schedule = [
  { at_s = 0.0, v_mps = 0.8, w_radps = 0.0 },
  { at_s = 3.0, v_mps = 0.8, w_radps = 0.5 },
  { at_s = 6.0, v_mps = 1.2, w_radps = -0.3 },
  { at_s = 9.0, v_mps = 0.0, w_radps = 1.0 },
  { at_s = 11.0, v_mps = 0.5, w_radps = 0.0 },
]
"#;

fn trajectory(plant: PlantKind) -> Vec<(f64, f64, f64, f64)> {
    let text = open_loop_world("", SCHEDULE, "duration_s = 14.0");
    let mut w = world("agree.toml", &text);
    w.spec.plant = plant;
    let mut sim = Sim::new(w);
    let mut out = Vec::new();
    run_to_end(&mut sim, |s| {
        let p = s.robot_state().pose;
        out.push((s.time_s(), p.x_m, p.y_m, p.theta_rad));
    });
    out
}

#[test]
fn physics_and_model_plants_agree_on_open_loop_references() {
    let physics = trajectory(PlantKind::Physics);
    let model = trajectory(PlantKind::Model);
    assert_eq!(physics.len(), model.len());
    let h = 1.0 / 240.0;
    let (n, v_max, w_max, t_total) = (5.0, 1.2, 1.0, 14.0);
    let pos_tol = n * h * v_max * (1.0 + w_max * t_total) + 1e-3;
    let heading_tol = n * h * w_max + 1e-4;
    let mut worst = (0.0f64, 0.0f64);
    for (p, m) in physics.iter().zip(&model) {
        assert_eq!(p.0, m.0);
        worst.0 = worst.0.max((p.1 - m.1).hypot(p.2 - m.2));
        worst.1 = worst.1.max(proxemic::math::wrap_angle(p.3 - m.3).abs());
    }
    assert!(
        worst.0 < pos_tol,
        "positions differ by {} m (tolerance {pos_tol})",
        worst.0
    );
    assert!(
        worst.1 < heading_tol,
        "headings differ by {} rad (tolerance {heading_tol})",
        worst.1
    );
    // The path is long and curved, so agreement is not trivial.
    let end = physics.last().unwrap();
    assert!(end.1.hypot(end.2) > 5.0);
}
