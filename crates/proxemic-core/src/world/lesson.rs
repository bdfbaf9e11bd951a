//! `[lesson]`: a world file that teaches. Its title and what the student should learn, what
//! the paper claims and what the sandbox shows, timed captions (each may highlight a zone, a
//! person, a force or a trace), pauses where the student predicts, "try this" parameter
//! changes (dotted paths as in `sweep --set`) and questions checked against a run's metrics.
//! A plain `run` ignores the table; [`crate::lesson`] runs the lesson and evaluates it.
//! The format is documented in `docs/teaching.md`.

use super::error::{Problem, SpannedDoc};
use super::validate::Checker;
use super::{Role, WorldSpec};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `[lesson]` table.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LessonSpec {
    /// The lesson's title (drawn across the top of its animation).
    pub title: String,
    /// What the student should learn, one point per entry.
    #[serde(default)]
    pub learn: Vec<String>,
    /// What the paper claims about this scene.
    #[serde(default)]
    pub paper: String,
    /// What the sandbox shows.
    #[serde(default)]
    pub sandbox: String,
    /// Timed captions, in time order.
    #[serde(default)]
    pub captions: Vec<CaptionSpec>,
    /// Moments where the run stops and the student is asked to predict, in time order.
    #[serde(default)]
    pub pauses: Vec<PauseSpec>,
    /// Parameter changes for the student to try.
    #[serde(default)]
    pub try_this: Vec<TryThisSpec>,
    /// Questions whose answers are measured.
    #[serde(default)]
    pub questions: Vec<QuestionSpec>,
    /// Runs the prose quotes besides the lesson's own, by name: each a set of changes as a
    /// question's `set` (`{name/metric}` in the text reads one, [`crate::lesson::prose`]).
    #[serde(default)]
    pub runs: BTreeMap<String, BTreeMap<String, toml::Value>>,
    /// One of `runs` drawn beside the lesson's own in its animation and key frames (lesson
    /// 6: the diverging model plant beside the stable physics run).
    #[serde(default)]
    pub beside: Option<BesideSpec>,
}

/// `[lesson.beside]`: a run of `[lesson.runs]` shown in a panel of its own beside the
/// lesson's run, stepped to the same time, frozen after its last step where it diverges or
/// ends (a banner says when, from the run).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BesideSpec {
    /// The run's name in `[lesson.runs]`.
    pub run: String,
    /// The title of its panel.
    pub title: String,
    /// The title of the lesson run's panel.
    pub main_title: String,
}

/// A caption shown from `at_s` until the next caption's `at_s` (or the end).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CaptionSpec {
    /// When the caption appears, simulated seconds.
    pub at_s: f64,
    /// The caption's text (one line).
    pub text: String,
    /// What to draw attention to while the caption shows.
    #[serde(default)]
    pub highlight: Option<Highlight>,
}

/// One thing a caption points at; exactly one field is given.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Highlight {
    /// A zone round the target: `intimate`, `threshold` (rho < rho_d), `personal` or `social`.
    #[serde(default)]
    pub zone: Option<String>,
    /// A person, by `id`.
    #[serde(default)]
    pub person: Option<String>,
    /// A force, drawn as a labelled arrow from the robot: `interaction` (the repulsion F_i
    /// the follower feels from its target), `spring` (the impedance spring's pull k e
    /// towards the place behind the person) or `both`.
    #[serde(default)]
    pub force: Option<String>,
    /// An angle, drawn at the robot: `beta` (its heading against the target's).
    #[serde(default)]
    pub angle: Option<String>,
    /// A trace: `robot`, or a person's `id`.
    #[serde(default)]
    pub trace: Option<String>,
    /// A formation's o-space, by the formation's `id` (`[[formations]]`).
    #[serde(default)]
    pub formation: Option<String>,
}

