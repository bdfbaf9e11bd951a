//! Lessons: a world file with a `[lesson]` table ([`crate::world::lesson`]), read once and
//! then asked what a class or a viewer needs: the caption at time t, the pauses, the world
//! of a "try this" change, and each question's answer measured on a finished run.
//!
//! A question's run is an ordinary headless run of the world with the question's `set`
//! applied (as a sweep job makes it), so its answer is what `proxemic run` would measure.
//!
//! Numbers in a lesson's prose are placeholders ([`prose`]) filled from its runs
//! ([`Lesson::measure`], [`Lesson::filled`]): the text follows the follower it describes.
//!
//! [`handout`] writes a rendered lesson's `handout.md` from its key frames and answers, and
//! the student's worksheet with the teacher's key.

use crate::experiment::{metric_columns, metric_names};
use crate::proxemics;
use crate::record::{RecordError, RunOptions, Summary, run_metrics, run_metrics_observed};
use crate::sim::Sim;
use crate::view::{Traces, build_frame, force_arrow_tip, person_label};
use crate::world::lesson::{
    AnswerSpec, CaptionSpec, Comparison, Highlight, LessonSpec, PauseSpec, ProseProblem,
    QuestionSpec, prose_problems, unknown_metric, variant_text,
};
use crate::world::{World, WorldError, WorldSpec};
use proxemic_frame::{Disc, Frame, Label, Layers, Polyline, Rgba, palette};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

mod beside;
mod handout;
pub mod plots;
pub mod prose;

pub use beside::{BesideRun, divergence_banner};
pub use handout::{
    KeyFrame, PAUSE_HOLD_S, answer_key, command, handout, significant, unit_of, with_unit,
    worksheet,
};
pub use prose::{Placeholder, Quantity, TraceTable};

/// Reads and validates a world file as `proxemic check` does: [`World::load`], and for a
/// lesson also its questions' metrics against the columns its runs give.
pub fn load_world(path: impl AsRef<Path>) -> Result<World, WorldError> {
    let path = path.as_ref();
    let text = std::fs::read_to_string(path).map_err(|source| WorldError::Io {
        file: path.to_path_buf(),
        source,
    })?;
    world_from_source(path, &text)
}

/// [`World::from_source`], and for a lesson its questions' metrics checked against the
/// columns its runs give ([`metric_names`]): the world does not know the metrics, which sit
/// above it, so this check lives here. Its problems join the world's own, in source order.
pub fn world_from_source(file: impl AsRef<Path>, text: &str) -> Result<World, WorldError> {
    let file = file.as_ref();
    let loaded = World::from_source(file, text);
    // A text that does not parse has no questions to check (the world's error says why).
    let Ok(spec) = toml::from_str::<WorldSpec>(text) else {
        return loaded;
    };
    let names = metric_names(&spec);
    let mut more = crate::world::lesson::question_metric_problems(&spec, text, &names);
    let columns = loaded.as_ref().ok().and_then(trace_column_names);
    if let Some(lesson) = &spec.lesson {
        more.extend(prose_problems(&spec, text, |field| {
            placeholder_problems(lesson, field, &names, columns.as_deref())
        }));
    }
    if more.is_empty() {
        return loaded;
    }
    let mut problems = match loaded {
        Ok(_) => Vec::new(),
        Err(WorldError::Invalid { problems, .. }) => problems,
        Err(e) => return Err(e),
    };
    problems.extend(more);
    // Stable: problems at one place keep the order in which they were found.
    problems.sort_by_key(|p| p.span.start);
    Err(WorldError::Invalid {
        file: file.to_path_buf(),
        source_text: std::sync::Arc::from(text),
        problems,
    })
}

/// The trace columns a run of `world` writes (`None` when it cannot be built here, as with
/// an external controller: then trace placeholders are checked when the lesson runs).
fn trace_column_names(world: &World) -> Option<Vec<String>> {
    let sim = Sim::with_controllers(world.clone(), Default::default()).ok()?;
    Some(crate::record::columns(&sim))
}

