//! Checkpoints of headless runs: `OUT/checkpoint.bin` holds the whole simulation state (see
//! [`Sim::save_state`]), the metrics so far and where each of the run's files stood, so that
//! [`super::resume_headless`] continues the run and its `trace.csv`, `crowd.csv` and metrics
//! come out byte-identical to an uninterrupted run's.
//!
//! The file is a magic line, a layout version, the SHA-256 of the contents and the contents
//! (postcard); a file cut short or changed is refused before anything is decoded. A
//! checkpoint is taken between two physics steps, after every file's rows so far are written
//! and synced; it is written to `checkpoint.bin.partial`, synced and renamed over the last
//! one, so a run killed at any moment leaves either the previous checkpoint or the new one,
//! never half of one.

use super::recorder::{FileMark, Recorder};
use crate::files::{FileContext, FileError};
use crate::metrics::Metrics;
use crate::runner::{Observer, ObserverError, Runner};
use crate::sim::{ExternalControllers, Sim, StateSaveError};
use crate::world::{World, WorldError, WorldSpec};
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The name of a run's checkpoint in its output folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.bin";

/// The first bytes of every checkpoint file.
const MAGIC: &[u8] = b"proxemic checkpoint\n";

/// The layout version; a checkpoint of another version is refused, not misread. 2: the
/// metrics gained the whole-run following errors and the bystanders. 3: the tracker carries
/// its line-of-sight state (its detection stream, who is in flight, its track), the metrics
/// `following.success` and the perception fold, the improved follower its search. 4: the
/// metrics carry the formations' o-space folds. 5: the impedance, improved and
/// potential-field tables carry alpha_d, and the metrics the bearing they measure against.
/// 6: the potential-field table carries `face_person_below_mps`.
const VERSION: u32 = 6;

/// Why a checkpoint could not be written or read.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointError {
    /// The file could not be read or written.
    #[error(transparent)]
    Io(#[from] FileError),
    /// The file is not a checkpoint.
    #[error("{} is not a proxemic checkpoint (it does not start with {:?})", path.display(), String::from_utf8_lossy(MAGIC).trim_end())]
    NotACheckpoint {
        /// The file.
        path: PathBuf,
    },
    /// The checkpoint was written by a build with another layout.
    #[error(
        "{} is a version {found} checkpoint and this build reads version {VERSION}: resume it \
         with the proxemic that wrote it",
        path.display()
    )]
    Version {
        /// The file.
        path: PathBuf,
        /// Its version.
        found: u32,
    },
    /// The checkpoint's contents cannot be read back (a damaged file).
    #[error("{} is damaged: {why}", path.display())]
    Damaged {
        /// The file.
        path: PathBuf,
        /// What failed.
        why: String,
    },
    /// The world saved in the checkpoint no longer validates.
    #[error("the world saved in {} does not validate: {source}", path.display())]
    World {
        /// The file.
        path: PathBuf,
        /// The problems.
        #[source]
        source: Box<WorldError>,
    },
    /// The simulation state could not be saved.
    #[error(transparent)]
    State(#[from] StateSaveError),
    /// The checkpoint's checksum matches, but its state does not hang together (a file edited
    /// by hand, or written by another build): refused at restore.
    #[error("{} cannot be resumed: {source}", path.display())]
    Restore {
        /// The file.
        path: PathBuf,
        /// What does not fit.
        #[source]
        source: StateSaveError,
    },
    /// The run resumed from the checkpoint failed at a later step, because its state did not
    /// hang together in a way the checks at restore could not see.
    #[error(
        "{} cannot be resumed: the restored run failed at step {step} ({why}); its state does \
         not hang together (a file edited by hand, or written by another build)",
        path.display()
    )]
    Inconsistent {
        /// The file.
        path: PathBuf,
        /// The physics step that failed.
        step: u64,
        /// The failure.
        why: String,
    },
}

/// What a checkpoint file holds after its magic and version.
#[derive(Serialize, Deserialize)]
struct Contents {
    world_file: String,
    world_sha256: String,
    world: WorldSpec,
    at_s: f64,
    sim: Vec<u8>,
    metrics: Vec<u8>,
    files: Vec<FileMark>,
    /// Wall-clock seconds the run had taken up to the checkpoint.
    wall_time_s: f64,
    /// The interval the run was checkpointing at, s.
    every_s: f64,
}

/// A checkpoint read back from its file.
pub struct Checkpoint {
    path: PathBuf,
    contents: Contents,
}

impl Checkpoint {
    /// Reads and checks the checkpoint at `path`.
    pub fn read(path: &Path) -> Result<Checkpoint, CheckpointError> {
        let bytes = std::fs::read(path).file_context("cannot read", path)?;
        Checkpoint::from_bytes(path, &bytes)
    }

