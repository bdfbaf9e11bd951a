//! The fixed-step loop: people move, the robot's wheels push, Rapier steps; every control
//! period the controller sees an observation and its command is held (zero-order hold).
//!
//! [`Sim`] is made of owned parts, each a value with the methods that step it, taking the
//! other parts it needs as arguments: the physics (the [`Scene`]: Rapier's bodies, colliders
//! and pipeline), the world file's people (`people::People`), the robot rigs (`rig::Rigs`,
//! stepped by `drive` and `contacts`, with the drive model in [`robot`]), the crowd
//! (`spawn::CrowdState`: its membership in `spawn`, its step in `crowd_step`, the model in
//! [`crowd`]), the sensors (`sensors::Sensors`: the tracker and the lidars, whose sweep is in
//! `lidar` and models in [`sensing`]) and the clock (`clock`). [`Sim::advance`] and
//! [`Sim::tick_if_due`] are the ordered lists of their calls.

mod cfsm;
mod checkpoint;
mod clock;
mod contacts;
pub mod crowd;
mod crowd_step;
mod drive;
mod free_walk;
mod lidar;
pub mod people;
mod rig;
pub mod robot;
pub mod sensing;
mod sensors;
mod sight;
pub(crate) mod spawn;
mod static_index;
/// The arena's solids, now [`crate::geometry`] (below `world` and `sim`); kept at this path
/// for the files of `sim` and the tests that name it here.
pub use crate::geometry as surfaces;
#[cfg(test)]
mod surfaces_tests;
#[cfg(test)]
mod weaving;

pub use checkpoint::StateSaveError;
pub use contacts::{CONTACT_TOLERANCE_M, ContactLog};

use crate::control::{Controller, Observation, Output, RobotState};
use crate::math::{Pose2, wrap_angle};
use crate::scene::{self, Scene};
use crate::world::World;
use crate::world::crowd_spots::crowd_rng;
use clock::Clock;
use people::{Driver, KeyboardInput, People, Person};
use rig::{Plant, Rigs};
use robot::{BodyVelocity, DriveParams, WheelForces};
use sensors::Sensors;
use spawn::CrowdState;
use std::collections::BTreeMap;

/// A running simulation of one world.
///
/// A world may hold several robots (`[robot]`, then `[[robots]]`); methods without an index
/// are about `[robot]`, robot 0. All robots share the control clock and the person tracker.
pub struct Sim {
    world: World,
    scene: Scene,
    people: People,
    robots: Rigs,
    clock: Clock,
    crowd: CrowdState,
    sensors: Sensors,
}

/// Controllers the program supplies, by robot id (`"robot"` for `[robot]`), for the robots
/// whose world says `kind = "external"`.
pub type ExternalControllers = BTreeMap<String, Box<dyn Controller>>;

/// Why a simulation could not be built.
#[derive(Debug, thiserror::Error)]
pub enum SimError {
    /// A robot's world says `kind = "external"` and no controller was supplied for it.
    #[error(
        "robot {id:?} has kind = \"external\": its controller comes from the program, and none \
         was given (pass one with Sim::with_controllers, or choose a built-in kind)"
    )]
    MissingController {
        /// The robot's id.
        id: String,
    },
    /// A controller was supplied for a robot that has none to take.
    #[error("a controller was supplied for robot {id:?}, which {why}")]
    UnexpectedController {
        /// The id it was supplied for.
        id: String,
        /// Why it cannot be used.
        why: String,
    },
}

impl Sim {
    /// Builds the scene and controllers of a validated world, at t = 0.
    ///
    /// # Panics
    /// If a robot's controller is `kind = "external"`: use [`Sim::with_controllers`].
    pub fn new(world: World) -> Sim {
        Sim::with_controllers(world, ExternalControllers::new()).unwrap_or_else(|e| panic!("{e}"))
    }

    /// Builds the scene of a validated world at t = 0, with the built-in controllers the world
    /// names and, for each robot with `kind = "external"`, the one `external` holds for its id.
    pub fn with_controllers(world: World, external: ExternalControllers) -> Result<Sim, SimError> {
        let controllers = Rigs::controllers(&world.spec, external)?;
        Ok(Sim::build(world, controllers))
    }

    /// The simulation of `world` with one controller per robot, in robot order.
    fn build(world: World, controllers: Vec<Box<dyn Controller>>) -> Sim {
        let mut scene = scene::build(&world);
        let spec = &world.spec;
        let robots = Rigs::of(spec, controllers);
        let (rng, speeds) = crowd_rng(spec);
        let people = People::of(&world, speeds);
        let mut sensors = Sensors::of(&world, &scene);
        let mut crowd = CrowdState::of(spec, rng, &people);
        crowd.hand_off(&robots, &mut scene);
        // The tracker sees t = 0 where everyone starts.
        sensors.track(0.0, &world, &people, &crowd, &robots, &scene);
        Sim {
            clock: Clock::of(&spec.run),
            world,
            scene,
            people,
            robots,
            crowd,
            sensors,
        }
    }

