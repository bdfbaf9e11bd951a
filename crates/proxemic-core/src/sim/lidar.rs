//! Every robot's lidar: sweeps cast from its centroid against what its collision groups let
//! it see, each beam only against the colliders whose bearing cone holds it, and the scans
//! taken at the lidar's own rate. The sensor model (clustering, noise) is in
//! [`super::sensing`].

use super::Sim;
use super::sensing::{self, LidarScan};
use crate::math::wrap_angle;
use crate::scene;
use rapier2d::prelude::*;

/// A collider a lidar sweep may meet, with the bearing cone it covers
/// ([`sensing::bearing_cone`]; `None` for every bearing).
type LidarCandidate<'a> = (&'a Collider, Option<([f64; 2], f64)>);

impl Sim {
    /// A lidar sweep from the centroid of `[robot]` now; see [`Sim::lidar_scan_for`].
    pub fn lidar_scan(&self) -> Option<LidarScan> {
        self.lidar_scan_for(0)
    }

    /// A lidar sweep from robot `index`'s centroid now, with its hits clustered; `None` when
    /// the robots have no lidar. Noise is drawn per control tick and robot, so a sweep is
    /// repeatable. Ghosts and the robots they pass through do not see each other.
    pub fn lidar_scan_for(&self, index: usize) -> Option<LidarScan> {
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
        Some(LidarScan {
            origin_in_world_m: origin,
            beams,
            obstacles,
        })
    }

    /// Takes a fresh scan for every robot when one is due at the lidar's rate; without a
    /// rate there is nothing to hold, as every observation sweeps afresh.
    pub(super) fn scan_if_due(&mut self) {
        if let Some(rate) = self.world.spec.sensing.lidar.rate_hz
            && self.time_s() + 1e-9 >= self.next_scan_s
        {
            for i in 0..self.robots.len() {
                self.robots[i].scan = self.lidar_scan_for(i);
            }
            self.next_scan_s += 1.0 / rate;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::world::World;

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
