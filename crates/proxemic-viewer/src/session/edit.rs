//! Hands on the scene: picking bodies under the pointer and editing the world's layout.
//!
//! An edit changes the session's [`WorldSpec`] (the same description a world file holds), is
//! checked as the text "save world as" would write, and restarts the run at t = 0 from the
//! edited layout. So what the window shows after an edit is exactly the run of the saved file:
//! `proxemic run` of it starts from the same layout and gives the same trace.

use super::Session;
use proxemic_core::world::{Leg, ObstacleSpec, World, WorldSpec};
use std::path::Path;

/// A body of the scene the user can grab: a world-file person, a robot or an obstacle.
/// Crowd members spawned by groups and flows are not in the world file's layout, so they are
/// not grabbed (their spots come from the seed).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Body {
    /// `people[i]` of the world file.
    Person(usize),
    /// Robot `i` (0 is `[robot]`, then `[[robots]]`).
    Robot(usize),
    /// `arena.obstacles[i]`.
    Obstacle(usize),
}

/// What the hover tooltip says about a body.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyInfo {
    /// Its id in the world file (obstacles: `obstacle N`).
    pub id: String,
    /// Its speed now, m/s (0 for obstacles).
    pub speed_mps: f64,
    /// Centre-to-centre distance to the target person now, m (`None` without a target, or for
    /// the target itself).
    pub distance_to_target_m: Option<f64>,
}

impl Session {
    /// Where `body` is drawn now (its centre, or the robot's centroid), world metres; `None`
    /// when the index is out of range.
    pub fn body_position_in_world_m(&self, body: Body) -> Option<[f64; 2]> {
        let sim = self.sim();
        match body {
            Body::Person(i) => sim.people().get(i).map(|p| p.motion.pose.position()),
            Body::Robot(i) => {
                (i < sim.robot_count()).then(|| sim.robot_state_of(i).pose.position())
            }
            Body::Obstacle(i) => self.world.spec.arena.obstacles.get(i).map(|o| o.center),
        }
    }

    /// The body under the world point `p_in_world_m`, if any: people over robots over
    /// obstacles (the order they are drawn, topmost first), the nearest centre within each.
    pub fn body_at(&self, p_in_world_m: [f64; 2]) -> Option<Body> {
        let sim = self.sim();
        let spec = &self.world.spec;
        let robot_r = spec.robot.footprint.bounding_radius_m();
        let candidates = sim
            .people()
            .iter()
            .enumerate()
            .map(|(i, p)| (Body::Person(i), p.radius_m))
            .chain((0..sim.robot_count()).map(|i| (Body::Robot(i), robot_r)))
            .chain(
                spec.arena
                    .obstacles
                    .iter()
                    .enumerate()
                    .map(|(i, o)| (Body::Obstacle(i), o.radius_m)),
            );
        let mut best: Option<(u8, f64, Body)> = None;
        for (body, radius_m) in candidates {
            let Some(c) = self.body_position_in_world_m(body) else {
                continue;
            };
            let d = distance(c, p_in_world_m);
            let layer = match body {
                Body::Person(_) => 0,
                Body::Robot(_) => 1,
                Body::Obstacle(_) => 2,
            };
            if d <= radius_m && best.is_none_or(|(l, bd, _)| (layer, d) < (l, bd)) {
                best = Some((layer, d, body));
            }
        }
        best.map(|(_, _, b)| b)
    }

    /// The hover tooltip's facts about `body`; `None` when the index is out of range.
    pub fn body_info(&self, body: Body) -> Option<BodyInfo> {
        let sim = self.sim();
        let pos = self.body_position_in_world_m(body)?;
        let target = sim.target_index();
        let (id, speed_mps) = match body {
            Body::Person(i) => {
                let v = sim.people()[i].motion.velocity_mps;
                (sim.people()[i].id.clone(), v[0].hypot(v[1]))
            }
            Body::Robot(i) => (
                sim.robot_id(i).to_string(),
                sim.robot_state_of(i).v_mps.abs(),
            ),
            Body::Obstacle(i) => (format!("obstacle {i}"), 0.0),
        };
        let distance_to_target_m = target
            .filter(|&t| body != Body::Person(t))
            .map(|t| distance(pos, sim.people()[t].motion.pose.position()));
        Some(BodyInfo {
            id,
            speed_mps,
            distance_to_target_m,
        })
    }