    /// How many crowd members have a Rapier body now (those near a robot, or all of them
    /// with `crowd.bodies = "all"`); the others walk without one.
    pub fn crowd_with_body(&self) -> usize {
        self.crowd.bodies.iter().filter(|b| b.is_some()).count()
    }

    /// Crowd members from groups and flows (not the world file's `[[people]]`), in the
    /// order they joined.
    pub fn crowd(&self) -> &[Person] {
        &self.crowd.members
    }

    /// Drives the wheel motors with fixed torques `(left, right)` in N m instead of the
    /// controller's references (physics plant only), or hands control back with `None`.
    /// For testing the drive itself; the tyres and motor limits still apply.
    pub fn set_motor_torque_override(&mut self, torques_nm: Option<(f64, f64)>) {
        self.robots[0].torque_override = torques_nm;
    }

    /// Pose of person `index`'s Rapier body (where physics has them, not where the script says).
    pub fn person_body_pose(&self, index: usize) -> Pose2 {
        let body = &self.scene.physics.bodies[self.scene.person_bodies[index]];
        let t = body.translation();
        Pose2::new(t.x as f64, t.y as f64, body.rotation().angle() as f64)
    }

    /// The world being simulated.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Physics time step, s.
    pub fn dt_s(&self) -> f64 {
        self.clock.dt_s
    }

    /// The overlap Rapier's solver leaves in a resting contact on purpose, m: its
    /// `allowed_linear_error` at the scene's length unit. The invariant of the walls is
    /// that nobody ends a step deeper than this inside one.
    pub fn physics_allowed_linear_error_m(&self) -> f64 {
        self.scene
            .physics
            .integration_parameters
            .allowed_linear_error() as f64
    }

    /// Simulation time, s.
    pub fn time_s(&self) -> f64 {
        self.clock.time_s()
    }

    /// Physics steps taken.
    pub fn step_index(&self) -> u64 {
        self.clock.step_index
    }

    /// Control ticks run (0 before the run's first, at t = 0).
    pub fn ticks_run(&self) -> u64 {
        self.clock.ticks
    }

    /// Whether the world's duration has been simulated.
    pub fn finished(&self) -> bool {
        self.clock.step_index >= self.clock.total_steps
    }

    /// The people, in world-file order.
    pub fn people(&self) -> &[Person] {
        &self.people
    }

    /// Index of the target person, if any.
    pub fn target_index(&self) -> Option<usize> {
        self.people.target
    }

    /// How many robots there are (`[robot]` and `[[robots]]`).
    pub fn robot_count(&self) -> usize {
        self.robots.len()
    }

    /// The id of robot `index` (`"robot"` for `[robot]`).
    pub fn robot_id(&self, index: usize) -> &str {
        self.world.spec.robot_id(index)
    }