/// The problems of the placeholders in `field`, one prose field of `lesson`: syntax, runs
/// the lesson does not define, metrics and trace columns its runs do not give.
fn placeholder_problems(
    lesson: &LessonSpec,
    field: &str,
    metrics: &[String],
    columns: Option<&[String]>,
) -> Vec<ProseProblem> {
    let syntax = "a placeholder is {metric:.2f}, {run/metric}, {trace.COLUMN@T} or {min trace.COLUMN@A..B} (docs/teaching.md)";
    let found = match prose::placeholders(field) {
        Ok(p) => p,
        Err(bad) => {
            return vec![ProseProblem {
                raw: bad.raw,
                message: format!("this placeholder does not parse: {}", bad.why),
                help: syntax.into(),
            }];
        }
    };
    let mut out = Vec::new();
    for p in found {
        let problem = |message: String, help: String| ProseProblem {
            raw: p.raw.clone(),
            message,
            help,
        };
        if let Some(run) = &p.run
            && run_set(lesson, run).is_none()
        {
            let mut names: Vec<String> = lesson.runs.keys().cloned().collect();
            names.extend((1..=lesson.try_this.len()).map(|n| format!("try{n}")));
            out.push(problem(
                format!("the placeholder {} names no run {run:?}", p.raw),
                if names.is_empty() {
                    "define it in [lesson.runs] as name = { \"dotted.path\" = value }".into()
                } else {
                    format!(
                        "one of: {} (or define it in [lesson.runs])",
                        names.join(", ")
                    )
                },
            ));
            continue;
        }
        match &p.quantity {
            Quantity::Metric(m) => {
                if let Some((why, help)) = unknown_metric(m, metrics) {
                    out.push(problem(format!("the placeholder {}: {why}", p.raw), help));
                }
            }
            Quantity::Given(_) => {}
            Quantity::Trace { column, .. } => {
                if let Some(columns) = columns
                    && !columns.iter().any(|c| c == column)
                {
                    out.push(problem(
                        format!(
                            "the placeholder {}: the trace has no column {column:?}",
                            p.raw
                        ),
                        format!("one of: {}", columns.join(", ")),
                    ));
                }
            }
        }
    }
    out
}

/// The changes of the run named `name` in a placeholder: one of `[lesson.runs]`, or `tryN`,
/// the N-th "try this".
fn run_set<'a>(lesson: &'a LessonSpec, name: &str) -> Option<&'a BTreeMap<String, toml::Value>> {
    if let Some(set) = lesson.runs.get(name) {
        return Some(set);
    }
    let n: usize = name.strip_prefix("try")?.parse().ok()?;
    lesson.try_this.get(n.checked_sub(1)?).map(|t| &t.set)
}

/// A finished run of a lesson: its metrics and its trace.
#[derive(Debug, Clone)]
pub struct LessonRun {
    /// What `summary.json` would hold.
    pub summary: Summary,
    /// What `trace.csv` would hold.
    pub trace: TraceTable,
}

/// Every run a lesson quotes or asks about, each distinct set of changes once: the lesson's
/// own (no changes), its `[lesson.runs]`, its "try this" changes and its questions' runs.
#[derive(Debug, Clone)]
pub struct Measurements(pub Vec<(BTreeMap<String, toml::Value>, LessonRun)>);

impl Measurements {
    /// The run with the changes `set` (none: the lesson's own).
    pub fn of(&self, set: &BTreeMap<String, toml::Value>) -> Option<&LessonRun> {
        self.0.iter().find(|(s, _)| s == set).map(|(_, r)| r)
    }

    /// The lesson's own run.
    pub fn base(&self) -> &LessonRun {
        self.of(&BTreeMap::new())
            .expect("measurements always hold the lesson's own run")
    }

    /// The summaries by their changes, as the questions take them.
    pub fn question_runs(&self) -> QuestionRuns {
        QuestionRuns(
            self.0
                .iter()
                .map(|(s, r)| (s.clone(), r.summary.clone()))
                .collect(),
        )
    }
}

/// A metric or trace value of `run`, as a placeholder or a try-this asks for it.
fn quantity_of(run: &LessonRun, q: &Quantity) -> Result<Measured, String> {
    match q {
        Quantity::Given(text) => Ok(Measured::Text(text.clone())),
        Quantity::Metric(m) => metric_columns(&run.summary)
            .iter()
            .find(|(k, _)| k == m)
            .map(|(_, v)| parse_measured(v))
            .ok_or_else(|| format!("the run's metrics have no {m:?}")),
        Quantity::Trace {
            agg,
            column,
            condition,
            when,
        } => Ok(run
            .trace
            .evaluate(*agg, column, *condition, *when)?
            .map_or(Measured::Never, Measured::Number)),
    }
}

