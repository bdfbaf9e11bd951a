//! Proxemics metrics, computed online after every physics step and the same for every
//! controller. Distances are centre to centre: robot centroid to person centre.

use crate::sim::{Sim, relative_state};
use serde::Serialize;

/// Hall's zones by centre-to-centre distance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Zone {
    /// [0, 0.45) m.
    Intimate,
    /// [0.45, 1.2) m.
    Personal,
    /// [1.2, 3.6) m.
    Social,
    /// 3.6 m and beyond.
    Public,
}

impl Zone {
    /// Outer radius of the intimate zone, m.
    pub const INTIMATE_M: f64 = 0.45;
    /// Outer radius of the personal zone, m.
    pub const PERSONAL_M: f64 = 1.2;
    /// Outer radius of the social zone, m.
    pub const SOCIAL_M: f64 = 3.6;

    /// The zone a distance falls in.
    pub fn of_distance(rho_m: f64) -> Zone {
        if rho_m < Self::INTIMATE_M {
            Zone::Intimate
        } else if rho_m < Self::PERSONAL_M {
            Zone::Personal
        } else if rho_m < Self::SOCIAL_M {
            Zone::Social
        } else {
            Zone::Public
        }
    }

    /// The zone's name as written in traces.
    pub fn as_str(self) -> &'static str {
        match self {
            Zone::Intimate => "intimate",
            Zone::Personal => "personal",
            Zone::Social => "social",
            Zone::Public => "public",
        }
    }
}

/// Seconds the robot spent in each of the target's zones.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ZoneTimes {
    /// Seconds in the intimate zone.
    pub intimate_s: f64,
    /// Seconds in the personal zone.
    pub personal_s: f64,
    /// Seconds in the social zone.
    pub social_s: f64,
    /// Seconds in the public zone.
    pub public_s: f64,
}

impl ZoneTimes {
    fn add(&mut self, zone: Zone, dt_s: f64) {
        match zone {
            Zone::Intimate => self.intimate_s += dt_s,
            Zone::Personal => self.personal_s += dt_s,
            Zone::Social => self.social_s += dt_s,
            Zone::Public => self.public_s += dt_s,
        }
    }
}

/// The smallest distance from the robot to one person.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MinDistance {
    /// The person's id.
    pub id: String,
    /// Smallest centre-to-centre distance, m.
    pub min_distance_m: f64,
    /// When it happened, s.
    pub at_s: f64,
}

/// Robot contacts of one kind.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Collisions {
    /// `wall`, `box`, `obstacle` or `person`.
    pub with: &'static str,
    /// Number of contacts begun.
    pub count: u64,
    /// Seconds in contact.
    pub duration_s: f64,
}

/// Running metrics of a run.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Metrics {
    /// Per person, in world-file order.
    pub min_distance: Vec<MinDistance>,
    /// Time in each of the target's zones (all zero without a target).
    pub target_zone_time: ZoneTimes,
    /// Robot contacts per partner kind.
    pub collisions: Vec<Collisions>,
    /// Simulated time covered, s.
    pub covered_s: f64,
}

impl Metrics {
    /// Empty metrics for the people of `sim`.
    pub fn new(sim: &Sim) -> Metrics {
        Metrics {
            min_distance: sim
                .people()
                .iter()
                .map(|p| MinDistance {
                    id: p.id.clone(),
                    min_distance_m: f64::INFINITY,
                    at_s: 0.0,
                })
                .collect(),
            target_zone_time: ZoneTimes::default(),
            collisions: Vec::new(),
            covered_s: 0.0,
        }
    }

    /// Samples the state before a physics step of `dt_s`.
    pub fn observe_step(&mut self, sim: &Sim) {
        let robot = sim.robot_state().pose;
        let now = sim.time_s();
        for (m, p) in self.min_distance.iter_mut().zip(sim.people()) {
            let d = robot.distance_to(&p.motion.pose);
            if d < m.min_distance_m {
                m.min_distance_m = d;
                m.at_s = now;
            }
        }
        if let Some(t) = sim.target_index() {
            let (rho, _, _) = relative_state(&robot, &sim.people()[t].motion.pose);
            self.target_zone_time
                .add(Zone::of_distance(rho), sim.dt_s());
        }
        self.covered_s += sim.dt_s();
    }

    /// Copies the contact log at the end of a run.
    pub fn finish(&mut self, sim: &Sim) {
        let log = sim.contacts();
        self.collisions = ["wall", "box", "obstacle", "person"]
            .into_iter()
            .map(|with| Collisions {
                with,
                count: log.count(with),
                duration_s: log.duration_s(with),
            })
            .collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zone_boundaries_belong_to_the_outer_zone() {
        assert_eq!(Zone::of_distance(0.0), Zone::Intimate);
        assert_eq!(Zone::of_distance(0.449), Zone::Intimate);
        assert_eq!(Zone::of_distance(0.45), Zone::Personal);
        assert_eq!(Zone::of_distance(1.2), Zone::Social);
        assert_eq!(Zone::of_distance(3.6), Zone::Public);
    }
}