/// The zones a caption can highlight.
pub const HIGHLIGHT_ZONES: [&str; 4] = ["intimate", "threshold", "personal", "social"];
/// The forces a caption can highlight.
pub const HIGHLIGHT_FORCES: [&str; 3] = ["interaction", "spring", "both"];
/// The angles a caption can highlight.
pub const HIGHLIGHT_ANGLES: [&str; 1] = ["beta"];

/// A pause: the run stops at `at_s` and asks the student to predict.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PauseSpec {
    /// When to stop, simulated seconds.
    pub at_s: f64,
    /// The question put to the student.
    pub ask: String,
    /// What happens next, for the teacher's key (placeholders give the measured numbers).
    #[serde(default)]
    pub answer: String,
}

/// A parameter change for the student to try.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TryThisSpec {
    /// What to try and what to look for.
    pub text: String,
    /// Dotted paths into the world file and their new values, as `sweep --set` takes them.
    pub set: BTreeMap<String, toml::Value>,
    /// The metric that answers it (a column as a question's `metric`), measured on the
    /// change's run and on the lesson's for the key.
    #[serde(default)]
    pub metric: Option<String>,
    /// What the change shows, for the teacher's key (placeholders give the measured numbers).
    #[serde(default)]
    pub answer: String,
}

/// How a question compares its metric with `value` (or `range`).
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
pub enum Comparison {
    /// Less than.
    #[serde(rename = "<")]
    Less,
    /// Less than or equal.
    #[serde(rename = "<=")]
    LessOrEqual,
    /// Greater than.
    #[serde(rename = ">")]
    Greater,
    /// Greater than or equal.
    #[serde(rename = ">=")]
    GreaterOrEqual,
    /// Within `range`, ends included.
    #[serde(rename = "between")]
    Between,
}

impl Comparison {
    /// The operator as written in a lesson.
    pub fn as_str(self) -> &'static str {
        match self {
            Comparison::Less => "<",
            Comparison::LessOrEqual => "<=",
            Comparison::Greater => ">",
            Comparison::GreaterOrEqual => ">=",
            Comparison::Between => "between",
        }
    }
}

/// The answer a lesson states: `"yes"`/`"no"` for a comparison, a number for a measurement.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(untagged)]
pub enum AnswerSpec {
    /// A measured number, within the question's `tolerance`.
    Number(f64),
    /// `yes` (the comparison holds) or `no`.
    Word(String),
}

/// A question: run the world (with `set` applied), read `metric`, and either compare it (a
/// yes/no answer) or give it (a number within `tolerance`).
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct QuestionSpec {
    /// The question as the student reads it.
    pub text: String,
    /// Parameter changes for the question's run (none: the lesson's own run).
    #[serde(default)]
    pub set: BTreeMap<String, toml::Value>,
    /// A column of the run's metrics (`proxemic sweep`'s names), e.g.
    /// `following.intimate_zone_entries`.
    pub metric: String,
    /// The comparison of a yes/no question.
    #[serde(default)]
    pub op: Option<Comparison>,
    /// What the metric is compared with (all comparisons but `between`).
    #[serde(default)]
    pub value: Option<f64>,
    /// `[low, high]` of `between`.
    #[serde(default)]
    pub range: Option<[f64; 2]>,
    /// The answer the lesson's text states.
    pub answer: AnswerSpec,
    /// How far the measured number may be from a numeric answer.
    #[serde(default)]
    pub tolerance: Option<f64>,
    /// Why the answer is what it is: shown once the student has answered.
    #[serde(default)]
    pub explain: String,
}

/// The most captions, pauses, changes or questions one lesson holds: a lesson is read in a
/// class period, and every question may cost a run.
pub const MAX_LESSON_ITEMS: usize = 64;