    /// Moves `body` so that it starts at `to_in_world_m`: a person's whole route moves with
    /// it (its `walk_to` points shift by the same amount), a robot's start pose keeps its
    /// heading, an obstacle's centre moves. Restarts the run from the edited layout.
    pub(super) fn move_body(&mut self, body: Body, to_in_world_m: [f64; 2]) {
        if !to_in_world_m.iter().all(|v| v.is_finite()) {
            self.message = Some(format!("cannot move to {to_in_world_m:?}"));
            return;
        }
        self.edit_world(|spec| match body {
            Body::Person(i) => {
                let p = spec
                    .people
                    .get_mut(i)
                    .ok_or(format!("there is no person {i}"))?;
                // A replayed person's path is the recording's: there is no start to move.
                let start = p.start.as_mut().ok_or(format!(
                    "person {i} replays a recorded walk; edit the trajectory file to move it"
                ))?;
                let shift = [to_in_world_m[0] - start.x_m, to_in_world_m[1] - start.y_m];
                start.x_m = to_in_world_m[0];
                start.y_m = to_in_world_m[1];
                for leg in &mut p.route {
                    if let Leg::WalkTo { to, .. } = leg {
                        *to = [to[0] + shift[0], to[1] + shift[1]];
                    }
                }
                Ok(())
            }
            Body::Robot(0) => {
                spec.robot.start.x_m = to_in_world_m[0];
                spec.robot.start.y_m = to_in_world_m[1];
                Ok(())
            }
            Body::Robot(i) => {
                let r = spec
                    .robots
                    .get_mut(i - 1)
                    .ok_or(format!("there is no robot {i}"))?;
                r.start.x_m = to_in_world_m[0];
                r.start.y_m = to_in_world_m[1];
                Ok(())
            }
            Body::Obstacle(i) => {
                let o = spec
                    .arena
                    .obstacles
                    .get_mut(i)
                    .ok_or(format!("there is no obstacle {i}"))?;
                o.center = to_in_world_m;
                Ok(())
            }
        });
    }

    /// Adds a circular obstacle (appended: the others keep their indices).
    pub(super) fn add_obstacle(&mut self, center_in_world_m: [f64; 2], radius_m: f64) {
        self.edit_world(|spec| {
            spec.arena.obstacles.push(ObstacleSpec {
                center: center_in_world_m,
                radius_m,
            });
            Ok(())
        });
    }

    /// Deletes `arena.obstacles[index]` (the later ones move down one index).
    pub(super) fn remove_obstacle(&mut self, index: usize) {
        self.edit_world(|spec| {
            if index >= spec.arena.obstacles.len() {
                return Err(format!("there is no obstacle {index}"));
            }
            spec.arena.obstacles.remove(index);
            Ok(())
        });
    }

    /// The world file text of the session's world: its layout edits and parameters.
    pub fn world_text(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(&self.world.spec)
    }

    /// Writes the session's world to `path` ("save world as"): a world file that
    /// `proxemic check` accepts and `proxemic run` starts from the edited layout.
    pub(super) fn save_world_as(&mut self, path: &Path) {
        let written = self
            .world_text()
            .map_err(|e| e.to_string())
            .and_then(|text| {
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir).map_err(|e| e.to_string())?;
                }
                std::fs::write(path, text).map_err(|e| e.to_string())
            });
        self.message = Some(match written {
            Ok(()) => format!("saved the world as {}", path.display()),
            Err(e) => format!("cannot save the world as {}: {e}", path.display()),
        });
    }

    /// Applies `edit` to a copy of the world's description, checks it as the text a save would
    /// write (so a refused edit says what and where, and leaves the world as it was), then
    /// restarts the run from it.
    fn edit_world(&mut self, edit: impl FnOnce(&mut WorldSpec) -> Result<(), String>) {
        let mut spec = self.world.spec.clone();
        if let Err(e) = edit(&mut spec) {
            self.message = Some(e);
            return;
        }
        let world = toml::to_string(&spec)
            .map_err(|e| e.to_string())
            .and_then(|text| {
                World::from_source(&self.world.file, &text)
                    .map_err(|e| proxemic_core::world::render_report(&e))
            });
        match world {
            Ok(world) => {
                self.world = world;
                self.message = None;
                self.restart();
            }
            Err(e) => self.message = Some(format!("edit refused: {e}")),
        }
    }
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}
