//! The sensors' part of a [`super::Sim`]: the person tracker, fed the target's true pose every
//! step, and the lidars' clock with what every sweep reuses (the static colliders, gathered
//! once, and the beam table). The sweep itself is in `lidar`, the sensor models in
//! [`super::sensing`].

use super::lidar::{BeamTable, StaticIndex};
use super::people::People;
use super::rig::Rigs;
use super::sensing::{Scenery, Tracker};
use super::sight::{Disc, Viewpoint};
use super::spawn::CrowdState;
use crate::scene::Scene;
use crate::world::World;

/// The tracker and the lidars' clock and tables.
pub(super) struct Sensors {
    pub(super) tracker: Tracker,
    /// When the next lidar scan is due.
    pub(super) next_scan_s: f64,
    /// The static colliders the lidars cast against, gathered from the scene once.
    pub(super) statics: StaticIndex,
    /// The lidar's beam offsets, turned by each scan's bearing.
    pub(super) beam_table: BeamTable,
}

impl Sensors {
    /// The sensors of `world` at t = 0, in its built `scene`; the tracker has seen nothing
    /// yet (the sim shows it t = 0 once the crowd is in place).
    pub(super) fn of(world: &World, scene: &Scene) -> Sensors {
        let spec = &world.spec;
        Sensors {
            tracker: Tracker::new(spec.sensing.tracker.clone(), spec.run.seed),
            next_scan_s: 0.0,
            statics: StaticIndex::of(&scene.physics),
            beam_table: BeamTable::of(&spec.sensing.lidar),
        }
    }

    /// Shows the tracker the target at `time_s` (nothing without a target): its true pose,
    /// or, for a line-of-sight tracker, what the sensor of `[robot]` sees of everyone.
    pub(super) fn track(
        &mut self,
        time_s: f64,
        world: &World,
        people: &People,
        crowd: &CrowdState,
        rigs: &Rigs,
        scene: &Scene,
    ) {
        let Some(target) = people.target else {
            return;
        };
        if !self.tracker.line_of_sight() {
            self.tracker.on_step(time_s, people[target].motion.pose);
            return;
        }
        let spec = &world.spec.sensing.tracker;
        let robot = rigs.state_of(0, scene).pose;
        let [mx, my] = spec.mount_in_robot_m;
        let (s, c) = robot.theta_rad.sin_cos();
        let radius_m = world.spec.robot.footprint.bounding_radius_m();
        let robots: Vec<Disc> = (1..rigs.len())
            .map(|i| Disc {
                center_in_world_m: rigs.state_of(i, scene).pose.position(),
                radius_m,
            })
            .collect();
        let scenery = Scenery {
            view: Viewpoint {
                origin_in_world_m: [robot.x_m + c * mx - s * my, robot.y_m + s * mx + c * my],
                heading_rad: robot.theta_rad,
                fov_rad: spec.fov_rad,
                statics: &self.statics,
            },
            people: &people[..],
            crowd: &crowd.members,
            crowd_serials: &crowd.serials,
            robots: &robots,
            target,
        };
        self.tracker.on_step_seen(time_s, &scenery);
    }

    /// Takes a fresh scan for every robot into its rig when one is due at `time_s` at the
    /// lidar's rate; without a rate there is nothing to hold, as every observation sweeps
    /// afresh.
    pub(super) fn scan_if_due(
        &mut self,
        time_s: f64,
        world: &World,
        scene: &Scene,
        rigs: &mut Rigs,
        people: &People,
        ticks: u64,
    ) {
        if let Some(rate) = world.spec.sensing.lidar.rate_hz
            && time_s + 1e-9 >= self.next_scan_s
        {
            for i in 0..rigs.len() {
                rigs[i].scan = self.scan(i, &world.spec, scene, rigs, people.target, ticks);
            }
            self.next_scan_s += 1.0 / rate;
        }
    }
}