/// `m` as a placeholder writes it: `decimals` decimals, else as the handout prints a metric.
fn placeholder_text(m: &Measured, decimals: Option<usize>) -> String {
    match (m, decimals) {
        (Measured::Number(v), Some(d)) => {
            let s = format!("{v:.d$}");
            // No "-0.00".
            if s.trim_start_matches('-')
                .chars()
                .all(|c| c == '0' || c == '.')
            {
                s.trim_start_matches('-').to_string()
            } else {
                s
            }
        }
        _ => m.to_string(),
    }
}

/// Why a lesson could not be read, changed, run or evaluated.
#[derive(Debug, thiserror::Error)]
pub enum LessonError {
    /// The file is not a valid world (its `[lesson]` included).
    #[error(transparent)]
    World(#[from] WorldError),
    /// The world has no `[lesson]` table (no error value: the file is a valid world).
    #[error("{}: this world is not a lesson: it has no [lesson] table (docs/teaching.md describes one)", file.display())]
    NotALesson {
        /// The file.
        file: PathBuf,
    },
    /// A change (`set`) does not make a valid world (text: the cause is the edit, named).
    #[error("{}: {what}: {why}", file.display())]
    Variant {
        /// The lesson file.
        file: PathBuf,
        /// Which change, e.g. `lesson.questions[2].set`.
        what: String,
        /// Why its world is not valid.
        why: String,
    },
    /// A run failed.
    #[error(transparent)]
    Run(#[from] RecordError),
    /// The prose's placeholders could not be filled from the runs (each problem at its
    /// place in the file).
    #[error(transparent)]
    Prose(WorldError),
    /// The run's metrics lack the question's metric (no error value: the run succeeded).
    #[error("{what}: the run's metrics have no {metric:?}")]
    NoMetric {
        /// Which question, e.g. `lesson.questions[2]`.
        what: String,
        /// The metric asked for.
        metric: String,
    },
}

/// A metric as a run measured it.
#[derive(Debug, Clone, PartialEq)]
pub enum Measured {
    /// A number (a flag counts as 1 for true, 0 for false).
    Number(f64),
    /// No value: what it measures never happened (a settling time of a run that never
    /// settled, the divergence time of a run that did not diverge).
    Never,
    /// A word (the `outcome`, a controller's name).
    Text(String),
}

impl std::fmt::Display for Measured {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            // Four significant decimals: what the handout prints and the lessons state.
            Measured::Number(v) if v.fract() == 0.0 && v.abs() < 1e15 => write!(f, "{v}"),
            Measured::Number(v) => write!(f, "{v:.4}"),
            Measured::Never => write!(f, "never"),
            Measured::Text(s) => write!(f, "{s}"),
        }
    }
}

/// A question's answer as measured, beside the one the lesson states.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The question's index in `[lesson].questions`.
    pub question: usize,
    /// The metric's value in the question's run.
    pub measured: Measured,
    /// The answer the run gives: `yes`/`no` for a comparison, else the measured number.
    pub measured_answer: String,
    /// The answer the lesson states.
    pub stated_answer: String,
    /// Whether the two agree (a number within the question's tolerance).
    pub agrees: bool,
}

/// A moment worth a key frame: a caption or a pause.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyMoment {
    /// When, simulated seconds.
    pub at_s: f64,
    /// The caption's text or the pause's question.
    pub text: String,
    /// Whether it is a pause (else a caption).
    pub pause: bool,
}

/// A lesson: its world and the text it was read from.
#[derive(Debug, Clone)]
pub struct Lesson {
    world: World,
    text: String,
    /// `--set` changes made to the shipped lesson's world ([`Lesson::with_set`]): applied
    /// before each variant's own.
    changes: BTreeMap<String, toml::Value>,
}

