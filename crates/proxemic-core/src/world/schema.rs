//! The serde schema of a world file. Units are in the field names; everything is SI
//! (metres, seconds, radians, kilograms, newtons). Unknown fields are errors everywhere.

use crate::math::Pose2;
use serde::{Deserialize, Serialize};

pub use crate::control::{
    ExternalSpec, ImpedancePlusSpec, ImpedanceSpec, ModelSpec, OpenLoopSpec, PidSpec,
    PotentialFieldSpec, Setpoint,
};

/// A whole world: arena, people, robot, controller and run settings.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WorldSpec {
    /// A short name; defaults to the file stem.
    #[serde(default)]
    pub name: Option<String>,
    /// What the world shows, for people reading the file or the `check` summary.
    #[serde(default)]
    pub description: String,
    /// Which robot plant integrates the motion.
    #[serde(default)]
    pub plant: PlantKind,
    /// Time step, control rate, duration and seed.
    #[serde(default)]
    pub run: RunSpec,
    /// Static walls, boxes and circular obstacles.
    #[serde(default)]
    pub arena: ArenaSpec,
    /// The target person and bystanders.
    #[serde(default)]
    pub people: Vec<PersonSpec>,
    /// Crowd groups and flows moved by the social force model.
    #[serde(default)]
    pub crowd: CrowdSpec,
    /// The robot's sensors: the person tracker and the lidar.
    #[serde(default)]
    pub sensing: SensingSpec,
    /// The differential-drive robot.
    pub robot: RobotSpec,
    /// The controller that drives the robot.
    pub controller: ControllerSpec,
    /// More robots that follow the same person, each with its own controller (the paper's
    /// Robot-1 and Robot-2 side by side). They share `[robot]`'s hardware and the plant.
    #[serde(default)]
    pub robots: Vec<ExtraRobotSpec>,
}

/// The id of the `[robot]` robot in traces and summaries.
pub const PRIMARY_ROBOT_ID: &str = "robot";

/// A further robot in `[[robots]]`: the hardware of `[robot]`, its own start and controller.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ExtraRobotSpec {
    /// A unique id among the robots (`"robot"` is `[robot]`'s); names its trace file
    /// `trace_<id>.csv`, so letters, digits and `_` only.
    pub id: String,
    /// Pose of the centroid at t = 0.
    pub start: Pose2,
    /// A ghost passes through the other robots (and their lidars do not see it); it still
    /// collides with walls, obstacles and people.
    #[serde(default)]
    pub ghost: bool,
    /// The controller that drives this robot.
    pub controller: ControllerSpec,
}

impl WorldSpec {
    /// How many robots the world holds: `[robot]` and every `[[robots]]` entry.
    pub fn robot_count(&self) -> usize {
        1 + self.robots.len()
    }

    /// The id of robot `index` (0 is `[robot]`).
    pub fn robot_id(&self, index: usize) -> &str {
        match index {
            0 => PRIMARY_ROBOT_ID,
            i => &self.robots[i - 1].id,
        }
    }

    /// The start pose of robot `index`.
    pub fn robot_start(&self, index: usize) -> Pose2 {
        match index {
            0 => self.robot.start,
            i => self.robots[i - 1].start,
        }
    }

    /// The controller of robot `index`.
    pub fn controller_of(&self, index: usize) -> &ControllerSpec {
        match index {
            0 => &self.controller,
            i => &self.robots[i - 1].controller,
        }
    }

    /// The ids of the robots whose controller the program supplies (`kind = "external"`).
    pub fn external_robots(&self) -> Vec<&str> {
        (0..self.robot_count())
            .filter(|&i| self.controller_of(i).kind == ControllerKind::External)
            .map(|i| self.robot_id(i))
            .collect()
    }

    /// Whether robot `index` is a ghost (`[robot]` never is).
    pub fn robot_is_ghost(&self, index: usize) -> bool {
        index > 0 && self.robots[index - 1].ghost
    }
}

/// Which plant moves the robot.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum PlantKind {
    /// A Rapier rigid body pushed by wheel forces (the default).
    #[default]
    Physics,
    /// The paper's model (2) integrated directly with RK4.
    Model,
}

impl PlantKind {
    /// The name used in world files and summaries.
    pub fn as_str(self) -> &'static str {
        match self {
            PlantKind::Physics => "physics",
            PlantKind::Model => "model",
        }
    }
}