/// Checks `[lesson]`'s own values: times within the run, in order, highlights that exist,
/// questions whose metric exists and whose answer fits their comparison. Paths of `set` are
/// checked against the file's text by [`check_variants`].
pub(super) fn check(c: &mut Checker<'_, '_>, spec: &WorldSpec, lesson: &LessonSpec) {
    let duration_s = spec.run.duration_s;
    if lesson.title.trim().is_empty() {
        c.fail(
            "lesson.title",
            "the lesson has no title",
            "give a short title",
        );
    }
    for (name, n) in [
        ("captions", lesson.captions.len()),
        ("pauses", lesson.pauses.len()),
        ("try_this", lesson.try_this.len()),
        ("questions", lesson.questions.len()),
    ] {
        c.count_at_most(
            &format!("lesson.{name}"),
            n as u64,
            MAX_LESSON_ITEMS as u64,
            &format!("the number of {name}"),
            "a lesson is read in one class period",
        );
    }
    let times = |c: &mut Checker<'_, '_>, what: &str, at: &mut dyn Iterator<Item = f64>| {
        let mut last = f64::NEG_INFINITY;
        for (i, at_s) in at.enumerate() {
            let path = format!("lesson.{what}[{i}].at_s");
            if !c.finite(&path, at_s) {
                continue;
            }
            if !(0.0..=duration_s).contains(&at_s) {
                c.fail(
                    &path,
                    format!("{at_s} s is outside the run, which lasts {duration_s} s"),
                    format!("give a time from 0 to run.duration_s = {duration_s}"),
                );
            } else if at_s < last {
                c.fail(
                    &path,
                    format!("{at_s} s comes before the previous entry's {last} s"),
                    format!("list the {what} in time order"),
                );
            }
            last = last.max(at_s);
        }
    };
    times(c, "captions", &mut lesson.captions.iter().map(|k| k.at_s));
    times(c, "pauses", &mut lesson.pauses.iter().map(|p| p.at_s));
    for (i, k) in lesson.captions.iter().enumerate() {
        if k.text.trim().is_empty() {
            c.fail(
                &format!("lesson.captions[{i}].text"),
                "the caption is empty",
                "write the caption's text",
            );
        }
        if let Some(h) = &k.highlight {
            check_highlight(c, &format!("lesson.captions[{i}].highlight"), spec, h);
        }
    }
    for (i, p) in lesson.pauses.iter().enumerate() {
        if p.ask.trim().is_empty() {
            c.fail(
                &format!("lesson.pauses[{i}].ask"),
                "the pause asks nothing",
                "write what the student should predict",
            );
        }
    }
    for (i, t) in lesson.try_this.iter().enumerate() {
        if t.set.is_empty() {
            c.fail(
                &format!("lesson.try_this[{i}].set"),
                "the change sets nothing",
                "give at least one \"dotted.path\" = value",
            );
        }
    }
    for (i, q) in lesson.questions.iter().enumerate() {
        check_question(c, &format!("lesson.questions[{i}]"), q);
    }
    if let Some(b) = &lesson.beside {
        if !lesson.runs.contains_key(&b.run) {
            let names: Vec<&str> = lesson.runs.keys().map(String::as_str).collect();
            c.fail(
                "lesson.beside.run",
                format!("[lesson.runs] has no run {:?}", b.run),
                if names.is_empty() {
                    "define it in [lesson.runs] as name = { \"dotted.path\" = value }".into()
                } else {
                    format!("one of: {}", names.join(", "))
                },
            );
        }
        for (field, text) in [("title", &b.title), ("main_title", &b.main_title)] {
            if text.trim().is_empty() {
                c.fail(
                    &format!("lesson.beside.{field}"),
                    "the panel has no title",
                    "say which run the panel shows",
                );
            }
        }
    }
}

/// The problems of a lesson's questions that ask about a metric no run of the world gives:
/// `names` are the columns its runs have (`crate::lesson` knows them, from the metrics; the
/// world file does not). `text` is the world's source, so each problem points at its line.
pub fn question_metric_problems(spec: &WorldSpec, text: &str, names: &[String]) -> Vec<Problem> {
    let Some(lesson) = &spec.lesson else {
        return Vec::new();
    };
    let doc = SpannedDoc::parse(text);
    super::validate::problems_of(&doc, |c| {
        for (i, q) in lesson.questions.iter().enumerate() {
            check_metric_name(
                c,
                &format!("lesson.questions[{i}].metric"),
                &q.metric,
                names,
            );
        }
        for (i, t) in lesson.try_this.iter().enumerate() {
            if let Some(m) = &t.metric {
                check_metric_name(c, &format!("lesson.try_this[{i}].metric"), m, names);
            }
        }
    })
}

