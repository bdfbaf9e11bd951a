use super::*;
use crate::proxemics;
use crate::runner::Runner;
use crate::world::World;
use proxemic_frame::Disc;
use proxemic_frame::{Camera, View};

const WORLD: &str = r#"
[arena]
walls = [{ from = [0, 0], to = [10, 0] }, { from = [10, 0], to = [10, 5] }]
obstacles = [{ center = [5, 2], radius_m = 0.3 }]

[[people]]
id = "t"
role = "target"
start = { x_m = 3.0, y_m = 2.0 }
route = [{ walk_to = { to = [8.0, 2.0], speed_mps = 1.0 } }]

[robot]
start = { x_m = 1.0, y_m = 2.0 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.5 }
"#;

fn sim() -> Sim {
    Sim::new(World::from_source("test.toml", WORLD).unwrap())
}

#[test]
fn fit_camera_frames_the_walls_with_the_margin() {
    let frame = build_frame(&sim(), &Layers::default(), None);
    assert_eq!(frame.bounds_in_world_m, [0.0, 0.0, 10.0, 5.0]);
    let view = View::new(&Camera::Fit { margin_m: 1.0 }, &frame, [240, 100]);
    // 12 m across 240 px (20 px/m) vs 7 m down 100 px (14.3 px/m): height limits.
    assert!((view.px_per_m - 100.0 / 7.0).abs() < 1e-9);
    let p = view.px_from_world([5.0, 2.5]);
    assert!((p[0] - 120.0).abs() < 1e-9 && (p[1] - 50.0).abs() < 1e-9);
    // y up in the world is y down in the image.
    assert!(view.px_from_world([5.0, 3.5])[1] < 50.0);
}

#[test]
fn follow_camera_puts_the_robot_at_the_image_centre() {
    let frame = build_frame(&sim(), &Layers::default(), None);
    let view = View::new(&Camera::Follow { px_per_m: 80.0 }, &frame, [320, 180]);
    assert_eq!(view.px_from_world([1.0, 2.0]), [160.0, 90.0]);
    assert_eq!(view.px_from_world([2.0, 2.0]), [240.0, 90.0]);
}

#[test]
fn every_robot_is_drawn_in_its_own_colour_and_a_ghost_translucent() {
    let text = format!(
        "{WORLD}
[[robots]]
id = \"second\"
start = {{ x_m = 1.0, y_m = 4.0 }}
ghost = true
[robots.controller]
kind = \"open_loop\"
open_loop = {{ v_mps = 0.5 }}
"
    );
    let mut s = Sim::new(World::from_source("two.toml", &text).unwrap());
    let mut traces = Traces::default();
    let mut runner = Runner::new(&mut s);
    for _ in 0..240 {
        runner.step(&mut [&mut traces]).unwrap();
    }
    let frame = build_frame(&s, &Layers::default(), Some(&traces));
    let robot_disc = |i: usize| {
        let at = s.robot_state_of(i).pose.position();
        frame
            .discs
            .iter()
            .find(|d| d.center_in_world_m == at && d.radius_m == 0.3)
            .copied()
    };
    let (first, second) = (robot_disc(0).unwrap(), robot_disc(1).unwrap());
    assert_eq!(first.fill, palette::robot(0));
    assert_eq!(second.fill, palette::robot(1).with_alpha(0.5));
    assert_ne!(palette::robot(0), palette::robot(1));
    // Each robot leaves a trace in its colour.
    assert_eq!(traces.other_robots.len(), 1);
    let drew = |c: Rgba| frame.polylines.iter().any(|l| l.color.with_alpha(1.0) == c);
    assert!(drew(palette::robot(0)) && drew(palette::robot(1)));
}

