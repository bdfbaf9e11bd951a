//! Lesson mode: a world with a `[lesson]` table runs with its captions, stops at its
//! prediction points, applies its "try this" changes and checks its questions, all through
//! [`proxemic_core::lesson::Lesson`] so the viewer shows what `proxemic lesson` writes.

use super::Session;
use proxemic_core::lesson::{Evaluation, Lesson};
use proxemic_core::record::{RunOptions, run_metrics};
use proxemic_core::world::World;
use std::path::{Path, PathBuf};
use std::sync::mpsc::{Receiver, TryRecvError, channel};

/// Where a question's check stands.
#[derive(Debug)]
pub enum Check {
    /// Its world is running headless in a background thread.
    Running(Receiver<Result<Evaluation, String>>),
    /// The run finished: the measured answer beside the stated one, or why it could not run.
    Done(Result<Evaluation, String>),
}

/// The lesson a session runs and where the student is in it.
#[derive(Debug)]
pub struct LessonState {
    /// The lesson as read.
    pub lesson: Lesson,
    /// The prediction point the run stopped at and that awaits Continue, by index in
    /// `[lesson].pauses`.
    pub pending_pause: Option<usize>,
    /// The "try this" change the run shows, by index in `[lesson].try_this`.
    pub applied_try: Option<usize>,
    /// Each question's check, by index in `[lesson].questions` (`None`: not checked yet).
    pub checks: Vec<Option<Check>>,
}

impl LessonState {
    fn new(lesson: Lesson) -> Self {
        // The prose's measured numbers are placeholders: fill them from the lesson's runs,
        // as `proxemic lesson` does (a lesson whose runs fail shows them unfilled).
        let lesson = match lesson.measure().and_then(|m| lesson.filled(&m)) {
            Ok(filled) => filled,
            Err(_) => lesson,
        };
        let questions = lesson.spec().questions.len();
        Self {
            lesson,
            pending_pause: None,
            applied_try: None,
            checks: (0..questions).map(|_| None).collect(),
        }
    }
}

/// The lesson a world is, read from its file: `None` for a world without `[lesson]`.
pub(super) fn lesson_of(world: &World) -> Result<Option<LessonState>, String> {
    if world.spec.lesson.is_none() {
        return Ok(None);
    }
    // The Lesson keeps the file's text: "try this" changes are edits of that text.
    Lesson::load(&world.file)
        .map(|l| Some(LessonState::new(l)))
        .map_err(|e| e.to_string())
}

/// The lesson files a picker lists for a session showing `world`: the `*.toml` of the
/// `lessons` folder beside the world's own folder (`worlds/x.toml` and `lessons/y.toml` both
/// give `lessons/`), else of `lessons/` in the working directory; sorted.
pub fn lesson_files(world: &Path) -> Vec<PathBuf> {
    let folder = world
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let beside = folder.join("..").join("lessons");
    let dir = if beside.is_dir() {
        beside
    } else {
        PathBuf::from("lessons")
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|d| {
            d.filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect()
        })
        .unwrap_or_default();
    files.sort();
    files
}

impl Session {
    /// The lesson this session runs, if its world has a `[lesson]`.
    pub fn lesson(&self) -> Option<&LessonState> {
        self.lesson.as_ref()
    }

    /// The index of the caption showing now in `[lesson].captions`.
    pub fn caption_index(&self) -> Option<usize> {
        let l = self.lesson.as_ref()?;
        let t = self.runner.sim().time_s();
        l.lesson.spec().captions.iter().rposition(|c| c.at_s <= t)
    }

    /// What the lesson panel shows, as numbers: the caption, the pending pause, the applied
    /// change and how many checks are done. The window redraws its cached panels when this
    /// changes, so a new caption shows at once, not at the next timed redraw.
    pub fn lesson_key(&self) -> Option<[usize; 4]> {
        let l = self.lesson.as_ref()?;
        let done = l
            .checks
            .iter()
            .filter(|c| matches!(c, Some(Check::Done(_))))
            .count();
        let code = |i: Option<usize>| i.map_or(0, |i| i + 1);
        Some([
            code(self.caption_index()),
            code(l.pending_pause),
            code(l.applied_try),
            done,
        ])
    }

