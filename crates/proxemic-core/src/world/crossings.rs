//! Scripted routes that pass through a wall, box or obstacle. A scripted person is moved
//! kinematically along their route, so nothing stops them: the world is valid, but what it
//! shows is a person walking through a wall. `proxemic check` warns about it.

use super::{MotionKind, World};

/// A scripted person whose route passes through something solid.
#[derive(Debug, Clone, PartialEq)]
pub struct Crossing {
    /// Index of the person in `[[people]]`.
    pub person: usize,
    /// Their id.
    pub id: String,
    /// What they pass through: `arena.walls[2]`, `arena.boxes[0]` or `arena.obstacles[1]`.
    pub what: String,
    /// When they first overlap it, s.
    pub at_s: f64,
    /// Where, `[x, y]`, m.
    pub pos_in_world_m: [f64; 2],
}

impl std::fmt::Display for Crossing {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "people[{}] ({:?}): the scripted route passes through {} at t = {:.2} s, at \
             ({:.2}, {:.2}); scripted people are not stopped by walls",
            self.person,
            self.id,
            self.what,
            self.at_s,
            self.pos_in_world_m[0],
            self.pos_in_world_m[1]
        )
    }
}

/// Time between the samples of a route, s: at walking speeds (up to 2.5 m/s) a step of under
/// 5 cm, less than the smallest person's diameter, so no wall is stepped over unseen.
const SAMPLE_S: f64 = 0.02;

/// Every scripted person's first overlap with each wall, box and obstacle along their route
/// (in person order, then by time). Touching is not overlapping: a route may run along a wall
/// at the person's radius.
pub fn route_crossings(world: &World) -> Vec<Crossing> {
    let spec = &world.spec;
    let arena = &spec.arena;
    let mut out = Vec::new();
    for (i, (p, route)) in spec.people.iter().zip(&world.routes).enumerate() {
        if p.motion != MotionKind::Script {
            continue;
        }
        let r = p.radius_m - 1e-6;
        let end_s = route.end_s().min(spec.run.duration_s);
        let samples = (end_s / SAMPLE_S).ceil().max(0.0) as u64;
        let mut seen: Vec<String> = Vec::new();
        for k in 0..=samples {
            let t = (k as f64 * SAMPLE_S).min(end_s);
            let q = route.sample(t).pose.position();
            let mut hit = |what: String| {
                if !seen.contains(&what) {
                    seen.push(what.clone());
                    out.push(Crossing {
                        person: i,
                        id: p.id.clone(),
                        what,
                        at_s: t,
                        pos_in_world_m: q,
                    });
                }
            };
            for (j, w) in arena.walls.iter().enumerate() {
                if segment_distance(q, w.from, w.to) < r + w.thickness_m / 2.0 {
                    hit(format!("arena.walls[{j}]"));
                }
            }
            for (j, b) in arena.boxes.iter().enumerate() {
                let (s, c) = b.angle_rad.sin_cos();
                let (dx, dy) = (q[0] - b.center[0], q[1] - b.center[1]);
                let (lx, ly) = (c * dx + s * dy, -s * dx + c * dy);
                // Distance from the box's outline outward (negative inside).
                let ox = (lx.abs() - b.half_extents_m[0]).max(0.0);
                let oy = (ly.abs() - b.half_extents_m[1]).max(0.0);
                if ox.hypot(oy) < r {
                    hit(format!("arena.boxes[{j}]"));
                }
            }
            for (j, o) in arena.obstacles.iter().enumerate() {
                if (q[0] - o.center[0]).hypot(q[1] - o.center[1]) < r + o.radius_m {
                    hit(format!("arena.obstacles[{j}]"));
                }
            }
        }
    }
    out
}

/// Distance from `p` to the segment `a`-`b`, m.
fn segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
    let len2 = abx * abx + aby * aby;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - (a[0] + t * abx)).hypot(p[1] - (a[1] + t * aby))
}
