//! `perception.*`: how often and how long the robot lost its person, with a line-of-sight
//! tracker (`docs/metrics.md`, "Perception"). Folded from one sample per physics step of
//! what the trace's `target_visible` and `tracked_id` columns hold, so the same numbers
//! follow from the trace.

use serde::{Deserialize, Serialize};

/// Losing and finding the target (present only with a line-of-sight tracker).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Perception {
    /// Share of the run's time (0 to 1) in which the tracker saw the target: its latest
    /// sample a detection, of the target.
    pub visible_fraction: f64,
    /// Times the target went from seen to unseen (including by being taken for someone
    /// else).
    pub losses: u64,
    /// The longest time the target was unseen after first being seen, s (0 without a loss);
    /// a loss still open at the end counts up to the end.
    pub longest_loss_s: f64,
    /// The mean time from a loss to the target being seen again, over the losses that
    /// ended, s; `None` when none did.
    pub reacquire_mean_s: Option<f64>,
    /// Whether the run ended with the target unseen.
    pub lost_at_end: bool,
    /// Time in which the tracker's track was someone other than the target, s.
    pub wrong_person_s: f64,
    /// Path the robot drove while the tracker saw nobody, m.
    pub search_path_m: f64,
}

/// One sample of what the tracker reported over a physics step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PerceptionSample {
    /// Time at the start of the step, s.
    pub time_s: f64,
    /// The step's length, s.
    pub dt_s: f64,
    /// Whether the tracker's latest sample is a detection (`target_visible`).
    pub visible: bool,
    /// Whether the tracker's track is the target (`tracked_id` names the target), `None`
    /// before its first detection.
    pub tracking_target: Option<bool>,
    /// How far the robot moved over the step, m.
    pub robot_step_m: f64,
}

/// The running fold behind [`Perception`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PerceptionWork {
    covered_s: f64,
    seen_s: f64,
    losses: u64,
    /// When the current loss began, if the target is unseen after having been seen.
    lost_since_s: Option<f64>,
    ever_seen: bool,
    longest_loss_s: f64,
    /// (count, total) of losses that ended.
    reacquired: (u64, f64),
    wrong_person_s: f64,
    search_path_m: f64,
    seen_now: bool,
}

impl PerceptionWork {
    /// Folds in one step's sample.
    pub fn observe(&mut self, s: PerceptionSample) {
        let seen = s.visible && s.tracking_target == Some(true);
        self.covered_s += s.dt_s;
        if seen {
            self.seen_s += s.dt_s;
            if let Some(since) = self.lost_since_s.take() {
                let took = s.time_s - since;
                self.reacquired.0 += 1;
                self.reacquired.1 += took;
                self.longest_loss_s = self.longest_loss_s.max(took);
            }
            self.ever_seen = true;
        } else if self.ever_seen && self.lost_since_s.is_none() {
            self.losses += 1;
            self.lost_since_s = Some(s.time_s);
        }
        if s.tracking_target == Some(false) {
            self.wrong_person_s += s.dt_s;
        }
        if !s.visible {
            self.search_path_m += s.robot_step_m;
        }
        self.seen_now = seen;
    }

    /// The metrics so far, a loss still open counted up to `end_s`.
    pub fn metrics(&self, end_s: f64) -> Perception {
        let open = self.lost_since_s.map_or(0.0, |since| end_s - since);
        Perception {
            visible_fraction: if self.covered_s > 0.0 {
                self.seen_s / self.covered_s
            } else {
                0.0
            },
            losses: self.losses,
            longest_loss_s: self.longest_loss_s.max(open),
            reacquire_mean_s: (self.reacquired.0 > 0)
                .then(|| self.reacquired.1 / self.reacquired.0 as f64),
            lost_at_end: !self.seen_now,
            wrong_person_s: self.wrong_person_s,
            search_path_m: self.search_path_m,
        }
    }

    /// Whether the target is seen now (the latest sample).
    pub fn seen_now(&self) -> bool {
        self.seen_now
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constructed trace at 10 steps per second: `pattern` gives per step `v` (seen, the
    /// target), `w` (seen, someone else), `.` (unseen); the robot moves 0.1 m a step.
    fn fold(pattern: &str) -> Perception {
        let mut w = PerceptionWork::default();
        for (k, c) in pattern.chars().enumerate() {
            w.observe(PerceptionSample {
                time_s: k as f64 * 0.1,
                dt_s: 0.1,
                visible: c != '.',
                tracking_target: Some(c != 'w'),
                robot_step_m: 0.1,
            });
        }
        w.metrics(pattern.len() as f64 * 0.1)
    }

    #[test]
    fn losses_reacquisitions_and_the_wrong_person_on_a_constructed_trace() {
        // Seen 3 steps, lost 2, seen 2, someone else 3, seen 1, lost 4 to the end.
        let p = fold("vvv..vvwwwv....");
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(p.visible_fraction, 6.0 / 15.0), "{p:?}");
        assert_eq!(p.losses, 3, "{p:?}");
        // The losses: 0.2 s (ended), 0.3 s to the wrong person (ended), 0.4 s (open).
        assert!(close(p.longest_loss_s, 0.4), "{p:?}");
        assert!(close(p.reacquire_mean_s.unwrap(), 0.25), "{p:?}");
        assert!(p.lost_at_end);
        assert!(close(p.wrong_person_s, 0.3), "{p:?}");
        // Six steps with nobody seen, 0.1 m each.
        assert!(close(p.search_path_m, 0.6), "{p:?}");
    }

    #[test]
    fn a_target_never_lost_has_no_loss_and_unseen_before_first_sight_is_no_loss() {
        let p = fold("..vvvv");
        assert_eq!(p.losses, 0);
        assert_eq!(p.longest_loss_s, 0.0);
        assert_eq!(p.reacquire_mean_s, None);
        assert!(!p.lost_at_end);
        assert!((p.visible_fraction - 4.0 / 6.0).abs() < 1e-9);
        assert!((p.search_path_m - 0.2).abs() < 1e-9);
    }
}