    /// Checks and decodes the bytes of a checkpoint; `path` names them in errors (the file
    /// they came from, or a label such as `<state>` for bytes held in memory).
    pub fn from_bytes(path: &Path, bytes: &[u8]) -> Result<Checkpoint, CheckpointError> {
        let Some(rest) = bytes.strip_prefix(MAGIC) else {
            return Err(CheckpointError::NotACheckpoint {
                path: path.to_path_buf(),
            });
        };
        let damaged = |why: String| CheckpointError::Damaged {
            path: path.to_path_buf(),
            why,
        };
        let (version, body) = rest
            .split_first_chunk::<4>()
            .ok_or_else(|| damaged("it ends before its version".into()))?;
        let found = u32::from_le_bytes(*version);
        if found != VERSION {
            return Err(CheckpointError::Version {
                path: path.to_path_buf(),
                found,
            });
        }
        // A flipped bit must be refused here: decoded, it could be a state that panics later.
        let (digest, body) = body
            .split_first_chunk::<32>()
            .ok_or_else(|| damaged("it ends before its checksum".into()))?;
        if Sha256::digest(body).as_slice() != digest {
            return Err(damaged(
                "its SHA-256 does not match its contents (cut short or changed)".into(),
            ));
        }
        let contents: Contents = postcard::from_bytes(body).map_err(|e| damaged(e.to_string()))?;
        Ok(Checkpoint {
            path: path.to_path_buf(),
            contents,
        })
    }

    /// The file it was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Simulated time of the checkpoint, s.
    pub fn at_s(&self) -> f64 {
        self.contents.at_s
    }

    /// The interval the run was checkpointing at, s.
    pub fn every_s(&self) -> f64 {
        self.contents.every_s
    }

    /// Wall-clock seconds the run had taken up to the checkpoint.
    pub fn wall_time_s(&self) -> f64 {
        self.contents.wall_time_s
    }

    /// The files of the run and where each stood.
    pub fn files(&self) -> &[FileMark] {
        &self.contents.files
    }

    /// The world of the run, as it ran (with its overrides), validated again.
    pub fn world(&self) -> Result<World, CheckpointError> {
        let c = &self.contents;
        World::from_spec(&c.world_file, c.world_sha256.clone(), c.world.clone()).map_err(|source| {
            CheckpointError::World {
                path: self.path.clone(),
                source: Box::new(source),
            }
        })
    }

    /// The saved simulation state, for [`Sim::restore`].
    pub fn sim_state(&self) -> &[u8] {
        &self.contents.sim
    }

    /// The sim at the checkpoint: the world rebuilt, the saved state put over it and checked
    /// against it (`external` as for [`Sim::with_controllers`]). Whatever the file holds, this
    /// returns an error naming the file rather than panicking.
    pub fn restore(&self, external: ExternalControllers) -> Result<Sim, CheckpointError> {
        let world = self.world()?;
        let restored = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            Sim::restore(world, external, self.sim_state())
        }));
        match restored {
            Ok(Ok(sim)) => Ok(sim),
            Ok(Err(source)) => Err(CheckpointError::Restore {
                path: self.path.clone(),
                source,
            }),
            Err(panic) => Err(CheckpointError::Inconsistent {
                path: self.path.clone(),
                step: 0,
                why: panic_message(&*panic),
            }),
        }
    }

    /// Runs `f` on a runner of a sim restored from this checkpoint. A panic inside (the state
    /// passed the checks at restore but breaks a later step, say a physics structure edited by
    /// hand) becomes [`CheckpointError::Inconsistent`], naming the file and the step.
    pub fn guard<T>(
        &self,
        runner: &mut Runner,
        f: impl FnOnce(&mut Runner) -> T,
    ) -> Result<T, CheckpointError> {
        let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| f(&mut *runner)));
        outcome.map_err(|panic| CheckpointError::Inconsistent {
            path: self.path.clone(),
            step: runner.sim().step_index(),
            why: panic_message(&*panic),
        })
    }

    /// The metrics of every robot at the checkpoint.
    pub fn metrics(&self) -> Result<Vec<Metrics>, CheckpointError> {
        Metrics::restore_states(&self.contents.metrics).map_err(|why| CheckpointError::Damaged {
            path: self.path.clone(),
            why: format!("its metrics: {why}"),
        })
    }
}

/// The message a panic carried (a `&str` or a `String`, as `panic!` makes them).
fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = panic.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = panic.downcast_ref::<String>() {
        s.clone()
    } else {
        "a panic without a message".to_string()
    }
}

/// When and where a run writes its checkpoints.
pub(super) struct Plan {
    every_s: f64,
    every_steps: u64,
    next_step: u64,
    path: PathBuf,
    /// Wall-clock time before this process took the run over (a resumed run's).
    wall_before_s: f64,
    started: Instant,
    /// Checkpoints written by this process.
    pub(super) written: u64,
}

