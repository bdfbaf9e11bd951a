//! `handout.md` of a rendered lesson: the lesson's text, its key frames with their captions,
//! what to try, and each question with its check and the answer the run measured; and for a
//! class, `worksheet.md` (the same without anything a run answers) with `answers.md`, the
//! teacher's key. Plain text from the filled lesson and its answers: writing it needs no GPU.

use super::{Evaluation, KeyMoment, Lesson, Measured};
use crate::world::lesson::QuestionSpec;
use std::path::Path;

/// How long a lesson's animation holds still at a pause, seconds: time to read the question.
pub const PAUSE_HOLD_S: f64 = 3.0;

/// A key frame written to disk.
#[derive(Debug, Clone)]
pub struct KeyFrame {
    /// The caption or pause it shows.
    pub moment: KeyMoment,
    /// The PNG, relative to the output folder.
    pub file: String,
    /// The time of the frame, s (the first control tick at or after the moment).
    pub at_s: f64,
    /// What the panel beside the lesson's run shows (`[lesson.beside]`): its title, and its
    /// run's divergence banner once it has diverged.
    pub beside: Option<String>,
}

/// The unit of a metric, from its name's suffix (docs/metrics.md): `""` for a count or a
/// flag.
pub fn unit_of(metric: &str) -> &'static str {
    let last = metric.rsplit('.').next().unwrap_or(metric);
    // Longest suffixes first: `_mps2` ends in `_s2`, not `_s`.
    for (suffix, unit) in [
        ("_radps2", "rad/s^2"),
        ("_mps2", "m/s^2"),
        ("_mps3", "m/s^3"),
        ("_radps", "rad/s"),
        ("_mps", "m/s"),
        ("_npm", "N/m"),
        ("_rad", "rad"),
        ("_m", "m"),
        ("_s", "s"),
        ("_n", "N"),
    ] {
        if last.ends_with(suffix) {
            return unit;
        }
    }
    match last {
        "duration_s" | "diverged_at_s" => "s",
        _ => "",
    }
}

