//! `[controller]` as data: which controller drives a robot ([`ControllerKind`]) with its
//! parameter tables ([`ControllerSpec`]), and the built-in controller each names, built for a
//! robot's [`Hardware`]. The world file embeds these types and checks them (`world`); this
//! module builds from them, so the controllers and what builds them sit together.

use super::{
    Controller, ExternalSpec, Impedance, ImpedancePlus, ImpedancePlusSpec, ImpedanceSpec,
    ModelSpec, OpenLoop, OpenLoopSpec, Pid, PidSpec, PotentialField, PotentialFieldSpec,
};
use serde::{Deserialize, Serialize};

/// What a built-in controller needs to know of the robot it drives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Hardware {
    /// The drive model's parameters (`[robot.model]`).
    pub model: ModelSpec,
    /// Offset d of the centroid ahead of the axle centre, m (`[robot] centroid_offset_m`).
    pub centroid_offset_m: f64,
    /// The radius of the circle round the robot's footprint, m.
    pub bounding_radius_m: f64,
}

/// Which controller drives the robot, and its parameters.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ControllerSpec {
    /// The controller's name.
    pub kind: ControllerKind,
    /// Parameters of `open_loop`.
    #[serde(default)]
    pub open_loop: Option<OpenLoopSpec>,
    /// Parameters of `pid` (defaults when absent).
    #[serde(default)]
    pub pid: Option<PidSpec>,
    /// Parameters of `potential_field` (defaults when absent).
    #[serde(default)]
    pub potential_field: Option<PotentialFieldSpec>,
    /// Parameters of `impedance`; when absent, Table I of the paper with every part switched on.
    #[serde(default)]
    pub impedance: Option<ImpedanceSpec>,
    /// Parameters of `impedance_plus` (the project's improved follower; defaults when absent).
    #[serde(default)]
    pub impedance_plus: Option<ImpedancePlusSpec>,
    /// Parameters of `external` (a controller the program supplies; defaults when absent).
    #[serde(default)]
    pub external: Option<ExternalSpec>,
}

impl ControllerSpec {
    /// The following distance rho_d of this controller, which the metrics measure errors
    /// against (the paper's 1 m for controllers that have none).
    pub fn rho_d_m(&self) -> f64 {
        match self.kind {
            ControllerKind::Impedance => self.impedance.clone().unwrap_or_default().rho_d_m,
            ControllerKind::ImpedancePlus => self.impedance_plus.unwrap_or_default().rho_d_m,
            ControllerKind::Pid => self.pid.unwrap_or_default().desired_distance_m,
            ControllerKind::PotentialField => {
                self.potential_field.unwrap_or_default().desired_distance_m
            }
            ControllerKind::External => self.external.unwrap_or_default().desired_distance_m,
            ControllerKind::OpenLoop => crate::proxemics::DEFAULT_RHO_D_M,
        }
    }

    /// The bearing alpha_d of the place this controller keeps, seen from the person relative
    /// to their heading, which the metrics measure the bearing error against: pi (behind)
    /// for controllers that keep no other (pid follows behind the person it faces).
    pub fn alpha_d_rad(&self) -> f64 {
        match self.kind {
            ControllerKind::Impedance => self.impedance.clone().unwrap_or_default().alpha_d_rad,
            ControllerKind::ImpedancePlus => self.impedance_plus.unwrap_or_default().alpha_d_rad,
            ControllerKind::PotentialField => self.potential_field.unwrap_or_default().alpha_d_rad,
            _ => super::impedance::ALPHA_D_RAD,
        }
    }

    /// The safe range d_s this controller keeps round obstacles, for controllers that have
    /// one (drawn round each obstacle).
    pub fn safe_range_m(&self) -> Option<f64> {
        match self.kind {
            ControllerKind::Impedance => {
                Some(self.impedance.clone().unwrap_or_default().safe_distance_m)
            }
            ControllerKind::ImpedancePlus => {
                Some(self.impedance_plus.unwrap_or_default().obstacle_range_m)
            }
            _ => None,
        }
    }
}

/// The controllers a world can name.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// Constant or scheduled target velocities, for testing the drive.
    OpenLoop,
    /// A PID follower on distance and bearing (the common industrial baseline).
    Pid,
    /// An artificial-potential-field follower: attraction to the follow point, repulsion
    /// from obstacles and the person.
    PotentialField,
    /// The paper's impedance follower: repulsion (3)-(4), impedance law (12), heading
    /// compensator (13)-(14) and behavioural-dynamics avoidance (15)-(17).
    Impedance,
    /// The project's improved follower: the paper's impedance and repulsion acting on a
    /// compliant reference point, obstacle forces on that point, a social barrier on the
    /// approach speed, and a saturating, reversing tracker.
    ImpedancePlus,
    /// A controller the program supplies through the library (a `control::Controller`
    /// implemented outside this crate); a run without one fails.
    External,
}

impl ControllerKind {
    /// Every controller, in the order they are listed to users.
    pub const ALL: [ControllerKind; 6] = [
        ControllerKind::OpenLoop,
        ControllerKind::Impedance,
        ControllerKind::ImpedancePlus,
        ControllerKind::Pid,
        ControllerKind::PotentialField,
        ControllerKind::External,
    ];

    /// The controller a world-file name stands for.
    pub fn from_name(name: &str) -> Option<ControllerKind> {
        Self::ALL.into_iter().find(|k| k.as_str() == name)
    }

    /// The name used in world files.
    pub fn as_str(self) -> &'static str {
        match self {
            ControllerKind::OpenLoop => "open_loop",
            ControllerKind::Pid => "pid",
            ControllerKind::PotentialField => "potential_field",
            ControllerKind::Impedance => "impedance",
            ControllerKind::ImpedancePlus => "impedance_plus",
            ControllerKind::External => "external",
        }
    }
}

impl ControllerSpec {
    /// Builds the controller this section names for a robot with `hardware`; `None` for
    /// `kind = "external"`, whose controller the program supplies.
    pub fn build(&self, hardware: &Hardware) -> Option<Box<dyn Controller>> {
        let model = hardware.model;
        Some(match self.kind {
            ControllerKind::OpenLoop => Box::new(OpenLoop::new(
                self.open_loop.clone().unwrap_or_default(),
                model,
            )),
            ControllerKind::Pid => Box::new(Pid::new(self.pid.unwrap_or_default(), model)),
            ControllerKind::PotentialField => Box::new(PotentialField::new(
                self.potential_field.unwrap_or_default(),
                model,
            )),
            ControllerKind::Impedance => Box::new(Impedance::new(
                self.impedance.clone().unwrap_or_default(),
                model,
                hardware.centroid_offset_m,
            )),
            ControllerKind::ImpedancePlus => Box::new(ImpedancePlus::new(
                self.impedance_plus.unwrap_or_default(),
                model,
                hardware.centroid_offset_m,
                hardware.bounding_radius_m,
            )),
            ControllerKind::External => return None,
        })
    }
}