/// Physics time step, control rate, duration and seed.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// Physics time step, seconds.
    #[serde(default = "default_dt_s")]
    pub dt_s: f64,
    /// Control loop rate, hertz. Ticks fall on the nearest physics step when the control
    /// period is not a whole number of steps.
    #[serde(default = "default_control_hz")]
    pub control_hz: f64,
    /// Simulated duration, seconds.
    #[serde(default = "default_duration_s")]
    pub duration_s: f64,
    /// Seed of every random stream in the run.
    #[serde(default)]
    pub seed: u64,
}

fn default_dt_s() -> f64 {
    1.0 / 240.0
}
fn default_control_hz() -> f64 {
    50.0
}
fn default_duration_s() -> f64 {
    30.0
}

impl Default for RunSpec {
    fn default() -> Self {
        Self {
            dt_s: default_dt_s(),
            control_hz: default_control_hz(),
            duration_s: default_duration_s(),
            seed: 0,
        }
    }
}

/// The static scene.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArenaSpec {
    /// Walls as line segments.
    #[serde(default)]
    pub walls: Vec<WallSpec>,
    /// Walls or furniture as (rotated) boxes.
    #[serde(default)]
    pub boxes: Vec<BoxSpec>,
    /// Circular obstacles.
    #[serde(default)]
    pub obstacles: Vec<ObstacleSpec>,
}

/// A wall from one point to another.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallSpec {
    /// Start point `[x, y]`, metres.
    pub from: [f64; 2],
    /// End point `[x, y]`, metres.
    pub to: [f64; 2],
    /// Thickness, metres; 0 makes an infinitely thin segment.
    #[serde(default)]
    pub thickness_m: f64,
}

/// A rectangular static box.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Centre `[x, y]`, metres.
    pub center: [f64; 2],
    /// Half extents `[half_x, half_y]` in the box's own frame, metres.
    pub half_extents_m: [f64; 2],
    /// Rotation of the box, radians.
    #[serde(default)]
    pub angle_rad: f64,
}

/// A circular obstacle.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ObstacleSpec {
    /// Centre `[x, y]`, metres.
    pub center: [f64; 2],
    /// Radius, metres.
    pub radius_m: f64,
}

/// One person in the world.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PersonSpec {
    /// A unique id; used for trace column names, so letters, digits and `_` only.
    pub id: String,
    /// Whether the robot follows this person.
    #[serde(default)]
    pub role: Role,
    /// Pose at t = 0.
    pub start: Pose2,
    /// Body radius, metres.
    #[serde(default = "default_person_radius_m")]
    pub radius_m: f64,
    /// How the person moves.
    #[serde(default)]
    pub motion: MotionKind,
    /// The scripted route with `motion = "script"`; with `motion = "crowd"`, the `walk_to`
    /// points (and `stop` pauses) the person heads for through the crowd.
    #[serde(default)]
    pub route: Vec<Leg>,
    /// Preferred walking speed of a crowd person, m/s (default: the crowd's).
    #[serde(default)]
    pub desired_speed_mps: Option<f64>,
}

fn default_person_radius_m() -> f64 {
    0.25
}

/// A person's role.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum Role {
    /// The person the robot follows; at most one per world.
    Target,
    /// Anyone else.
    #[default]
    Bystander,
}

/// How a person moves.
#[derive(Debug, Clone, Copy, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum MotionKind {
    /// Follows `route` exactly, then stands still.
    #[default]
    Script,
    /// Driven from the keyboard in the interactive viewer; stands still in headless runs.
    Keyboard,
    /// Moved by the social force model towards its route's `walk_to` points.
    Crowd,
}

/// One leg of a scripted route. Exactly one kind per table, for example
/// `{ walk_to = { to = [10, 3], speed_mps = 1.2 } }`.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Leg {
    /// Face a point and walk to it in a straight line.
    WalkTo {
        /// Goal `[x, y]`, metres.
        to: [f64; 2],
        /// Walking speed; defaults to the speed the previous leg ended with.
        #[serde(default)]
        speed_mps: Option<f64>,
    },
    /// Walk along a circular arc, turning by `angle_rad` (positive = left).
    Arc {
        /// Arc radius, metres.
        radius_m: f64,
        /// Heading change over the arc, radians; positive turns left.
        angle_rad: f64,
        /// Walking speed; defaults to the speed the previous leg ended with.
        #[serde(default)]
        speed_mps: Option<f64>,
    },
    /// Stand still.
    Stop {
        /// How long, seconds.
        duration_s: f64,
    },
    /// Turn in place at a constant rate.
    Turn {
        /// Heading change, radians; positive turns left.
        angle_rad: f64,
        /// How long the turn takes, seconds.
        duration_s: f64,
    },
    /// Step backwards along the current heading, facing the same way.
    StepBack {
        /// Distance, metres.
        distance_m: f64,
        /// Backward speed (positive), metres per second.
        speed_mps: f64,
    },
    /// Keep walking straight ahead while the speed ramps linearly to a new value.
    SpeedChange {
        /// Speed at the end of the ramp, metres per second.
        to_mps: f64,
        /// Duration of the ramp, seconds.
        over_s: f64,
    },
}

