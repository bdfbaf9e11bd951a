//! The soak's code path on a short run (the hour itself is `proxemic bench soak`, see
//! docs/reliability.md, "The one-hour soak"), and that its checks catch what they are meant to.

use proxemic::bench::soak::{SoakChecks, SoakSpec, ViolationKind, run_soak, soak_world};
use proxemic::runner::Runner;
use proxemic::sim::Sim;
use proxemic::world::ObstacleSpec;

#[test]
fn a_short_soak_passes_its_checks() {
    let spec = SoakSpec::new(4.0, 50, 1);
    let mut lines = 0;
    let report = run_soak(&spec, 2.0, |_, _| lines += 1).expect("the soak world is valid");
    // The memory verdict is not asserted: seconds of a small crowd in a test process say
    // nothing about a leak (the hour does that).
    assert_eq!(report.end, proxemic::runner::RunEnd::Completed, "{report}");
    assert_eq!(report.violation_count, 0, "{report}");
    assert!((report.sim_s - 4.0).abs() < 1e-6, "{report}");
    // A check at t = 0, 1, 2, 3, 4 s and one of the final state.
    assert_eq!(report.checks, 6, "{report}");
    assert_eq!(lines, 2);
    // Both groups, and the flows have started.
    assert!(
        report.crowd_at_end > 2 * spec.group_count() as usize,
        "{report}"
    );
    assert!(report.memory.is_some());
}

#[test]
fn the_checks_catch_a_body_in_an_obstacle_and_a_missing_walker() {
    let spec = SoakSpec::new(2.0, 20, 1);
    let world = soak_world(&spec).unwrap();
    // The checks judge the sim against a world that differs from the one simulated: an
    // obstacle over the target's start, and a group one walker bigger than the room holds.
    let mut judged = world.clone();
    judged.spec.arena.obstacles.push(ObstacleSpec {
        center: [6.0, 4.1],
        radius_m: 0.3,
    });
    judged.spec.crowd.groups[0].count += 1;
    let mut checks = SoakChecks::new(&judged, 1.0);
    let mut runner = Runner::new(Sim::new(world));
    runner.run_until(0.5, &mut [&mut checks]).unwrap();
    assert!(!checks.passed());
    let kinds: Vec<_> = checks.violations.iter().map(|v| &v.kind).collect();
    assert!(
        checks
            .violations
            .iter()
            .any(|v| v.id == "target" && matches!(v.kind, ViolationKind::Penetration { .. })),
        "{kinds:?}"
    );
    assert!(
        kinds.iter().any(|k| matches!(
            k,
            ViolationKind::HeadCount { expected, found, .. } if *expected == found + 1
        )),
        "{kinds:?}"
    );
}

#[test]
fn a_crowd_too_big_for_the_room_is_refused() {
    assert!(soak_world(&SoakSpec::new(2.0, 100_000, 1)).is_err());
}

/// The hour itself, as `proxemic bench soak` runs it (minutes in release, far longer in
/// debug): `cargo test --release --test soak -- --ignored`.
#[test]
#[ignore = "one simulated hour: run with --release -- --ignored"]
fn one_hour_with_500_people_passes() {
    let report = run_soak(&SoakSpec::new(3600.0, 500, 1), 600.0, |_, _| {}).unwrap();
    assert!(report.passed(), "{report}");
}