impl Plan {
    /// Checkpoints every `every_s` simulated seconds of `sim`'s run into `dir`.
    pub(super) fn new(every_s: f64, dir: &Path, sim: &Sim, wall_before_s: f64) -> Plan {
        let every_steps = ((every_s / sim.dt_s()).round() as u64).max(1);
        Plan {
            every_s,
            every_steps,
            next_step: (sim.step_index() / every_steps + 1) * every_steps,
            path: dir.join(CHECKPOINT_FILE),
            wall_before_s,
            started: Instant::now(),
            written: 0,
        }
    }

    /// Wall-clock seconds of the whole run so far.
    pub(super) fn wall_time_s(&self) -> f64 {
        self.wall_before_s + self.started.elapsed().as_secs_f64()
    }
}

/// The observer of a recorded run: its files, its metrics and, when asked for, its
/// checkpoints. One observer for all three, because a checkpoint needs the other two's state.
pub(super) struct Recording {
    pub(super) recorder: Recorder,
    pub(super) metrics: Vec<Metrics>,
    pub(super) plan: Option<Plan>,
}

impl Recording {
    /// Writes a checkpoint of the run as it stands (between two steps).
    pub(super) fn checkpoint(&mut self, sim: &Sim) -> Result<PathBuf, CheckpointError> {
        let Some(plan) = &mut self.plan else {
            unreachable!("a checkpoint without a plan");
        };
        let dir = plan.path.parent().unwrap_or(Path::new(".")).to_path_buf();
        let files = self
            .recorder
            .marks()
            .file_context("cannot sync the run's files into", &dir)?;
        let bytes = encode(sim, &self.metrics, files, plan.wall_time_s(), plan.every_s)?;
        write_atomically(&plan.path, &bytes)?;
        plan.written += 1;
        plan.next_step = (sim.step_index() / plan.every_steps + 1) * plan.every_steps;
        Ok(plan.path.clone())
    }
}

impl Observer for Recording {
    fn on_step(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        // Before the metrics see the step's starting state: a resumed run's first call is
        // this same on_step, with the same state.
        if let Some(plan) = &self.plan
            && sim.step_index() >= plan.next_step
        {
            self.checkpoint(sim)?;
        }
        self.metrics.on_step(sim)
    }

    fn on_tick(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        self.recorder.on_tick(sim)?;
        self.metrics.on_tick(sim)
    }

    fn on_end(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        self.metrics.on_end(sim)
    }
}

/// The bytes of a checkpoint of `sim` now, with its robots' `metrics` and its files' marks.
fn encode(
    sim: &Sim,
    metrics: &[Metrics],
    files: Vec<FileMark>,
    wall_time_s: f64,
    every_s: f64,
) -> Result<Vec<u8>, CheckpointError> {
    let world = sim.world();
    let contents = Contents {
        world_file: world.file.display().to_string(),
        world_sha256: world.sha256.clone(),
        // A run does not use a lesson, and postcard cannot hold the TOML values of its
        // changes: the checkpoint keeps the world without it.
        world: crate::world::WorldSpec {
            lesson: None,
            ..world.spec.clone()
        },
        at_s: sim.time_s(),
        sim: sim.save_state()?,
        metrics: Metrics::save_states(metrics),
        files,
        wall_time_s,
        every_s,
    };
    let body = postcard::to_allocvec(&contents).expect("serialising to memory cannot fail");
    let mut bytes = MAGIC.to_vec();
    bytes.extend_from_slice(&VERSION.to_le_bytes());
    bytes.extend_from_slice(&Sha256::digest(&body));
    bytes.extend(body);
    Ok(bytes)
}

/// The state of a run held in memory rather than written into a run folder (Python's
/// `Sim.save_state`): a checkpoint of `sim` and its robots' `metrics` with no files, which
/// [`Checkpoint::from_bytes`] reads back. Its wall time and checkpoint interval are 0.
pub fn state_bytes(sim: &Sim, metrics: &[Metrics]) -> Result<Vec<u8>, CheckpointError> {
    encode(sim, metrics, Vec::new(), 0.0, 0.0)
}

/// Writes `bytes` to `path` through `path.partial`: synced, then renamed over `path`.
fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let partial = path.with_extension("bin.partial");
    let mut file = std::fs::File::create(&partial).file_context("cannot write", &partial)?;
    file.write_all(bytes)
        .file_context("cannot write", &partial)?;
    file.sync_all().file_context("cannot sync", &partial)?;
    drop(file);
    std::fs::rename(&partial, path).file_context("cannot rename", &partial)?;
    // The rename itself is durable once the folder is synced (best effort where a folder
    // cannot be opened for it).
    if let Some(dir) = path.parent()
        && let Ok(d) = std::fs::File::open(if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        })
    {
        let _ = d.sync_all();
    }
    Ok(())
}
