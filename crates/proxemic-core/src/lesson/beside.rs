//! A lesson's run drawn beside its own (`[lesson.beside]`): stepped to the lesson run's time
//! as the animation goes, and frozen at its last finite tick once it diverges or ends, with a
//! banner that says when, from the run itself.

use super::{Lesson, LessonError};
use crate::runner::divergence::AgentKind;
use crate::runner::{Divergence, Observer, ObserverError, Runner};
use crate::sim::Sim;
use crate::view::{Traces, build_frame};
use proxemic_frame::{Frame, Layers};

/// The banner of a run that diverged: when, and what passed which bound, e.g. `Diverged at
/// 0.145 s: robot w_radps = 83.4 (bound 16.3); frozen at its last finite tick`.
pub fn divergence_banner(d: &Divergence) -> String {
    let who = match d.agent {
        AgentKind::Robot => "robot",
        AgentKind::Person => "person",
    };
    let bound = d
        .bound
        .map_or(String::new(), |b| format!(" (bound {b:.1})"));
    format!(
        "Diverged at {:.3} s: {who} {} = {:.1}{bound}; frozen at its last finite tick",
        d.at_s,
        d.quantity.as_str(),
        d.value
    )
}

/// Records the traces and the frame of every control tick, so that the frame kept is the
/// last tick the run checked finite (the runner stops before any observer sees a state that
/// left physics).
struct LastTick {
    traces: Traces,
    layers: Layers,
    frame: Frame,
    at_s: f64,
}

impl Observer for LastTick {
    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        self.traces.record(sim);
        self.at_s = sim.time_s();
        self.frame = build_frame(sim, &self.layers, Some(&self.traces));
        Ok(())
    }
}

/// The run `[lesson.beside]` names, stepped beside the lesson's own.
pub struct BesideRun {
    runner: Runner,
    last: LastTick,
    title: String,
}

impl BesideRun {
    /// The run `lesson`'s `[lesson.beside]` names (`None` without one), before its start, drawn
    /// with `layers`; its panel is titled from the lesson's `beside.title`.
    pub fn new(lesson: &Lesson, layers: Layers) -> Result<Option<BesideRun>, LessonError> {
        let Some(b) = &lesson.spec().beside else {
            return Ok(None);
        };
        let set = lesson
            .spec()
            .runs
            .get(&b.run)
            .expect("validation makes beside.run name one of [lesson.runs]");
        let world = lesson.variant(&format!("lesson.runs.{}", b.run), set)?;
        let sim = Sim::with_controllers(world, Default::default())
            .map_err(crate::record::RecordError::from)?;
        Ok(Some(BesideRun {
            last: LastTick {
                frame: build_frame(&sim, &layers, None),
                traces: Traces::new(30.0),
                layers,
                at_s: 0.0,
            },
            runner: Runner::new(sim),
            title: b.title.clone(),
        }))
    }

    /// Steps the run to the first step at or after `t_s` (or its end or divergence).
    pub fn advance_to(&mut self, t_s: f64) -> Result<(), ObserverError> {
        self.runner.run_until(t_s, &mut [&mut self.last])
    }

    /// What stopped the run, once it has diverged.
    pub fn divergence(&self) -> Option<&Divergence> {
        self.runner.divergence()
    }

    /// The time of the tick the panel shows, s: now, or the last finite tick of a run that
    /// diverged.
    pub fn shown_at_s(&self) -> f64 {
        self.last.at_s
    }

    /// The panel's frame: the last tick stepped to (the last finite one once the run has
    /// diverged), titled, with the divergence banner as its caption once it has.
    pub fn frame(&self) -> Frame {
        let mut frame = self.last.frame.clone();
        frame.title = Some(self.title.clone());
        frame.caption = self.divergence().map(divergence_banner);
        frame
    }
}