impl Leg {
    /// The leg's kind as written in the file.
    pub fn kind(&self) -> &'static str {
        match self {
            Leg::WalkTo { .. } => "walk_to",
            Leg::Arc { .. } => "arc",
            Leg::Stop { .. } => "stop",
            Leg::Turn { .. } => "turn",
            Leg::StepBack { .. } => "step_back",
            Leg::SpeedChange { .. } => "speed_change",
        }
    }
}

/// The differential-drive robot: body, wheels, motors and the model its low-level loop promises.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotSpec {
    /// Pose of the centroid at t = 0.
    pub start: Pose2,
    /// Mass, kilograms (Table I: 40).
    #[serde(default = "default_mass_kg")]
    pub mass_kg: f64,
    /// Moment of inertia about the centroid, kg m^2.
    #[serde(default = "default_inertia_kgm2")]
    pub inertia_kgm2: f64,
    /// Collision footprint, centred on the centroid.
    #[serde(default)]
    pub footprint: Footprint,
    /// Wheel radius r, metres (Table I: 0.216).
    #[serde(default = "default_wheel_radius_m")]
    pub wheel_radius_m: f64,
    /// Track width L between the wheels, metres (Table I: 0.525).
    #[serde(default = "default_track_width_m")]
    pub track_width_m: f64,
    /// Offset d of the centroid ahead of the axle centre, metres (Table I: 0.04).
    #[serde(default = "default_centroid_offset_m")]
    pub centroid_offset_m: f64,
    /// Peak torque of each wheel motor, newton metres.
    #[serde(default = "default_max_wheel_torque_nm")]
    pub max_wheel_torque_nm: f64,
    /// Speed above which a wheel motor gives no more torque, radians per second.
    #[serde(default = "default_max_wheel_speed_radps")]
    pub max_wheel_speed_radps: f64,
    /// Largest sideways force the tyres hold at the axle before they slip, newtons.
    #[serde(default = "default_lateral_friction_limit_n")]
    pub lateral_friction_limit_n: f64,
    /// The first-order model (2) that the low-level loop makes the robot obey.
    #[serde(default)]
    pub model: ModelSpec,
}

fn default_mass_kg() -> f64 {
    40.0
}
fn default_inertia_kgm2() -> f64 {
    // A 40 kg disc of radius 0.3 m: m r^2 / 2.
    1.8
}
fn default_wheel_radius_m() -> f64 {
    0.216
}
fn default_track_width_m() -> f64 {
    0.525
}
fn default_centroid_offset_m() -> f64 {
    0.04
}
fn default_max_wheel_torque_nm() -> f64 {
    30.0
}
fn default_max_wheel_speed_radps() -> f64 {
    10.0
}
fn default_lateral_friction_limit_n() -> f64 {
    // mu = 0.8 on 40 kg.
    0.8 * 40.0 * 9.81
}

/// The robot's collision shape.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Footprint {
    /// A disc.
    Disc {
        /// Radius, metres.
        radius_m: f64,
    },
    /// A box aligned with the heading.
    Box {
        /// Half length along the heading, metres.
        half_length_m: f64,
        /// Half width across the heading, metres.
        half_width_m: f64,
    },
}

impl Default for Footprint {
    fn default() -> Self {
        Footprint::Disc { radius_m: 0.3 }
    }
}

impl Footprint {
    /// Radius of the smallest disc round the centroid that holds the footprint, metres.
    pub fn bounding_radius_m(&self) -> f64 {
        match *self {
            Footprint::Disc { radius_m } => radius_m,
            Footprint::Box {
                half_length_m,
                half_width_m,
            } => half_length_m.hypot(half_width_m),
        }
    }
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

/// Bystanders moved by the social force model: parameters, groups and flows.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct CrowdSpec {
    /// Parameters of the social force model.
    #[serde(default)]
    pub model: SocialForceSpec,
    /// Groups of walkers placed at random in a region at t = 0.
    #[serde(default)]
    pub groups: Vec<GroupSpec>,
    /// Streams of walkers that appear in one region and leave in another.
    #[serde(default)]
    pub flows: Vec<FlowSpec>,
    /// Write `crowd.csv` (every crowd member's pose) every this many control ticks; 0 = never.
    #[serde(default = "default_crowd_trace_every")]
    pub trace_every_ticks: u32,
}

