//! The shipped lessons: each validates, runs headless, and every question's measured answer is
//! the one its text states (a change to the follower that flips an answer fails here); every
//! number in their prose is a placeholder filled from the runs, a number derived by hand
//! (`{=..}`) or an input of the world, so that a changed follower changes the text or fails
//! here; broken `[lesson]` tables are reported at their place; `proxemic lesson` writes the
//! animation, the key frames, a handout that names them, and a worksheet that gives away no
//! answer beside a key that holds every one.

use proxemic::lesson::prose::{self, Piece};
use proxemic::lesson::{Lesson, Measured};
use proxemic::world::world_files;
use rayon::prelude::*;
use std::process::Command;

/// The lessons, in order, as the issues list them.
const LESSONS: [&str; 11] = [
    "01_halls_zones",
    "02_impedance_spring",
    "03_social_repulsion",
    "04_heading_compensator",
    "05_obstacle_avoidance",
    "06_control_rate",
    "07_crowd_following",
    "08_losing_the_person",
    "09_body_gap",
    "10_bystanders_zones",
    "11_f_formations",
];

#[test]
fn every_lesson_answers_its_questions_as_its_text_says() {
    let files = world_files("lessons").unwrap();
    let stems: Vec<String> = files
        .iter()
        .map(|f| f.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(stems, LESSONS, "lessons/ holds the lessons in order");
    let results: Vec<(String, Vec<String>)> = files
        .par_iter()
        .map(|file| {
            let lesson = Lesson::load(file).unwrap_or_else(|e| panic!("{e}"));
            let s = lesson.spec();
            assert!(!s.paper.trim().is_empty() && !s.sandbox.trim().is_empty());
            assert!(!s.captions.is_empty() && !s.pauses.is_empty() && !s.questions.is_empty());
            // Every pause is answered and every change names the metric that answers it.
            for (i, p) in s.pauses.iter().enumerate() {
                assert!(
                    !p.answer.trim().is_empty(),
                    "{}: pause {i} has no answer",
                    file.display()
                );
            }
            for (i, t) in s.try_this.iter().enumerate() {
                assert!(
                    t.metric.is_some(),
                    "{}: try_this {i} names no metric",
                    file.display()
                );
            }
            let measured = lesson.measure().unwrap_or_else(|e| panic!("{e}"));
            // Every placeholder fills from the runs, and the filled text has none left.
            let filled = lesson.filled(&measured).unwrap_or_else(|e| panic!("{e}"));
            let fs = filled.spec();
            for text in std::iter::once(&fs.sandbox).chain(fs.captions.iter().map(|c| &c.text)) {
                assert!(!text.contains('{'), "{}: {text}", file.display());
            }
            assert!(filled.try_answers(&measured).iter().all(Option::is_some));
            let answers = lesson
                .answers(None, &measured.question_runs())
                .unwrap_or_else(|e| panic!("{e}"));
            for a in &answers {
                let q = &s.questions[a.question];
                println!(
                    "{}: {}: {} = {}",
                    file.display(),
                    q.text,
                    q.metric,
                    a.measured
                );
            }
            let wrong = answers
                .iter()
                .filter(|a| !a.agrees)
                .map(|a| {
                    format!(
                        "question {} ({:?}): measured {} -> {}, the lesson states {}",
                        a.question + 1,
                        s.questions[a.question].text,
                        a.measured,
                        a.measured_answer,
                        a.stated_answer
                    )
                })
                .collect();
            (file.display().to_string(), wrong)
        })
        .collect();
    let wrong: Vec<String> = results
        .iter()
        .flat_map(|(f, w)| w.iter().map(move |w| format!("{f}: {w}")))
        .collect();
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Every number written in a prose field, outside placeholders: the field's path, the
/// number, whether a unit follows it, and the text round it.
fn literal_numbers(lesson: &Lesson) -> Vec<(String, f64, bool, String)> {
    let mut out = Vec::new();
    for (path, text) in proxemic::world::lesson::prose_fields(lesson.spec()) {
        for piece in prose::parse(text).unwrap_or_else(|e| panic!("{path}: {e:?}")) {
            let Piece::Text(t) = piece else { continue };
            let bytes = t.as_bytes();
            let mut i = 0;
            while i < bytes.len() {
                let starts = bytes[i].is_ascii_digit()
                    && (i == 0 || !(bytes[i - 1].is_ascii_alphanumeric() || bytes[i - 1] == b'_'));
                if !starts {
                    i += 1;
                    continue;
                }
                let mut j = i;
                while j < bytes.len()
                    && (bytes[j].is_ascii_digit()
                        || (bytes[j] == b'.'
                            && j + 1 < bytes.len()
                            && bytes[j + 1].is_ascii_digit()))
                {
                    j += 1;
                }
                // A name with digits (Fig7, x2) is no number.
                if j < bytes.len() && (bytes[j].is_ascii_alphabetic() || bytes[j] == b'_') {
                    i = j;
                    continue;
                }
                let rest = &t[j..];
                let unit = [" s", " m", " N", " rad", " %", " cm"].iter().any(|u| {
                    rest.strip_prefix(u)
                        .is_some_and(|after| !after.starts_with(|c: char| c.is_alphabetic()))
                });
                out.push((path.clone(), t[i..j].parse().unwrap(), unit, t.clone()));
                i = j;
            }
        }
    }
    out
}

/// Every number of the world the lesson runs and of its changes: its inputs.
fn input_numbers(file: &std::path::Path) -> Vec<f64> {
    fn walk(v: &toml::Value, out: &mut Vec<f64>) {
        match v {
            toml::Value::Integer(i) => out.push(*i as f64),
            toml::Value::Float(f) => out.push(*f),
            toml::Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
            toml::Value::Table(t) => t.values().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let mut doc: toml::Table = toml::from_str(&std::fs::read_to_string(file).unwrap()).unwrap();
    let lesson = doc.remove("lesson").unwrap();
    let mut out = Vec::new();
    walk(&toml::Value::Table(doc), &mut out);
    let lesson = lesson.as_table().unwrap();
    for key in ["try_this", "questions"] {
        for entry in lesson
            .get(key)
            .and_then(|v| v.as_array())
            .into_iter()
            .flatten()
        {
            for field in ["set", "value", "range"] {
                if let Some(v) = entry.get(field) {
                    walk(v, &mut out);
                }
            }
        }
    }
    if let Some(runs) = lesson.get("runs") {
        walk(runs, &mut out);
    }
    // Hall's zones, the paper's rho_d and the lesson numbers in titles.
    out.extend([0.45, 1.2, 3.6, 1.0]);
    out
}

/// A number in a lesson's prose is measured (a placeholder filled from a run), derived by
/// hand and marked so (`{=0.625}`), or an input of its world: a literal that is none of these
/// would go stale when the follower changes, and fails here.
#[test]
fn every_number_in_the_prose_is_measured_derived_or_an_input() {
    let mut stray = Vec::new();
    for file in world_files("lessons").unwrap() {
        let lesson = Lesson::load(&file).unwrap();
        let inputs = input_numbers(&file);
        for (path, n, unit, text) in literal_numbers(&lesson) {
            // Ordinals and small factors without a unit: "Fig. 9", "lesson 2", "2 sqrt(k i)".
            let small_integer = n.fract() == 0.0 && n <= 12.0 && !unit;
            if !small_integer && !inputs.iter().any(|x| (x - n).abs() < 1e-9) {
                stray.push(format!("{}: {path}: {n} in {text:?}", file.display()));
            }
        }
    }
    assert!(
        stray.is_empty(),
        "numbers that are neither measured, nor marked as derived {{=..}}, nor inputs:\n{}",
        stray.join("\n")
    );
}

/// A change to the follower changes the prose with it: the text quotes the new run, and the
/// number a question states no longer agrees, so the test above fails.
#[test]
fn a_changed_gain_moves_the_prose_and_fails_the_stated_answer() {
    let shipped = Lesson::load("lessons/03_social_repulsion.toml").unwrap();
    let mut set = std::collections::BTreeMap::new();
    set.insert(
        "controller.impedance.stiffness_npm".to_string(),
        toml::Value::Float(0.3),
    );
    let changed = shipped.with_set(&set).unwrap();
    let (a, b) = (shipped.measure().unwrap(), changed.measure().unwrap());
    let before = shipped.filled(&a).unwrap();
    let after = changed.filled(&b).unwrap();
    let Measured::Number(rho) = changed
        .placeholder_value(
            &prose::placeholders("{following.min_rho_m}").unwrap()[0],
            &b,
        )
        .unwrap()
    else {
        panic!("min_rho_m is a number")
    };
    assert!(rho < 0.8, "a stiffer spring pulls the robot closer: {rho}");
    assert_ne!(before.spec().sandbox, after.spec().sandbox);
    assert!(
        after.spec().sandbox.contains(&format!("{rho:.3} m")),
        "{}",
        after.spec().sandbox
    );
    let answers = changed.answers(None, &b.question_runs()).unwrap();
    assert!(
        !answers[0].agrees,
        "question 1 states 0.844 m and must disagree"
    );
    // A placeholder names a metric, a run or a trace column that exists.
    for bad in [
        "{following.min_rho}",
        "{nosuch/following.min_rho_m}",
        "{trace.rho@1}",
    ] {
        let p = &prose::placeholders(bad).unwrap()[0];
        assert!(shipped.placeholder_value(p, &a).is_err(), "{bad}");
    }
}

#[test]
fn captions_and_pauses_follow_the_lesson_clock() {
    let lesson = Lesson::load("lessons/01_halls_zones.toml").unwrap();
    let captions = &lesson.spec().captions;
    // A caption shows from its time until the next one's.
    assert_eq!(lesson.caption_at(0.0), Some(&captions[0]));
    let mid = 0.5 * (captions[1].at_s + captions[2].at_s);
    assert_eq!(lesson.caption_at(mid), Some(&captions[1]));
    assert_eq!(lesson.caption_at(1e9), captions.last());
    // A viewer stepping across a pause stops there, and only once.
    let pause = &lesson.pauses()[0];
    assert_eq!(
        lesson.pause_between(pause.at_s - 0.01, pause.at_s + 0.01),
        Some(pause)
    );
    assert_eq!(lesson.pause_between(pause.at_s, pause.at_s + 0.01), None);
    // The "try this" worlds are the lesson's world with the change, and no lesson.
    let changed = lesson.try_this(0).unwrap();
    let key = lesson.spec().try_this[0].set.keys().next().unwrap().clone();
    assert_eq!(key, "controller.impedance.rho_d_m");
    assert_eq!(changed.spec.controller.rho_d_m(), 0.6);
    assert!(changed.spec.lesson.is_none());
    // Key moments are the captions and the pause, in time order.
    let moments = lesson.key_moments();
    assert_eq!(moments.len(), captions.len() + lesson.pauses().len());
    assert!(moments.windows(2).all(|w| w[0].at_s <= w[1].at_s));
}

#[test]
fn switching_the_follower_drops_the_other_followers_table() {
    let lesson = Lesson::load("lessons/05_obstacle_avoidance.toml").unwrap();
    let plus = lesson.try_this(0).unwrap();
    assert_eq!(plus.spec.controller.kind.as_str(), "impedance_plus");
    assert!(plus.spec.controller.impedance.is_none());
}

#[test]
fn a_plain_world_is_not_a_lesson_and_a_lesson_is_a_plain_world() {
    let err = Lesson::load("worlds/straight.toml").unwrap_err();
    assert!(err.to_string().contains("no [lesson] table"), "{err}");
    // `run` and `check` take a lesson as the world it is.
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["check", "lessons/03_social_repulsion.toml"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn proxemic_lesson_writes_the_animation_key_frames_and_handout() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("lesson3");
    let file = "lessons/03_social_repulsion.toml";
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["lesson", file, "--out"])
        .arg(&out_dir)
        .args(["--size", "320x180", "--worksheet"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let lesson = Lesson::load(file).unwrap();
    // MP4 where ffmpeg is on PATH, else GIF; the command says which.
    let mp4 = out_dir.join("animation.mp4");
    let gif_path = out_dir.join("animation.gif");
    if mp4.exists() {
        assert!(stdout.contains("animation.mp4 (ffmpeg)"), "{stdout}");
        assert!(std::fs::metadata(&mp4).unwrap().len() > 0);
    } else {
        assert!(stdout.contains("no ffmpeg on PATH"), "{stdout}");
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let mut decoder = options
            .read_info(std::fs::File::open(&gif_path).unwrap())
            .unwrap();
        assert_eq!((decoder.width(), decoder.height()), (320, 180));
        let (mut frames, mut delay_cs) = (0u64, 0u64);
        while let Some(frame) = decoder.read_next_frame().unwrap() {
            frames += 1;
            delay_cs += u64::from(frame.delay);
        }
        assert!(frames > 1);
        // The animation plays the run at real speed, plus the hold at each pause.
        let duration_s = lesson.world().spec.run.duration_s;
        let hold_s = proxemic::lesson::PAUSE_HOLD_S * lesson.pauses().len() as f64;
        let played_s = delay_cs as f64 / 100.0;
        // One frame time (0.1 s at 10 fps) of rounding either way.
        assert!(
            (played_s - (duration_s + hold_s)).abs() <= 0.1 + 1e-9,
            "plays {played_s} s"
        );
    }
    // The handout names every key frame, which exist, and every question with its answer.
    let handout = std::fs::read_to_string(out_dir.join("handout.md")).unwrap();
    assert!(handout.starts_with(&format!("# {}", lesson.title())));
    let pngs: Vec<_> = std::fs::read_dir(out_dir.join("keyframes"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(pngs.len(), lesson.key_moments().len());
    for png in &pngs {
        assert!(handout.contains(&format!("(keyframes/{png})")), "{png}");
    }
    let measured = lesson.measure().unwrap();
    let filled = lesson.filled(&measured).unwrap();
    let answers = filled.answers(None, &measured.question_runs()).unwrap();
    let key = std::fs::read_to_string(out_dir.join("answers.md")).unwrap();
    let sheet = std::fs::read_to_string(out_dir.join("worksheet.md")).unwrap();
    for (q, a) in filled.spec().questions.iter().zip(&answers) {
        assert!(handout.contains(q.text.trim()));
        // The key gives each answer with its unit, to three significant figures.
        let answer = match q.op {
            Some(_) => a.measured_answer.clone(),
            None => proxemic::lesson::with_unit(&q.metric, &a.measured),
        };
        assert!(
            handout.contains(&format!("Answer: **{answer}**")),
            "{answer}"
        );
        assert!(key.contains(&format!("Answer: **{answer}**")), "{answer}");
        // The worksheet asks every question and answers none.
        assert!(sheet.contains(q.text.trim()));
        if q.op.is_none() {
            assert!(
                !sheet.contains(&answer),
                "the worksheet gives away {answer}"
            );
        }
        if !q.explain.trim().is_empty() {
            assert!(!sheet.contains(q.explain.trim()), "{}", q.explain);
        }
    }
    let s = filled.spec();
    assert!(!sheet.contains(s.sandbox.trim()) && !sheet.contains("Answer: **"));
    // The key answers every pause and every change with its metric measured on its run.
    for p in &s.pauses {
        assert!(key.contains(p.ask.trim()) && key.contains(p.answer.trim()));
        assert!(!sheet.contains(p.answer.trim()));
    }
    for (t, m) in s.try_this.iter().zip(filled.try_answers(&measured)) {
        let (changed, _) = m.unwrap();
        let metric = t.metric.as_deref().unwrap();
        let line = format!(
            "`{metric}`: **{}** with the change",
            proxemic::lesson::with_unit(metric, &changed)
        );
        assert!(key.contains(&line), "{line}");
        assert!(!sheet.contains(t.answer.trim()));
    }
    assert!(!handout.contains("DISAGREES"));
    assert!(out_dir.join("run/summary.json").exists());
    // The run's time series, as PNGs the handout shows (and the worksheet, which they would
    // answer, does not).
    for plot in ["rho", "beta", "v", "w"] {
        let file = format!("plots/{plot}.png");
        assert!(out_dir.join(&file).exists(), "{file}");
        assert!(handout.contains(&format!("({file})")), "{file}");
        assert!(!sheet.contains(&file), "{file}");
    }

    // The handout's "try this" commands run from the repository folder as written: the
    // first one, with its output folder moved into the temporary one.
    let command = handout
        .lines()
        .find_map(|l| l.trim().strip_prefix("`cargo run --release -- lesson "))
        .expect("a try-this command");
    let words: Vec<&str> = command.trim_end_matches('`').split_whitespace().collect();
    let out_at = words.iter().position(|w| *w == "--out").unwrap();
    let variant_dir = dir.path().join("try1");
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .arg("lesson")
        .args(&words[..out_at])
        .arg("--out")
        .arg(&variant_dir)
        .args(["--size", "160x90"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    // The variant's handout quotes the variant's run (gamma = 0.2 N runs the robot through).
    let variant = std::fs::read_to_string(variant_dir.join("handout.md")).unwrap();
    assert!(variant.contains("THE RUN DISAGREES"), "{variant}");
    let summary = std::fs::read_to_string(variant_dir.join("run/summary.json")).unwrap();
    assert!(
        summary.contains("\"intimate_zone_entries\": 1"),
        "{summary}"
    );
}

#[test]
fn run_takes_set_as_sweep_does() {
    let dir = tempfile::tempdir().unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["run", "lessons/03_social_repulsion.toml", "--out"])
        .arg(dir.path())
        .args(["--set", "controller.impedance.repulsion_gain_n=0.3"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    let rho = summary["metrics"]["following"]["min_rho_m"]
        .as_f64()
        .unwrap();
    assert!((rho - 0.297).abs() < 0.005, "{rho}");
    // A path that leads nowhere is an error that names it.
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["run", "lessons/03_social_repulsion.toml", "--out"])
        .arg(dir.path().join("b"))
        .args(["--set", "controller.impedance.no_such_gain=1"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no_such_gain"));
}

/// Every lesson fixture among the broken worlds is a lesson broken in its `[lesson]` table
/// (tests/worlds.rs checks their place and message).
#[test]
fn broken_lesson_fixtures_break_only_the_lesson_table() {
    let fixtures: Vec<_> = world_files("tests/broken_worlds")
        .unwrap()
        .into_iter()
        .filter(|f| {
            f.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with("lesson_")
        })
        .collect();
    assert!(fixtures.len() >= 5);
    for f in fixtures {
        let text = std::fs::read_to_string(&f).unwrap();
        let err = Lesson::from_source(&f, &text).unwrap_err();
        assert!(
            err.to_string().contains(": lesson."),
            "{}: {err}",
            f.display()
        );
        // Without its [lesson] table the world is valid.
        let cut = text.find("[lesson]").unwrap();
        proxemic::world::World::from_source(&f, &text[..cut]).unwrap_or_else(|e| panic!("{e}"));
    }
}

#[test]
fn a_lesson_run_checkpoints_and_resumes_like_any_world() {
    let dir = tempfile::tempdir().unwrap();
    let run = |args: &[&str]| {
        let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
            .args(args)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let a = dir.path().join("a");
    let b = dir.path().join("b");
    let (a, b) = (a.to_str().unwrap(), b.to_str().unwrap());
    run(&[
        "run",
        "lessons/03_social_repulsion.toml",
        "--out",
        a,
        "--checkpoint-every",
        "2",
    ]);
    run(&["resume", &format!("{a}/checkpoint.bin"), "--out", b]);
    let trace = |d: &str| std::fs::read(format!("{d}/trace.csv")).unwrap();
    assert_eq!(trace(a), trace(b));
}

/// A highlighted force is a labelled black arrow: the spring's pull k e in lesson 2 (k =
/// 0.2 N/m on a 2 m error: 0.40 N, pointing at the target), beta an arc labelled with its size.
#[test]
fn highlighted_forces_and_beta_are_drawn_and_labelled() {
    use proxemic::runner::Runner;
    use proxemic::sim::Sim;
    let lesson = Lesson::load("lessons/02_impedance_spring.toml").unwrap();
    let mut runner = Runner::new(Sim::new(lesson.world().clone()));
    runner.run_until(0.01, &mut []).unwrap();
    let frame = lesson.frame(runner.sim(), &Default::default(), None);
    let spring = proxemic::lesson::spring_force_n(runner.sim()).unwrap();
    assert!(
        (spring[0] - 0.4).abs() < 0.01 && spring[1].abs() < 1e-6,
        "{spring:?}"
    );
    assert!(
        frame.labels.iter().any(|l| l.text == "spring k e 0.40 N"),
        "{:?}",
        frame.labels
    );
    let lesson = Lesson::load("lessons/04_heading_compensator.toml").unwrap();
    let mut runner = Runner::new(Sim::new(lesson.world().clone()));
    runner.run_until(7.0, &mut []).unwrap();
    let frame = lesson.frame(runner.sim(), &Default::default(), None);
    assert!(
        frame
            .labels
            .iter()
            .any(|l| l.text.starts_with("beta ") && l.text.ends_with(" rad")),
        "{:?}",
        frame.labels
    );
}

/// The share of pixels of `image` in columns `x0..x1`, rows `y0..y1`, within 40 per channel of
/// `rgb` (antialiased edges blend towards the background).
fn share_near(image: &proxemic::render::Image, [x0, x1, y0, y1]: [u32; 4], rgb: [u8; 3]) -> f64 {
    let mut n = 0;
    for y in y0..y1 {
        for x in x0..x1 {
            let p = image.pixel(x, y);
            if (0..3).all(|i| p[i].abs_diff(rgb[i]) <= 40) {
                n += 1;
            }
        }
    }
    n as f64 / ((x1 - x0) * (y1 - y0)) as f64
}

#[test]
fn lesson_6_shows_the_diverging_run_frozen_beside_the_stable_one_with_plots_under_them() {
    use proxemic::lesson::{BesideRun, divergence_banner};
    use proxemic::render::{Image, Layers};
    let file = "lessons/06_control_rate.toml";
    let lesson = Lesson::load(file).unwrap();
    let measured = lesson.measure().unwrap();
    let filled = lesson.filled(&measured).unwrap();
    // The model-plant run as the prose measured it.
    let beside = filled
        .spec()
        .beside
        .as_ref()
        .expect("lesson 6 has [lesson.beside]");
    let model = &measured
        .of(&filled.spec().runs[&beside.run])
        .unwrap()
        .summary;
    let diverged = model
        .divergence
        .as_ref()
        .expect("the model plant diverges at 20 Hz");
    let control_period_s = 1.0 / lesson.world().spec.run.control_hz;

    // Stepped beside the lesson's run to 1 s, the panel stays on the last tick before the
    // divergence, at most one control period before it, under the run's own banner.
    let mut run = BesideRun::new(&filled, Layers::default()).unwrap().unwrap();
    run.advance_to(diverged.at_s / 2.0).unwrap();
    assert!(run.divergence().is_none() && run.frame().caption.is_none());
    run.advance_to(1.0).unwrap();
    let d = run.divergence().unwrap();
    assert_eq!(d, diverged);
    let shown = run.shown_at_s();
    assert!(
        shown < d.at_s && d.at_s - shown <= control_period_s + 1e-9,
        "{shown}"
    );
    let banner = divergence_banner(d);
    assert_eq!(run.frame().caption.as_deref(), Some(banner.as_str()));
    assert!(banner.contains(&format!("{:.3} s", d.at_s)) && banner.contains(d.quantity.as_str()));
    assert_eq!(run.frame().time_s, Some(shown));

    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("lesson6");
    let out = Command::new(env!("CARGO_BIN_EXE_proxemic"))
        .args(["lesson", file, "--out"])
        .arg(&out_dir)
        .args(["--size", "640x360", "--fps", "2", "--plots"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let key = |name: &str| Image::load_png(&out_dir.join("keyframes").join(name)).unwrap();
    let at_1s = key("02_caption_1.0s.png");
    // The strip of plots makes the frame a third taller.
    assert_eq!(at_1s.size_px, [640, 360 + 120]);
    // Two panels of the whole arena: the robot (orange) starts 1 m from the left wall of a
    // 24 m arena, so one panel of the arena would show it only in its left half; each panel
    // shows its own robot near its own left wall.
    let orange = [230, 159, 0];
    let near_left_wall = |x0: u32| [x0, x0 + 80, 0, 360];
    assert!(share_near(&at_1s, near_left_wall(0), orange) > 0.0);
    assert!(share_near(&at_1s, near_left_wall(320), orange) > 0.0);
    // They differ: the right one stopped within its first ticks, the left one ran on.
    let differ = (0..360)
        .flat_map(|y| (0..320).map(move |x| (x, y)))
        .filter(|&(x, y)| at_1s.pixel(x, y) != at_1s.pixel(x + 320, y))
        .count();
    assert!(differ > 320 * 360 / 50, "{differ} pixels differ");
    // The handout names what the right panel shows, with the run's banner once it diverged.
    let handout = std::fs::read_to_string(out_dir.join("handout.md")).unwrap();
    let note = format!("Right panel: {}. {banner}.", beside.title);
    assert!(handout.contains(&note), "{handout}");
    assert!(handout.contains(&format!("Right panel: {}.\n", beside.title)));
    // The strip's curves (orange) grow with the time of the frame.
    let strip = [0, 640, 360, 480];
    let curve: Vec<f64> = [
        "00_caption_0.0s.png",
        "02_caption_1.0s.png",
        "03_caption_4.0s.png",
    ]
    .iter()
    .map(|k| share_near(&key(k), strip, orange))
    .collect();
    assert!(curve[0] < curve[1] && curve[1] < curve[2], "{curve:?}");
}
