//! The viewer's state without a window: the running [`Sim`], its metrics, plot history and
//! recording, changed only by [`UiCommand`]s applied between physics steps. Everything here
//! runs headless, so the commands are tested without a window or a GPU.

mod commands;
mod edit;
mod frame;
mod lesson;
mod plots;
mod recording;

pub use commands::{Layer, Limit, Param, ResetTo, Switch, UiCommand};
pub use edit::{Body, BodyInfo};
pub use frame::what_to_watch;
pub use lesson::{Check, LessonState, lesson_files};
use plots::Plots;
pub use plots::Sample;
use proxemic_core::metrics::Metrics;
use proxemic_core::runner::{Observer, Observers, Runner};
use proxemic_core::sim::Sim;
use proxemic_core::sim::people::{Driver, KeyboardInput};
use proxemic_core::view::Traces;
use proxemic_core::world::{ControllerKind, ImpedanceSpec, World};
use recording::Recording;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

/// Slowest and fastest speed factors (simulated seconds per real second).
pub const SPEED_RANGE: (f64, f64) = (0.1, 8.0);

/// Seconds of history the live plots keep.
pub const HISTORY_S: f64 = 20.0;

/// Most simulated time one frame may catch up, seconds of real time (times the speed): a slow
/// frame drops time instead of stepping ever more to catch up (the spiral of death).
pub const MAX_CATCH_UP_S: f64 = 0.1;

/// Which of the viewer's layers are shown.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ViewLayers {
    /// Zones and rings round the target, and the formations' o-spaces.
    pub zones: bool,
    /// The interaction force arrow.
    pub forces: bool,
    /// Lidar beams and obstacles.
    pub lidar: bool,
    /// Fading paths.
    pub traces: bool,
    /// The desired position X_d.
    pub desired_position: bool,
    /// Text labels (zones, ids, forces) and the legend.
    pub labels: bool,
    /// The line-of-sight tracker's view: line of sight, last-seen pose, prediction.
    pub perception: bool,
}

impl Default for ViewLayers {
    fn default() -> Self {
        Self {
            zones: true,
            forces: true,
            lidar: false,
            traces: true,
            desired_position: true,
            labels: true,
            perception: true,
        }
    }
}

/// The viewer's state: the world, its simulation, and what the panels show.
pub struct Session {
    /// The world as loaded (what [`ResetTo::World`] goes back to).
    loaded: World,
    /// The world with the user's parameters, which restarts use.
    world: World,
    runner: Runner,
    /// Running metrics of every robot, `[robot]` first.
    metrics: Vec<Metrics>,
    traces: Traces,
    plots: Plots,
    /// The robot the panels and the lidar and X_d layers are about.
    selected: usize,
    /// Shown layers.
    pub layers: ViewLayers,
    paused: bool,
    speed: f64,
    accumulator_s: f64,
    recording: Option<Recording>,
    keyboard: KeyboardInput,
    /// The latest problem to show (broken world file, refused command, failed write).
    pub message: Option<String>,
    /// Summaries of recordings finished in this session: (folder, trace rows).
    pub finished_recordings: Vec<(PathBuf, u64)>,
    /// The lesson, when the loaded world has a `[lesson]` (lesson mode).
    lesson: Option<LessonState>,
}

/// Why the viewer cannot run `world`: it has robots whose controller the program supplies.
pub fn external_message(world: &World) -> String {
    format!(
        "{}: robot(s) {} have kind = \"external\"; their controllers come from a program \
         (the library's Sim::with_controllers), which the viewer is not",
        world.file.display(),
        world.spec.external_robots().join(", ")
    )
}

impl Session {
    /// A paused-or-running session of `world` at t = 0 (running: the viewer starts playing).
    pub fn new(world: World) -> Session {
        let sim = Sim::new(world.clone());
        let metrics = Metrics::for_every_robot(&sim);
        let runner = Runner::new(sim);
        let mut session = Session {
            loaded: world.clone(),
            world,
            runner,
            metrics,
            traces: Traces::default(),
            plots: Plots::default(),
            selected: 0,
            layers: ViewLayers::default(),
            paused: false,
            speed: 1.0,
            accumulator_s: 0.0,
            recording: None,
            keyboard: KeyboardInput::default(),
            message: None,
            finished_recordings: Vec::new(),
            lesson: None,
        };
        match lesson::lesson_of(&session.loaded) {
            Ok(l) => session.lesson = l,
            Err(e) => session.message = Some(e),
        }
        session.observe(|runner, observers| runner.start(observers));
        session
    }