fn default_crowd_trace_every() -> u32 {
    5
}

/// An axis-aligned rectangle in the world frame.
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Region {
    /// Lower-left corner `[x, y]`, m.
    pub min: [f64; 2],
    /// Upper-right corner `[x, y]`, m.
    pub max: [f64; 2],
}

impl Region {
    /// Whether a point lies inside (edges included).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        (self.min[0]..=self.max[0]).contains(&p[0]) && (self.min[1]..=self.max[1]).contains(&p[1])
    }
}

/// A group of walkers with random goals.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GroupSpec {
    /// Prefix of the members' ids (`<id>_<n>`).
    pub id: String,
    /// How many walkers.
    pub count: u32,
    /// Where they start (placed at random without overlap).
    pub region: Region,
    /// Where their random goals are drawn (default: `region`); a new one when one is reached.
    #[serde(default)]
    pub goal_region: Option<Region>,
    /// Points every member walks through first, in order (a door, a corridor entrance): the
    /// model steers straight at its goal and has no path planner.
    #[serde(default)]
    pub via: Vec<[f64; 2]>,
    /// Body radius, m.
    #[serde(default = "default_person_radius_m")]
    pub radius_m: f64,
}

/// A stream of walkers from one region to another.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct FlowSpec {
    /// Prefix of the members' ids (`<id>_<n>`).
    pub id: String,
    /// Where walkers appear.
    pub from: Region,
    /// Where they walk to, and leave the scene on arrival.
    pub to: Region,
    /// Mean arrivals per second (Poisson, seeded).
    pub rate_per_s: f64,
    /// At most this many of the flow in the scene at once.
    #[serde(default = "default_flow_max_alive")]
    pub max_alive: u32,
    /// Body radius, m.
    #[serde(default = "default_person_radius_m")]
    pub radius_m: f64,
}

fn default_flow_max_alive() -> u32 {
    50
}

/// Parameters of the social force model (Helbing and Molnar 1995, with the obstacle term
/// and field-of-view weight as in PySocialForce and PedSim).
#[derive(Debug, Clone, Copy, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SocialForceSpec {
    /// Mean preferred speed, m/s (1.34 m/s: Helbing and Molnar 1995).
    #[serde(default = "sf_speed_mean")]
    pub desired_speed_mps: f64,
    /// Standard deviation of the preferred speed across people, m/s (0.26 m/s, ibid.).
    #[serde(default = "sf_speed_sd")]
    pub desired_speed_sd_mps: f64,
    /// Cap on speed as a multiple of the preferred speed (1.3, ibid.).
    #[serde(default = "sf_max_speed_factor")]
    pub max_speed_factor: f64,
    /// Relaxation time towards the desired velocity, s (0.5 s, ibid.).
    #[serde(default = "sf_tau")]
    pub relaxation_time_s: f64,
    /// Strength V0 of the repulsion between people, m^2/s^2 (2.1, ibid.).
    #[serde(default = "sf_v0")]
    pub person_strength_m2ps2: f64,
    /// Range sigma of the repulsion between people, m (0.3 m, ibid.).
    #[serde(default = "sf_sigma")]
    pub person_range_m: f64,
    /// Step time dt of the elliptical potential, s (2 s, Helbing and Molnar 1995).
    #[serde(default = "sf_step")]
    pub step_time_s: f64,
    /// Strength U0 of wall and obstacle repulsion, m^2/s^2 (10, Helbing and Molnar 1995).
    #[serde(default = "sf_u0")]
    pub wall_strength_m2ps2: f64,
    /// Range R of wall and obstacle repulsion, m (0.2 m, ibid.).
    #[serde(default = "sf_r")]
    pub wall_range_m: f64,
    /// Strength of the robot's repulsion, m^2/s^2 (as a person's by default).
    #[serde(default = "sf_v0")]
    pub robot_strength_m2ps2: f64,
    /// Half-angle of the field of view, rad (100 degrees, ibid.).
    #[serde(default = "sf_fov")]
    pub fov_half_angle_rad: f64,
    /// Weight of forces from behind, outside the field of view (0.5, ibid.).
    #[serde(default = "sf_out_of_view")]
    pub out_of_view_weight: f64,
    /// Distance within which a goal counts as reached, m.
    #[serde(default = "sf_goal")]
    pub goal_tolerance_m: f64,
    /// Body mass of a person, kg (80 kg, as in Helbing, Farkas and Vicsek 2000).
    #[serde(default = "sf_mass")]
    pub mass_kg: f64,
}