    /// The name of robot `index`'s controller.
    pub fn controller_name(&self, index: usize) -> &'static str {
        self.robots[index].controller.name()
    }

    /// The latest controller output of `[robot]` (held until the next tick).
    pub fn output(&self) -> &Output {
        self.output_of(0)
    }

    /// The latest controller output of robot `index`.
    pub fn output_of(&self, index: usize) -> &Output {
        &self.robots[index].output
    }

    /// Contacts of `[robot]` so far.
    pub fn contacts(&self) -> &ContactLog {
        self.contacts_of(0)
    }

    /// Contacts of robot `index` so far.
    pub fn contacts_of(&self, index: usize) -> &ContactLog {
        &self.robots[index].contacts
    }

    /// The drive's parameters.
    pub fn drive(&self) -> &DriveParams {
        &self.robots.drive
    }

    /// Wheel forces of `[robot]` in the last physics step (none on the model plant).
    pub fn wheel_forces(&self) -> Option<WheelForces> {
        self.wheel_forces_of(0)
    }

    /// Wheel forces of robot `index` in the last physics step (none on the model plant).
    pub fn wheel_forces_of(&self, index: usize) -> Option<WheelForces> {
        match &self.robots[index].plant {
            Plant::Physics { last } => Some(*last),
            Plant::Model(_) => None,
        }
    }

    /// Sets the keyboard input of person `index`; ignored unless that person is keyboard-driven.
    pub fn set_keyboard_input(&mut self, index: usize, input: KeyboardInput) {
        if let Some(Person {
            driver: Driver::Keyboard(k),
            ..
        }) = self.people.get_mut(index)
        {
            *k = input;
        }
    }

    /// Hands person `index` to the keyboard (the viewer's take-over key): from now on they
    /// integrate [`KeyboardInput`], starting at rest where they stand. Returns whether the
    /// person is now keyboard-driven; crowd members are refused, because their bodies are
    /// dynamic (pushed by the social force model) and the keyboard moves kinematic ones.
    pub fn take_keyboard_control(&mut self, index: usize) -> bool {
        match self.people.get_mut(index) {
            Some(Person {
                driver: Driver::Keyboard(_),
                ..
            }) => true,
            Some(
                person @ Person {
                    driver: Driver::Script(_) | Driver::Replay(_),
                    ..
                },
            ) => {
                person.driver = Driver::Keyboard(KeyboardInput::default());
                true
            }
            _ => false,
        }
    }

    /// Replaces the world's controller section and rebuilds the controller from it, effective
    /// at the next control tick (the viewer's live parameters). The new controller starts from
    /// its initial state, as at t = 0; the control rate is not changed by this.
    pub fn set_controller_spec(
        &mut self,
        spec: crate::world::ControllerSpec,
    ) -> Result<(), SimError> {
        let controller = spec
            .build(&self.world.spec.robot.hardware())
            .ok_or_else(|| SimError::UnexpectedController {
                id: self.robot_id(0).to_string(),
                why: "cannot build kind = \"external\" from the world: the program supplies it"
                    .into(),
            })?;
        self.world.spec.controller = spec;
        self.robots[0].controller = controller;
        Ok(())
    }

    /// Robot `index`'s Rapier body velocity in its own frame, the centroid's sideways slip
    /// included: what the drive measures at the start of each step (on the model plant, the
    /// velocity Rapier infers for the kinematic body).
    pub fn robot_body_velocity_of(&self, index: usize) -> BodyVelocity {
        Rigs::body_velocity(&self.scene, index)
    }

    /// The state of `[robot]` as odometry reports it.
    pub fn robot_state(&self) -> RobotState {
        self.robot_state_of(0)
    }

    /// The state of robot `index` as odometry reports it.
    pub fn robot_state_of(&self, index: usize) -> RobotState {
        self.robots.state_of(index, &self.scene)
    }

    /// The observation the controller of `[robot]` gets now.
    pub fn observe(&self) -> Observation {
        self.observe_for(0)
    }

    /// The observation the controller of robot `index` gets now.
    pub fn observe_for(&self, index: usize) -> Observation {
        let period_s = 1.0 / self.world.spec.run.control_hz;
        Observation {
            time_s: self.time_s(),
            period_s: self
                .clock
                .last_tick_s
                .map_or(period_s, |t| self.time_s() - t),
            robot: self.robot_state_of(index),
            target: self
                .people
                .target
                .and_then(|t| self.sensors.tracker.observation_at(self.time_s(), t)),
            obstacles: match (
                &self.robots[index].scan,
                self.world.spec.sensing.lidar.rate_hz,
            ) {
                (Some(scan), Some(_)) => scan.obstacles.clone(),
                // Without a rate every observation is a fresh scan.
                _ => self
                    .lidar_scan_for(index)
                    .map(|s| s.obstacles)
                    .unwrap_or_default(),
            },
        }
    }

    /// What the line-of-sight tracker knows now (who it tracks, whether it sees them, what
    /// it last saw, how much of the target it sees); `None` without `line_of_sight`.
    pub fn sight(&self) -> Option<sensing::SightReport> {
        self.sensors.tracker.sight()
    }

    /// The position of the line-of-sight sensor now (on `[robot]`, at its
    /// `mount_in_robot_m`), world frame, m.
    pub fn sight_origin_in_world_m(&self) -> [f64; 2] {
        let robot = self.robot_state().pose;
        let [mx, my] = self.world.spec.sensing.tracker.mount_in_robot_m;
        let (s, c) = robot.theta_rad.sin_cos();
        [robot.x_m + c * mx - s * my, robot.y_m + s * mx + c * my]
    }

    /// The id of the person of `key` ([`sensing::PersonKey`]): a world-file person's or a
    /// crowd member's; `None` for a crowd member who has left.
    pub fn person_id_of_key(&self, key: sensing::PersonKey) -> Option<&str> {
        let n = self.people.len();
        if key < n {
            return Some(&self.people[key].id);
        }
        let k = self.crowd.serials.iter().position(|&s| s == key - n)?;
        Some(&self.crowd.members[k].id)
    }

    /// Whether a control tick falls on this step (the one [`Sim::tick_if_due`] would run).
    pub fn tick_due(&self) -> bool {
        self.clock.tick_due()
    }

    /// A lidar sweep from the centroid of `[robot]` now; see [`Sim::lidar_scan_for`].
    pub fn lidar_scan(&self) -> Option<sensing::LidarScan> {
        self.lidar_scan_for(0)
    }

    /// A lidar sweep from robot `index`'s centroid now, with its hits clustered; `None` when
    /// the robots have no lidar. Noise is drawn per control tick and robot, so a sweep is
    /// repeatable. Ghosts and the robots they pass through do not see each other.
    pub fn lidar_scan_for(&self, index: usize) -> Option<sensing::LidarScan> {
        let (spec, target) = (&self.world.spec, self.people.target);
        self.sensors.scan(
            index,
            spec,
            &self.scene,
            &self.robots,
            target,
            self.clock.ticks,
        )
    }

    /// Takes a fresh scan for every robot when one is due at the lidar's rate.
    fn scan_if_due(&mut self) {
        let (time_s, ticks) = (self.time_s(), self.clock.ticks);
        let (world, scene, people) = (&self.world, &self.scene, &self.people);
        self.sensors
            .scan_if_due(time_s, world, scene, &mut self.robots, people, ticks);
    }

    /// Takes the lidar scan that the tick due now would take (worlds with
    /// `sensing.lidar.rate_hz`), so that a program can read the tick's observation before the
    /// tick runs; the tick then finds it taken and uses it, so the run is unchanged.
    pub fn scan_for_tick(&mut self) {
        if self.tick_due() {
            self.scan_if_due();
        }
    }

    /// The latest lidar scan robot `index`'s controller has: only in worlds with
    /// `sensing.lidar.rate_hz` (without one every observation is a fresh
    /// [`Sim::lidar_scan_for`]).
    pub fn held_scan(&self, index: usize) -> Option<&sensing::LidarScan> {
        self.robots[index].scan.as_ref()
    }

    /// Runs the controller if a tick falls on this step, and says whether it did. Ticks fall
    /// on the physics step nearest to each multiple of the control period.
    pub fn tick_if_due(&mut self) -> bool {
        if !self.tick_due() {
            return false;
        }
        self.scan_if_due();
        for i in 0..self.robots.len() {
            let observation = self.observe_for(i);
            self.robots.tick(i, &observation);
        }
        self.clock.ticked();
        true
    }

    /// Advances one physics step with the held command.
    pub fn advance(&mut self) {
        self.advance_motion();
        self.update_contacts();
    }

    /// [`Sim::advance`] less the contact logs: the runner checks the new state first, so that
    /// the contacts of a step that blew up are not counted.
    pub(crate) fn advance_motion(&mut self) {
        let (dt, now) = (self.dt_s(), self.time_s());
        let (spec, step) = (&self.world.spec, self.clock.step_index);
        let (people, robots, scene) = (&mut self.people, &mut self.robots, &mut self.scene);
        // Before Rapier steps: the kinematic people's next poses, the wheels' and the
        // crowd's forces.
        people.step(scene, now, dt);
        robots.drive(scene, dt);
        self.crowd.push(people, robots, scene, spec, step, now);
        scene.physics.step();
        // After it: the walkers without a body, then everyone the crowd moves read back.
        self.crowd.step_free(people, scene, dt);
        self.clock.stepped();
        self.crowd.sync(people, robots, scene, spec, now + dt);
        let (world, crowd) = (&self.world, &self.crowd);
        self.sensors
            .track(self.clock.time_s(), world, people, crowd, robots, scene);
    }

    /// Brings every robot's contact log up to the step just taken.
    pub(crate) fn update_contacts(&mut self) {
        self.robots.update_contacts(&self.scene, self.dt_s());
    }
}

/// Distance, bearing and relative heading of the robot with respect to a person, as the
/// `docs/model.md` defines them: `rho` centre to centre, `alpha` the bearing of the robot
/// seen from the person relative to the person's heading (pi = straight behind), `beta` the
/// heading error `theta_h - theta_r` (beta_d = 0).
pub fn relative_state(robot: &Pose2, person: &Pose2) -> (f64, f64, f64) {
    let (dx, dy) = (robot.x_m - person.x_m, robot.y_m - person.y_m);
    let rho = dx.hypot(dy);
    let alpha = wrap_angle(dy.atan2(dx) - person.theta_rad);
    let beta = wrap_angle(person.theta_rad - robot.theta_rad);
    (rho, alpha, beta)
}