    /// The running simulation.
    pub fn sim(&self) -> &Sim {
        self.runner.sim()
    }

    /// Running metrics of the selected robot in the current run.
    pub fn metrics(&self) -> &Metrics {
        &self.metrics[self.selected]
    }

    /// The selected robot's live-plot samples, oldest first (the last [`HISTORY_S`] seconds).
    pub fn history(&self) -> &VecDeque<Sample> {
        &self.plots.0[self.selected]
    }

    /// The robot the panels show (0 is `[robot]`).
    pub fn selected_robot(&self) -> usize {
        self.selected
    }

    /// Whether stepping is paused.
    pub fn paused(&self) -> bool {
        self.paused
    }

    /// Simulated seconds per real second.
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// The world with the user's parameters (what a restart runs).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The folder being recorded into, if any.
    pub fn recording_dir(&self) -> Option<&Path> {
        self.recording.as_ref().map(|r| r.dir.as_path())
    }

    /// The follower's current parameters (the paper's when the world names none); `None` when
    /// the world's controller is not the impedance follower.
    pub fn impedance(&self) -> Option<ImpedanceSpec> {
        let c = &self.world.spec.controller;
        (c.kind == ControllerKind::Impedance).then(|| c.impedance.clone().unwrap_or_default())
    }

    /// The keyboard-driven person (the first one, in world-file order), if any.
    pub fn keyboard_person(&self) -> Option<usize> {
        self.runner
            .sim()
            .people()
            .iter()
            .position(|p| matches!(p.driver, Driver::Keyboard(_)))
    }