#[test]
fn zones_and_safe_ranges_are_each_robots_own() {
    let text = WORLD.replace(
        "[controller]\nkind = \"open_loop\"\nopen_loop = { v_mps = 0.5 }",
        "[controller]\nkind = \"impedance\"\nimpedance = { rho_d_m = 1.4, safe_distance_m = 0.8 }",
    ) + "
[[robots]]
id = \"second\"
start = { x_m = 1.0, y_m = 4.0 }
ghost = true
[robots.controller]
kind = \"pid\"
pid = { desired_distance_m = 0.9 }
";
    let s = Sim::new(World::from_source("own.toml", &text).unwrap());
    let frame = build_frame(&s, &Layers::default(), None);
    let target = s.people()[0].motion.pose.position();
    let rings_round = |at: [f64; 2]| -> Vec<f64> {
        frame
            .discs
            .iter()
            .filter(|d| d.center_in_world_m == at)
            .map(|d| d.radius_m)
            .collect()
    };
    let round_target = rings_round(target);
    for r in [1.4, 0.9, proxemics::INTIMATE_M] {
        assert!(round_target.contains(&r), "no {r} m ring: {round_target:?}");
    }
    assert!(!round_target.contains(&proxemics::DEFAULT_RHO_D_M));
    // Only the impedance robot keeps a safe range: one dashed ring at 0.3 + 0.8 m.
    let dashed: Vec<f64> = frame
        .discs
        .iter()
        .filter(|d| d.center_in_world_m == [5.0, 2.0] && d.dashes > 0)
        .map(|d| d.radius_m)
        .collect();
    assert_eq!(dashed.len(), 1);
    assert!((dashed[0] - 1.1).abs() < 1e-12, "{dashed:?}");
}

#[test]
fn crowd_members_are_drawn_as_bystanders() {
    let text = format!(
        "{WORLD}
[[crowd.groups]]
id = \"g\"
count = 5
region = {{ min = [6.0, 1.0], max = [9.0, 4.0] }}
"
    );
    let s = Sim::new(World::from_source("crowd.toml", &text).unwrap());
    assert_eq!(s.crowd().len(), 5);
    let frame = build_frame(&s, &Layers::default(), None);
    for member in s.crowd() {
        let at = member.motion.pose.position();
        let disc = frame
            .discs
            .iter()
            .find(|d| d.center_in_world_m == at && d.radius_m == member.radius_m)
            .unwrap_or_else(|| panic!("{} is not drawn", member.id));
        assert_eq!(disc.fill, palette::REDDISH_PURPLE);
    }
}

#[test]
fn layers_switch_their_shapes_off() {
    let s = sim();
    let all = build_frame(&s, &Layers::default(), None);
    // Social, personal, threshold, intimate, obstacle, person, robot (open_loop keeps no
    // safe range round obstacles, so none is drawn).
    assert_eq!(all.discs.len(), 7);
    let none = Layers {
        walls: false,
        obstacles: false,
        obstacle_safe_range: false,
        people: false,
        target_zones: false,
        proxemic_rings: false,
        robot: false,
        forces: false,
        force_n_per_m: 50.0,
        traces: false,
        trace_segment_m: 0.1,
        time_stamp: false,
        scale_bar: false,
        labels: false,
        legend: false,
        perception: false,
        o_spaces: false,
    };
    let empty = build_frame(&s, &none, None);
    assert!(empty.discs.is_empty() && empty.lines.is_empty());
    assert!(empty.labels.is_empty() && empty.legend.is_empty());
    assert_eq!(empty.time_s, None);
}

