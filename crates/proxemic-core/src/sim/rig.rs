//! A robot rig: one robot of the world with its plant, controller, held output, contacts and
//! latest lidar scan. [`super::Sim::new`] builds one per robot; the step loop drives them.

use super::contacts::ContactLog;
use super::robot::WheelForces;
use super::sensing::LidarScan;
use crate::control::{Controller, Output};
use crate::plant::ModelPlant;

/// How the robot's motion is integrated.
#[derive(serde::Serialize, serde::Deserialize)]
pub(super) enum Plant {
    /// Wheel forces on a dynamic Rapier body.
    Physics {
        /// The forces of the latest physics step.
        last: WheelForces,
    },
    /// Model (2) integrated with RK4; the Rapier body only follows it for contacts.
    Model(ModelPlant),
}

/// One robot of the world: its plant, controller, latest output, contacts and lidar scan.
pub(super) struct Rig {
    pub(super) plant: Plant,
    pub(super) controller: Box<dyn Controller>,
    /// The controller's latest output, held until its next tick.
    pub(super) output: Output,
    pub(super) contacts: ContactLog,
    /// Fixed motor torques `(left, right)` in N m that replace the controller's references.
    pub(super) torque_override: Option<(f64, f64)>,
    /// The latest lidar scan its controller has.
    pub(super) scan: Option<LidarScan>,
}