impl Lesson {
    /// Reads a lesson file: a valid world with a `[lesson]` table.
    pub fn load(path: impl AsRef<Path>) -> Result<Lesson, LessonError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| WorldError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        Lesson::from_source(path, &text)
    }

    /// Parses lesson text; `file` names it in errors.
    pub fn from_source(file: impl AsRef<Path>, text: &str) -> Result<Lesson, LessonError> {
        let world = world_from_source(file, text)?;
        if world.spec.lesson.is_none() {
            return Err(LessonError::NotALesson { file: world.file });
        }
        Ok(Lesson {
            world,
            text: text.to_string(),
            changes: BTreeMap::new(),
        })
    }

    /// The world the lesson runs.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The `[lesson]` table.
    pub fn spec(&self) -> &LessonSpec {
        self.world
            .spec
            .lesson
            .as_ref()
            .expect("a Lesson is made only from a world with [lesson]")
    }

    /// The lesson's title.
    pub fn title(&self) -> &str {
        &self.spec().title
    }

    /// The caption showing at `t_s`: the last whose `at_s` is at or before it.
    pub fn caption_at(&self, t_s: f64) -> Option<&CaptionSpec> {
        self.spec().captions.iter().rev().find(|c| c.at_s <= t_s)
    }

    /// The pauses, in time order.
    pub fn pauses(&self) -> &[PauseSpec] {
        &self.spec().pauses
    }

    /// The first pause in `(from_s, to_s]`: where a viewer stepping from `from_s` to `to_s`
    /// stops.
    pub fn pause_between(&self, from_s: f64, to_s: f64) -> Option<&PauseSpec> {
        self.pauses()
            .iter()
            .find(|p| p.at_s > from_s && p.at_s <= to_s)
    }

    /// Every caption and pause in time order (a caption before a pause at the same time).
    pub fn key_moments(&self) -> Vec<KeyMoment> {
        let s = self.spec();
        let mut out: Vec<KeyMoment> = s
            .captions
            .iter()
            .map(|c| KeyMoment {
                at_s: c.at_s,
                text: c.text.clone(),
                pause: false,
            })
            .chain(s.pauses.iter().map(|p| KeyMoment {
                at_s: p.at_s,
                text: p.ask.clone(),
                pause: true,
            }))
            .collect();
        out.sort_by(|a, b| a.at_s.total_cmp(&b.at_s).then(a.pause.cmp(&b.pause)));
        out
    }

    /// The world with `set` applied (dotted paths as `sweep --set` takes them), without its
    /// `[lesson]`; `what` names the change in errors.
    pub fn variant(
        &self,
        what: &str,
        set: &BTreeMap<String, toml::Value>,
    ) -> Result<World, LessonError> {
        if set.is_empty() && self.changes.is_empty() {
            return Ok(self.world.clone());
        }
        let failed = |why: String| LessonError::Variant {
            file: self.world.file.clone(),
            what: what.to_string(),
            why,
        };
        let mut all = self.changes.clone();
        all.extend(set.iter().map(|(k, v)| (k.clone(), v.clone())));
        let text = variant_text(&self.text, &all).map_err(|e| failed(e.to_string()))?;
        let name = format!("{} [{what}]", self.world.file.display());
        let mut world = World::from_source(name, &text).map_err(|e| failed(e.to_string()))?;
        // The variant keeps the lesson's name for its summary.
        world.spec.name = Some(self.world.name());
        Ok(world)
    }

    /// The world of "try this" number `index`.
    pub fn try_this(&self, index: usize) -> Result<World, LessonError> {
        let t = &self.spec().try_this[index];
        self.variant(&format!("lesson.try_this[{index}].set"), &t.set)
    }

    /// The world question `index` runs.
    pub fn question_world(&self, index: usize) -> Result<World, LessonError> {
        let q = &self.spec().questions[index];
        self.variant(&format!("lesson.questions[{index}].set"), &q.set)
    }

    /// The lesson with `set` applied to its world (dotted paths, as `proxemic lesson --set`
    /// takes them): its runs, questions and changes then start from the changed world (a
    /// change's own `set` applied after it).
    pub fn with_set(&self, set: &BTreeMap<String, toml::Value>) -> Result<Lesson, LessonError> {
        let mut changes = self.changes.clone();
        changes.extend(set.iter().map(|(k, v)| (k.clone(), v.clone())));
        let mut lesson = Lesson {
            changes,
            ..self.clone()
        };
        let mut world = lesson.variant("--set", &BTreeMap::new())?;
        world.spec.lesson = self.world.spec.lesson.clone();
        lesson.world = world;
        Ok(lesson)
    }

    /// The `--set` changes made to the shipped lesson ([`Lesson::with_set`]).
    pub fn changes(&self) -> &BTreeMap<String, toml::Value> {
        &self.changes
    }

    /// Every run the lesson needs, in parallel on rayon's pool, each distinct set of changes
    /// once: its own, its `[lesson.runs]`, its "try this" changes and its questions'.
    pub fn measure(&self) -> Result<Measurements, LessonError> {
        let s = self.spec();
        let mut sets: Vec<(String, &BTreeMap<String, toml::Value>)> = Vec::new();
        let empty = BTreeMap::new();
        let all = std::iter::once(("lesson".to_string(), &empty))
            .chain(
                s.runs
                    .iter()
                    .map(|(n, set)| (format!("lesson.runs.{n}"), set)),
            )
            .chain(
                s.try_this
                    .iter()
                    .enumerate()
                    .map(|(i, t)| (format!("lesson.try_this[{i}].set"), &t.set)),
            )
            .chain(
                s.questions
                    .iter()
                    .enumerate()
                    .map(|(i, q)| (format!("lesson.questions[{i}].set"), &q.set)),
            );
        for (what, set) in all {
            if sets.iter().all(|(_, s)| *s != set) {
                sets.push((what, set));
            }
        }
        let runs: Vec<Result<LessonRun, LessonError>> = sets
            .par_iter()
            .map(|(what, set)| {
                let world = self.variant(what, set)?;
                let mut trace = TraceTable::default();
                let summary = run_metrics_observed(world, RunOptions::default(), &mut trace)?;
                Ok(LessonRun { summary, trace })
            })
            .collect();
        let runs = runs.into_iter().collect::<Result<Vec<_>, _>>()?;
        Ok(Measurements(
            sets.into_iter().map(|(_, s)| s.clone()).zip(runs).collect(),
        ))
    }

    /// The value of placeholder `p` in `m`.
    pub fn placeholder_value(&self, p: &Placeholder, m: &Measurements) -> Result<Measured, String> {
        let empty = BTreeMap::new();
        let set = match &p.run {
            None => &empty,
            Some(name) => run_set(self.spec(), name).ok_or_else(|| format!("no run {name:?}"))?,
        };
        let run = m
            .of(set)
            .ok_or_else(|| "that run was not measured".to_string())?;
        quantity_of(run, &p.quantity)
    }

    /// The lesson with every placeholder of its prose filled from `m` (see [`prose`]); a
    /// placeholder that cannot be filled is an error at its line and column.
    pub fn filled(&self, m: &Measurements) -> Result<Lesson, LessonError> {
        let fill = |text: &str| {
            prose::fill(text, |p| {
                self.placeholder_value(p, m)
                    .map(|v| placeholder_text(&v, p.decimals))
            })
        };
        let problems = prose_problems(&self.world.spec, &self.text, |field| match fill(field) {
            Ok(_) => Vec::new(),
            Err(bad) => vec![ProseProblem {
                raw: bad.raw.clone(),
                message: format!("the placeholder {} cannot be filled: {}", bad.raw, bad.why),
                help: "name a metric or trace column the run gives".into(),
            }],
        });
        if !problems.is_empty() {
            return Err(LessonError::Prose(WorldError::Invalid {
                file: self.world.file.clone(),
                source_text: std::sync::Arc::from(self.text.as_str()),
                problems,
            }));
        }
        let done = |text: &mut String| {
            *text = fill(text).expect("every placeholder was filled above");
        };
        let mut lesson = self.clone();
        let spec = lesson
            .world
            .spec
            .lesson
            .as_mut()
            .expect("a Lesson is made only from a world with [lesson]");
        done(&mut spec.title);
        spec.learn.iter_mut().for_each(done);
        done(&mut spec.paper);
        done(&mut spec.sandbox);
        spec.captions.iter_mut().for_each(|c| done(&mut c.text));
        for p in &mut spec.pauses {
            done(&mut p.ask);
            done(&mut p.answer);
        }
        for t in &mut spec.try_this {
            done(&mut t.text);
            done(&mut t.answer);
        }
        for q in &mut spec.questions {
            done(&mut q.text);
            done(&mut q.explain);
        }
        if let Some(b) = &mut spec.beside {
            done(&mut b.title);
            done(&mut b.main_title);
        }
        Ok(lesson)
    }

    /// Each "try this" that names its metric: the metric on the change's run and on the
    /// lesson's own, from `m`.
    pub fn try_answers(&self, m: &Measurements) -> Vec<Option<(Measured, Measured)>> {
        self.spec()
            .try_this
            .iter()
            .map(|t| {
                let metric = Quantity::Metric(t.metric.clone()?);
                let changed = quantity_of(m.of(&t.set)?, &metric).ok()?;
                let base = quantity_of(m.base(), &metric).ok()?;
                Some((changed, base))
            })
            .collect()
    }

    /// Question `index` answered from `summary`, a finished run of [`Lesson::question_world`].
    pub fn evaluate(&self, index: usize, summary: &Summary) -> Result<Evaluation, LessonError> {
        let q = &self.spec().questions[index];
        let columns = metric_columns(summary);
        let raw = columns
            .iter()
            .find(|(k, _)| *k == q.metric)
            .map(|(_, v)| v.as_str())
            .ok_or_else(|| LessonError::NoMetric {
                what: format!("lesson.questions[{index}]"),
                metric: q.metric.clone(),
            })?;
        let measured = parse_measured(raw);
        Ok(judge(index, q, measured))
    }

    /// Every question answered, each from its own run (the lesson's own run is `base` when
    /// given, else run here); distinct runs go in parallel on rayon's pool.
    pub fn answer_questions(&self, base: Option<&Summary>) -> Result<Vec<Evaluation>, LessonError> {
        let runs = self.run_questions(base.is_none())?;
        self.answers(base, &runs)
    }

    /// The runs the questions need, each distinct `set` once, in parallel; the lesson's own
    /// run (for questions without `set`) only with `with_base`.
    pub fn run_questions(&self, with_base: bool) -> Result<QuestionRuns, LessonError> {
        let questions = &self.spec().questions;
        let mut sets: Vec<usize> = Vec::new();
        for (i, q) in questions.iter().enumerate() {
            let first = sets.iter().all(|&j| questions[j].set != q.set);
            if first && (with_base || !q.set.is_empty()) {
                sets.push(i);
            }
        }
        let runs: Vec<Result<Summary, LessonError>> = sets
            .par_iter()
            .map(|&i| Ok(run_metrics(self.question_world(i)?, RunOptions::default())?))
            .collect();
        let runs = runs.into_iter().collect::<Result<Vec<_>, _>>()?;
        Ok(QuestionRuns(
            sets.into_iter()
                .map(|i| questions[i].set.clone())
                .zip(runs)
                .collect(),
        ))
    }

    /// Every question answered from `runs`, and from `base` (the lesson's own run) where
    /// `runs` lacks it.
    pub fn answers(
        &self,
        base: Option<&Summary>,
        runs: &QuestionRuns,
    ) -> Result<Vec<Evaluation>, LessonError> {
        self.spec()
            .questions
            .iter()
            .enumerate()
            .map(|(i, q)| {
                let found = runs.0.iter().find(|(set, _)| *set == q.set).map(|(_, s)| s);
                let summary = match (found, base) {
                    (Some(s), _) => s,
                    (None, Some(b)) if q.set.is_empty() => b,
                    _ => {
                        return Err(LessonError::NoMetric {
                            what: format!("lesson.questions[{i}]"),
                            metric: q.metric.clone(),
                        });
                    }
                };
                self.evaluate(i, summary)
            })
            .collect()
    }
}