fn sf_speed_mean() -> f64 {
    1.34
}
fn sf_speed_sd() -> f64 {
    0.26
}
fn sf_max_speed_factor() -> f64 {
    1.3
}
fn sf_tau() -> f64 {
    0.5
}
fn sf_v0() -> f64 {
    2.1
}
fn sf_sigma() -> f64 {
    0.3
}
fn sf_step() -> f64 {
    2.0
}
fn sf_u0() -> f64 {
    10.0
}
fn sf_r() -> f64 {
    0.2
}
fn sf_fov() -> f64 {
    100f64.to_radians()
}
fn sf_out_of_view() -> f64 {
    0.5
}
fn sf_goal() -> f64 {
    0.5
}
fn sf_mass() -> f64 {
    80.0
}

impl Default for SocialForceSpec {
    fn default() -> Self {
        Self {
            desired_speed_mps: sf_speed_mean(),
            desired_speed_sd_mps: sf_speed_sd(),
            max_speed_factor: sf_max_speed_factor(),
            relaxation_time_s: sf_tau(),
            person_strength_m2ps2: sf_v0(),
            person_range_m: sf_sigma(),
            step_time_s: sf_step(),
            wall_strength_m2ps2: sf_u0(),
            wall_range_m: sf_r(),
            robot_strength_m2ps2: sf_v0(),
            fov_half_angle_rad: sf_fov(),
            out_of_view_weight: sf_out_of_view(),
            goal_tolerance_m: sf_goal(),
            mass_kg: sf_mass(),
        }
    }
}

/// The robot's sensors.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SensingSpec {
    /// The tracker that reports the target person's pose.
    #[serde(default)]
    pub tracker: TrackerSpec,
    /// The 2D lidar that finds obstacles.
    #[serde(default)]
    pub lidar: LidarSpec,
}

/// The person tracker (the paper used an electromagnetic tracker at 20 Hz). Exact by default:
/// a sample at every control tick, no latency, no noise.
#[derive(Debug, Clone, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct TrackerSpec {
    /// Sample rate, Hz; absent = a fresh sample at every control tick.
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// Age of a sample when it reaches the controller, s.
    #[serde(default)]
    pub latency_s: f64,
    /// Standard deviation of the position noise on each axis, m (seeded).
    #[serde(default)]
    pub position_noise_m: f64,
    /// Standard deviation of the heading noise, rad (seeded).
    #[serde(default)]
    pub heading_noise_rad: f64,
}

/// A planar lidar at the robot's centroid; its hits are clustered into circles and points.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct LidarSpec {
    /// Whether the robot has one.
    #[serde(default = "yes")]
    pub enabled: bool,
    /// Scan rate, Hz; absent = a fresh scan at every control tick. Between scans the
    /// controller sees the last one (real 2D lidars turn at 5-40 Hz).
    #[serde(default)]
    pub rate_hz: Option<f64>,
    /// Number of beams over the field of view.
    #[serde(default = "lidar_beams")]
    pub beams: u32,
    /// Field of view centred on the heading, rad (2 pi = all round).
    #[serde(default = "lidar_fov")]
    pub fov_rad: f64,
    /// Maximum range, m.
    #[serde(default = "lidar_range")]
    pub range_m: f64,
    /// Standard deviation of the range noise, m (seeded).
    #[serde(default)]
    pub noise_m: f64,
    /// Neighbouring hits closer than this belong to one cluster, m.
    #[serde(default = "lidar_gap")]
    pub cluster_gap_m: f64,
    /// Clusters wider than this (walls) are reported as points this far apart, m.
    #[serde(default = "lidar_max_circle")]
    pub max_circle_diameter_m: f64,
    /// Whether the target person's own hits are left out of the obstacles.
    #[serde(default = "yes")]
    pub ignore_target: bool,
}

fn yes() -> bool {
    true
}
fn lidar_beams() -> u32 {
    360
}
fn lidar_fov() -> f64 {
    2.0 * std::f64::consts::PI
}
fn lidar_range() -> f64 {
    8.0
}
fn lidar_gap() -> f64 {
    0.15
}
fn lidar_max_circle() -> f64 {
    1.2
}

impl Default for LidarSpec {
    fn default() -> Self {
        Self {
            enabled: true,
            rate_hz: None,
            beams: lidar_beams(),
            fov_rad: lidar_fov(),
            range_m: lidar_range(),
            noise_m: 0.0,
            cluster_gap_m: lidar_gap(),
            max_circle_diameter_m: lidar_max_circle(),
            ignore_target: true,
        }
    }
}
