//! Benchmarks behind `proxemic bench`: measurements of a running [`Sim`] that are no part of
//! simulating it.

pub mod soak;

use crate::scene::Partner;
use crate::sim::Sim;
use rapier2d::prelude::*;

/// One neighbour search timed two ways; see [`compare_neighbour_search`].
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

/// Times one neighbour search over everyone in `sim`, both ways the crowd could do it: the
/// uniform grid the model uses (rebuild and queries) and Rapier's broad-phase BVH (queries
/// only: physics keeps it up to date anyway). Both must find the same pairs.
pub fn compare_neighbour_search(sim: &mut Sim) -> NeighbourSearchTiming {
    let positions: Vec<[f64; 2]> = sim
        .people()
        .iter()
        .chain(sim.crowd())
        .map(|p| p.motion.pose.position())
        .collect();
    let (params, grid, physics) = sim.neighbour_search_parts();
    let cell_m = (8.0 * params.person_range_m).max(1.0);
    let within = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]) <= cell_m;
    let started = std::time::Instant::now();
    // The sim's own grid, so the rebuild reuses its buffers as a step's would.
    grid.rebuild(&positions, cell_m);
    let mut grid_pairs = 0u64;
    for p in &positions {
        grid.for_each_near(*p, |j| grid_pairs += within(*p, positions[j]) as u64);
    }
    let grid_s = started.elapsed().as_secs_f64();

    let started = std::time::Instant::now();
    let query = physics.query_pipeline();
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
