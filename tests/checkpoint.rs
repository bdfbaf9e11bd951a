//! Checkpoints: a sim saved mid-run and restored steps on bit for bit as the uninterrupted
//! run does, for every shipped world (physics and model plants, crowds and flows, two robots,
//! the lidar).

use proxemic::runner::{OnTick, Runner};
use proxemic::sim::{ExternalControllers, Sim};
use proxemic::world::{World, world_files};

/// Every number the state shows at a tick: each robot's odometry and command, each person's
/// and crowd member's motion, as bits.
fn fingerprint(sim: &Sim) -> Vec<u64> {
    let mut v = vec![sim.time_s().to_bits()];
    for i in 0..sim.robot_count() {
        let s = sim.robot_state_of(i);
        let c = sim.output_of(i).command;
        v.extend(
            [s.pose.x_m, s.pose.y_m, s.pose.theta_rad, s.v_mps, s.w_radps]
                .iter()
                .chain(&[c.v_ref, c.w_ref])
                .map(|x| x.to_bits()),
        );
        v.push(sim.contacts_of(i).total());
    }
    for p in sim.people().iter().chain(sim.crowd()) {
        let m = &p.motion;
        v.extend(
            [m.pose.x_m, m.pose.y_m, m.pose.theta_rad]
                .iter()
                .chain(&m.velocity_mps)
                .map(|x| x.to_bits()),
        );
    }
    v
}

/// The fingerprints of every tick after `from_step` of a run stepped by `runner`.
fn ticks_from<S: std::borrow::BorrowMut<Sim>>(runner: &mut Runner<S>) -> Vec<Vec<u64>> {
    let mut out = Vec::new();
    runner
        .run_to_end(&mut [&mut OnTick(|s: &Sim| out.push(fingerprint(s)))], None)
        .unwrap();
    out
}

fn check_world(world: &World, cut_fraction: f64) {
    let sim = Sim::new(world.clone());
    let total = (world.spec.run.duration_s / world.spec.run.dt_s).round() as u64;
    // Off the control grid on purpose: the held command must survive the checkpoint too.
    let cut = ((total as f64 * cut_fraction) as u64) | 1;

    let mut whole = Runner::new(sim);
    for _ in 0..cut {
        whole.step(&mut []).unwrap();
    }
    let saved = whole.sim().save_state().unwrap();
    let after_whole = ticks_from(&mut whole);

    let restored = Sim::restore(world.clone(), ExternalControllers::new(), &saved).unwrap();
    assert_eq!(restored.step_index(), cut);
    // Saving the restored sim gives the same bytes: nothing was lost or added on the way.
    assert_eq!(
        restored.save_state().unwrap(),
        saved,
        "{}: the restored state saves differently",
        world.name()
    );
    let after_restore = ticks_from(&mut Runner::resume(restored));
    assert_eq!(after_whole.len(), after_restore.len(), "{}", world.name());
    for (k, (a, b)) in after_whole.iter().zip(&after_restore).enumerate() {
        assert_eq!(
            a,
            b,
            "{}: tick {k} after the checkpoint differs",
            world.name()
        );
    }
}

#[test]
fn every_shipped_world_resumes_bit_for_bit() {
    for file in world_files("worlds").unwrap() {
        let world = World::load(&file).unwrap();
        check_world(&world, 0.4);
    }
}
