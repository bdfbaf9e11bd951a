//! The suite's matrix, templates and episodes.

use super::*;
use std::f64::consts::PI;

fn follow() -> Suite {
    Suite::find("follow-v1").unwrap()
}

/// follow-v1's SHA-256. A suite is versioned: when this test fails, the suite's files
/// changed, and the changed suite needs a new name (`follow-v2`), not a new digest here.
const FOLLOW_V1_SHA256: &str = "ffce4e36fe720876d17277840757e1cd6acdcd7ab957e7922151bb6a4f334fb0";

/// follow-v2's: over its `suite.toml` and `controllers.toml` and follow-v1's other files.
const FOLLOW_V2_SHA256: &str = "3667539ebe46f0eff92e642fcb71a46d40da55c4530890304323cb0c120e77bb";

#[test]
fn follow_v1_has_its_families_and_controllers() {
    let s = follow();
    assert_eq!(s.name, "follow-v1");
    assert_eq!(s.scenarios.len(), 20);
    let mut families: Vec<&str> = s.scenarios.iter().map(|x| x.family.as_str()).collect();
    families.dedup();
    assert_eq!(
        families,
        [
            "open",
            "corridor",
            "doorway",
            "intersection",
            "pillars",
            "corner",
            "stop_step_back",
            "formation"
        ]
    );
    assert_eq!(
        s.controllers,
        ["impedance", "impedance_plus", "pid", "potential_field"]
    );
    assert_eq!(s.sha256.len(), 64);
}

#[test]
fn follow_v1_is_the_version_it_says() {
    let s = follow();
    assert_eq!(
        s.sha256, FOLLOW_V1_SHA256,
        "the suite's files changed: give it a new name"
    );
    // The folder in the repository is the built-in suite.
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benchmarks/follow-v1");
    assert_eq!(Suite::load_dir(&dir).unwrap().sha256, s.sha256);
}

#[test]
fn follow_v2_is_follow_v1_with_the_line_of_sight_tracker() {
    let (v1, v2) = (follow(), Suite::find(DEFAULT_SUITE).unwrap());
    assert_eq!(v2.name, "follow-v2");
    assert_eq!(
        (v1.tracker.as_str(), v2.tracker.as_str()),
        ("oracle", "line_of_sight")
    );
    // follow-v1's scenarios, each keeping its place: behind, or beside (alpha_d = pi/2)
    // with an all-round tracker, as the beside scenarios start.
    assert_eq!(v2.scenarios.len(), v1.scenarios.len());
    for (a, b) in v1.scenarios.iter().zip(&v2.scenarios) {
        assert_eq!((&a.name, &a.family, &a.draw), (&b.name, &b.family, &b.draw));
        let beside = a.name.starts_with("beside");
        let alpha = if beside { PI / 2.0 } else { PI };
        assert_eq!(
            b.set["alpha_d_rad"],
            toml::Value::Float(alpha),
            "{}",
            b.name
        );
        let tracker = if beside {
            "line_of_sight_360"
        } else {
            "line_of_sight"
        };
        assert_eq!(b.tracker, tracker, "{}", b.name);
        let mut set = b.set.clone();
        set.remove("alpha_d_rad");
        assert_eq!(set, a.set);
    }
    assert_eq!(v2.controllers, v1.controllers);
    assert_eq!(
        v2.sha256, FOLLOW_V2_SHA256,
        "the suite's files (or follow-v1's) changed: give it a new name"
    );
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../benchmarks/follow-v2");
    assert_eq!(Suite::load_dir(&dir).unwrap().sha256, v2.sha256);
    // Its worlds see the target through the line-of-sight tracker; follow-v1's through none.
    let (a, b) = (
        v1.world_text(0, 1, "pid").unwrap(),
        v2.world_text(0, 1, "pid").unwrap(),
    );
    assert!(!a.contains("[sensing.tracker]"));
    assert!(b.contains("[sensing.tracker]") && b.contains("line_of_sight = true"));
    // Beside, the followers with a bearing setpoint keep it; pid faces its person behind.
    let beside = v2.scenario_index("beside-1.5").unwrap();
    let w = v2.world(beside, 1, "impedance", false).unwrap();
    assert_eq!(w.spec.controller.alpha_d_rad(), PI / 2.0);
    assert_eq!(w.spec.sensing.tracker.fov_rad, 2.0 * PI);
    let w = v2.world(beside, 1, "pid", false).unwrap();
    assert_eq!(w.spec.controller.alpha_d_rad(), PI);
    let behind = v2.scenario_index("behind-1.5").unwrap();
    let w = v2.world(behind, 1, "potential_field", false).unwrap();
    assert_eq!(w.spec.controller.alpha_d_rad(), PI);
    assert!(w.spec.sensing.tracker.fov_rad < PI);
}