/// `v` to three significant figures (whole numbers from 100 on), as a class reads it:
/// 0.8443 -> 0.844, 1.2542 -> 1.25, 4.9 -> 4.90, 12.0 -> 12.0.
pub fn significant(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let magnitude = v.abs().log10().floor() as i32;
    let decimals = (2 - magnitude).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A measured value with its unit: `0.844 m`, `3` (a count), `never`, `yes`.
pub fn with_unit(metric: &str, m: &Measured) -> String {
    match m {
        Measured::Number(v) => {
            let unit = unit_of(metric);
            if unit.is_empty() {
                // Counts and flags are whole.
                if v.fract() == 0.0 {
                    format!("{v}")
                } else {
                    significant(*v)
                }
            } else {
                format!("{} {unit}", significant(*v))
            }
        }
        other => other.to_string(),
    }
}

/// A question's answer as the key gives it: yes/no for a comparison, else the measured
/// number with its unit.
fn answer_of(q: &QuestionSpec, a: &Evaluation) -> String {
    match q.op {
        Some(_) => a.measured_answer.clone(),
        None => with_unit(&q.metric, &a.measured),
    }
}

/// The answer the lesson states, with its unit and tolerance.
fn stated_of(q: &QuestionSpec) -> String {
    use crate::world::lesson::AnswerSpec;
    match &q.answer {
        AnswerSpec::Word(w) => w.clone(),
        AnswerSpec::Number(v) => {
            let unit = unit_of(&q.metric);
            let sp = if unit.is_empty() { "" } else { " " };
            format!("{v}{sp}{unit} +- {}{sp}{unit}", q.tolerance.unwrap_or(0.0))
        }
    }
}

/// The shell command that runs `args` from the repository folder, as the README writes it.
pub fn command(args: &str) -> String {
    format!("cargo run --release -- {args}")
}

/// `--set 'PATH=VALUE'` for each change, as `proxemic lesson` and `run` take them.
fn set_args(set: &std::collections::BTreeMap<String, toml::Value>) -> String {
    set.iter()
        .map(|(k, v)| match v {
            toml::Value::String(s) => format!("--set {k}={s}"),
            v => format!("--set {k}={v}"),
        })
        .collect::<Vec<_>>()
        .join(" ")
}

/// What the student should try, with the command that renders it from the repository
/// folder and the metric that answers it.
fn try_this_lines(lesson: &Lesson, lesson_file: &Path, line: &mut dyn FnMut(&str)) {
    let s = lesson.spec();
    if s.try_this.is_empty() {
        return;
    }
    let stem = lesson_file
        .file_stem()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    line("## Try this");
    line("");
    for (i, t) in s.try_this.iter().enumerate() {
        line(&format!("{}. {}", i + 1, t.text.trim()));
        line(&format!(
            "   `{}`",
            command(&format!(
                "lesson {} {} --out out/{stem}-try{}",
                lesson_file.display(),
                set_args(&t.set),
                i + 1
            ))
        ));
        if let Some(m) = &t.metric {
            line(&format!(
                "   - Read `{m}` in `out/{stem}-try{}/run/summary.json` (its `metrics`), and compare it with the lesson's run.",
                i + 1
            ));
        }
    }
    line("");
}

/// The header and the text both handouts share: title, files, what to learn, the paper.
fn preamble(lesson: &Lesson, lesson_file: &Path, animation: &Path, line: &mut dyn FnMut(&str)) {
    let s = lesson.spec();
    line(&format!("# {}", s.title));
    line("");
    line(&format!(
        "Lesson file: `{}`; simulated {} s. Animation: `{}`.",
        lesson_file.display(),
        lesson.world().spec.run.duration_s,
        animation
            .file_name()
            .map_or_else(String::new, |n| n.to_string_lossy().into_owned())
    ));
    line("");
    if !s.learn.is_empty() {
        line("## What you will learn");
        line("");
        for l in &s.learn {
            line(&format!("- {}", l.trim()));
        }
        line("");
    }
    if !s.paper.trim().is_empty() {
        line("## What the paper claims");
        line("");
        line(s.paper.trim());
        line("");
    }
}

/// The plots of the run (`plots/*.png`, relative to the output folder), if any.
fn plot_lines(plots: &[String], line: &mut dyn FnMut(&str)) {
    if plots.is_empty() {
        return;
    }
    line("## The run in numbers");
    line("");
    for p in plots {
        line(&format!("![{p}]({p})"));
        line("");
    }
}

/// `handout.md`: the lesson's text, its key frames with their captions, what to try, and
/// each question with its check and the answer the run measured (`lesson` filled from its
/// runs, [`Lesson::filled`]).
pub fn handout(
    lesson: &Lesson,
    lesson_file: &Path,
    animation: &Path,
    key_frames: &[KeyFrame],
    answers: &[Evaluation],
    plots: &[String],
) -> String {
    let s = lesson.spec();
    let mut o = String::new();
    let mut line = |text: &str| {
        o.push_str(text);
        o.push('\n');
    };
    preamble(lesson, lesson_file, animation, &mut line);
    line("## The run, step by step");
    line("");
    for k in key_frames {
        let label = if k.moment.pause {
            format!(
                "**Pause at {:.1} s - predict:** {}",
                k.moment.at_s, k.moment.text
            )
        } else {
            format!("**{:.1} s:** {}", k.moment.at_s, k.moment.text)
        };
        line(&label);
        line("");
        if let Some(beside) = &k.beside {
            line(&format!("Right panel: {beside}"));
            line("");
        }
        line(&format!("![t = {:.2} s]({})", k.at_s, k.file));
        line("");
    }
    plot_lines(plots, &mut line);
    if !s.sandbox.trim().is_empty() {
        line("## What the sandbox shows");
        line("");
        line(s.sandbox.trim());
        line("");
    }
    try_this_lines(lesson, lesson_file, &mut line);
    if !s.questions.is_empty() {
        line("## Questions");
        line("");
        for (q, a) in s.questions.iter().zip(answers) {
            line(&format!("{}. {}", a.question + 1, q.text.trim()));
            line(&format!(
                "   - Checked on {}: `{}`, measured {}.",
                run_of(q),
                q.check_text(),
                with_unit(&q.metric, &a.measured)
            ));
            line(&format!(
                "   - Answer: **{}** (the lesson states {}{}).",
                answer_of(q, a),
                stated_of(q),
                if a.agrees { "" } else { "; THE RUN DISAGREES" }
            ));
            if !q.explain.trim().is_empty() {
                line(&format!("   - Why: {}", q.explain.trim()));
            }
        }
        line("");
    }
    o
}

/// Which run a question is checked on, in words.
fn run_of(q: &QuestionSpec) -> String {
    if q.set.is_empty() {
        String::from("the lesson's run")
    } else {
        let parts: Vec<String> = q.set.iter().map(|(k, v)| format!("{k} = {v}")).collect();
        format!("a run with {}", parts.join(", "))
    }
}

/// `worksheet.md`, the student's handout: the lesson's text, its key frames (captions and
/// pauses), what to try and the questions, with nothing a run answers: no measured answers,
/// explanations, checks or "what the sandbox shows" (they are in [`answer_key`]). The key
/// frames are the captions' own, so the captions carry no answer of a question or pause.
pub fn worksheet(
    lesson: &Lesson,
    lesson_file: &Path,
    animation: &Path,
    key_frames: &[KeyFrame],
) -> String {
    let s = lesson.spec();
    let mut o = String::new();
    let mut line = |text: &str| {
        o.push_str(text);
        o.push('\n');
    };
    preamble(lesson, lesson_file, animation, &mut line);
    line("## The run, step by step");
    line("");
    let mut pause = 0;
    for k in key_frames {
        if k.moment.pause {
            pause += 1;
            line(&format!(
                "**Pause {pause} at {:.1} s - predict:** {}",
                k.moment.at_s, k.moment.text
            ));
            line("");
            line("Your prediction: ______________________________________________");
        } else {
            line(&format!("**{:.1} s:** {}", k.moment.at_s, k.moment.text));
        }
        line("");
        line(&format!("![t = {:.2} s]({})", k.at_s, k.file));
        line("");
    }
    try_this_lines(lesson, lesson_file, &mut line);
    if !s.questions.is_empty() {
        line("## Questions");
        line("");
        for (i, q) in s.questions.iter().enumerate() {
            let unit = match q.op {
                Some(_) => "(yes or no)".to_string(),
                None => match unit_of(&q.metric) {
                    "" => "(a number)".to_string(),
                    u => format!("(in {u})"),
                },
            };
            line(&format!("{}. {} {unit}", i + 1, q.text.trim()));
            line("");
            line("   Answer: ____________________");
            line("");
        }
    }
    o
}

/// `answers.md`, the teacher's key: every pause with what happens, every "try this" with
/// its metric measured on its run and the lesson's, every question with its answer (units,
/// three significant figures), its check and why, and what the sandbox shows.
pub fn answer_key(
    lesson: &Lesson,
    answers: &[Evaluation],
    tries: &[Option<(Measured, Measured)>],
) -> String {
    let s = lesson.spec();
    let mut o = String::new();
    let mut line = |text: &str| {
        o.push_str(text);
        o.push('\n');
    };
    line(&format!("# {}: answers", s.title));
    line("");
    line(
        "For the teacher: the numbers are measured on the runs the lesson names, as `proxemic lesson` ran them.",
    );
    line("");
    if !s.pauses.is_empty() {
        line("## Pauses");
        line("");
        for (i, p) in s.pauses.iter().enumerate() {
            line(&format!("{}. At {:.1} s: {}", i + 1, p.at_s, p.ask.trim()));
            if !p.answer.trim().is_empty() {
                line(&format!("   - **{}**", p.answer.trim()));
            }
        }
        line("");
    }
    if !s.try_this.is_empty() {
        line("## Try this");
        line("");
        for (i, (t, m)) in s.try_this.iter().zip(tries).enumerate() {
            line(&format!("{}. {}", i + 1, t.text.trim()));
            if let (Some(metric), Some((changed, base))) = (&t.metric, m) {
                line(&format!(
                    "   - `{metric}`: **{}** with the change, {} in the lesson's run.",
                    with_unit(metric, changed),
                    with_unit(metric, base)
                ));
            }
            if !t.answer.trim().is_empty() {
                line(&format!("   - {}", t.answer.trim()));
            }
        }
        line("");
    }
    if !s.questions.is_empty() {
        line("## Questions");
        line("");
        for (q, a) in s.questions.iter().zip(answers) {
            line(&format!("{}. {}", a.question + 1, q.text.trim()));
            line(&format!(
                "   - Answer: **{}**{}",
                answer_of(q, a),
                if a.agrees {
                    String::new()
                } else {
                    format!(" (the lesson states {}; THE RUN DISAGREES)", stated_of(q))
                }
            ));
            line(&format!(
                "   - Checked on {}: `{}`, measured {}.",
                run_of(q),
                q.check_text(),
                with_unit(&q.metric, &a.measured)
            ));
            if !q.explain.trim().is_empty() {
                line(&format!("   - Why: {}", q.explain.trim()));
            }
        }
        line("");
    }
    if !s.sandbox.trim().is_empty() {
        line("## What the sandbox shows");
        line("");
        line(s.sandbox.trim());
        line("");
    }
    o
}
