//! `formations.*`: the robot's intrusions into the o-space of each standing conversational
//! group (`[[formations]]`; `docs/metrics.md`, "Formations"). Kendon (1990, "Conducting
//! Interaction") calls the space the members of an F-formation face and share the o-space: a
//! passer-by who walks into it breaks the conversation, one who passes outside the members
//! does not. The robot intrudes while its body (the circle round its footprint) overlaps the
//! o-space's disc. Present only in worlds that declare formations.

use crate::world::OSpace;
use serde::{Deserialize, Serialize};

/// The robot against one formation's o-space.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FormationIntrusions {
    /// The formation's id.
    pub id: String,
    /// The o-space's radius, m.
    pub o_space_radius_m: f64,
    /// Seconds with the robot's body overlapping the o-space.
    pub intrusion_s: f64,
    /// Times the robot's body began to overlap the o-space.
    pub entries: u64,
    /// Smallest gap between the robot's body and the o-space's edge, m: |centre to robot|
    /// less the robot's radius less the o-space's; negative while intruding (by that depth).
    pub min_clearance_m: f64,
    /// When the robot first entered the o-space, s; `None` if it never did.
    pub first_entry_s: Option<f64>,
}

/// One formation's running fold: its o-space, the metrics so far, and whether the robot is in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FormationWork {
    center_in_world_m: [f64; 2],
    inside: bool,
    metrics: FormationIntrusions,
}

impl FormationWork {
    /// The fold of `o`, before the first step.
    pub fn new(o: &OSpace) -> FormationWork {
        FormationWork {
            center_in_world_m: o.center_in_world_m,
            inside: false,
            metrics: FormationIntrusions {
                id: o.id.clone(),
                o_space_radius_m: o.radius_m,
                intrusion_s: 0.0,
                entries: 0,
                min_clearance_m: f64::INFINITY,
                first_entry_s: None,
            },
        }
    }

    /// Folds in one step of `dt_s` from `time_s` with the robot's centroid at
    /// `robot_pos_in_world_m` and its body a circle of `robot_radius_m`.
    pub fn observe(
        &mut self,
        time_s: f64,
        dt_s: f64,
        robot_pos_in_world_m: [f64; 2],
        robot_radius_m: f64,
    ) {
        let [cx, cy] = self.center_in_world_m;
        let m = &mut self.metrics;
        let d = (robot_pos_in_world_m[0] - cx).hypot(robot_pos_in_world_m[1] - cy);
        let clearance_m = d - robot_radius_m - m.o_space_radius_m;
        m.min_clearance_m = m.min_clearance_m.min(clearance_m);
        let inside = clearance_m < 0.0;
        if inside {
            m.intrusion_s += dt_s;
            if !self.inside {
                m.entries += 1;
                m.first_entry_s.get_or_insert(time_s);
            }
        }
        self.inside = inside;
    }

    /// The metrics so far.
    pub fn metrics(&self) -> &FormationIntrusions {
        &self.metrics
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_crossing_an_o_space_on_a_constructed_trace() {
        // An o-space of radius 0.35 m at (5, 0.5); a robot of radius 0.35 m drives along the
        // x axis at 1 m/s, sampled every 0.1 s. Its body overlaps the disc while its centre is
        // within 0.70 m of the centre: |x - 5| < sqrt(0.70^2 - 0.5^2) = 0.490 m, so at the
        // samples x = 4.6 .. 5.4 (9 samples, 0.9 s). The deepest point is x = 5: a gap of
        // 0.5 - 0.35 - 0.35 = -0.20 m. Then it turns back through it once more from x = 10 to
        // 4, for a second entry.
        let o = OSpace {
            id: "pair".into(),
            center_in_world_m: [5.0, 0.5],
            radius_m: 0.35,
        };
        let mut w = FormationWork::new(&o);
        let mut t = 0.0;
        let xs: Vec<f64> = (0..=100)
            .map(|k| k as f64 * 0.1)
            .chain((0..=60).map(|k| 10.0 - k as f64 * 0.1))
            .collect();
        for x in xs {
            w.observe(t, 0.1, [x, 0.0], 0.35);
            t += 0.1;
        }
        let m = w.metrics();
        assert_eq!(m.entries, 2, "{m:?}");
        assert!((m.intrusion_s - 1.8).abs() < 1e-9, "{m:?}");
        assert!((m.min_clearance_m + 0.20).abs() < 1e-9, "{m:?}");
        // The first entry at x = 4.6, the 47th sample.
        assert!((m.first_entry_s.unwrap() - 4.6).abs() < 1e-9, "{m:?}");
        assert_eq!(m.o_space_radius_m, 0.35);
    }

    #[test]
    fn passing_outside_the_o_space_is_no_intrusion() {
        // The same o-space, the robot 1.2 m off its centre: a gap of 1.2 - 0.70 = 0.50 m.
        let o = OSpace {
            id: "trio".into(),
            center_in_world_m: [5.0, 1.2],
            radius_m: 0.35,
        };
        let mut w = FormationWork::new(&o);
        for k in 0..=100 {
            w.observe(k as f64 * 0.1, 0.1, [k as f64 * 0.1, 0.0], 0.35);
        }
        let m = w.metrics();
        assert_eq!((m.entries, m.intrusion_s, m.first_entry_s), (0, 0.0, None));
        assert!((m.min_clearance_m - 0.50).abs() < 1e-9, "{m:?}");
    }
}
