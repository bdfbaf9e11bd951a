//! The fixed-step loop: people move, the robot's wheels push, Rapier steps; every control
//! period the controller sees an observation and its command is held (zero-order hold).

pub mod people;
pub mod robot;

use crate::control::{self, Controller, Observation, Output, PersonObservation, RobotState};
use crate::math::{Pose2, wrap_angle};
use crate::plant::ModelPlant;
use crate::scene::{self, Partner, Scene};
use crate::world::{MotionKind, PlantKind, World};
use people::{Driver, KeyboardInput, Person};
use rapier2d::prelude::*;
use robot::{BodyVelocity, DriveParams, WheelForces};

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
            .map(|(_, _, t)| t)
            .sum()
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

/// A running simulation of one world.
pub struct Sim {
    world: World,
    scene: Scene,
    plant: Plant,
    drive: DriveParams,
    people: Vec<Person>,
    target: Option<usize>,
    controller: Box<dyn Controller>,
    output: Output,
    step_index: u64,
    total_steps: u64,
    ticks: u64,
    last_tick_s: Option<f64>,
    steps_per_tick: f64,
    contacts: ContactLog,
    torque_override: Option<(f64, f64)>,
}

impl Sim {
    /// Builds the scene and controller of a validated world, at t = 0.
    pub fn new(world: World) -> Sim {
        let scene = scene::build(&world);
        let spec = &world.spec;
        let drive = DriveParams::from(&spec.robot);
        let plant = match spec.plant {
            PlantKind::Physics => Plant::Physics {
                last: WheelForces::default(),
            },
            PlantKind::Model => Plant::Model(ModelPlant::new(
                spec.robot.start,
                spec.robot.model,
                spec.robot.centroid_offset_m,
            )),
        };
        let people = spec
            .people
            .iter()
            .zip(&world.routes)
            .map(|(p, route)| {
                let driver = match p.motion {
                    MotionKind::Keyboard => Driver::Keyboard(KeyboardInput::default()),
                    // Crowd is refused by validation; a route is all we have.
                    MotionKind::Script | MotionKind::Crowd => Driver::Script(route.clone()),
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
        let controller = control::from_world(spec);
        let dt = spec.run.dt_s;
        Sim {
            target: world.target_index(),
            total_steps: (spec.run.duration_s / dt).round() as u64,
            steps_per_tick: 1.0 / (spec.run.control_hz * dt),
            world,
            scene,
            plant,
            drive,
            people,
            controller,
            output: Output::default(),
            step_index: 0,
            ticks: 0,
            last_tick_s: None,
            contacts: ContactLog::default(),
            torque_override: None,
        }
    }

    /// Drives the wheel motors with fixed torques `(left, right)` in N m instead of the
    /// controller's references (physics plant only), or hands control back with `None`.
    /// For testing the drive itself; the tyres and motor limits still apply.
    pub fn set_motor_torque_override(&mut self, torques_nm: Option<(f64, f64)>) {
        self.torque_override = torques_nm;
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

    /// The latest controller output (held until the next tick).
    pub fn output(&self) -> &Output {
        &self.output
    }

    /// Robot contacts so far.
    pub fn contacts(&self) -> &ContactLog {
        &self.contacts
    }

    /// The drive's parameters.
    pub fn drive(&self) -> &DriveParams {
        &self.drive
    }

    /// Wheel forces applied in the last physics step (none on the model plant).
    pub fn wheel_forces(&self) -> Option<WheelForces> {
        match &self.plant {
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

    /// The rapier body's velocity in the robot frame.
    fn body_velocity(&self) -> BodyVelocity {
        let body = &self.scene.physics.bodies[self.scene.robot_body];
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

    /// The robot's state as odometry reports it.
    pub fn robot_state(&self) -> RobotState {
        match &self.plant {
            Plant::Model(m) => m.state(),
            Plant::Physics { .. } => {
                let body = &self.scene.physics.bodies[self.scene.robot_body];
                let t = body.translation();
                let vel = self.body_velocity();
                RobotState {
                    pose: Pose2::new(t.x as f64, t.y as f64, body.rotation().angle() as f64),
                    v_mps: vel.v_mps,
                    w_radps: vel.w_radps,
                }
            }
        }
    }

    /// The observation the controller gets now.
    pub fn observe(&self) -> Observation {
        let period_s = 1.0 / self.world.spec.run.control_hz;
        Observation {
            time_s: self.time_s(),
            period_s: self.last_tick_s.map_or(period_s, |t| self.time_s() - t),
            robot: self.robot_state(),
            target: self.target.map(|i| {
                let m = &self.people[i].motion;
                PersonObservation {
                    pose: m.pose,
                    velocity_in_world_mps: m.velocity_mps,
                    w_radps: m.w_radps,
                }
            }),
            obstacles: Vec::new(),
        }
    }

    /// Runs the controller if a tick falls on this step, and says whether it did. Ticks fall
    /// on the physics step nearest to each multiple of the control period.
    pub fn tick_if_due(&mut self) -> bool {
        let due_step = (self.ticks as f64 * self.steps_per_tick).round() as u64;
        if self.step_index < due_step {
            return false;
        }
        let observation = self.observe();
        self.output = self.controller.tick(&observation);
        self.ticks += 1;
        self.last_tick_s = Some(observation.time_s);
        true
    }

    /// Advances one physics step with the held command.
    pub fn advance(&mut self) {
        let dt = self.dt_s();
        let now = self.time_s();
        let physics = &mut self.scene.physics;
        for (person, &handle) in self.people.iter_mut().zip(&self.scene.person_bodies) {
            let next = person.motion_at(now, dt);
            let pos = Pose::new(
                Vector::new(next.pose.x_m as f32, next.pose.y_m as f32),
                next.pose.theta_rad as f32,
            );
            physics.bodies[handle].set_next_kinematic_position(pos);
            person.motion = next;
        }

        let command = self.output.command;
        let vel = self.body_velocity();
        let drive = self.drive;
        let physics = &mut self.scene.physics;
        let body = &mut physics.bodies[self.scene.robot_body];
        match &mut self.plant {
            Plant::Physics { last } => {
                let forces = match self.torque_override {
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
                let along = |f: f64| Vector::new((f * heading[0]) as f32, (f * heading[1]) as f32);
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

        physics.step();
        self.step_index += 1;
        let touching = self.touching_partners();
        self.contacts.update(touching, dt);
    }

    fn touching_partners(&self) -> Vec<Partner> {
        let physics = &self.scene.physics;
        let me = self.scene.robot_collider;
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
