//! The social force crowd: people avoid each other, walls and obstacles, a closed room keeps
//! its head count, runs are deterministic per seed, and dense packing stays finite.

mod common;

use common::*;
use proxemic::record::{RunOptions, run_headless};
use proxemic::sim::Sim;
use proxemic::world::World;

fn room(extra: &str, duration_s: f64, seed: u64) -> String {
    format!(
        r#"
[run]
duration_s = {duration_s}
seed = {seed}

[arena]
walls = [
  {{ from = [0, 0], to = [12, 0] }}, {{ from = [12, 0], to = [12, 8] }},
  {{ from = [12, 8], to = [0, 8] }}, {{ from = [0, 8], to = [0, 0] }},
]
obstacles = [ {{ center = [6.0, 4.0], radius_m = 0.8 }} ]

{extra}

[robot]
start = {{ x_m = 11.0, y_m = 7.0 }}
footprint = {{ disc = {{ radius_m = 0.3 }} }}

[controller]
kind = "open_loop"
open_loop = {{ v_mps = 0.0 }}
"#
    )
}

#[test]
fn two_people_walking_head_on_pass_without_contact() {
    // 10 cm of lateral offset breaks the symmetry, as it always is in life.
    let people = r#"
[[people]]
id = "east"
start = { x_m = 1.0, y_m = 2.05 }
motion = "crowd"
desired_speed_mps = 1.2
route = [ { walk_to = { to = [11.0, 2.05] } } ]

[[people]]
id = "west"
start = { x_m = 11.0, y_m = 1.95, theta_rad = 3.14159 }
motion = "crowd"
desired_speed_mps = 1.2
route = [ { walk_to = { to = [1.0, 1.95] } } ]
"#;
    let mut sim = Sim::new(world("head_on.toml", &room(people, 14.0, 1)));
    let mut min_gap = f64::INFINITY;
    run_to_end(&mut sim, |s| {
        let (a, b) = (s.people()[0].motion.pose, s.people()[1].motion.pose);
        min_gap = min_gap.min(a.distance_to(&b) - 0.5);
    });
    assert!(min_gap > 0.0, "they touched: surface gap {min_gap} m");
    // And they did pass: each ends near the other's start.
    let (a, b) = (sim.people()[0].motion.pose, sim.people()[1].motion.pose);
    assert!(
        a.x_m > 10.0 && b.x_m < 2.0,
        "east at {}, west at {}",
        a.x_m,
        b.x_m
    );
}

fn plaza_group(count: u32) -> String {
    format!(
        r#"
[[crowd.groups]]
id = "g"
count = {count}
region = {{ min = [0.5, 0.5], max = [11.5, 7.5] }}
"#
    )
}

#[test]
fn a_closed_room_keeps_its_head_count_and_everyone_out_of_walls_and_obstacles() {
    let mut sim = Sim::new(world("room.toml", &room(&plaza_group(40), 20.0, 2)));
    assert_eq!(sim.crowd().len(), 40);
    // Rapier resolves contacts with a few millimetres of slop; 1 cm covers it.
    let slop = 0.01;
    let mut moved = 0.0f64;
    let start: Vec<_> = sim.crowd().iter().map(|p| p.motion.pose).collect();
    run_to_end(&mut sim, |s| {
        assert_eq!(s.crowd().len(), 40);
        for p in s.crowd() {
            let q = p.motion.pose;
            let r = p.radius_m - slop;
            assert!(
                q.x_m > r && q.x_m < 12.0 - r && q.y_m > r && q.y_m < 8.0 - r,
                "{} in a wall at {q:?}",
                p.id
            );
            let to_obstacle = (q.x_m - 6.0).hypot(q.y_m - 4.0) - 0.8;
            assert!(to_obstacle > r, "{} inside the obstacle at {q:?}", p.id);
        }
    });
    for (p, s0) in sim.crowd().iter().zip(&start) {
        moved = moved.max(p.motion.pose.distance_to(s0));
    }
    assert!(moved > 3.0, "nobody walked anywhere");
}