/// The finished runs of a lesson's questions, by their `set`.
#[derive(Debug, Clone)]
pub struct QuestionRuns(pub Vec<(BTreeMap<String, toml::Value>, Summary)>);

/// The colour highlights are drawn in: black, which no zone, person or trace uses as a
/// fill, in a thick dashed ring that reads under colour blindness too.
const HIGHLIGHT: Rgba = palette::BLACK;

impl Lesson {
    /// The frame of `sim` as the lesson shows it at its time: [`build_frame`]'s shapes, the
    /// lesson's title, the caption showing now and what that caption highlights.
    pub fn frame(&self, sim: &Sim, layers: &Layers, traces: Option<&Traces>) -> Frame {
        let mut frame = build_frame(sim, layers, traces);
        frame.title = Some(self.title().to_string());
        if let Some(caption) = self.caption_at(sim.time_s()) {
            frame.caption = Some(caption.text.clone());
            if let Some(h) = &caption.highlight {
                push_highlight(&mut frame, sim, traces, h);
                // A highlighted person is named even in a crowd too large for every label.
                let highlighted = h
                    .person
                    .as_deref()
                    .and_then(|id| sim.people().iter().find(|p| p.id == id));
                if let (Some(p), true, true) = (highlighted, layers.labels, layers.people)
                    && !frame.labels.iter().any(|l| l.text == p.id)
                {
                    frame.labels.insert(0, person_label(p));
                }
            }
        }
        frame
    }
}