    /// Opens the lesson at `path` (a world file with `[lesson]`) in place of the session's
    /// world; a file that is no lesson leaves the session as it was and says why.
    pub(super) fn open_lesson(&mut self, path: &Path) {
        match Lesson::load(path) {
            Ok(lesson) if !lesson.world().spec.external_robots().is_empty() => {
                self.message = Some(super::external_message(lesson.world()));
            }
            Ok(lesson) => {
                self.loaded = lesson.world().clone();
                self.world = lesson.world().clone();
                self.lesson = Some(LessonState::new(lesson));
                self.message = None;
                self.restart();
            }
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    /// Jumps to the caption `delta` away from the one showing (before the first: the first).
    pub(super) fn step_caption(&mut self, delta: isize) {
        let Some(l) = &self.lesson else {
            self.message = Some("this world is not a lesson: it has no captions".into());
            return;
        };
        let count = l.lesson.spec().captions.len();
        if count == 0 {
            self.message = Some("this lesson has no captions".into());
            return;
        }
        let now = self.caption_index().map_or(-1, |i| i as isize);
        let to = (now + delta).clamp(0, count as isize - 1) as usize;
        let at_s = l.lesson.spec().captions[to].at_s;
        self.run_to(at_s);
    }

    /// Restarts and runs to `at_s` (the first step at or after it), so that the state there
    /// is the one a run from t = 0 reaches: the same whichever caption the student came from.
    /// Prediction points on the way are passed over: the student chose to jump.
    fn run_to(&mut self, at_s: f64) {
        self.restart();
        while self.runner.sim().time_s() < at_s
            && !self.runner.finished()
            && self.runner.divergence().is_none()
        {
            self.step_without_pauses();
        }
        if let Some(l) = &mut self.lesson {
            l.pending_pause = None;
        }
    }

    /// Stops at a prediction point in `(from_s, to_s]`, the times of the step just taken.
    pub(super) fn stop_at_pause(&mut self, from_s: f64, to_s: f64) {
        let Some(l) = &mut self.lesson else {
            return;
        };
        if let Some(i) = l
            .lesson
            .pauses()
            .iter()
            .position(|p| p.at_s > from_s && p.at_s <= to_s)
        {
            l.pending_pause = Some(i);
            self.paused = true;
        }
    }

    /// Applies "try this" number `i` through the lesson and restarts from the changed world.
    pub(super) fn try_this(&mut self, i: usize) {
        let Some(l) = &mut self.lesson else {
            self.message = Some("this world is not a lesson: nothing to try".into());
            return;
        };
        if i >= l.lesson.spec().try_this.len() {
            self.message = Some(format!("the lesson has no try_this[{i}]"));
            return;
        }
        match l.lesson.try_this(i) {
            Ok(world) => {
                l.applied_try = Some(i);
                l.pending_pause = None;
                self.world = world;
                self.message = None;
                self.restart();
            }
            Err(e) => self.message = Some(e.to_string()),
        }
    }

    /// Goes back to the lesson's own world (undoing a "try this") and restarts.
    pub(super) fn lesson_world(&mut self) {
        let Some(l) = &mut self.lesson else {
            return;
        };
        l.applied_try = None;
        l.pending_pause = None;
        self.world = l.lesson.world().clone();
        self.restart();
    }

    /// Starts question `i`'s check: its world runs headless in a thread of its own, so the
    /// window keeps drawing; [`Session::poll_checks`] collects the answer.
    pub(super) fn check_question(&mut self, i: usize) {
        let Some(l) = &mut self.lesson else {
            self.message = Some("this world is not a lesson: no questions".into());
            return;
        };
        if i >= l.checks.len() {
            self.message = Some(format!("the lesson has no questions[{i}]"));
            return;
        }
        if matches!(l.checks[i], Some(Check::Running(_))) {
            return;
        }
        let lesson = l.lesson.clone();
        let (tx, rx) = channel();
        std::thread::spawn(move || {
            let answer = lesson
                .question_world(i)
                .and_then(|w| Ok(run_metrics(w, RunOptions::default())?))
                .and_then(|summary| lesson.evaluate(i, &summary))
                .map_err(|e| e.to_string());
            // The session may be gone (window closed): then nobody wants the answer.
            let _ = tx.send(answer);
        });
        l.checks[i] = Some(Check::Running(rx));
    }

    /// Collects the answers of checks that finished; `true` when one did.
    pub fn poll_checks(&mut self) -> bool {
        let Some(l) = &mut self.lesson else {
            return false;
        };
        let mut any = false;
        for c in &mut l.checks {
            if let Some(Check::Running(rx)) = c {
                let done = match rx.try_recv() {
                    Ok(answer) => answer,
                    Err(TryRecvError::Empty) => continue,
                    Err(TryRecvError::Disconnected) => Err("the check's run stopped".into()),
                };
                *c = Some(Check::Done(done));
                any = true;
            }
        }
        any
    }

    /// Waits for every running check to finish (for scripts and tests; the window polls).
    pub fn wait_for_checks(&mut self) {
        let Some(l) = &mut self.lesson else {
            return;
        };
        for c in &mut l.checks {
            if let Some(Check::Running(rx)) = c {
                let done = rx
                    .recv()
                    .unwrap_or_else(|_| Err("the check's run stopped".into()));
                *c = Some(Check::Done(done));
            }
        }
    }
}