#[test]
fn the_same_seed_gives_a_byte_identical_trace_and_another_seed_does_not() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, seed: u64| {
        let mut w = World::load("worlds/corridor_crowd.toml").unwrap();
        w.spec.run.seed = seed;
        w.spec.run.duration_s = 15.0;
        let out = dir.path().join(name);
        run_headless(w, &out, RunOptions::default()).unwrap();
        (
            std::fs::read(out.join("trace.csv")).unwrap(),
            std::fs::read(out.join("crowd.csv")).unwrap(),
        )
    };
    let a = run("a", 3);
    let b = run("b", 3);
    let c = run("c", 4);
    assert!(a.1.len() > 1000, "the flow spawned nobody");
    assert!(a == b, "same seed, different bytes");
    assert!(a.1 != c.1, "the seed changed nothing");
}

#[test]
fn a_densely_packed_crowd_stays_finite() {
    // 150 people in 8 m^2 of goals: 3 per m^2 around the obstacle, pushing.
    let extra = r#"
[[crowd.groups]]
id = "dense"
count = 150
region = { min = [0.3, 0.3], max = [11.7, 7.7] }
goal_region = { min = [4.5, 2.5], max = [7.5, 5.5] }
"#;
    let mut sim = Sim::new(world("dense.toml", &room(extra, 15.0, 9)));
    assert!(
        sim.crowd().len() >= 140,
        "placed only {}",
        sim.crowd().len()
    );
    run_to_end(&mut sim, |s| {
        for p in s.crowd() {
            let m = p.motion;
            assert!(
                m.pose.x_m.is_finite() && m.pose.y_m.is_finite() && m.pose.theta_rad.is_finite(),
                "{} is at {:?}",
                p.id,
                m.pose
            );
            assert!(m.velocity_mps.iter().all(|v| v.is_finite()));
            assert!(m.pose.x_m > 0.0 && m.pose.x_m < 12.0 && m.pose.y_m > 0.0 && m.pose.y_m < 8.0);
        }
    });
}

#[test]
fn a_flow_spawns_and_removes_walkers_and_people_bump_the_robot() {
    let mut w = World::load("worlds/corridor_crowd.toml").unwrap();
    w.spec.run.duration_s = 40.0;
    let mut sim = Sim::new(w);
    let mut peak = 0;
    run_to_end(&mut sim, |s| peak = peak.max(s.crowd().len()));
    assert!(peak > 5, "the flow never filled: {peak}");
    assert!(peak <= 30, "max_alive exceeded: {peak}");
    // The robot stands in the corridor; the counter-flow walks into it.
    assert!(sim.contacts().count("person") >= 1);
}

#[test]
fn a_walker_arriving_at_its_final_goal_stops_on_it() {
    // One person walks 8 m along y = 2 to (9, 2) and stays there; nobody else about.
    let people = r#"
[[people]]
id = "walker"
start = { x_m = 1.0, y_m = 2.0 }
motion = "crowd"
desired_speed_mps = 1.34
route = [ { walk_to = { to = [9.0, 2.0] } } ]
"#;
    let mut sim = Sim::new(world("arrive.toml", &room(people, 16.0, 1)));
    let dt = sim.world().spec.run.dt_s;
    let mut furthest = f64::NEG_INFINITY;
    run_to_end(&mut sim, |s| {
        furthest = furthest.max(s.people()[0].motion.pose.x_m)
    });
    let end = sim.people()[0].motion.pose;
    // Walking at full speed to within the goal tolerance (0.5 m) and then relaxing to rest
    // carried them v tau - 0.5 = 0.17 m past the point. Slowing to d / (4 tau) within
    // 4 tau v of it is critically damped: the model stops on the point without passing it,
    // and its time steps (semi-implicit Euler, whose update of this linear law has real
    // eigenvalues at any dt < tau) do not make it oscillate. What is left is bounded by one
    // step's travel at full speed, v dt (5.6 mm at 1/240 s).
    let bound = 1.34 * dt;
    assert!(
        furthest - 9.0 < bound,
        "overshot the goal by {} m (bound {bound} m)",
        furthest - 9.0
    );
    // And they got there: 11 s after entering the slowing radius the critically damped
    // approach has 18 m exp(-11 s / (2 tau)), under 1 mm, to go.
    let miss = (end.x_m - 9.0).hypot(end.y_m - 2.0);
    assert!(miss < 0.01, "stopped {miss} m from the goal, at {end:?}");
}

