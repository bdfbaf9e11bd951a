//! Lesson mode without a window: the lesson's captions, prediction points, "try this" changes
//! and question checks, driven by `UiCommand`s as the lesson panel sends them.

use proxemic_core::world::World;
use proxemic_core::world::lesson::AnswerSpec;
use proxemic_viewer::session::{Check, Session, UiCommand, lesson_files};
use std::path::Path;

const LESSON: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../lessons/03_social_repulsion.toml"
);
const PLAIN: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../worlds/straight.toml");

fn lesson_session() -> Session {
    let s = Session::new(World::load(LESSON).unwrap());
    assert!(
        s.lesson().is_some(),
        "a world with [lesson] opens in lesson mode"
    );
    assert_eq!(s.message, None);
    s
}

/// The caption text the panel shows and the frame carries.
fn caption(s: &Session) -> String {
    let l = s.lesson().unwrap();
    let panel = l.lesson.spec().captions[s.caption_index().unwrap()]
        .text
        .clone();
    assert_eq!(s.frame().caption.as_deref(), Some(panel.as_str()));
    panel
}

/// A jump lands on the first physics step at or after the caption's time.
fn assert_at(s: &Session, at_s: f64) {
    let (t, dt) = (s.sim().time_s(), s.sim().dt_s());
    assert!(
        t >= at_s && t < at_s + dt + 1e-9,
        "t = {t}, caption at {at_s}"
    );
}

#[test]
fn next_and_previous_jump_the_run_to_each_caption_deterministically() {
    let mut s = lesson_session();
    let captions = s.lesson().unwrap().lesson.spec().captions.clone();
    assert!(captions.len() >= 3);
    assert_eq!(caption(&s), captions[0].text);
    for (i, c) in captions.iter().enumerate().skip(1) {
        let key = s.lesson_key();
        s.apply(UiCommand::NextCaption);
        // The window redraws its cached panels when this changes.
        assert_ne!(s.lesson_key(), key, "caption {i}");
        assert_eq!(s.message, None);
        assert_eq!(s.caption_index(), Some(i));
        assert_at(&s, c.at_s);
        assert_eq!(caption(&s), c.text);
    }
    let last = captions.len() - 1;
    let robot_at_last = s.sim().robot_state();
    // Next from the last caption stays there, run again from t = 0 to the same state.
    s.apply(UiCommand::NextCaption);
    assert_eq!(s.caption_index(), Some(last));
    assert_eq!(s.sim().robot_state(), robot_at_last);
    s.apply(UiCommand::PreviousCaption);
    assert_eq!(s.caption_index(), Some(last - 1));
    assert_at(&s, captions[last - 1].at_s);
    assert_eq!(caption(&s), captions[last - 1].text);
    // Coming back from an earlier caption reaches exactly the same state.
    s.apply(UiCommand::NextCaption);
    assert_eq!(s.sim().robot_state(), robot_at_last);
}

#[test]
fn the_run_pauses_at_a_prediction_point_until_continue() {
    let mut s = lesson_session();
    let pause = s.lesson().unwrap().lesson.pauses()[0].clone();
    s.apply(UiCommand::SetSpeed(8.0));
    let mut frames = 0;
    while !s.paused() {
        s.advance_real(0.1);
        frames += 1;
        assert!(frames < 1000, "never paused; t = {}", s.sim().time_s());
    }
    assert_eq!(s.lesson().unwrap().pending_pause, Some(0));
    assert_eq!(
        s.lesson_key().unwrap()[1],
        1,
        "the pause shows in the panel's key"
    );
    let (t, dt) = (s.sim().time_s(), s.sim().dt_s());
    assert!(
        t >= pause.at_s && t < pause.at_s + dt + 1e-9,
        "paused at {t}"
    );
    // Paused: time stands still.
    assert_eq!(s.advance_real(0.1), 0);
    s.apply(UiCommand::ContinueFromPause);
    assert!(!s.paused());
    assert_eq!(s.lesson().unwrap().pending_pause, None);
    assert!(s.advance_real(0.1) > 0);
    // Past the point the run plays on without stopping there again.
    while !s.sim().finished() {
        s.advance_real(0.1);
        assert!(!s.paused(), "paused again at {}", s.sim().time_s());
    }
}

