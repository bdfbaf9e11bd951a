//! Benchmarks behind `proxemic bench`: measurements of a running [`Sim`] that are no part of
//! simulating it.

pub mod soak;

use crate::scene::Partner;
use crate::sim::Sim;
use crate::sim::crowd::{AgentState, Extent, reach};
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
/// uniform grid the model uses (rebuild, each person registered in the cells their elliptical
/// potential reaches, and one single-cell query per person) and Rapier's broad-phase BVH
/// (queries only, one per person with the box of their potential's reach: physics keeps the
/// BVH up to date anyway). Both must find the same pairs: `(i, j)` with `i` inside `j`'s box.
pub fn compare_neighbour_search(sim: &mut Sim) -> NeighbourSearchTiming {
    let agents: Vec<AgentState> = sim
        .people()
        .iter()
        .chain(sim.crowd())
        .map(|p| AgentState {
            pos: p.motion.pose.position(),
            vel: p.motion.velocity_mps,
            heading: p.motion.pose.heading_in_world(),
        })
        .collect();
    let (params, grid, physics) = sim.neighbour_search_parts();
    let boxes: Vec<Extent> = agents
        .iter()
        .map(|a| reach(a, params.person_range_m, params.step_time_s))
        .collect();
    let inside =
        |p: [f64; 2], b: &Extent| b[0] <= p[0] && p[0] <= b[2] && b[1] <= p[1] && p[1] <= b[3];
    let started = std::time::Instant::now();
    // The sim's own grid, so the rebuild reuses its buffers as a step's would.
    grid.rebuild_reach(&agents, params);
    let mut grid_pairs = 0u64;
    for a in &agents {
        grid.for_each_at(a.pos, |j| grid_pairs += inside(a.pos, &boxes[j]) as u64);
    }
    let grid_s = started.elapsed().as_secs_f64();

    let started = std::time::Instant::now();
    let query = physics.query_pipeline();
    let mut bvh_pairs = 0u64;
    for b in &boxes {
        let aabb = parry2d::bounding_volume::Aabb::new(
            Vector::new(b[0] as f32, b[1] as f32),
            Vector::new(b[2] as f32, b[3] as f32),
        );
        for (_, collider) in query.intersect_aabb_conservative(aabb) {
            let is_person = matches!(
                Partner::decode(collider.user_data),
                Some(Partner::Person(_) | Partner::CrowdMember(_))
            );
            let t = collider.translation();
            bvh_pairs += (is_person && inside([t.x as f64, t.y as f64], b)) as u64;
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
