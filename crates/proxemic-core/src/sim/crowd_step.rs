//! Each physics step's crowd work: social forces (the model in [`super::crowd`]) pushed onto
//! the bodies of everyone the crowd drives before Rapier steps, and after it their motion read
//! back, their goals updated and walkers that reached the way out let go.

use super::Sim;
use super::crowd::{self, AgentState, Goal, Grid};
use super::people::Driver;
use super::spawn::random_point;
use crate::math::{Pose2, wrap_angle};
use crate::world::{PersonMotion, SocialForceSpec};
use rapier2d::prelude::*;

impl Sim {
    /// Social forces on every crowd-driven person for the coming step.
    pub(super) fn push_crowd(&mut self, now_s: f64) {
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
                Some(t) => {
                    let speed = t.speed_mps.unwrap_or(w.desired_speed_mps);
                    let v0 = crowd::desired_velocity(here, &t, speed, params.relaxation_time_s);
                    (v0, speed)
                }
                None => ([0.0, 0.0], w.desired_speed_mps),
            };
            members.push(i);
            bodies.push(body);
            desired.push(v0);
            caps.push(params.max_speed_factor * speed);
        }
        self.crowd.grid.rebuild_reach(&agents, &params);
        let acc = crowd::accelerations(
            &params,
            &agents,
            &desired,
            &members,
            &self.crowd.grid,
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
    pub(super) fn sync_crowd(&mut self, now_s: f64) {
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
            self.crowd.despawn(&mut self.scene, k);
        }
        self.spawn_flows(dt);
    }

    /// The crowd model's parameters, its neighbour grid and the physics world, for timing the
    /// neighbour search in [`crate::bench`].
    pub(crate) fn neighbour_search_parts(
        &mut self,
    ) -> (&SocialForceSpec, &mut Grid, &PhysicsWorld) {
        (
            &self.crowd.params,
            &mut self.crowd.grid,
            &self.scene.physics,
        )
    }
}