#[test]
fn scenario_set_gives_named_scenarios_values_and_a_tracker() {
    let own = |text: &str| BTreeMap::from([("suite.toml".to_string(), text.to_string())]);
    let head = "name = \"mine-v1\"\nextends = \"follow-v1\"\ntracker = \"line_of_sight\"\n";
    let s = Suite::from_files(own(&format!(
        "{head}[scenario_set.open-10]\ntracker = \"line_of_sight_360\"\n"
    )))
    .unwrap();
    let open = s.scenario_index("open-10").unwrap();
    assert_eq!(s.scenarios[open].tracker, "line_of_sight_360");
    assert!(!s.scenarios[open].set.contains_key("tracker"));
    assert_eq!(s.scenarios[open + 1].tracker, "line_of_sight");
    // A scenario the suite does not have, or a tracker it does not know, is an error at its
    // place that lists what there is.
    let e = Suite::from_files(own(&format!("{head}[scenario_set.open-11]\nx = 1\n")))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("suite.toml:4:") && e.contains("\"open-11\"") && e.contains("open-10"),
        "{e}"
    );
    let e = Suite::from_files(own(&format!(
        "{head}[scenario_set.open-10]\ntracker = \"sonar\"\n"
    )))
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("suite.toml:4:") && e.contains("sonar") && e.contains("line_of_sight_360"),
        "{e}"
    );
}