#[test]
fn traces_fade_and_forget_old_samples() {
    let mut s = sim();
    let mut traces = Traces::new(1.0);
    Runner::new(&mut s)
        .run_until(2.0, &mut [&mut traces])
        .unwrap();
    let (oldest, newest) = (traces.people[0][0].0, traces.people[0].back().unwrap().0);
    assert!(newest - oldest <= 1.0 + 1e-9 && newest - oldest > 0.9);
    let layers = Layers {
        people: false,
        robot: false,
        walls: false,
        ..Layers::default()
    };
    let frame = build_frame(&s, &layers, Some(&traces));
    // One polyline per body: the robot's, then the person's.
    assert_eq!(frame.polylines.len(), 2);
    let points: usize = frame
        .polylines
        .iter()
        .map(|p| p.points_in_world_m.len())
        .sum();
    // The robot (0.5 m/s) and the person (1 m/s) walk 0.5 m and 1 m in the last second:
    // about 5 and 10 segments of at least 0.1 m, one point more than segments each.
    assert!((15..=19).contains(&points), "{points} points");
    for (p, trace) in frame
        .polylines
        .iter()
        .zip([&traces.robot, &traces.people[0]])
    {
        assert_eq!(p.alphas.len(), p.points_in_world_m.len());
        // Only the segment that joins the trace's newest sample may be shorter.
        let short = p
            .points_in_world_m
            .windows(2)
            .filter(|w| (w[0][0] - w[1][0]).hypot(w[0][1] - w[1][1]) < 0.1 - 1e-9)
            .count();
        assert!(short <= 1, "{short} short segments");
        // Oldest first, so the alpha rises along it, to 0.8 at the newest sample.
        assert!(p.alphas.windows(2).all(|w| w[0] <= w[1]), "{:?}", p.alphas);
        assert!(p.alphas[0] < p.alphas[p.alphas.len() - 1]);
        // The newest sample is always kept, so each trace ends where its owner last was.
        assert_eq!(p.points_in_world_m.last(), Some(&trace.back().unwrap().1));
    }
}

#[test]
fn a_crowd_of_named_people_labels_only_its_target() {
    // One person more than are labelled one by one: only the target keeps its label; at the
    // limit every person has one.
    let people = |n: usize| {
        let mut text = String::new();
        for i in 0..n {
            let role = if i == 0 { "target" } else { "bystander" };
            text += &format!(
                "[[people]]\nid = \"p{i}\"\nrole = \"{role}\"\nstart = {{ x_m = {}, y_m = 3.0 }}\n",
                i as f64
            );
        }
        text + "[robot]\nstart = { x_m = 0.0, y_m = 0.0 }\n[controller]\nkind = \"open_loop\"\nopen_loop = { v_mps = 0.0, w_radps = 0.0 }\n"
    };
    let ids = |n: usize| -> Vec<String> {
        let s = Sim::new(World::from_source("crowd.toml", &people(n)).unwrap());
        let frame = build_frame(&s, &Layers::default(), None);
        let named: Vec<String> = s.people().iter().map(|p| p.id.clone()).collect();
        frame
            .labels
            .iter()
            .map(|l| l.text.clone())
            .filter(|t| named.contains(t))
            .collect()
    };
    assert_eq!(ids(LABELLED_PEOPLE_MAX).len(), LABELLED_PEOPLE_MAX);
    assert_eq!(ids(LABELLED_PEOPLE_MAX + 1), ["p0"]);
}

#[test]
fn force_arrows_scale_with_newtons_per_metre() {
    let tip = force_arrow_tip([1.0, 2.0], [30.0, -40.0], 50.0);
    assert!((tip[0] - 1.6).abs() < 1e-12 && (tip[1] - 1.2).abs() < 1e-12);
}

#[test]
fn arrows_have_a_shaft_and_two_barbs_of_the_head_length() {
    let mut f = Frame::default();
    f.arrow([0.0, 0.0], [2.0, 0.0], 2.0, 0.2, palette::BLACK);
    assert_eq!(f.lines.len(), 3);
    for barb in &f.lines[1..] {
        let [x, y] = barb.to_in_world_m;
        assert!(((x - 2.0).hypot(y) - 0.2).abs() < 1e-9);
        assert!(x < 2.0);
    }
}