    /// Applies one command. Nothing here panics on bad input: refused commands set
    /// [`Session::message`].
    pub fn apply(&mut self, command: UiCommand) {
        match command {
            UiCommand::Pause => self.paused = true,
            UiCommand::Resume | UiCommand::ContinueFromPause => {
                if let Some(l) = &mut self.lesson {
                    l.pending_pause = None;
                }
                self.paused = false;
                self.accumulator_s = 0.0;
            }
            UiCommand::OpenLesson(path) => self.open_lesson(&path),
            UiCommand::NextCaption => self.step_caption(1),
            UiCommand::PreviousCaption => self.step_caption(-1),
            UiCommand::TryThis(i) => self.try_this(i),
            UiCommand::LessonWorld => self.lesson_world(),
            UiCommand::CheckQuestion(i) => self.check_question(i),
            UiCommand::Step => {
                self.paused = true;
                self.step();
            }
            UiCommand::SetSpeed(s) if s.is_finite() => {
                self.speed = s.clamp(SPEED_RANGE.0, SPEED_RANGE.1);
            }
            UiCommand::SetSpeed(s) => self.message = Some(format!("speed {s} is not a number")),
            UiCommand::Restart => self.restart(),
            UiCommand::LoadWorld(path) => match World::load(&path) {
                Ok(world) if !world.spec.external_robots().is_empty() => {
                    self.message = Some(external_message(&world));
                }
                Ok(world) => {
                    self.message = None;
                    // A lesson file opens in lesson mode; any other world leaves it.
                    match lesson::lesson_of(&world) {
                        Ok(l) => self.lesson = l,
                        Err(e) => {
                            self.lesson = None;
                            self.message = Some(e);
                        }
                    }
                    self.loaded = world.clone();
                    self.world = world;
                    self.restart();
                }
                Err(e) => self.message = Some(proxemic_core::world::render_report(&e)),
            },
            UiCommand::SetParam(Param::ControlHz, hz) => {
                if !(hz.is_finite() && hz > 0.0) {
                    self.message = Some(format!("control rate {hz} Hz must be positive"));
                } else {
                    self.world.spec.run.control_hz = hz;
                    // The tick schedule is fixed at t = 0, so a new rate needs a new run.
                    if self.runner.sim().step_index() == 0 {
                        self.restart();
                    }
                }
            }
            UiCommand::SetParam(param, value) => self.edit_impedance(|s| {
                let slot = match param {
                    Param::RhoD => &mut s.rho_d_m,
                    Param::Inertia => &mut s.inertia_kg,
                    Param::Damping => &mut s.damping_nspm,
                    Param::Stiffness => &mut s.stiffness_npm,
                    Param::Gamma => &mut s.repulsion_gain_n,
                    Param::Exponent => &mut s.repulsion_exponent,
                    Param::HeadingGain => &mut s.heading_gain_per_s,
                    Param::DeltaX => &mut s.compensator_threshold_m[0],
                    Param::DeltaY => &mut s.compensator_threshold_m[1],
                    Param::K0 => &mut s.avoidance_gain_per_s2,
                    Param::C1 => &mut s.avoidance_angle_decay_per_rad,
                    Param::C2 => &mut s.avoidance_distance_decay_per_m,
                    Param::SafeDistance => &mut s.safe_distance_m,
                    Param::ControlHz => unreachable!("handled above"),
                };
                *slot = value;
            }),
            UiCommand::SetLimit(limit, value) => self.edit_impedance(|s| {
                let slot = match limit {
                    Limit::Speed => &mut s.max_speed_mps,
                    Limit::TurnRate => &mut s.max_turn_rate_radps,
                    Limit::Accel => &mut s.max_accel_mps2,
                    Limit::AngularAccel => &mut s.max_angular_accel_radps2,
                };
                *slot = value;
            }),
            UiCommand::SetSwitch(switch, on) => self.edit_impedance(|s| match switch {
                Switch::Repulsion => s.repulsion = on,
                Switch::Compensator => s.compensator = on,
                Switch::Avoidance => s.avoidance = on,
            }),
            UiCommand::ResetParams(to) => {
                let hz = self.loaded.spec.run.control_hz;
                self.world.spec.run.control_hz = hz;
                let controller = match to {
                    ResetTo::World => self.loaded.spec.controller.clone(),
                    ResetTo::Paper => {
                        let mut c = self.world.spec.controller.clone();
                        c.impedance = Some(ImpedanceSpec::default());
                        c
                    }
                };
                self.set_controller(controller);
            }
            UiCommand::KeyInput(input) => {
                self.keyboard = input;
                match self.keyboard_person() {
                    Some(i) => self.runner.sim_mut().set_keyboard_input(i, input),
                    None if input != KeyboardInput::default() => {
                        self.message = Some(
                            "nobody is keyboard-driven: press T to take over the target".into(),
                        )
                    }
                    None => {}
                }
            }
            UiCommand::TakeOverTarget => match self.runner.sim().target_index() {
                Some(t) if self.runner.sim_mut().take_keyboard_control(t) => {
                    self.runner.sim_mut().set_keyboard_input(t, self.keyboard);
                }
                Some(_) => self.message = Some("the target is a crowd member".into()),
                None => self.message = Some("this world has no target".into()),
            },
            UiCommand::SetLayer(layer, on) => {
                let l = &mut self.layers;
                match layer {
                    Layer::Zones => l.zones = on,
                    Layer::Forces => l.forces = on,
                    Layer::Lidar => l.lidar = on,
                    Layer::Traces => l.traces = on,
                    Layer::DesiredPosition => l.desired_position = on,
                    Layer::Labels => l.labels = on,
                    Layer::Perception => l.perception = on,
                }
            }
            UiCommand::StartRecording(dir) => {
                self.stop_recording();
                if let Err(e) = self.start_recording(&dir) {
                    self.message = Some(format!("cannot record into {}: {e}", dir.display()));
                }
            }
            UiCommand::StopRecording => self.stop_recording(),
            UiCommand::SelectRobot(i) if i < self.runner.sim().robot_count() => {
                self.selected = i;
                self.message = None;
            }
            UiCommand::SelectRobot(i) => {
                self.message = Some(format!(
                    "there is no robot {i}: this world has {} (0 is [robot])",
                    self.runner.sim().robot_count()
                ));
            }
            UiCommand::MoveBody(body, to_in_world_m) => self.move_body(body, to_in_world_m),
            UiCommand::AddObstacle {
                center_in_world_m,
                radius_m,
            } => self.add_obstacle(center_in_world_m, radius_m),
            UiCommand::RemoveObstacle(i) => self.remove_obstacle(i),
            UiCommand::SaveWorldAs(path) => self.save_world_as(&path),
        }
    }