#[test]
fn try_this_changes_the_world_through_the_lesson_and_restarts() {
    let mut s = lesson_session();
    s.apply(UiCommand::NextCaption);
    let gain = |w: &World| {
        w.spec
            .controller
            .impedance
            .as_ref()
            .unwrap()
            .repulsion_gain_n
    };
    let before = gain(s.world());
    let expected = s.lesson().unwrap().lesson.try_this(0).unwrap();
    s.apply(UiCommand::TryThis(0));
    assert_eq!(s.message, None);
    assert_eq!(s.sim().step_index(), 0, "the change restarts the run");
    assert_eq!(s.lesson().unwrap().applied_try, Some(0));
    // lessons/03's first change is gamma = 0.2 N (the lesson's own run has 1 N).
    assert_eq!(gain(s.world()), 0.2);
    assert_ne!(gain(s.world()), before);
    assert_eq!(s.world().spec.controller, expected.spec.controller);
    // Captions still step in the changed world.
    s.apply(UiCommand::NextCaption);
    assert_eq!(s.caption_index(), Some(1));
    s.apply(UiCommand::LessonWorld);
    assert_eq!(gain(s.world()), before);
    assert_eq!(s.lesson().unwrap().applied_try, None);
    s.apply(UiCommand::TryThis(99));
    assert!(s.message.as_deref().unwrap().contains("try_this[99]"));
}

#[test]
fn checking_a_question_runs_its_world_and_gives_the_stated_answer() {
    let mut s = lesson_session();
    // Question 0 measures a number, question 2 answers yes/no in a changed world.
    for i in [0, 2] {
        s.apply(UiCommand::CheckQuestion(i));
    }
    assert!(matches!(
        s.lesson().unwrap().checks[0],
        Some(Check::Running(_)) | Some(Check::Done(_))
    ));
    s.wait_for_checks();
    let l = s.lesson().unwrap();
    assert!(l.checks[1].is_none(), "only the questions asked are run");
    for i in [0, 2] {
        let q = &l.lesson.spec().questions[i];
        let Some(Check::Done(Ok(e))) = &l.checks[i] else {
            panic!("question {i}: {:?}", l.checks[i]);
        };
        assert_eq!(e.question, i);
        match &q.answer {
            AnswerSpec::Number(stated) => {
                let proxemic_core::lesson::Measured::Number(m) = e.measured else {
                    panic!("question {i} measured {:?}", e.measured);
                };
                let tol = q.tolerance.unwrap();
                assert!((m - stated).abs() <= tol, "measured {m}, stated {stated}");
            }
            AnswerSpec::Word(stated) => assert_eq!(&e.measured_answer, stated),
        }
        assert!(e.agrees, "question {i}: {e:?}");
    }
}

#[test]
fn lessons_open_from_the_picker_and_a_plain_world_is_refused() {
    let mut s = Session::new(World::load(PLAIN).unwrap());
    assert!(s.lesson().is_none());
    assert_eq!(s.lesson_key(), None);
    // The picker lists lessons/ beside the world's folder worlds/.
    let files = lesson_files(Path::new(PLAIN));
    assert!(
        files
            .iter()
            .any(|f| f.ends_with("03_social_repulsion.toml")),
        "{files:?}"
    );
    assert!(files.windows(2).all(|w| w[0] < w[1]));
    s.apply(UiCommand::NextCaption);
    assert!(s.message.take().unwrap().contains("not a lesson"));
    s.apply(UiCommand::OpenLesson(PLAIN.into()));
    assert!(s.message.take().unwrap().contains("no [lesson] table"));
    assert!(s.lesson().is_none());
    s.apply(UiCommand::OpenLesson(LESSON.into()));
    assert_eq!(s.message, None);
    assert!(s.lesson().is_some());
    assert_eq!(s.sim().time_s(), 0.0);
    // Loading a plain world leaves lesson mode.
    s.apply(UiCommand::LoadWorld(PLAIN.into()));
    assert!(s.lesson().is_none());
    assert_eq!(s.frame().caption, None);
}