#[test]
fn the_x_d_marker_sits_where_the_followers_error_says() {
    // The paper's follower behind a walking target; X_d is rho_d behind the person as the
    // controller sees them (the tracker's view at the tick), by (5) with alpha_d = pi.
    let world = World::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../worlds/straight_follow.toml"
    ))
    .unwrap();
    let rho_d = world.spec.controller.rho_d_m();
    let mut sim = Sim::new(world);
    let mut checked = 0;
    let mut worst_m: f64 = 0.0;
    Runner::new(&mut sim)
        .run_until(
            6.0,
            &mut [&mut crate::runner::OnTick(|s: &Sim| {
                let (Some(marker), Some(target)) =
                    (desired_position_in_world_m(s, 0), s.observe_for(0).target)
                else {
                    return;
                };
                let p = target.pose;
                let expected = [
                    p.x_m - rho_d * p.theta_rad.cos(),
                    p.y_m - rho_d * p.theta_rad.sin(),
                ];
                worst_m = worst_m.max((marker[0] - expected[0]).hypot(marker[1] - expected[1]));
                checked += 1;
            })],
        )
        .unwrap();
    assert!(checked > 100, "only {checked} ticks with an X_d");
    // Rounding only: the marker once sat d = 4 cm ahead of X_d.
    assert!(worst_m < 1e-9, "the marker is {worst_m} m off X_d");
}

#[test]
fn the_compare_frame_draws_every_robot_at_its_last_pose_in_its_colour_and_not_the_worlds() {
    let sim = sim();
    let traces = Traces::new(f64::INFINITY);
    let orange = Rgba::rgb8(0xd5, 0x5e, 0x00);
    let green = Rgba::rgb8(0x00, 0x9e, 0x73);
    let path = |y: f64, end_x: f64| -> Vec<crate::math::Pose2> {
        let mut p: Vec<_> = (0..=20)
            .map(|k| crate::math::Pose2::new(end_x * k as f64 / 20.0, y, 0.0))
            .collect();
        // A diverged run's last row: the robot stays at its last finite pose.
        p.push(crate::math::Pose2::new(f64::NAN, y, 0.0));
        p
    };
    let frame = compare_frame(
        &sim,
        &traces,
        &[
            (orange, "impedance".to_string(), path(1.0, 6.0)),
            (green, "pure_pursuit".to_string(), path(3.0, 4.0)),
        ],
    );
    // The legend names each colour's controller, first.
    let legend: Vec<(Rgba, &str)> = frame.legend[..2]
        .iter()
        .map(|e| (e.color, e.text.as_str()))
        .collect();
    assert_eq!(legend, [(orange, "impedance"), (green, "pure_pursuit")]);
    for (color, at) in [(orange, [6.0, 1.0]), (green, [4.0, 3.0])] {
        let robots: Vec<&Disc> = frame.discs.iter().filter(|d| d.fill == color).collect();
        assert_eq!(robots.len(), 1, "one robot in {color:?}");
        assert_eq!(robots[0].center_in_world_m, at);
        assert!(frame.lines.iter().any(|l| l.color == color), "its path");
    }
    // The world's own robot (open loop, at x = 1 m) is not one of the compared.
    assert!(!frame.discs.iter().any(|d| d.fill == palette::robot(0)));
}

