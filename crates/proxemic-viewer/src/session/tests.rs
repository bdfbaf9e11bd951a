use super::*;

fn world() -> World {
    World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../worlds/straight.toml"
    ))
    .unwrap()
}

#[test]
fn the_accumulator_steps_whole_physics_steps_and_carries_the_rest() {
    let mut s = Session::new(world());
    let dt = s.sim().dt_s();
    s.apply(UiCommand::SetSpeed(2.0));
    let steps = s.advance_real(2.5 * dt);
    assert_eq!(steps, 5);
    let steps = s.advance_real(0.25 * dt);
    assert_eq!(steps, 0);
    assert_eq!(s.advance_real(0.25 * dt), 1);
    s.apply(UiCommand::Pause);
    assert_eq!(s.advance_real(0.05), 0);
    s.apply(UiCommand::Step);
    assert_eq!(s.sim().step_index(), 7);
}

#[test]
fn a_broken_world_keeps_the_old_one_running_and_says_where() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("broken.toml");
    let text = std::fs::read_to_string(&world().file).unwrap();
    let line = 1 + text
        .lines()
        .position(|l| l.starts_with("duration_s"))
        .unwrap();
    std::fs::write(
        &path,
        text.replace("duration_s = 20.0", "duration_s = -20.0"),
    )
    .unwrap();
    let mut s = Session::new(world());
    s.advance_real(0.05);
    let t = s.sim().time_s();
    s.apply(UiCommand::LoadWorld(path.clone()));
    let msg = s.message.clone().unwrap();
    // The terminal's report: file:line:column, then the line itself with a caret under it.
    assert!(
        msg.contains(&format!("{}:{line}:", path.display())),
        "{msg}"
    );
    assert!(
        msg.contains("duration_s = -20.0") && msg.contains("here"),
        "{msg}"
    );
    assert_eq!(s.sim().time_s(), t);
    assert_eq!(s.world().name(), world().name());
}

#[test]
fn take_over_makes_the_keyboard_move_the_target() {
    let mut s = Session::new(world());
    let t = s.sim().target_index().unwrap();
    assert_eq!(s.keyboard_person(), None);
    s.apply(UiCommand::TakeOverTarget);
    assert_eq!(s.keyboard_person(), Some(t));
    let start = s.sim().people()[t].motion.pose;
    // Step back at 0.5 m/s for 0.5 s: the target moves 0.25 m against its heading.
    s.apply(UiCommand::KeyInput(KeyboardInput {
        forward_mps: -0.5,
        turn_radps: 0.0,
    }));
    let steps = (0.5 / s.sim().dt_s()).round() as u64;
    for _ in 0..steps {
        s.step();
    }
    let end = s.sim().people()[t].motion.pose;
    let moved = (end.x_m - start.x_m) * start.theta_rad.cos()
        + (end.y_m - start.y_m) * start.theta_rad.sin();
    assert!((moved + 0.25).abs() < 1e-6, "moved {moved}");
}

#[test]
fn a_parameter_change_mid_run_rebuilds_the_controller_without_restarting() {
    let mut s = Session::new(world());
    s.advance_real(0.05);
    let t = s.sim().time_s();
    s.apply(UiCommand::SetParam(Param::Stiffness, 0.7));
    assert_eq!(s.sim().time_s(), t);
    assert_eq!(
        s.sim()
            .world()
            .spec
            .controller
            .impedance
            .as_ref()
            .unwrap()
            .stiffness_npm,
        0.7
    );
    s.apply(UiCommand::ResetParams(ResetTo::Paper));
    assert_eq!(s.impedance().unwrap(), ImpedanceSpec::default());
}
