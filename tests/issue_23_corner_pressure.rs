//! A dense crowd driven into the corner between a wall, a box and a pillar, with flows across
//! it and a robot among them, checked after every physics step: nobody ends a step inside a
//! solid, whoever stepped them (the crowd's own projection far from the robot, Rapier near
//! it). The hour-long soak once let walkers 0.23 m into a pillar; this scene reproduces that
//! pressure in seconds.

use proxemic::bench::soak::SoakChecks;
use proxemic::runner::{Observer, ObserverError, Runner};
use proxemic::sim::Sim;
use proxemic::sim::surfaces::Surfaces;
use proxemic::world::World;

/// Rapier's allowed linear error at the scene's length unit (1 m): the slack its solver
/// leaves in a resting contact on purpose, m.
const ALLOWED_LINEAR_ERROR_M: f64 = proxemic::bench::soak::PENETRATION_TOLERANCE_M;

fn corner_world(bodies: &str) -> World {
    let text = format!(
        r#"
name = "corner_pressure"
description = "A crowd pressed into the corner of a wall, a box and a pillar."

[run]
dt_s = 0.01
control_hz = 50.0
duration_s = 12.0
seed = 3

[arena]
walls = [
  {{ from = [0, 0], to = [16, 0] }}, {{ from = [16, 0], to = [16, 10] }},
  {{ from = [16, 10], to = [0, 10] }}, {{ from = [0, 10], to = [0, 0] }},
  {{ from = [8, 0], to = [8, 3.0], thickness_m = 0.2 }},
]
# The pillar leaves 0.3 m to the wall and 0.2 m to the box: less than a walker is wide.
obstacles = [ {{ center = [6.0, 0.8], radius_m = 0.5 }} ]
boxes = [ {{ center = [6.7, 2.5], half_extents_m = [1.2, 0.4], angle_rad = 0.3 }} ]

[crowd]
bodies = "{bodies}"

[[crowd.groups]]
id = "press"
count = 120
region = {{ min = [0.5, 3.5], max = [7.5, 9.5] }}
goal_region = {{ min = [6.0, 0.1], max = [7.9, 0.6] }}

[[crowd.flows]]
id = "across"
from = {{ min = [0.5, 0.5], max = [1.5, 3.0] }}
to = {{ min = [14.5, 0.5], max = [15.5, 3.0] }}
rate_per_s = 4.0
max_alive = 40

[[crowd.flows]]
id = "back"
from = {{ min = [14.5, 0.5], max = [15.5, 3.0] }}
to = {{ min = [0.5, 0.5], max = [1.5, 3.0] }}
rate_per_s = 4.0
max_alive = 40

[[people]]
id = "target"
role = "target"
start = {{ x_m = 3.0, y_m = 1.5, theta_rad = 0.0 }}
motion = "crowd"
route = [ {{ walk_to = {{ to = [7.0, 0.4] }} }} ]

[robot]
start = {{ x_m = 1.5, y_m = 1.5, theta_rad = 0.0 }}
footprint = {{ disc = {{ radius_m = 0.35 }} }}

[controller]
kind = "impedance"
"#
    );
    World::from_source("corner_pressure.toml", &text).expect("the corner world is valid")
}

/// The deepest anyone is in a solid after each step, with who and when.
struct Deepest {
    surfaces: Surfaces,
    robot_radius_m: f64,
    deepest: (f64, String, f64),
    steps: u64,
}

impl Observer for Deepest {
    fn on_step(&mut self, sim: &Sim) -> Result<(), ObserverError> {
        self.steps += 1;
        let people = sim
            .people()
            .iter()
            .chain(sim.crowd())
            .map(|p| (p.id.clone(), p.motion.pose.position(), p.radius_m));
        let robots = (0..sim.robot_count()).map(|i| {
            (
                sim.robot_id(i).to_string(),
                sim.robot_state_of(i).pose.position(),
                self.robot_radius_m,
            )
        });
        for (id, p, r) in people.chain(robots) {
            let depth = self.surfaces.depth(p, r);
            if depth > self.deepest.0 {
                self.deepest = (depth, id, sim.time_s());
            }
        }
        Ok(())
    }
}

fn deepest_in(world: World) -> (f64, String, f64, u64, usize) {
    let mut deepest = Deepest {
        surfaces: Surfaces::from_arena(&world.spec.arena),
        robot_radius_m: world.spec.robot.footprint.bounding_radius_m(),
        deepest: (0.0, String::new(), 0.0),
        steps: 0,
    };
    let mut checks = SoakChecks::new(&world, 1.0);
    let mut runner = Runner::new(Sim::new(world));
    runner
        .run_to_end(&mut [&mut deepest, &mut checks], None)
        .expect("the run ends");
    let crowd = runner.sim().crowd().len();
    let (d, id, t) = deepest.deepest;
    (d, id, t, deepest.steps, crowd)
}

#[test]
fn a_crowd_pressed_into_a_corner_stays_out_of_every_solid() {
    for bodies in ["near_robots", "all"] {
        let (depth_m, id, at_s, steps, crowd) = deepest_in(corner_world(bodies));
        eprintln!("{bodies}: deepest {depth_m} {id} {at_s} crowd {crowd}");
        assert!(steps >= 1200, "{bodies}: {steps} steps checked");
        // The pressure is real: the group and both flows are in the scene.
        assert!(crowd > 150, "{bodies}: only {crowd} in the crowd");
        assert!(
            depth_m <= ALLOWED_LINEAR_ERROR_M,
            "{bodies}: {id} {:.1} mm inside a solid at t = {at_s:.2} s",
            depth_m * 1e3
        );
    }
}