#[test]
fn labels_and_the_legend_name_only_what_the_frame_shows() {
    let s = sim();
    let frame = build_frame(&s, &Layers::default(), None);
    let texts: Vec<&str> = frame.labels.iter().map(|l| l.text.as_str()).collect();
    let robot = s.robot_id(0).to_string();
    // Open loop keeps no threshold of its own: the default rho_d; no force, no d_s.
    assert_eq!(
        texts,
        [
            robot.as_str(),
            "t",
            "threshold rho_d = 1.00 m",
            "intimate 0.45 m",
            "personal 1.20 m",
            "social 3.60 m"
        ]
    );
    // A ring's label may sit anywhere on its ring; a body's beside the body.
    let target = s.people()[0].motion.pose.position();
    for (l, r) in frame.labels[2..4].iter().zip([1.0, 0.45]) {
        for a in &l.anchors_in_world_m {
            let d = (a[0] - target[0]).hypot(a[1] - target[1]);
            assert!((d - r).abs() < 1e-9, "{} at {d} m", l.text);
        }
    }
    // A body's label: on its rim or beyond (its disc is kept clear, so never over it).
    let r = s.people()[0].radius_m;
    for a in &frame.labels[1].anchors_in_world_m {
        let d = (a[0] - target[0]).hypot(a[1] - target[1]);
        assert!(d >= r - 1e-9, "{d} m");
    }
    // The robot, the person and the obstacle are kept clear.
    assert_eq!(frame.keep_clear.len(), 3);
    let legend: Vec<&str> = frame.legend.iter().map(|e| e.text.as_str()).collect();
    let robot_row = format!("{} ({})", robot, s.controller_name(0));
    assert_eq!(
        legend,
        [
            robot_row.as_str(),
            "target",
            "intimate zone",
            "threshold rho_d",
            "personal, social",
            "obstacle"
        ]
    );
    // Zones off: their labels and rows go with them.
    let no_zones = Layers {
        target_zones: false,
        proxemic_rings: false,
        ..Layers::default()
    };
    let frame = build_frame(&s, &no_zones, None);
    assert!(frame.labels.iter().all(|l| !l.text.contains(" m")));
    assert!(frame.legend.iter().all(|e| !e.text.contains("zone")
        && !e.text.contains("rho_d")
        && !e.text.contains("social")));
    // Labels off: none, whatever else is shown.
    let quiet = Layers {
        labels: false,
        legend: false,
        ..Layers::default()
    };
    let frame = build_frame(&s, &quiet, None);
    assert!(frame.labels.is_empty() && frame.legend.is_empty());
}

#[test]
fn the_perception_layer_draws_the_line_of_sight_the_prediction_and_lost_only_with_sight() {
    // Without a line-of-sight tracker the layer adds nothing (shipped images stay as they were).
    let s = sim();
    let off = Layers {
        perception: false,
        ..Layers::default()
    };
    assert_eq!(
        build_frame(&s, &Layers::default(), None),
        build_frame(&s, &off, None)
    );

    // A pillar between a standing robot and the target: hidden, then lost with a prediction.
    let text = r#"
[arena]
obstacles = [{ center = [3, 0], radius_m = 0.5 }]

[[people]]
id = "t"
role = "target"
start = { x_m = 6.0, y_m = -1.5, theta_rad = 1.5708 }
route = [{ walk_to = { to = [6.0, 3.0], speed_mps = 1.0 } }]

[sensing.tracker]
line_of_sight = true

[robot]
start = { x_m = 0.0, y_m = 0.0 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.0 }
"#;
    let mut s = Sim::new(World::from_source("sight.toml", text).unwrap());
    let seen = build_frame(&s, &Layers::default(), None);
    // The line of sight's pieces: one solid line while in sight, dashes while hidden.
    let sight_lines = |f: &Frame| -> Vec<proxemic_frame::Line> {
        f.lines
            .iter()
            .filter(|l| l.color == palette::SIGHT)
            .copied()
            .collect()
    };
    let legend = |f: &Frame| -> Vec<(Rgba, String)> {
        f.legend.iter().map(|e| (e.color, e.text.clone())).collect()
    };
    let solid = sight_lines(&seen);
    assert_eq!(solid.len(), 1);
    assert_eq!(solid[0].from_in_world_m, [0.0, 0.0]);
    assert_eq!(solid[0].to_in_world_m, [6.0, -1.5]);
    assert!(
        legend(&seen)
            .iter()
            .any(|(c, t)| *c == palette::SIGHT && t.starts_with("line of sight"))
    );
    assert!(!legend(&seen).iter().any(|(c, _)| *c == palette::PREDICTION));
    assert!(!seen.labels.iter().any(|l| l.text.starts_with("lost")));
    let mut runner = Runner::new(&mut s);
    // At 1.5 s the target stands behind the pillar (y = 0).
    for _ in 0..360 {
        runner.step(&mut []).unwrap();
    }
    let s = runner.sim();
    let lost = build_frame(s, &Layers::default(), None);
    // Dashed: pieces along the line from the robot to the target, with gaps between them.
    let dashes = sight_lines(&lost);
    assert!(dashes.len() > 1, "{dashes:?}");
    assert_eq!(dashes[0].from_in_world_m, [0.0, 0.0]);
    for w in dashes.windows(2) {
        assert!(w[0].to_in_world_m != w[1].from_in_world_m);
    }
    // The legend names the last-seen ring and the prediction, in the colours drawn.
    for colour in [palette::LAST_SEEN, palette::PREDICTION] {
        assert!(
            legend(&lost).iter().any(|(c, _)| *c == colour),
            "{colour:?}"
        );
        assert!(
            lost.discs
                .iter()
                .any(|d| d.stroke == colour && d.dashes > 0)
        );
    }
    assert!(
        lost.labels.iter().any(|l| l.text.starts_with("lost")),
        "{:?}",
        lost.labels
    );
    let quiet = build_frame(s, &off, None);
    assert!(!quiet.labels.iter().any(|l| l.text.starts_with("lost")));
    assert!(!legend(&quiet).iter().any(|(c, _)| *c == palette::SIGHT));
}

