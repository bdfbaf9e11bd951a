//! The fixed-step loop: people move, the robot's wheels push, Rapier steps; every control
//! period the controller sees an observation and its command is held (zero-order hold).

pub mod crowd;
pub mod people;
pub mod robot;
pub mod sensing;

use crate::control::{Controller, Observation, Output, RobotState};
use crate::math::{Pose2, wrap_angle};
use crate::plant::ModelPlant;
use crate::scene::{self, Partner, Scene};
use crate::world::{
    Leg, MotionKind, PersonMotion, PlantKind, Region, Role, SocialForceSpec, World,
};
use crowd::{AgentState, Goal, Grid, Surfaces, Walker};
use people::{Driver, KeyboardInput, Person};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier2d::prelude::*;
use robot::{BodyVelocity, DriveParams, WheelForces};
use std::collections::BTreeMap;

/// Surfaces closer than this count as touching. Rapier keeps a resting body a few
/// millimetres off a surface it pushes against (CCD stops it just before impact), so an exact
/// zero would miss real collisions.
pub const CONTACT_TOLERANCE_M: f64 = 0.01;

/// How the robot's motion is integrated.
enum Plant {
    /// Wheel forces on a dynamic Rapier body.
    Physics { last: WheelForces },
    /// Model (2) integrated with RK4; the Rapier body only follows it for contacts.
    Model(ModelPlant),
}

/// Robot contacts: how often each partner was touched and for how long.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ContactLog {
    touching: Vec<Partner>,
    /// `(partner, number of contacts begun, seconds in contact)`, sorted by partner.
    pub by_partner: Vec<(Partner, u64, f64)>,
}

impl ContactLog {
    /// Contacts begun with any partner of `kind` (`"wall"`, `"person"`, ...).
    pub fn count(&self, kind: &str) -> u64 {
        self.by_partner
            .iter()
            .filter(|(p, _, _)| p.kind() == kind)
            .map(|(_, n, _)| n)
            .sum()
    }

    /// Seconds in contact with partners of `kind`.
    pub fn duration_s(&self, kind: &str) -> f64 {
        self.by_partner
            .iter()
            .filter(|(p, _, _)| p.kind() == kind)
            .fold(0.0, |total, (_, _, t)| total + t)
    }

    /// Contacts begun in total.
    pub fn total(&self) -> u64 {
        self.by_partner.iter().map(|(_, n, _)| n).sum()
    }

    /// Partners touching the robot now, sorted.
    pub fn touching(&self) -> &[Partner] {
        &self.touching
    }

    fn update(&mut self, now: Vec<Partner>, dt_s: f64) {
        for p in &now {
            let entry = match self.by_partner.binary_search_by(|(q, _, _)| q.cmp(p)) {
                Ok(i) => i,
                Err(i) => {
                    self.by_partner.insert(i, (*p, 0, 0.0));
                    i
                }
            };
            if self.touching.binary_search(p).is_err() {
                self.by_partner[entry].1 += 1;
            }
            self.by_partner[entry].2 += dt_s;
        }
        self.touching = now;
    }
}

/// One robot of the world: its plant, controller, latest output, contacts and lidar scan.
struct Rig {
    plant: Plant,
    controller: Box<dyn Controller>,
    output: Output,
    contacts: ContactLog,
    torque_override: Option<(f64, f64)>,
    /// The latest lidar scan its controller has.
    scan: Option<sensing::LidarScan>,
}

/// A running simulation of one world.
///
/// A world may hold several robots (`[robot]`, then `[[robots]]`); methods without an index
/// are about `[robot]`, robot 0. All robots share the control clock and the person tracker.
pub struct Sim {
    world: World,
    scene: Scene,
    drive: DriveParams,
    people: Vec<Person>,
    target: Option<usize>,
    robots: Vec<Rig>,
    step_index: u64,
    total_steps: u64,
    ticks: u64,
    last_tick_s: Option<f64>,
    steps_per_tick: f64,
    crowd: CrowdState,
    tracker: sensing::Tracker,
    /// When the next lidar scan is due.
    next_scan_s: f64,
}

/// A collider a lidar sweep may meet, with the bearing cone it covers
/// ([`sensing::bearing_cone`]; `None` for every bearing).
type LidarCandidate<'a> = (&'a Collider, Option<([f64; 2], f64)>);

/// One neighbour search timed two ways; see [`Sim::compare_neighbour_search`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeighbourSearchTiming {
    /// Seconds for the uniform grid: rebuild plus one query per person.
    pub grid_s: f64,
    /// Seconds for Rapier's broad-phase BVH: one query per person.
    pub broad_phase_s: f64,
    /// Pairs within range that the grid found (self-pairs included).
    pub grid_pairs: u64,
    /// Pairs within range that the BVH found (self-pairs included).
    pub broad_phase_pairs: u64,
}

/// Crowd members (group and flow walkers) and what moves them.
struct CrowdState {
    members: Vec<Person>,
    bodies: Vec<RigidBodyHandle>,
    serials: Vec<usize>,
    /// Which flow each member belongs to (`None` for group members).
    flow_of: Vec<Option<usize>>,
    next_serial: usize,
    /// Per flow: members spawned so far and currently alive.
    flows: Vec<(u64, u32)>,
    rng: ChaCha8Rng,
    grid: Grid,
    surfaces: Surfaces,
    params: SocialForceSpec,
}