#[test]
fn five_thousand_walkers_keep_their_head_count_and_stay_out_of_walls_and_obstacles() {
    // The size `proxemic bench crowd` times: 5000 in a 40 m x 40 m room (3 per m^2) with
    // pillars, at the bench's dt, for 2 simulated seconds (200 steps) to keep it quick.
    let pillars = [
        ([10.0, 10.0], 1.0),
        ([30.0, 12.0], 0.6),
        ([20.0, 28.0], 1.5),
    ];
    let obstacles: Vec<String> = pillars
        .iter()
        .map(|(c, r)| format!("{{ center = [{}, {}], radius_m = {r} }}", c[0], c[1]))
        .collect();
    let text = format!(
        r#"
[run]
dt_s = 0.01
duration_s = 2.0
seed = 5

[arena]
walls = [
  {{ from = [0, 0], to = [40, 0] }}, {{ from = [40, 0], to = [40, 40] }},
  {{ from = [40, 40], to = [0, 40] }}, {{ from = [0, 40], to = [0, 0] }},
]
obstacles = [ {} ]

[[crowd.groups]]
id = "g"
count = 5000
region = {{ min = [0.3, 0.3], max = [39.7, 39.7] }}

[robot]
start = {{ x_m = 20.0, y_m = 20.0 }}
footprint = {{ disc = {{ radius_m = 0.3 }} }}

[controller]
kind = "open_loop"
open_loop = {{ v_mps = 0.0 }}
"#,
        obstacles.join(", ")
    );
    let mut sim = Sim::new(world("five_thousand.toml", &text));
    assert_eq!(sim.crowd().len(), 5000);
    // Rapier resolves contacts with a few millimetres of slop; 1 cm covers it.
    let slop = 0.01;
    let start: Vec<_> = sim.crowd().iter().map(|p| p.motion.pose).collect();
    run_to_end(&mut sim, |s| {
        assert_eq!(s.crowd().len(), 5000);
        for p in s.crowd() {
            let q = p.motion.pose;
            let r = p.radius_m - slop;
            assert!(
                q.x_m > r && q.x_m < 40.0 - r && q.y_m > r && q.y_m < 40.0 - r,
                "{} in a wall at {q:?}",
                p.id
            );
            for (c, radius) in &pillars {
                let gap = (q.x_m - c[0]).hypot(q.y_m - c[1]) - radius;
                assert!(gap > r, "{} inside the pillar at {c:?}: {q:?}", p.id);
            }
        }
    });
    let moved = sim
        .crowd()
        .iter()
        .zip(&start)
        .map(|(p, s0)| p.motion.pose.distance_to(s0))
        .fold(0.0, f64::max);
    assert!(moved > 0.5, "nobody walked anywhere");
}