#[test]
fn an_extending_suite_inherits_and_its_digest_covers_the_base() {
    let own = |text: &str| BTreeMap::from([("suite.toml".to_string(), text.to_string())]);
    let a = Suite::from_files(own(
        "name = \"mine-v1\"\nextends = \"follow-v1\"\ntracker = \"line_of_sight\"\n",
    ))
    .unwrap();
    assert_eq!(a.scenarios.len(), follow().scenarios.len());
    assert!(a.file("corridor.toml").is_some() && a.file("follow-v1/suite.toml").is_some());
    // Its own scenarios, set and duration replace the base's; its digest differs from a
    // suite that only names itself differently.
    let b = Suite::from_files(own(concat!(
        "name = \"mine-v2\"\nextends = \"follow-v1\"\nduration_s = 5.0\n",
        "[set]\nrho_d_m = 1.5\n",
        "[[scenario]]\nname = \"only\"\nfamily = \"open\"\ntemplate = \"open_empty.toml\"\n",
        "draw = { turn_y_m = [6.0, 14.0], end_y_m = [4.0, 16.0] }\n",
    )))
    .unwrap();
    assert_eq!(b.scenarios.len(), 1);
    assert_eq!(b.scenarios[0].duration_s, 5.0);
    assert_eq!(b.scenarios[0].set["rho_d_m"], toml::Value::Float(1.5));
    assert_eq!(b.tracker, "oracle");
    assert_ne!(a.sha256, b.sha256);
    // A base that is no built-in suite is an error at its place.
    let e = Suite::from_files(own("name = \"x\"\nextends = \"follow-v9\"\n"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("suite.toml:2:11:") && e.contains("follow-v1, follow-v2"),
        "{e}"
    );
    // Without a base, a matrix must give its tracker, duration and scenarios.
    let e = Suite::from_files(own("name = \"x\"\n"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("gives no duration_s"), "{e}");
}

#[test]
fn every_episode_world_is_valid() {
    let s = follow();
    for (i, _) in s.scenarios.iter().enumerate() {
        for c in &s.controllers {
            for seed in [1, 2] {
                if let Err(e) = s.world(i, seed, c, false) {
                    panic!("{} seed {seed} {c}: {e}", s.scenarios[i].name);
                }
            }
        }
    }
}

#[test]
fn episodes_are_drawn_from_their_seed() {
    let s = follow();
    let a = s.world_text(1, 1, "pid").unwrap();
    assert_eq!(a, s.world_text(1, 1, "pid").unwrap());
    assert_ne!(a, s.world_text(1, 2, "pid").unwrap());
    // Every controller meets the same episode: only the controller section differs.
    let b = s.world_text(1, 1, "impedance").unwrap();
    let strip = |t: &str| t.split("[controller").next().unwrap().to_string();
    assert_eq!(strip(&a), strip(&b));
    assert_ne!(s.run_seed(1, 1), s.run_seed(2, 1));
    // A program's own controller meets it too, as `kind = "external"` at the scenario's rho_d.
    let e = s.world_text_external(1, 1).unwrap();
    assert_eq!(strip(&a), strip(&e));
    assert!(
        e.contains("kind = \"external\"") && e.contains("desired_distance_m = 1.0"),
        "{e}"
    );
    let w = s
        .world(s.scenario_index("behind-2.5").unwrap(), 1, "mine", true)
        .unwrap();
    assert_eq!(w.spec.controller.rho_d_m(), 2.5);
}

fn with_file(name: &str, text: &str) -> BTreeMap<String, String> {
    let mut files: BTreeMap<String, String> = BUILTIN[0]
        .1
        .iter()
        .map(|(f, t)| (f.to_string(), t.to_string()))
        .collect();
    files.insert(name.to_string(), text.to_string());
    files
}

#[test]
fn a_typo_in_the_matrix_gets_its_line_and_column() {
    let text = BUILTIN[0].1[0]
        .1
        .replacen("family = \"corridor\"", "familly = \"corridor\"", 1);
    let err = Suite::from_files(with_file("suite.toml", &text))
        .unwrap_err()
        .to_string();
    let line = text.lines().position(|l| l.starts_with("familly")).unwrap() + 1;
    assert!(
        err.starts_with(&format!("suite.toml:{line}:1: unknown field `familly`")),
        "{err}"
    );
    let text =
        BUILTIN[0].1[0]
            .1
            .replacen("template = \"corner.toml\"", "template = \"cornr.toml\"", 1);
    let err = Suite::from_files(with_file("suite.toml", &text))
        .unwrap_err()
        .to_string();
    let line = text.lines().position(|l| l.contains("cornr")).unwrap() + 1;
    assert!(
        err.starts_with(&format!("suite.toml:{line}:12: no template \"cornr.toml\"")),
        "{err}"
    );
}

#[test]
fn an_unknown_placeholder_gets_its_line_and_column() {
    let text = BUILTIN[0].1[2]
        .1
        .replacen("${target_speed_mps}", "${target_sped_mps}", 1);
    let err = Suite::from_files(with_file("corner.toml", &text))
        .unwrap_err()
        .to_string();
    let line = text.lines().position(|l| l.contains("sped")).unwrap() + 1;
    assert!(
        err.starts_with(&format!(
            "corner.toml:{line}:21: unknown placeholder ${{target_sped_mps}}"
        )),
        "{err}"
    );
}

#[test]
fn unknown_suites_and_controllers_list_the_valid_ones() {
    let err = Suite::find("follow-v0").unwrap_err().to_string();
    assert!(err.contains("follow-v1"), "{err}");
    let err = follow().world_text(0, 1, "dwa").unwrap_err().to_string();
    assert_eq!(
        err,
        "unknown controller \"dwa\": this suite runs impedance, impedance_plus, pid, potential_field"
    );
}

#[test]
fn jobs_number_scenario_seed_controller() {
    let plan = run::Plan {
        controllers: vec!["a".into(), "b".into()],
        seeds: 3,
    };
    assert_eq!(plan.job(0), (0, 1, "a"));
    assert_eq!(plan.job(1), (0, 1, "b"));
    assert_eq!(plan.job(2), (0, 2, "a"));
    assert_eq!(plan.job(7), (1, 1, "b"));
    for j in 0..12 {
        let (s, seed, c) = plan.job(j);
        assert_eq!(plan.job_of(s, seed, c), Some(j));
    }
}