/// The scale of a highlighted force's arrow, newtons per metre of arrow.
pub const HIGHLIGHT_N_PER_M: f64 = 0.5;

/// Draws `h` over `frame`: a dashed ring round a zone, a person or an o-space, the force arrow drawn
/// thick, or a trace redrawn thick.
pub fn push_highlight(frame: &mut Frame, sim: &Sim, traces: Option<&Traces>, h: &Highlight) {
    let ring = |frame: &mut Frame, c: [f64; 2], r: f64| {
        frame.discs.push(Disc {
            center_in_world_m: c,
            radius_m: r,
            fill: Rgba::NONE,
            stroke: HIGHLIGHT,
            stroke_px: 3.0,
            dashes: 32,
            mark: None,
        });
    };
    let person = |id: &str| sim.people().iter().position(|p| p.id == id);
    if let (Some(zone), Some(t)) = (&h.zone, sim.target_index()) {
        let r = match zone.as_str() {
            "intimate" => proxemics::INTIMATE_M,
            "personal" => proxemics::PERSONAL_M,
            "social" => proxemics::SOCIAL_M,
            _ => sim.world().spec.controller.rho_d_m(),
        };
        ring(frame, sim.people()[t].motion.pose.position(), r);
    }
    if let Some(i) = h.person.as_deref().and_then(person) {
        let p = &sim.people()[i];
        ring(frame, p.motion.pose.position(), p.radius_m + 0.15);
    }
    if let Some(id) = &h.formation
        && let Some(o) = sim
            .world()
            .spec
            .o_spaces()
            .into_iter()
            .find(|o| &o.id == id)
    {
        ring(frame, o.center_in_world_m, o.radius_m);
    }
    let from = sim.robot_state().pose.position();
    // The follower's forces are fractions of a newton: at the force layer's 50 N per metre
    // they would hide under the robot, so a highlighted one is drawn at 0.5 N per metre.
    let n_per_m = HIGHLIGHT_N_PER_M;
    let labelled_arrow = |frame: &mut Frame, force: [f64; 2], name: &str| {
        let to = force_arrow_tip(from, force, n_per_m);
        frame.arrow(from, to, 6.0, 0.25, HIGHLIGHT);
        frame.labels.insert(
            0,
            Label {
                text: format!("{name} {:.2} N", force[0].hypot(force[1])),
                color: HIGHLIGHT,
                anchors_in_world_m: vec![to],
                clearance_m: 0.1,
            },
        );
    };
    let force = h.force.as_deref();
    if matches!(force, Some("interaction" | "both"))
        && let Some(f) = sim.output().diagnostics.interaction_force_n
    {
        labelled_arrow(frame, f, "repulsion F_i");
    }
    if matches!(force, Some("spring" | "both"))
        && let Some(f) = spring_force_n(sim)
    {
        labelled_arrow(frame, f, "spring k e");
    }
    if h.angle.as_deref() == Some("beta")
        && let Some(t) = sim.target_index()
    {
        push_beta(frame, sim, t);
    }
    if let (Some(who), Some(traces)) = (&h.trace, traces) {
        let trace = match who.as_str() {
            "robot" => Some(&traces.robot),
            id => person(id).and_then(|i| traces.people.get(i)),
        };
        if let Some(t) = trace.filter(|t| t.len() >= 2) {
            frame.polylines.push(Polyline {
                points_in_world_m: t.iter().map(|(_, p)| *p).collect(),
                alphas: vec![1.0; t.len()],
                color: HIGHLIGHT.with_alpha(0.7),
                width_px: 5.0,
            });
        }
    }
}