#[test]
fn a_walker_passing_the_robot_changes_hands_without_a_jump() {
    // One walker in a 30 m corridor walks from its far end to a point 3.5 m from a standing
    // robot and back: it gets a Rapier body inside the hand-off distance (the lidar's 8 m,
    // the radii and 1 m) and gives it up beyond that plus 1 m, its path continuous throughout.
    let text = r#"
[run]
dt_s = 0.01
duration_s = 45.0
seed = 3

[arena]
walls = [
  { from = [0, 0], to = [30, 0] }, { from = [30, 0], to = [30, 4] },
  { from = [30, 4], to = [0, 4] }, { from = [0, 4], to = [0, 0] },
]

[[crowd.groups]]
id = "w"
count = 1
region = { min = [26.5, 1.5], max = [27.5, 2.5] }
goal_region = { min = [27.0, 1.8], max = [27.5, 2.2] }
via = [ [5.5, 2.0] ]

[robot]
start = { x_m = 2.0, y_m = 2.0 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;
    let mut sim = Sim::new(world("hand_off.toml", text));
    assert_eq!(sim.crowd_with_body(), 0, "it starts 25 m from the robot");
    // The callback sees every control tick.
    let dt = 1.0 / sim.world().spec.run.control_hz;
    let mut last = sim.crowd()[0].motion;
    let mut first_body_at = None;
    let mut farthest_with_body = 0.0f64;
    let (mut nearest, mut nearest_had_body) = (f64::INFINITY, false);
    let mut gave_it_up = false;
    run_to_end(&mut sim, |s| {
        let now = s.crowd()[0].motion;
        // From the robot's pose, as the hand-off measures it.
        let robot = s.robot_state().pose;
        let d = (now.pose.x_m - robot.x_m).hypot(now.pose.y_m - robot.y_m);
        let has_body = s.crowd_with_body() == 1;
        if d < nearest {
            (nearest, nearest_had_body) = (d, has_body);
        }
        if has_body {
            first_body_at.get_or_insert(d);
            farthest_with_body = farthest_with_body.max(d);
        } else if first_body_at.is_some() {
            gave_it_up = true;
        }
        // At most 1.3 times a preferred speed well under 2.5 m/s, and an acceleration of
        // at most 20 m/s^2 (the driving term's 2 v / tau and the walls' push 2 m away are
        // far below it): a body put in the wrong place or at rest would break either.
        let step_m = (now.pose.x_m - last.pose.x_m).hypot(now.pose.y_m - last.pose.y_m);
        assert!(
            step_m < 3.3 * dt,
            "a jump of {step_m} m at {} s",
            s.time_s()
        );
        let dv = (now.velocity_mps[0] - last.velocity_mps[0])
            .hypot(now.velocity_mps[1] - last.velocity_mps[1]);
        assert!(
            dv < 20.0 * dt,
            "a velocity jump of {dv} m/s at {} s",
            s.time_s()
        );
        last = now;
    });
    assert!(
        nearest < 5.0 && nearest_had_body,
        "nearest {nearest} m, body {nearest_had_body}"
    );
    assert!(gave_it_up, "it never gave its body up");
    // The robot's bounding radius and the walker's 0.25 m. A tick is two steps of at most
    // 3.3 cm: it changes hands within that of each distance.
    let robot_radius_m = sim.world().spec.robot.footprint.bounding_radius_m();
    let near = 8.0 + robot_radius_m + 0.25 + 1.0;
    let first = first_body_at.expect("it got a body");
    assert!(
        first < near && first > near - 3.3 * dt,
        "a body at {first} m, not {near} m"
    );
    let far = near + 1.0;
    assert!(
        farthest_with_body <= far && farthest_with_body > far - 3.3 * dt,
        "it kept its body out to {farthest_with_body} m, not {far} m"
    );
}

/// A walker's world with `[crowd] model = <model>`, for the model's parsing and checks.
fn with_model(model: &str) -> String {
    room(
        &format!("[crowd]\nmodel = {model}\n{}", plaza_group(5)),
        5.0,
        1,
    )
}

#[test]
fn a_model_table_without_kind_is_the_social_force_model_and_kind_picks_the_other() {
    use proxemic::world::CrowdModelKind;
    let old = World::from_source("old.toml", &with_model("{ desired_speed_mps = 1.2 }")).unwrap();
    assert_eq!(old.spec.crowd.model.kind, CrowdModelKind::SocialForce);
    assert_eq!(old.spec.crowd.model.desired_speed_mps, 1.2);
    let cfs = World::from_source(
        "cfs.toml",
        &with_model("{ kind = \"collision_free_speed\", time_gap_s = 0.8 }"),
    )
    .unwrap();
    assert_eq!(
        cfs.spec.crowd.model.kind,
        CrowdModelKind::CollisionFreeSpeed
    );
    assert_eq!(cfs.spec.crowd.model.time_gap_s, 0.8);
}

#[test]
fn a_bad_collision_free_speed_parameter_or_a_field_of_the_other_model_is_named() {
    let err = |model: &str| {
        World::from_source("m.toml", &with_model(model))
            .unwrap_err()
            .to_string()
    };
    let e = err("{ kind = \"collision_free_speed\", time_gap_s = 0.0 }");
    assert!(e.contains("crowd.model.time_gap_s"), "{e}");
    let e = err("{ kind = \"collision_free_speed\", neighbour_strength = -1.0 }");
    assert!(e.contains("crowd.model.neighbour_strength"), "{e}");
    // A social force parameter the chosen model would never read.
    let e = err("{ kind = \"collision_free_speed\", step_time_s = 1.0 }");
    assert!(
        e.contains("crowd.model.step_time_s") && e.contains("social_force"),
        "{e}"
    );
    // And the other way round.
    let e = err("{ geometry_range_m = 0.05 }");
    assert!(
        e.contains("crowd.model.geometry_range_m") && e.contains("collision_free_speed"),
        "{e}"
    );
    let e = err("{ kind = \"collision_free\" }");
    assert!(e.contains("unknown variant"), "{e}");
    // The social force model's wall law and fluctuation are its own, and checked.
    let e = err("{ kind = \"collision_free_speed\", wall_law = \"body_surface\" }");
    assert!(e.contains("crowd.model.wall_law"), "{e}");
    let e = err("{ kind = \"collision_free_speed\", noise_sd_mps = 0.1 }");
    assert!(e.contains("crowd.model.noise_sd_mps"), "{e}");
    let e = err("{ noise_sd_mps = -0.1 }");
    assert!(e.contains("crowd.model.noise_sd_mps"), "{e}");
    let e = err("{ wall_law = \"body_surface\", body_wall_range_m = 0.0 }");
    assert!(e.contains("crowd.model.body_wall_range_m"), "{e}");
}

#[test]
fn the_collision_free_speed_crowd_keeps_out_of_walls_obstacles_and_each_other() {
    // The dense room of `a_densely_packed_crowd_stays_finite`, with the first-order model:
    // its walkers stop before they touch (the headway), so overlaps stay within the
    // contact resolution's one step of travel at the fastest preferred speed
    // (1.5 x 1.34 m/s x 10 ms = 2 cm).
    let extra = r#"
[crowd]
model = { kind = "collision_free_speed" }

[[crowd.groups]]
id = "dense"
count = 150
region = { min = [0.3, 0.3], max = [11.7, 7.7] }
goal_region = { min = [4.5, 2.5], max = [7.5, 5.5] }
"#;
    let mut sim = Sim::new(world("cfs_dense.toml", &room(extra, 10.0, 9)));
    let step_travel_m = 1.5 * 1.34 * 0.01;
    let mut worst = 0.0f64;
    run_to_end(&mut sim, |s| {
        let c = s.crowd();
        for (i, p) in c.iter().enumerate() {
            let q = p.motion.pose;
            let r = p.radius_m - step_travel_m;
            assert!(
                q.x_m > r && q.x_m < 12.0 - r && q.y_m > r && q.y_m < 8.0 - r,
                "{} in a wall at {q:?}",
                p.id
            );
            assert!(
                (q.x_m - 6.0).hypot(q.y_m - 4.0) - 0.8 > r,
                "{} in the obstacle",
                p.id
            );
            for o in &c[i + 1..] {
                let overlap = p.radius_m + o.radius_m - q.distance_to(&o.motion.pose);
                worst = worst.max(overlap);
            }
        }
    });
    assert!(
        worst <= step_travel_m,
        "walkers overlap by {worst} m, more than a step's travel {step_travel_m} m"
    );
}

#[test]
fn the_collision_free_speed_model_walks_a_corridor_as_jupedsims_does() {
    // The same scenario (`Corridor::SHORT` at 1 and 2 /m^2) in JuPedSim's own
    // CollisionFreeSpeedModel, where jupedsim is installed (PROXEMIC_PYTHON names the
    // interpreter, python3 by default): the specific flows `J_s = rho v` agree within three
    // standard errors of their difference (two independent estimates of one mean, walkers as
    // the samples: the placements and preferred speeds are drawn by different generators).
    // The flow, not the speed: the two runs' area densities differ by a few per cent, and
    // the model's speed falls steeply with density (0.73 to 0.35 m/s from 1 to 2 /m^2) while
    // the flow is nearly flat there. Each flow's error is taken as `rho SE(v)`, leaving out
    // the density's own, which only makes the bound tighter.
    use proxemic::bench::crowd_validation::{Corridor, run_corridor};
    use proxemic::world::CrowdModelKind;
    let python = std::env::var("PROXEMIC_PYTHON").unwrap_or_else(|_| "python3".into());
    let has = std::process::Command::new(&python)
        .args(["-c", "import jupedsim"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has {
        eprintln!(
            "jupedsim is not installed for {python} (pip install jupedsim==1.4.2 and set \
             PROXEMIC_PYTHON): skipped"
        );
        return;
    }
    let c = Corridor::SHORT;
    let pair = |v: [f64; 2]| format!("{},{}", v[0], v[1]);
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("jupedsim.csv");
    let status = std::process::Command::new(&python)
        .arg("scripts/jupedsim_validation.py")
        .arg("--out")
        .arg(&out)
        .args(["--models", "cfsm", "--densities", "1,2", "--widths", ""])
        .args([
            "--fill",
            &pair(c.fill_m),
            "--measure-x",
            &pair(c.measure_x_m),
        ])
        .args(["--measure-t", &pair(c.measure_t_s)])
        .status()
        .unwrap();
    assert!(status.success());
    let mut rows = csv::Reader::from_path(&out).unwrap();
    let header = rows.headers().unwrap().clone();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for row in rows.records() {
        let row = row.unwrap();
        let f = |name: &str| row[col(name)].parse::<f64>().unwrap();
        let density = f("parameter");
        let ours = run_corridor(&c, CrowdModelKind::CollisionFreeSpeed, density, 1).unwrap();
        let (theirs, theirs_se) = (f("speed_mps"), f("speed_se_mps"));
        let (theirs_rho, theirs_flow) = (f("density_per_m2"), f("specific_flow_per_ms"));
        let bound = 3.0
            * ((ours.density_per_m2 * ours.speed_se_mps).powi(2)
                + (theirs_rho * theirs_se).powi(2))
            .sqrt();
        eprintln!(
            "at {density} /m^2: proxemic {:.3} +- {:.3} m/s at {:.2} /m^2 (J_s {:.3}), \
             JuPedSim {theirs:.3} +- {theirs_se:.3} m/s at {theirs_rho:.2} /m^2 (J_s \
             {theirs_flow:.3})",
            ours.speed_mps, ours.speed_se_mps, ours.density_per_m2, ours.specific_flow_per_ms,
        );
        assert!(
            (ours.specific_flow_per_ms - theirs_flow).abs() <= bound,
            "at {density} /m^2 proxemic's specific flow is {} /(m s) and JuPedSim's \
             {theirs_flow} /(m s): more than {bound} apart",
            ours.specific_flow_per_ms
        );
    }
}
