//! The shipped lessons: each validates, runs headless, and every question's measured answer is
//! the one its text states (a change to the follower that flips an answer fails here); broken
//! `[lesson]` tables are reported at their place; `proxemic lesson` writes the animation, the
//! key frames and a handout that names them.

use proxemic::lesson::Lesson;
use proxemic::world::world_files;
use rayon::prelude::*;
use std::process::Command;

/// The lessons, in order, as the issue lists them.
const LESSONS: [&str; 8] = [
    "01_halls_zones",
    "02_impedance_spring",
    "03_social_repulsion",
    "04_heading_compensator",
    "05_obstacle_avoidance",
    "06_control_rate",
    "07_crowd_following",
    "08_losing_the_person",
];

#[test]
fn every_lesson_answers_its_questions_as_its_text_says() {
    let files = world_files("lessons").unwrap();
    let stems: Vec<String> = files
        .iter()
        .map(|f| f.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    assert_eq!(stems, LESSONS, "lessons/ holds the eight lessons in order");
    let results: Vec<(String, Vec<String>)> = files
        .par_iter()
        .map(|file| {
            let lesson = Lesson::load(file).unwrap_or_else(|e| panic!("{e}"));
            let s = lesson.spec();
            assert!(!s.paper.trim().is_empty() && !s.sandbox.trim().is_empty());
            assert!(!s.captions.is_empty() && !s.pauses.is_empty() && !s.questions.is_empty());
            let answers = lesson
                .answer_questions(None)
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
        .args(["--size", "320x180"])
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
    let answers = lesson.answer_questions(None).unwrap();
    for (q, a) in lesson.spec().questions.iter().zip(&answers) {
        assert!(handout.contains(q.text.trim()));
        assert!(handout.contains(&format!("Answer: **{}**", a.measured_answer)));
    }
    assert!(!handout.contains("DISAGREES"));
    assert!(out_dir.join("run/summary.json").exists());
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