fn check_highlight(c: &mut Checker<'_, '_>, path: &str, spec: &WorldSpec, h: &Highlight) {
    let ids: Vec<&str> = spec.people.iter().map(|p| p.id.as_str()).collect();
    let given = [
        &h.zone,
        &h.person,
        &h.force,
        &h.trace,
        &h.angle,
        &h.formation,
    ]
    .iter()
    .filter(|f| f.is_some())
    .count();
    if given != 1 {
        c.fail(
            path,
            format!("a highlight names one thing, this one names {given}"),
            "write one of { zone = .. }, { person = .. }, { force = .. }, { trace = .. }, { angle = .. }, { formation = .. }",
        );
        return;
    }
    let has_target = spec.people.iter().any(|p| p.role == Role::Target);
    let mut one_of = |field: &str, value: &str, allowed: Vec<&str>| {
        if !allowed.contains(&value) {
            c.fail(
                &format!("{path}.{field}"),
                format!("the world has no {field} {value:?}"),
                if allowed.is_empty() {
                    format!("this world has nothing of the kind: remove the highlight or add the {field}")
                } else {
                    format!("one of: {}", allowed.join(", "))
                },
            );
        }
    };
    if let Some(z) = &h.zone {
        if has_target {
            one_of("zone", z, HIGHLIGHT_ZONES.to_vec());
        } else {
            one_of("zone", z, Vec::new());
        }
    }
    if let Some(p) = &h.person {
        one_of("person", p, ids.clone());
    }
    if let Some(f) = &h.force {
        one_of("force", f, HIGHLIGHT_FORCES.to_vec());
    }
    if let Some(t) = &h.trace {
        one_of("trace", t, std::iter::once("robot").chain(ids).collect());
    }
    if let Some(f) = &h.formation {
        one_of(
            "formation",
            f,
            spec.formations.iter().map(|f| f.id.as_str()).collect(),
        );
    }
    if let Some(a) = &h.angle {
        if has_target {
            one_of("angle", a, HIGHLIGHT_ANGLES.to_vec());
        } else {
            one_of("angle", a, Vec::new());
        }
    }
}

fn check_question(c: &mut Checker<'_, '_>, path: &str, q: &QuestionSpec) {
    if q.text.trim().is_empty() {
        c.fail(
            &format!("{path}.text"),
            "the question is empty",
            "write the question",
        );
    }
    match (&q.answer, q.op) {
        (AnswerSpec::Word(w), Some(op)) => {
            if w != "yes" && w != "no" {
                c.fail(
                    &format!("{path}.answer"),
                    format!("{w:?} is not an answer to a comparison"),
                    "write \"yes\" (the comparison holds) or \"no\"",
                );
            }
            match (op, q.value, q.range) {
                (Comparison::Between, _, Some([lo, hi])) => {
                    if c.finite(&format!("{path}.range[0]"), lo)
                        && c.finite(&format!("{path}.range[1]"), hi)
                        && lo > hi
                    {
                        c.fail(
                            &format!("{path}.range"),
                            format!("the range runs backwards, {lo} to {hi}"),
                            "write [low, high]",
                        );
                    }
                }
                (Comparison::Between, _, None) => c.fail(
                    &format!("{path}.op"),
                    "\"between\" needs a range",
                    "add range = [low, high]",
                ),
                (_, Some(v), None) => {
                    c.finite(&format!("{path}.value"), v);
                }
                (_, _, Some(_)) => c.fail(
                    &format!("{path}.range"),
                    format!("{:?} compares with a value, not a range", op.as_str()),
                    "use op = \"between\" with a range, or value = .. with this op",
                ),
                (_, None, None) => c.fail(
                    &format!("{path}.op"),
                    format!("{:?} needs a value to compare with", op.as_str()),
                    "add value = ..",
                ),
            }
        }
        (AnswerSpec::Word(w), None) => c.fail(
            &format!("{path}.answer"),
            format!("the answer {w:?} needs a comparison"),
            "add op = \"<\" | \"<=\" | \">\" | \">=\" | \"between\" with a value or range, or give a number as the answer",
        ),
        (AnswerSpec::Number(v), None) => {
            c.finite(&format!("{path}.answer"), *v);
            match q.tolerance {
                Some(t) => c.non_negative(&format!("{path}.tolerance"), t, "the tolerance"),
                None => c.fail(
                    &format!("{path}.answer"),
                    "a numeric answer needs a tolerance",
                    "add tolerance = .. (in the metric's unit)",
                ),
            }
        }
        (AnswerSpec::Number(_), Some(_)) => c.fail(
            &format!("{path}.answer"),
            "a comparison's answer is \"yes\" or \"no\", not a number",
            "write answer = \"yes\" or \"no\", or drop op to state the measured number",
        ),
    }
}