/// The impedance spring's pull on the robot now, `k R(theta) e` in the world frame, N: the
/// stiffness times the position error towards the place behind the person (the paper's
/// followers only; `None` for others).
pub fn spring_force_n(sim: &Sim) -> Option<[f64; 2]> {
    use crate::control::ControllerKind;
    let spec = sim.world().spec.controller_of(0);
    let k = match spec.kind {
        ControllerKind::Impedance => spec.impedance.clone().unwrap_or_default().stiffness_npm,
        ControllerKind::ImpedancePlus => spec.impedance_plus.unwrap_or_default().stiffness_npm,
        _ => return None,
    };
    let [ex, ey] = sim.output().diagnostics.position_error_in_robot_m?;
    let theta = sim.robot_state().pose.theta_rad;
    let (c, s) = (theta.cos(), theta.sin());
    Some([k * (c * ex - s * ey), k * (s * ex + c * ey)])
}

/// Beta as an angle at the robot: the robot's heading (black) and the target's (blue, moved
/// to the robot), an arc between them and a label with its size.
fn push_beta(frame: &mut Frame, sim: &Sim, target: usize) {
    let at = sim.robot_state().pose.position();
    let robot = sim.robot_state().pose.theta_rad;
    let person = sim.people()[target].motion.pose.theta_rad;
    let beta = crate::math::wrap_angle(robot - person);
    let ray = |theta: f64, len: f64| [at[0] + len * theta.cos(), at[1] + len * theta.sin()];
    let line = |to: [f64; 2], color: Rgba| proxemic_frame::Line {
        from_in_world_m: at,
        to_in_world_m: to,
        width: 3.0,
        width_in_m: false,
        color,
        round: true,
    };
    frame.lines.push(line(ray(robot, 1.0), HIGHLIGHT));
    frame.lines.push(line(ray(person, 1.0), palette::BLUE));
    let n = 24;
    let points: Vec<[f64; 2]> = (0..=n)
        .map(|i| ray(person + beta * i as f64 / n as f64, 0.7))
        .collect();
    frame.polylines.push(Polyline {
        alphas: vec![1.0; points.len()],
        points_in_world_m: points,
        color: HIGHLIGHT,
        width_px: 3.0,
    });
    frame.labels.insert(
        0,
        Label {
            text: format!("beta {beta:.2} rad"),
            color: HIGHLIGHT,
            anchors_in_world_m: vec![ray(person + beta / 2.0, 0.8)],
            clearance_m: 0.1,
        },
    );
}

