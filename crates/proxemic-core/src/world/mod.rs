//! World files: the serde schema, its defaults, validation, and errors that point at the text.
//!
//! A world file is TOML in SI units (see docs/worlds.md for the format); units are in the field
//! names (metres, seconds, radians, kilograms, newtons). Loading parses with serde
//! (`deny_unknown_fields` everywhere), then checks that the values make sense; every problem
//! names the file, line, column and field path, and says what would be valid.
//!
//! The schema is split by TOML table, each table's type beside its checks: `run` (`plant`,
//! `[run]`), `arena`, `people`, `formations` (standing conversational groups), `crowd`,
//! `sensing`, `robot` (`[robot]`, `[[robots]]`) and `controller`, and `lesson` (a world that
//! teaches); `validate` holds the `Checker` and the order in which the tables are checked, and
//! `limits` the bounds on every count, size, rate, duration and coordinate.

mod arena;
mod controller;
pub mod crossings;
mod crowd;
mod crowd_check;
pub(crate) mod crowd_spots;
mod dotted;
mod error;
mod formations;
pub mod lesson;
pub mod limits;
mod people;
mod robot;
pub mod route;
mod run;
mod sensing;
pub mod summary;
pub mod trajectory;
mod validate;

pub use arena::{ArenaSpec, BoxSpec, ObstacleSpec, WallSpec};
pub use controller::{
    ControllerKind, ControllerSpec, ExternalSpec, ImpedancePlusSpec, ImpedanceSpec, OpenLoopSpec,
    PidSpec, PotentialFieldSpec, Setpoint,
};
pub use crowd::{
    CrowdBodies, CrowdModelKind, CrowdSpec, FlowSpec, GroupSpec, Region, SocialForceSpec, WallLaw,
};
pub use dotted::{SetPathError, set_path, unset_path};
pub use error::{Problem, WorldError, line_column, render_report};
pub use formations::{
    FACING_TOLERANCE_RAD, FormationSpec, MAX_FORMATION_MEMBERS, OSpace, P_SPACE_GAP_MAX_M,
};
pub use people::{Leg, MotionKind, PersonSpec, Role, replay_person_id};
pub use robot::{ExtraRobotSpec, Footprint, ModelSpec, PRIMARY_ROBOT_ID, RobotSpec};
pub use route::{PersonMotion, Route, RouteError};
pub use run::{PlantKind, RunSpec, duration_problem};
pub use sensing::{Association, LidarSpec, SensingSpec, TrackerSpec};
pub use trajectory::{ReplaySpec, Track, TrajectoryError, TrajectoryFormat};

use crate::math::Pose2;
use error::SpannedDoc;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};
use std::sync::Arc;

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
    /// The target person and bystanders. A loaded [`World`] holds one entry per person: an
    /// entry that replays a whole trajectory file is replaced by one entry per id of it.
    #[serde(default)]
    pub people: Vec<PersonSpec>,
    /// Standing conversational groups (F-formations) of named people, whose o-spaces the
    /// metrics watch and the frames draw.
    #[serde(default)]
    pub formations: Vec<FormationSpec>,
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
    /// What the world teaches, when it is a lesson (`proxemic lesson`); runs ignore it.
    /// Always serialised (`None` too), as postcard, which checkpoints use, needs.
    #[serde(default)]
    pub lesson: Option<lesson::LessonSpec>,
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

/// A validated world together with where it came from.
#[derive(Debug, Clone)]
pub struct World {
    /// The validated description.
    pub spec: WorldSpec,
    /// The file it was read from (or a name for text given directly).
    pub file: PathBuf,
    /// Hex SHA-256 of the source bytes, for provenance in run summaries.
    pub sha256: String,
    /// The compiled route of every person, in `spec.people` order (empty for non-scripted people).
    pub routes: Vec<Route>,
    /// The recorded track of every replayed person, in `spec.people` order (`None` for others).
    pub tracks: Vec<Option<Track>>,
}

impl World {
    /// The world's name: `name` in the file, else the file stem.
    pub fn name(&self) -> String {
        self.spec.name.clone().unwrap_or_else(|| {
            self.file
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "world".into())
        })
    }

    /// Index of the target person in `spec.people`, if there is one.
    pub fn target_index(&self) -> Option<usize> {
        self.spec.people.iter().position(|p| p.role == Role::Target)
    }

    /// Reads and validates a world file.
    pub fn load(path: impl AsRef<Path>) -> Result<World, WorldError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|source| WorldError::Io {
            file: path.to_path_buf(),
            source,
        })?;
        World::from_source(path, &text)
    }

    /// Parses and validates world text; `file` names it in errors, and its folder is where
    /// relative trajectory files are read from.
    pub fn from_source(file: impl AsRef<Path>, text: &str) -> Result<World, WorldError> {
        let files = trajectory::FileSource::beside(file.as_ref(), None);
        World::from_source_with(file, text, &files)
    }

    /// Parses and validates world text whose trajectory files are read from `files` (the
    /// files a package carries for its shipped worlds, say); `file` names it in errors.
    pub fn from_source_with(
        file: impl AsRef<Path>,
        text: &str,
        files: &trajectory::FileSource,
    ) -> Result<World, WorldError> {
        let file = file.as_ref().to_path_buf();
        let doc = SpannedDoc::parse(text);
        let invalid = |problems: Vec<Problem>| WorldError::Invalid {
            file: file.clone(),
            source_text: Arc::from(text),
            problems,
        };
        let spec: WorldSpec = toml::from_str(text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let message = e.message().trim().to_string();
            let help = help_for_serde_message(&message);
            invalid(vec![doc.problem(doc.path_at(&span), span, message, help)])
        })?;
        let (people, problems) = validate::validate(&spec, &doc, files);
        if !problems.is_empty() {
            return Err(invalid(problems));
        }
        let mut spec = spec;
        spec.people = people.specs;
        let sha256 = Sha256::digest(text.as_bytes())
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect();
        Ok(World {
            spec,
            file,
            sha256,
            routes: people.routes,
            tracks: people.tracks,
        })
    }
}

impl World {
    /// Validates a world given as its parsed description rather than its text (one restored
    /// from a checkpoint, say): the same checks as [`World::from_source`], with problems that
    /// name the field but point at no text. `file` and `sha256` are kept as its provenance.
    pub fn from_spec(
        file: impl AsRef<Path>,
        sha256: String,
        spec: WorldSpec,
    ) -> Result<World, WorldError> {
        let file = file.as_ref().to_path_buf();
        let doc = SpannedDoc::parse("");
        let files = trajectory::FileSource::beside(&file, None);
        let (people, problems) = validate::validate(&spec, &doc, &files);
        if !problems.is_empty() {
            return Err(WorldError::Invalid {
                file,
                source_text: Arc::from(""),
                problems,
            });
        }
        let mut spec = spec;
        spec.people = people.specs;
        Ok(World {
            spec,
            file,
            sha256,
            routes: people.routes,
            tracks: people.tracks,
        })
    }
}

fn help_for_serde_message(message: &str) -> Option<String> {
    if message.contains("unknown field") || message.contains("unknown variant") {
        Some("check the spelling against the world format in docs/worlds.md".into())
    } else if message.contains("missing field") {
        Some("add the field; docs/worlds.md lists what each table needs".into())
    } else if message.contains("invalid type") {
        Some("numbers need no quotes; points are written [x, y]".into())
    } else {
        None
    }
}

/// Every `*.toml` file in a folder, sorted by name.
pub fn world_files(dir: impl AsRef<Path>) -> std::io::Result<Vec<PathBuf>> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    Ok(files)
}