/// Whether a run of the world gives `metric` (one of `names`).
fn check_metric_name(c: &mut Checker<'_, '_>, path: &str, metric: &str, names: &[String]) {
    if let Some((why, help)) = unknown_metric(metric, names) {
        c.fail(path, why, help);
    }
}

/// Why `metric` is none of `names`, and what would be: `None` when it is one.
pub fn unknown_metric(metric: &str, names: &[String]) -> Option<(String, String)> {
    if !names.iter().any(|n| n == metric) {
        let root = metric.split('.').next().unwrap_or("");
        let near: Vec<&str> = names
            .iter()
            .filter(|n| n.starts_with(root) && !root.is_empty())
            .map(String::as_str)
            .take(24)
            .collect();
        return Some((
            format!("runs of this world have no metric {metric:?}"),
            if near.is_empty() {
                "use a column of summary.json's metrics as `proxemic sweep` names them, e.g. following.intimate_zone_entries".to_string()
            } else {
                format!("one of: {}", near.join(", "))
            },
        ));
    }
    None
}

/// Every field of the lesson that is prose a student reads (and so may hold placeholders),
/// by its path, e.g. `lesson.captions[2].text`.
pub fn prose_fields(lesson: &LessonSpec) -> Vec<(String, &str)> {
    let mut out: Vec<(String, &str)> = vec![("lesson.title".into(), lesson.title.as_str())];
    for (i, l) in lesson.learn.iter().enumerate() {
        out.push((format!("lesson.learn[{i}]"), l));
    }
    out.push(("lesson.paper".into(), &lesson.paper));
    out.push(("lesson.sandbox".into(), &lesson.sandbox));
    for (i, k) in lesson.captions.iter().enumerate() {
        out.push((format!("lesson.captions[{i}].text"), &k.text));
    }
    for (i, p) in lesson.pauses.iter().enumerate() {
        out.push((format!("lesson.pauses[{i}].ask"), &p.ask));
        out.push((format!("lesson.pauses[{i}].answer"), &p.answer));
    }
    for (i, t) in lesson.try_this.iter().enumerate() {
        out.push((format!("lesson.try_this[{i}].text"), &t.text));
        out.push((format!("lesson.try_this[{i}].answer"), &t.answer));
    }
    for (i, q) in lesson.questions.iter().enumerate() {
        out.push((format!("lesson.questions[{i}].text"), &q.text));
        out.push((format!("lesson.questions[{i}].explain"), &q.explain));
    }
    if let Some(b) = &lesson.beside {
        out.push(("lesson.beside.title".into(), &b.title));
        out.push(("lesson.beside.main_title".into(), &b.main_title));
    }
    out
}