fn parse_measured(raw: &str) -> Measured {
    match raw {
        "" => Measured::Never,
        "true" => Measured::Number(1.0),
        "false" => Measured::Number(0.0),
        _ => raw
            .parse::<f64>()
            .map_or_else(|_| Measured::Text(raw.to_string()), Measured::Number),
    }
}

/// Question `q`'s measured answer and whether it agrees with the stated one.
fn judge(index: usize, q: &QuestionSpec, measured: Measured) -> Evaluation {
    let (measured_answer, stated_answer, agrees) = match &q.answer {
        AnswerSpec::Word(word) => {
            // Validation made sure a yes/no question has its comparison.
            let holds = match (&measured, q.op) {
                (Measured::Number(v), Some(op)) => compare(*v, op, q.value, q.range),
                // What never happened, or a word, satisfies no comparison of numbers.
                _ => false,
            };
            let answer = if holds { "yes" } else { "no" };
            (answer.to_string(), word.clone(), answer == word)
        }
        AnswerSpec::Number(stated) => {
            let tolerance = q.tolerance.unwrap_or(0.0);
            let agrees = matches!(measured, Measured::Number(v) if (v - stated).abs() <= tolerance);
            (
                measured.to_string(),
                format!("{stated} +- {tolerance}"),
                agrees,
            )
        }
    };
    Evaluation {
        question: index,
        measured,
        measured_answer,
        stated_answer,
        agrees,
    }
}

fn compare(v: f64, op: Comparison, value: Option<f64>, range: Option<[f64; 2]>) -> bool {
    let x = value.unwrap_or(f64::NAN);
    match op {
        Comparison::Less => v < x,
        Comparison::LessOrEqual => v <= x,
        Comparison::Greater => v > x,
        Comparison::GreaterOrEqual => v >= x,
        Comparison::Between => range.is_some_and(|[lo, hi]| lo <= v && v <= hi),
    }
}

impl QuestionSpec {
    /// The question's check in words, e.g. `following.intimate_zone_entries > 0`.
    pub fn check_text(&self) -> String {
        match (self.op, self.value, self.range) {
            (Some(Comparison::Between), _, Some([lo, hi])) => {
                format!("{} between {lo} and {hi}", self.metric)
            }
            (Some(op), Some(v), _) => format!("{} {} {v}", self.metric, op.as_str()),
            _ => format!("{} (within {})", self.metric, self.tolerance.unwrap_or(0.0)),
        }
    }
}

#[cfg(test)]
mod tests;