/// A preferred speed drawn from N(mean, sd), kept within half and one and a half times the mean.
fn draw_speed(rng: &mut ChaCha8Rng, p: &SocialForceSpec) -> f64 {
    // Box-Muller: one standard normal from two uniforms in (0, 1].
    let (u1, u2): (f64, f64) = (1.0 - rng.random::<f64>(), rng.random::<f64>());
    let z = (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos();
    (p.desired_speed_mps + p.desired_speed_sd_mps * z)
        .clamp(0.5 * p.desired_speed_mps, 1.5 * p.desired_speed_mps)
}

fn random_point(rng: &mut ChaCha8Rng, r: &Region) -> [f64; 2] {
    [
        r.min[0] + rng.random::<f64>() * (r.max[0] - r.min[0]),
        r.min[1] + rng.random::<f64>() * (r.max[1] - r.min[1]),
    ]
}

/// Up to `count` non-overlapping spots for discs of `radius_m` in `region`: a lattice spaced
/// to spread them evenly, its slots shuffled (seeded) and jittered, skipping slots that touch
/// a surface or someone already there.
fn place_on_lattice(
    rng: &mut ChaCha8Rng,
    region: &Region,
    count: usize,
    radius_m: f64,
    surfaces: &Surfaces,
    taken: &[([f64; 2], f64)],
) -> Vec<[f64; 2]> {
    let (w, h) = (region.max[0] - region.min[0], region.max[1] - region.min[1]);
    let min_spacing = 2.0 * radius_m + 0.02;
    let slots_for = |spacing: f64| {
        (
            ((w / spacing).floor() as usize).max(1),
            ((h / spacing).floor() as usize).max(1),
        )
    };
    // As wide a spacing as still gives enough slots (a few spare for blocked ones).
    let mut spacing = (w * h / count.max(1) as f64).sqrt().max(min_spacing);
    while spacing > min_spacing && {
        let (nx, ny) = slots_for(spacing);
        nx * ny < count + count / 10 + 2
    } {
        spacing = (spacing * 0.98).max(min_spacing);
    }
    let (nx, ny) = slots_for(spacing);
    let mut slots: Vec<[f64; 2]> = (0..nx * ny)
        .map(|k| {
            [
                region.min[0] + (k % nx) as f64 * spacing + spacing / 2.0,
                region.min[1] + (k / nx) as f64 * spacing + spacing / 2.0,
            ]
        })
        .collect();
    // Fisher-Yates with the run's generator: the same seed gives the same crowd.
    for i in (1..slots.len()).rev() {
        let j = rng.random_range(0..=i);
        slots.swap(i, j);
    }
    let slack = ((spacing - min_spacing) / 2.0).max(0.0);
    let mut out = Vec::with_capacity(count);
    for slot in slots {
        if out.len() == count {
            break;
        }
        let p = [
            slot[0] + (rng.random::<f64>() * 2.0 - 1.0) * slack,
            slot[1] + (rng.random::<f64>() * 2.0 - 1.0) * slack,
        ];
        let free = taken
            .iter()
            .all(|(q, r)| (p[0] - q[0]).hypot(p[1] - q[1]) > r + radius_m + 0.01);
        if free && surfaces.clear(p, radius_m, 0.02) {
            out.push(p);
        }
    }
    if out.len() < count {
        tracing::warn!(
            placed = out.len(),
            count,
            "the region has room for fewer walkers than asked"
        );
    }
    out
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
    pub fn with_controllers(
        world: World,
        mut external: ExternalControllers,
    ) -> Result<Sim, SimError> {
        let spec = &world.spec;
        let mut controllers = Vec::with_capacity(spec.robot_count());
        for i in 0..spec.robot_count() {
            let id = spec.robot_id(i);
            match scene::built_in_controller(spec, spec.controller_of(i)) {
                Some(_) if external.contains_key(id) => {
                    return Err(SimError::UnexpectedController {
                        id: id.to_string(),
                        why: format!(
                            "has the built-in controller kind = {:?}; set kind = \"external\"",
                            spec.controller_of(i).kind.as_str()
                        ),
                    });
                }
                Some(built_in) => controllers.push(built_in),
                None => controllers.push(
                    external
                        .remove(id)
                        .ok_or_else(|| SimError::MissingController { id: id.to_string() })?,
                ),
            }
        }
        if let Some(id) = external.into_keys().next() {
            return Err(SimError::UnexpectedController {
                id,
                why: "is not in this world".into(),
            });
        }
        Ok(Sim::build(world, controllers))
    }

    /// The simulation of `world` with one controller per robot, in robot order.
    fn build(world: World, controllers: Vec<Box<dyn Controller>>) -> Sim {
        let scene = scene::build(&world);
        let spec = &world.spec;
        let drive = DriveParams::from(&spec.robot);
        let robots = (0..spec.robot_count())
            .zip(controllers)
            .map(|(i, controller)| Rig {
                plant: match spec.plant {
                    PlantKind::Physics => Plant::Physics {
                        last: WheelForces::default(),
                    },
                    PlantKind::Model => Plant::Model(ModelPlant::new(
                        spec.robot_start(i),
                        spec.robot.model,
                        spec.robot.centroid_offset_m,
                    )),
                },
                controller,
                output: Output::default(),
                contacts: ContactLog::default(),
                torque_override: None,
                scan: None,
            })
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(spec.run.seed);
        let params = spec.crowd.model;
        let people: Vec<Person> = spec
            .people
            .iter()
            .zip(&world.routes)
            .map(|(p, route)| {
                let driver = match p.motion {
                    MotionKind::Keyboard => Driver::Keyboard(KeyboardInput::default()),
                    MotionKind::Script => Driver::Script(route.clone()),
                    MotionKind::Crowd => Driver::Crowd(Walker {
                        desired_speed_mps: p
                            .desired_speed_mps
                            .unwrap_or_else(|| draw_speed(&mut rng, &params)),
                        via: Vec::new(),
                        goal: Goal::Waypoints {
                            points: crowd_waypoints(&p.route),
                            next: 0,
                            wait_until_s: 0.0,
                        },
                    }),
                };
                Person {
                    id: p.id.clone(),
                    role: p.role,
                    radius_m: p.radius_m,
                    driver,
                    motion: route.sample(0.0),
                }
            })
            .collect();
        let mut scene = scene;
        let mut crowd = CrowdState {
            members: Vec::new(),
            bodies: Vec::new(),
            serials: Vec::new(),
            flow_of: Vec::new(),
            next_serial: 0,
            flows: vec![(0, 0); spec.crowd.flows.len()],
            rng,
            grid: Grid::default(),
            surfaces: Surfaces::from_arena(&spec.arena),
            params,
        };
        let mut taken: Vec<([f64; 2], f64)> = people
            .iter()
            .map(|p| (p.motion.pose.position(), p.radius_m))
            .collect();
        for i in 0..spec.robot_count() {
            taken.push((
                spec.robot_start(i).position(),
                spec.robot.footprint.bounding_radius_m(),
            ));
        }
        for g in &spec.crowd.groups {
            let spots = place_on_lattice(
                &mut crowd.rng,
                &g.region,
                g.count as usize,
                g.radius_m,
                &crowd.surfaces,
                &taken,
            );
            let goal_region = g.goal_region.unwrap_or(g.region);
            for (n, p) in spots.into_iter().enumerate() {
                taken.push((p, g.radius_m));
                let goal = Goal::Random {
                    region: goal_region,
                    point: random_point(&mut crowd.rng, &goal_region),
                };
                let new = NewMember {
                    id: format!("{}_{n}", g.id),
                    pos: p,
                    radius_m: g.radius_m,
                    via: g.via.clone(),
                    goal,
                    flow: None,
                };
                crowd.spawn(&mut scene, new);
            }
        }
        let dt = spec.run.dt_s;
        let mut tracker = sensing::Tracker::new(spec.sensing.tracker.clone(), spec.run.seed);
        if let Some(t) = world.target_index() {
            tracker.on_step(0.0, people[t].motion.pose);
        }
        Sim {
            target: world.target_index(),
            total_steps: (spec.run.duration_s / dt).round() as u64,
            steps_per_tick: 1.0 / (spec.run.control_hz * dt),
            world,
            scene,
            drive,
            people,
            robots,
            step_index: 0,
            ticks: 0,
            last_tick_s: None,
            crowd,
            tracker,
            next_scan_s: 0.0,
        }
    }

    /// Times one neighbour search over everyone, both ways the crowd could do it: the uniform
    /// grid the model uses (rebuild and queries) and Rapier's broad-phase BVH (queries only:
    /// physics keeps it up to date anyway). Both must find the same pairs.
    pub fn compare_neighbour_search(&mut self) -> NeighbourSearchTiming {
        let cell_m = (8.0 * self.crowd.params.person_range_m).max(1.0);
        let positions: Vec<[f64; 2]> = self
            .people
            .iter()
            .chain(&self.crowd.members)
            .map(|p| p.motion.pose.position())
            .collect();
        let within = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) <= cell_m;
        let started = std::time::Instant::now();
        self.crowd.grid.rebuild(&positions, cell_m);
        let mut grid_pairs = 0u64;
        for p in &positions {
            self.crowd
                .grid
                .for_each_near(*p, |j| grid_pairs += within(*p, positions[j]) as u64);
        }
        let grid_s = started.elapsed().as_secs_f64();

        let started = std::time::Instant::now();
        let query = self.scene.physics.query_pipeline();
        let mut bvh_pairs = 0u64;
        let half = Vector::splat(cell_m as f32);
        for p in &positions {
            let c = Vector::new(p[0] as f32, p[1] as f32);
            let aabb = parry2d::bounding_volume::Aabb::new(c - half, c + half);
            for (_, collider) in query.intersect_aabb_conservative(aabb) {
                let is_person = matches!(
                    Partner::decode(collider.user_data),
                    Some(Partner::Person(_) | Partner::CrowdMember(_))
                );
                let t = collider.translation();
                bvh_pairs += (is_person && within(*p, [t.x as f64, t.y as f64])) as u64;
            }
        }
        let broad_phase_s = started.elapsed().as_secs_f64();
        NeighbourSearchTiming {
            grid_s,
            broad_phase_s,
            grid_pairs,
            broad_phase_pairs: bvh_pairs,
        }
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
        self.world.spec.run.dt_s
    }

    /// Simulation time, s.
    pub fn time_s(&self) -> f64 {
        self.step_index as f64 * self.dt_s()
    }

    /// Physics steps taken.
    pub fn step_index(&self) -> u64 {
        self.step_index
    }

    /// Whether the world's duration has been simulated.
    pub fn finished(&self) -> bool {
        self.step_index >= self.total_steps
    }

    /// The people, in world-file order.
    pub fn people(&self) -> &[Person] {
        &self.people
    }

    /// Index of the target person, if any.
    pub fn target_index(&self) -> Option<usize> {
        self.target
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
        &self.drive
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
                    driver: Driver::Script(_),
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
        let controller = scene::built_in_controller(&self.world.spec, &spec).ok_or_else(|| {
            SimError::UnexpectedController {
                id: self.robot_id(0).to_string(),
                why: "cannot build kind = \"external\" from the world: the program supplies it"
                    .into(),
            }
        })?;
        self.world.spec.controller = spec;
        self.robots[0].controller = controller;
        Ok(())
    }

    /// Robot `index`'s Rapier body velocity in its own frame.
    fn body_velocity(&self, index: usize) -> BodyVelocity {
        let body = &self.scene.physics.bodies[self.scene.robot_bodies[index]];
        let theta = body.rotation().angle() as f64;
        let (s, c) = theta.sin_cos();
        let lin = body.linvel();
        let (vx, vy) = (lin.x as f64, lin.y as f64);
        BodyVelocity {
            v_mps: vx * c + vy * s,
            lateral_mps: -vx * s + vy * c,
            w_radps: body.angvel() as f64,
        }
    }

    /// The state of `[robot]` as odometry reports it.
    pub fn robot_state(&self) -> RobotState {
        self.robot_state_of(0)
    }

    /// The state of robot `index` as odometry reports it.
    pub fn robot_state_of(&self, index: usize) -> RobotState {
        match &self.robots[index].plant {
            Plant::Model(m) => m.state(),
            Plant::Physics { .. } => {
                let body = &self.scene.physics.bodies[self.scene.robot_bodies[index]];
                let t = body.translation();
                let vel = self.body_velocity(index);
                RobotState {
                    pose: Pose2::new(t.x as f64, t.y as f64, body.rotation().angle() as f64),
                    v_mps: vel.v_mps,
                    w_radps: vel.w_radps,
                }
            }
        }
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
            period_s: self.last_tick_s.map_or(period_s, |t| self.time_s() - t),
            robot: self.robot_state_of(index),
            target: self.target.and_then(|_| self.tracker.observation()),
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

    /// A lidar sweep from the centroid of `[robot]` now; see [`Sim::lidar_scan_for`].
    pub fn lidar_scan(&self) -> Option<sensing::LidarScan> {
        self.lidar_scan_for(0)
    }

    /// A lidar sweep from robot `index`'s centroid now, with its hits clustered; `None` when
    /// the robots have no lidar. Noise is drawn per control tick and robot, so a sweep is
    /// repeatable. Ghosts and the robots they pass through do not see each other.
    pub fn lidar_scan_for(&self, index: usize) -> Option<sensing::LidarScan> {
        let spec = &self.world.spec.sensing.lidar;
        if !spec.enabled {
            return None;
        }
        let pose = self.robot_state_of(index).pose;
        let origin = [pose.x_m, pose.y_m];
        let mut filter = QueryFilter::default()
            .exclude_collider(self.scene.robot_colliders[index])
            .groups(scene::robot_groups(&self.world.spec, index));
        if let (true, Some(t)) = (spec.ignore_target, self.target) {
            filter = filter.exclude_rigid_body(self.scene.person_bodies[t]);
        }
        let query = self.scene.physics.query_pipeline_with_filter(filter);
        // Robot 0 keeps the stream of a one-robot world; the others get streams of their own.
        let seed = self.world.spec.run.seed ^ (index as u64).wrapping_mul(0xd1b5_4a32_d192_ed03);
        let mut rng = sensing::lidar_rng(seed, self.ticks);
        let full = spec.fov_rad >= 2.0 * std::f64::consts::PI - 1e-9;
        let n = spec.beams as usize;
        let step = if full {
            spec.fov_rad / n as f64
        } else {
            spec.fov_rad / (n.max(2) - 1) as f64
        };
        let first = if full {
            pose.theta_rad - std::f64::consts::PI
        } else {
            pose.theta_rad - spec.fov_rad / 2.0
        };
        // What the filter lets through within range, each with the bearings its bounding box
        // covers: a beam is cast only against the colliders in its direction, with the same
        // shape ray casts (and so the same ranges) as the query pipeline's BVH descent.
        let o = Vector::new(origin[0] as f32, origin[1] as f32);
        let max_toi = spec.range_m as f32;
        let reach = parry2d::bounding_volume::Aabb::new(
            o - Vector::splat(max_toi),
            o + Vector::splat(max_toi),
        );
        let candidates: Vec<LidarCandidate> = query
            .intersect_aabb_conservative(reach)
            .map(|(_, co)| (co, sensing::bearing_cone(origin, &co.compute_aabb())))
            .collect();
        let beams = (0..n)
            .map(|k| {
                let angle = first + k as f64 * step;
                let (sin, cos) = angle.sin_cos();
                let ray = Ray::new(o, Vector::new(cos as f32, sin as f32));
                let mut best = max_toi;
                for (co, bearings) in &candidates {
                    if let Some((axis, cos_half)) = bearings
                        && cos * axis[0] + sin * axis[1] < *cos_half
                    {
                        continue;
                    }
                    if let Some(toi) = co.shape().cast_ray(co.position(), &ray, best, true)
                        && toi < best
                    {
                        best = toi;
                    }
                }
                let hit = (best < max_toi).then(|| {
                    let noise = if spec.noise_m > 0.0 {
                        spec.noise_m * sensing::standard_normal(&mut rng)
                    } else {
                        0.0
                    };
                    let range = (best as f64 + noise).max(0.0);
                    [origin[0] + range * cos, origin[1] + range * sin]
                });
                (wrap_angle(angle), hit)
            })
            .collect::<Vec<_>>();
        let obstacles = sensing::cluster(spec, origin, &beams);
        Some(sensing::LidarScan {
            origin_in_world_m: origin,
            beams,
            obstacles,
        })
    }

    /// Runs the controller if a tick falls on this step, and says whether it did. Ticks fall
    /// on the physics step nearest to each multiple of the control period.
    pub fn tick_if_due(&mut self) -> bool {
        let due_step = (self.ticks as f64 * self.steps_per_tick).round() as u64;
        if self.step_index < due_step {
            return false;
        }
        if let Some(rate) = self.world.spec.sensing.lidar.rate_hz
            && self.time_s() + 1e-9 >= self.next_scan_s
        {
            for i in 0..self.robots.len() {
                self.robots[i].scan = self.lidar_scan_for(i);
            }
            self.next_scan_s += 1.0 / rate;
        }
        for i in 0..self.robots.len() {
            let observation = self.observe_for(i);
            let rig = &mut self.robots[i];
            rig.output = rig.controller.tick(&observation);
        }
        self.ticks += 1;
        self.last_tick_s = Some(self.time_s());
        true
    }

    /// Advances one physics step with the held command.
    pub fn advance(&mut self) {
        let dt = self.dt_s();
        let now = self.time_s();
        let physics = &mut self.scene.physics;
        for (person, &handle) in self.people.iter_mut().zip(&self.scene.person_bodies) {
            if matches!(person.driver, Driver::Crowd(_)) {
                continue;
            }
            let next = person.motion_at(now, dt);
            let pos = Pose::new(
                Vector::new(next.pose.x_m as f32, next.pose.y_m as f32),
                next.pose.theta_rad as f32,
            );
            physics.bodies[handle].set_next_kinematic_position(pos);
            person.motion = next;
        }

        let drive = self.drive;
        for i in 0..self.robots.len() {
            let vel = self.body_velocity(i);
            let rig = &mut self.robots[i];
            let command = rig.output.command;
            let body = &mut self.scene.physics.bodies[self.scene.robot_bodies[i]];
            match &mut rig.plant {
                Plant::Physics { last } => {
                    let forces = match rig.torque_override {
                        Some((left_nm, right_nm)) => {
                            drive.forces_for_torques(&vel, left_nm, right_nm, dt)
                        }
                        None => drive.wheel_forces(&vel, command, dt),
                    };
                    let theta = body.rotation().angle() as f64;
                    let (s, c) = theta.sin_cos();
                    let heading = [c, s];
                    let left = [-s, c];
                    let t = body.translation();
                    let d = drive.centroid_offset_m;
                    let half = drive.track_width_m / 2.0;
                    let axle = [t.x as f64 - d * c, t.y as f64 - d * s];
                    let at = |side: f64| {
                        Vector::new(
                            (axle[0] + side * half * left[0]) as f32,
                            (axle[1] + side * half * left[1]) as f32,
                        )
                    };
                    let along =
                        |f: f64| Vector::new((f * heading[0]) as f32, (f * heading[1]) as f32);
                    body.reset_forces(true);
                    body.reset_torques(true);
                    body.add_force_at_point(along(forces.left_n), at(1.0), true);
                    body.add_force_at_point(along(forces.right_n), at(-1.0), true);
                    body.add_force_at_point(
                        Vector::new(
                            (forces.lateral_n * left[0]) as f32,
                            (forces.lateral_n * left[1]) as f32,
                        ),
                        at(0.0),
                        true,
                    );
                    *last = forces;
                }
                Plant::Model(model) => {
                    model.step(command, dt);
                    let p = model.state().pose;
                    body.set_next_kinematic_position(Pose::new(
                        Vector::new(p.x_m as f32, p.y_m as f32),
                        p.theta_rad as f32,
                    ));
                }
            }
        }

        self.push_crowd(now);
        self.scene.physics.step();
        self.step_index += 1;
        self.sync_crowd(now + dt);
        if let Some(t) = self.target {
            self.tracker
                .on_step(self.time_s(), self.people[t].motion.pose);
        }
        for i in 0..self.robots.len() {
            let touching = self.touching_partners(i);
            self.robots[i].contacts.update(touching, dt);
        }
    }

    /// Social forces on every crowd-driven person for the coming step.
    fn push_crowd(&mut self, now_s: f64) {
        let named_crowd = self
            .people
            .iter()
            .filter(|p| matches!(p.driver, Driver::Crowd(_)))
            .count();
        if named_crowd == 0 && self.crowd.members.is_empty() {
            return;
        }
        let agent = |m: &PersonMotion| AgentState {
            pos: m.pose.position(),
            vel: m.velocity_mps,
            heading: m.pose.heading_in_world(),
        };
        let agents: Vec<AgentState> = self
            .people
            .iter()
            .chain(&self.crowd.members)
            .map(|p| agent(&p.motion))
            .collect();
        let d = self.drive.centroid_offset_m;
        let robots: Vec<AgentState> = (0..self.robots.len())
            .map(|i| {
                let r = self.robot_state_of(i);
                let (s, c) = r.pose.theta_rad.sin_cos();
                AgentState {
                    pos: r.pose.position(),
                    vel: [
                        r.v_mps * c - d * r.w_radps * s,
                        r.v_mps * s + d * r.w_radps * c,
                    ],
                    heading: [c, s],
                }
            })
            .collect();
        let params = self.crowd.params;
        let mut members = Vec::with_capacity(named_crowd + self.crowd.members.len());
        let mut bodies = Vec::with_capacity(members.capacity());
        let mut desired = Vec::with_capacity(members.capacity());
        let mut caps = Vec::with_capacity(members.capacity());
        let named = self.people.iter().zip(&self.scene.person_bodies);
        let joined = self.crowd.members.iter().zip(&self.crowd.bodies);
        for (i, (p, &body)) in named.chain(joined).enumerate() {
            let Driver::Crowd(w) = &p.driver else {
                continue;
            };
            let here = p.motion.pose.position();
            let (v0, speed) = match w.target(now_s) {
                Some((g, v)) => {
                    let speed = v.unwrap_or(w.desired_speed_mps);
                    let (dx, dy) = (g[0] - here[0], g[1] - here[1]);
                    let dist = dx.hypot(dy).max(1e-9);
                    ([speed * dx / dist, speed * dy / dist], speed)
                }
                None => ([0.0, 0.0], w.desired_speed_mps),
            };
            members.push(i);
            bodies.push(body);
            desired.push(v0);
            caps.push(params.max_speed_factor * speed);
        }
        let cell_m = (8.0 * params.person_range_m).max(1.0);
        let positions: Vec<[f64; 2]> = agents.iter().map(|a| a.pos).collect();
        self.crowd.grid.rebuild(&positions, cell_m);
        let acc = crowd::accelerations(
            &params,
            &agents,
            &desired,
            &members,
            &self.crowd.grid,
            cell_m,
            &self.crowd.surfaces,
            &robots,
        );
        let dt = self.dt_s();
        for (((&i, &body), mut a), cap) in members.iter().zip(&bodies).zip(acc).zip(caps) {
            let v = agents[i].vel;
            // Walkers do not exceed their top speed, however hard they are pushed socially;
            // contacts (Rapier) may still shove them faster.
            let next = [v[0] + a[0] * dt, v[1] + a[1] * dt];
            let speed = next[0].hypot(next[1]);
            if speed > cap {
                let k = cap / speed;
                a = [(next[0] * k - v[0]) / dt, (next[1] * k - v[1]) / dt];
            }
            let b = &mut self.scene.physics.bodies[body];
            b.reset_forces(true);
            let m = params.mass_kg;
            b.add_force(Vector::new((m * a[0]) as f32, (m * a[1]) as f32), true);
        }
    }

    /// Reads crowd-driven people back from physics; updates goals; lets flows come and go.
    fn sync_crowd(&mut self, now_s: f64) {
        let dt = self.dt_s();
        let tolerance = self.crowd.params.goal_tolerance_m;
        let physics = &self.scene.physics;
        let crowd_start = self.people.len();
        let named = self.people.iter_mut().zip(&self.scene.person_bodies);
        let joined = self.crowd.members.iter_mut().zip(&self.crowd.bodies);
        let mut leaving = Vec::new();
        for (i, (p, &body)) in named.chain(joined).enumerate() {
            let Driver::Crowd(w) = &mut p.driver else {
                continue;
            };
            let b = &physics.bodies[body];
            let (t, v) = (b.translation(), b.linvel());
            let pos = [t.x as f64, t.y as f64];
            let vel = [v.x as f64, v.y as f64];
            let speed = vel[0].hypot(vel[1]);
            let old = p.motion.pose.theta_rad;
            // Face the way one walks; a standing person keeps their heading.
            let theta = if speed > 0.1 {
                vel[1].atan2(vel[0])
            } else {
                old
            };
            p.motion = PersonMotion {
                pose: Pose2::new(pos[0], pos[1], theta),
                velocity_mps: vel,
                w_radps: wrap_angle(theta - old) / dt,
                speed_mps: speed,
            };
            let reached = |g: [f64; 2]| (g[0] - pos[0]).hypot(g[1] - pos[1]) < tolerance;
            if let Some(&v) = w.via.first() {
                if reached(v) {
                    w.via.remove(0);
                }
                continue;
            }
            match &mut w.goal {
                Goal::Waypoints {
                    points,
                    next,
                    wait_until_s,
                } => {
                    if let Some(&(g, _, pause_s)) = points.get(*next)
                        && now_s >= *wait_until_s
                        && reached(g)
                    {
                        *next += 1;
                        *wait_until_s = now_s + pause_s;
                    }
                }
                Goal::Random { region, point } => {
                    if reached(*point) {
                        *point = random_point(&mut self.crowd.rng, region);
                    }
                }
                Goal::Leave { point, .. } => {
                    if reached(*point) && i >= crowd_start {
                        leaving.push(i - crowd_start);
                    }
                }
            }
        }
        for &k in leaving.iter().rev() {
            self.scene.physics.remove_body(self.crowd.bodies[k]);
            if let Some(f) = self.crowd.flow_of[k] {
                self.crowd.flows[f].1 -= 1;
            }
            self.crowd.members.remove(k);
            self.crowd.bodies.remove(k);
            self.crowd.serials.remove(k);
            self.crowd.flow_of.remove(k);
        }
        self.spawn_flows(dt);
    }

    fn spawn_flows(&mut self, dt_s: f64) {
        if self.world.spec.crowd.flows.is_empty() {
            return;
        }
        let robot_r = self.world.spec.robot.footprint.bounding_radius_m();
        let robots: Vec<([f64; 2], f64)> = (0..self.robots.len())
            .map(|i| (self.robot_state_of(i).pose.position(), robot_r))
            .collect();
        for (f, flow) in self.world.spec.crowd.flows.iter().enumerate() {
            let crowd = &mut self.crowd;
            // Poisson arrivals, one Bernoulli trial per step (rate x dt << 1).
            if crowd.rng.random::<f64>() >= flow.rate_per_s * dt_s
                || crowd.flows[f].1 >= flow.max_alive
            {
                continue;
            }
            let occupied: Vec<([f64; 2], f64)> = self
                .people
                .iter()
                .chain(&crowd.members)
                .map(|p| (p.motion.pose.position(), p.radius_m))
                .collect();
            // A few tries for a free spot; a full doorway just delays the arrival.
            for _ in 0..10 {
                let p = random_point(&mut crowd.rng, &flow.from);
                let free = occupied
                    .iter()
                    .chain(&robots)
                    .all(|(q, r)| (p[0] - q[0]).hypot(p[1] - q[1]) > r + flow.radius_m + 0.05);
                if free && crowd.surfaces.clear(p, flow.radius_m, 0.02) {
                    let n = crowd.flows[f].0;
                    crowd.flows[f].0 += 1;
                    crowd.flows[f].1 += 1;
                    let goal = Goal::Leave {
                        region: flow.to,
                        point: random_point(&mut crowd.rng, &flow.to),
                    };
                    let id = format!("{}_{n}", flow.id);
                    let new = NewMember {
                        id,
                        pos: p,
                        radius_m: flow.radius_m,
                        via: Vec::new(),
                        goal,
                        flow: Some(f),
                    };
                    crowd.spawn(&mut self.scene, new);
                    break;
                }
            }
        }
    }

    fn touching_partners(&self, index: usize) -> Vec<Partner> {
        let physics = &self.scene.physics;
        let me = self.scene.robot_colliders[index];
        let mut partners: Vec<Partner> = physics
            .narrow_phase
            .contact_pairs_with(me)
            .filter(|pair| {
                pair.has_any_active_contact()
                    && pair.manifolds().iter().any(|m| {
                        m.points
                            .iter()
                            .any(|p| (p.dist as f64) < CONTACT_TOLERANCE_M)
                    })
            })
            .filter_map(|pair| {
                let other = if pair.collider1 == me {
                    pair.collider2
                } else {
                    pair.collider1
                };
                physics
                    .colliders
                    .get(other)
                    .and_then(|c| Partner::decode(c.user_data))
            })
            .collect();
        partners.sort();
        partners.dedup();
        partners
    }
}

/// The goals of a crowd person's route: each `walk_to` point, and the pause a `stop` after it adds.
fn crowd_waypoints(route: &[Leg]) -> Vec<([f64; 2], Option<f64>, f64)> {
    let mut points: Vec<([f64; 2], Option<f64>, f64)> = Vec::new();
    for leg in route {
        match leg {
            Leg::WalkTo { to, speed_mps } => points.push((*to, *speed_mps, 0.0)),
            Leg::Stop { duration_s } => {
                if let Some(last) = points.last_mut() {
                    last.2 += duration_s;
                }
            }
            _ => {}
        }
    }
    points
}

/// A walker about to join the crowd.
struct NewMember {
    id: String,
    pos: [f64; 2],
    radius_m: f64,
    via: Vec<[f64; 2]>,
    goal: Goal,
    flow: Option<usize>,
}

impl CrowdState {
    fn spawn(&mut self, scene: &mut Scene, new: NewMember) {
        let NewMember {
            id,
            pos,
            radius_m,
            via,
            goal,
            flow,
        } = new;
        let serial = self.next_serial;
        self.next_serial += 1;
        let body = scene::insert_walker(
            &mut scene.physics,
            pos,
            radius_m,
            self.params.mass_kg,
            Partner::CrowdMember(serial),
        );
        let walker = Walker {
            desired_speed_mps: draw_speed(&mut self.rng, &self.params),
            via,
            goal,
        };
        let heading = walker
            .target(0.0)
            .map_or(0.0, |(g, _)| (g[1] - pos[1]).atan2(g[0] - pos[0]));
        self.members.push(Person {
            id,
            role: Role::Bystander,
            radius_m,
            driver: Driver::Crowd(walker),
            motion: PersonMotion {
                pose: Pose2::new(pos[0], pos[1], heading),
                ..PersonMotion::default()
            },
        });
        self.bodies.push(body);
        self.serials.push(serial);
        self.flow_of.push(flow);
    }
}

/// Distance, bearing and relative heading of the robot with respect to a person, as the
/// controller spec defines them: `rho` centre to centre, `alpha` the bearing of the robot
/// seen from the person relative to the person's heading (pi = straight behind), `beta` the
/// heading error `theta_h - theta_r` (beta_d = 0).
pub fn relative_state(robot: &Pose2, person: &Pose2) -> (f64, f64, f64) {
    let (dx, dy) = (robot.x_m - person.x_m, robot.y_m - person.y_m);
    let rho = dx.hypot(dy);
    let alpha = wrap_angle(dy.atan2(dx) - person.theta_rad);
    let beta = wrap_angle(person.theta_rad - robot.theta_rad);
    (rho, alpha, beta)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cluttered room: thin and thick walls, rotated boxes, obstacles, people, and a second
    /// robot, so beams meet every kind of shape from many bearings.
    const CLUTTER: &str = r#"
[run]
duration_s = 3.0

[arena]
walls = [
  { from = [0, 0], to = [12, 0] },
  { from = [12, 0], to = [12, 8], thickness_m = 0.3 },
  { from = [12, 8], to = [0, 8] },
  { from = [0, 8], to = [0, 0], thickness_m = 0.2 },
  { from = [4, 2], to = [7, 5] },
]
boxes = [
  { center = [9, 2], half_extents_m = [0.6, 0.3], angle_rad = 0.7 },
  { center = [2.5, 6], half_extents_m = [0.2, 1.0], angle_rad = -0.3 },
]
obstacles = [
  { center = [3, 3], radius_m = 0.3 },
  { center = [8, 6], radius_m = 0.5 },
  { center = [10.5, 4.5], radius_m = 0.2 },
]

[[people]]
id = "walker"
start = { x_m = 6.0, y_m = 6.5 }
route = [{ walk_to = { to = [1.0, 6.5], speed_mps = 1.0 } }]

[sensing.lidar]
beams = 720
ignore_target = false

[robot]
start = { x_m = 5.0, y_m = 1.5, theta_rad = 0.4 }

[controller]
kind = "open_loop"
open_loop = { v_mps = 0.6, w_radps = 0.5 }

[[robots]]
id = "other"
start = { x_m = 7.0, y_m = 1.0, theta_rad = 2.0 }

[robots.controller]
kind = "open_loop"
open_loop = { v_mps = 0.4, w_radps = -0.3 }
"#;

    /// The ranges of a scan cast the plain way: one query-pipeline ray per beam.
    fn reference_ranges(sim: &Sim, index: usize) -> Vec<Option<f32>> {
        let spec = &sim.world.spec.sensing.lidar;
        let pose = sim.robot_state_of(index).pose;
        let filter = QueryFilter::default()
            .exclude_collider(sim.scene.robot_colliders[index])
            .groups(scene::robot_groups(&sim.world.spec, index));
        let query = sim.scene.physics.query_pipeline_with_filter(filter);
        let n = spec.beams as usize;
        let step = spec.fov_rad / n as f64;
        (0..n)
            .map(|k| {
                let angle = pose.theta_rad - std::f64::consts::PI + k as f64 * step;
                let (sin, cos) = angle.sin_cos();
                let ray = Ray::new(
                    Vector::new(pose.x_m as f32, pose.y_m as f32),
                    Vector::new(cos as f32, sin as f32),
                );
                query
                    .cast_ray(&ray, spec.range_m as f32, true)
                    .map(|(_, toi)| toi)
            })
            .collect()
    }

    #[test]
    fn bearing_culled_scans_equal_one_ray_per_beam_through_the_bvh() {
        let world = World::from_source("clutter.toml", CLUTTER).unwrap_or_else(|e| panic!("{e}"));
        let mut sim = Sim::new(world);
        let mut hits = 0;
        while !sim.finished() {
            for i in 0..sim.robot_count() {
                let scan = sim.lidar_scan_for(i).unwrap();
                let origin = scan.origin_in_world_m;
                for (k, ((_, hit), expect)) in
                    scan.beams.iter().zip(reference_ranges(&sim, i)).enumerate()
                {
                    let got = hit.map(|p| (p[0] - origin[0]).hypot(p[1] - origin[1]));
                    match (got, expect) {
                        (None, None) => {}
                        (Some(g), Some(e)) => {
                            hits += 1;
                            // The range is the same f32, re-projected through f64.
                            assert!((g - e as f64).abs() < 1e-6, "beam {k}: {g} vs {e}");
                        }
                        _ => panic!(
                            "robot {i}, beam {k} at t {}: {got:?} vs {expect:?}",
                            sim.time_s()
                        ),
                    }
                }
            }
            for _ in 0..24 {
                sim.tick_if_due();
                sim.advance();
            }
        }
        assert!(hits > 10_000, "{hits}");
    }
}