/// A problem inside a prose field: the piece of its text (`raw`, found in the field's source
/// after the field's earlier problems), what is wrong and what would be valid.
#[derive(Debug, Clone)]
pub struct ProseProblem {
    /// The offending text as it stands in the field.
    pub raw: String,
    /// What is wrong.
    pub message: String,
    /// What would be valid.
    pub help: String,
}

/// The problems `check` finds in each prose field of the lesson ([`prose_fields`]), each
/// placed at its own text in `text`, the world's source, so that it names line and column.
pub fn prose_problems(
    spec: &WorldSpec,
    text: &str,
    mut check: impl FnMut(&str) -> Vec<ProseProblem>,
) -> Vec<Problem> {
    let Some(lesson) = &spec.lesson else {
        return Vec::new();
    };
    let doc = SpannedDoc::parse(text);
    let mut out = Vec::new();
    for (path, field) in prose_fields(lesson) {
        let span = doc.span_of(&path);
        let mut from = span.start;
        for p in check(field) {
            let source = doc.source();
            // The piece as written; a field with escapes may not hold it verbatim, and then
            // the problem points at the field.
            let at = source
                .get(from..span.end)
                .and_then(|s| s.find(&p.raw))
                .map(|i| from + i);
            let place = match at {
                Some(i) => {
                    from = i + p.raw.len();
                    i..i + p.raw.len()
                }
                None => span.clone(),
            };
            out.push(doc.problem(&path, place, p.message, Some(p.help)));
        }
    }
    out
}

/// Changes of a world: dotted paths of its file and their new values, as `sweep --set`
/// takes them.
pub type Changes = BTreeMap<String, toml::Value>;

/// The world text with `set` applied (`[lesson]` left out), as a sweep job makes it and
/// `proxemic run --set` runs it. A
/// change of `controller.kind` drops the parameter tables of the other kinds
/// ([`super::set_path`]), so that a lesson can switch followers in one line.
pub fn variant_text(text: &str, set: &Changes) -> Result<String, VariantError> {
    let mut doc: toml::Table = toml::from_str(text).map_err(VariantError::Parse)?;
    doc.remove("lesson");
    for (path, value) in set {
        super::set_path(&mut doc, path, value.clone())?;
    }
    Ok(toml::to_string(&doc)?)
}

/// Why a lesson's change could not be applied to the world's text.
#[derive(Debug, thiserror::Error)]
pub enum VariantError {
    /// The world's text is not TOML (the message alone: the world's own check names the place).
    #[error("{}", .0.message())]
    Parse(toml::de::Error),
    /// A dotted path leads nowhere in the world.
    #[error(transparent)]
    Path(#[from] super::SetPathError),
    /// The changed document cannot be written back as TOML.
    #[error(transparent)]
    Write(#[from] toml::ser::Error),
}

/// Checks that every `set` of the lesson makes a valid world from the file's `text`.
pub(super) fn check_variants(c: &mut Checker<'_, '_>, text: &str, lesson: &LessonSpec) {
    let sets = lesson
        .try_this
        .iter()
        .enumerate()
        .map(|(i, t)| (format!("lesson.try_this[{i}].set"), &t.set))
        .chain(
            lesson
                .questions
                .iter()
                .enumerate()
                .map(|(i, q)| (format!("lesson.questions[{i}].set"), &q.set)),
        )
        .chain(
            lesson
                .runs
                .iter()
                .map(|(name, set)| (format!("lesson.runs.{name}"), set)),
        );
    for (path, set) in sets {
        if set.is_empty() {
            continue;
        }
        let why = match variant_text(text, set) {
            Err(why) => why.to_string(),
            Ok(variant) => match super::World::from_source("variant", &variant) {
                Ok(_) => continue,
                Err(e) => e
                    .problems()
                    .first()
                    .map_or_else(|| e.to_string(), |p| format!("{}: {}", p.path, p.message)),
            },
        };
        c.fail(
            &path,
            format!("this change does not make a valid world: {why}"),
            "use dotted paths of the world file, as `proxemic sweep --set` takes them",
        );
    }
}