    /// Advances by `real_dt_s` of wall-clock time times the speed factor, in whole physics
    /// steps (the remainder carries to the next frame). Returns the steps taken.
    pub fn advance_real(&mut self, real_dt_s: f64) -> u64 {
        if self.paused || self.runner.finished() {
            self.accumulator_s = 0.0;
            return 0;
        }
        let dt = self.runner.sim().dt_s();
        self.accumulator_s += real_dt_s.clamp(0.0, MAX_CATCH_UP_S) * self.speed;
        let mut steps = 0;
        // A prediction point pauses the run mid-frame: the rest of the frame's time is dropped.
        while self.accumulator_s >= dt && !self.runner.finished() && !self.paused {
            self.step();
            self.accumulator_s -= dt;
            steps += 1;
        }
        steps
    }

    /// One physics step, then the control tick if one is due, through the same run loop as
    /// the headless run, so that a recording matches `proxemic run`. A step that diverges
    /// pauses the session and shows the divergence as its message.
    pub fn step(&mut self) {
        let from_s = self.runner.sim().time_s();
        self.step_without_pauses();
        let to_s = self.runner.sim().time_s();
        self.stop_at_pause(from_s, to_s);
    }

    /// [`Session::step`] without stopping at a lesson's prediction points.
    fn step_without_pauses(&mut self) {
        let before = self.runner.divergence().is_some();
        self.observe(|runner, observers| runner.step(observers).map(|_| ()));
        if !before && let Some(d) = self.runner.divergence() {
            self.message = Some(format!("the run {d}; restart to run again"));
            self.paused = true;
        }
    }

    /// The divergence that stopped this run, if one did.
    pub fn divergence(&self) -> Option<&proxemic_core::runner::Divergence> {
        self.runner.divergence()
    }

    /// Runs `f` on the runner with the session's observers: metrics, render traces, plots
    /// and, last, the recording (the only one that can fail: a failed write stops it).
    fn observe(
        &mut self,
        f: impl FnOnce(&mut Runner, Observers) -> Result<(), proxemic_core::runner::ObserverError>,
    ) {
        let Self {
            runner,
            metrics,
            traces,
            plots,
            recording,
            message,
            ..
        } = self;
        let mut observers: Vec<&mut dyn Observer> = vec![metrics, traces, plots];
        if let Some(r) = recording.as_mut() {
            observers.push(&mut r.files);
        }
        if let Err(e) = f(runner, &mut observers) {
            *message = Some(format!("recording stopped: {e}"));
            *recording = None;
        }
    }

    fn restart(&mut self) {
        let recording = self.recording.as_ref().map(|r| r.dir.clone());
        self.stop_recording();
        self.runner = Runner::new(Sim::new(self.world.clone()));
        self.metrics = Metrics::for_every_robot(self.runner.sim());
        self.traces = Traces::default();
        self.plots = Plots::default();
        // A world with fewer robots shows [robot] again.
        if self.selected >= self.runner.sim().robot_count() {
            self.selected = 0;
        }
        self.accumulator_s = 0.0;
        self.keyboard = KeyboardInput::default();
        if let Some(l) = &mut self.lesson {
            l.pending_pause = None;
        }
        self.observe(|runner, observers| runner.start(observers));
        // A restart while recording starts a fresh recording of the new run.
        if let Some(dir) = recording
            && let Err(e) = self.start_recording(&dir)
        {
            self.message = Some(format!("cannot record into {}: {e}", dir.display()));
        }
    }

    fn edit_impedance(&mut self, edit: impl FnOnce(&mut ImpedanceSpec)) {
        let Some(mut spec) = self.impedance() else {
            self.message = Some(format!(
                "the follower parameters belong to the impedance controller; this world runs {}",
                self.world.spec.controller.kind.as_str()
            ));
            return;
        };
        edit(&mut spec);
        let mut controller = self.world.spec.controller.clone();
        controller.impedance = Some(spec);
        self.set_controller(controller);
    }

    /// Makes `controller` the world's: before anything is simulated the run restarts from the
    /// changed world (so it is exactly the run of a file with these values); later the
    /// simulation keeps going and only its controller is rebuilt.
    fn set_controller(&mut self, controller: proxemic_core::world::ControllerSpec) {
        self.world.spec.controller = controller.clone();
        if self.runner.sim().step_index() == 0 {
            self.restart();
        } else {
            if let Err(e) = self.runner.sim_mut().set_controller_spec(controller) {
                self.message = Some(e.to_string());
                return;
            }
        }
        self.message = None;
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        // Closing the window mid-recording still leaves a complete trace and summary.
        self.stop_recording();
    }
}

#[cfg(test)]
mod tests;