#[test]
fn a_formations_o_space_is_a_sand_disc_under_its_members_with_its_legend_row() {
    // A pair 2 m apart (centres) face to face across (5, 4): their bodies (0.25 m) leave
    // an o-space of 1 - 0.25 = 0.75 m round the midpoint.
    let text = format!(
        "{WORLD}
[[people]]
id = \"ana\"
start = {{ x_m = 5.0, y_m = 3.0, theta_rad = 1.5707963267948966 }}

[[people]]
id = \"ben\"
start = {{ x_m = 5.0, y_m = 5.0, theta_rad = -1.5707963267948966 }}

[[formations]]
id = \"pair\"
members = [\"ana\", \"ben\"]
"
    );
    let s = Sim::new(World::from_source("pair.toml", &text).unwrap());
    let frame = build_frame(&s, &Layers::default(), None);
    let o_space: Vec<&Disc> = frame
        .discs
        .iter()
        .filter(|d| d.stroke == palette::SAND)
        .collect();
    assert_eq!(o_space.len(), 1);
    assert_eq!(o_space[0].center_in_world_m, [5.0, 4.0]);
    assert!((o_space[0].radius_m - 0.75).abs() < 1e-12);
    // Faint, so the people and the robot drawn over it stay readable, and drawn before them.
    assert!(o_space[0].fill.0[3] <= 0.25);
    let at = |pred: &dyn Fn(&Disc) -> bool| frame.discs.iter().position(pred).unwrap();
    assert!(at(&|d| d.stroke == palette::SAND) < at(&|d| d.fill == palette::REDDISH_PURPLE));
    assert!(
        frame
            .legend
            .iter()
            .any(|e| e.color == palette::SAND && e.text.contains("o-space"))
    );
    assert!(frame.labels.iter().any(|l| l.text == "o-space pair 0.75 m"));
    // The layer off: no disc, no row, no label; and a world without formations has none.
    let off = build_frame(
        &s,
        &Layers {
            o_spaces: false,
            ..Layers::default()
        },
        None,
    );
    assert!(!off.discs.iter().any(|d| d.stroke == palette::SAND));
    assert!(!off.legend.iter().any(|e| e.color == palette::SAND));
    assert!(!off.labels.iter().any(|l| l.text.contains("o-space")));
    let plain = build_frame(&sim(), &Layers::default(), None);
    assert!(!plain.discs.iter().any(|d| d.stroke == palette::SAND));
}
