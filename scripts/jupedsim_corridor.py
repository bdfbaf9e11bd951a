#!/usr/bin/env python3
"""A small real JuPedSim run for `motion = "replay"`: agents walk down a corridor.

Writes JuPedSim's own SQLite trajectory output (`SqliteTrajectoryWriter`), the file a
`[[people]]` entry with `replay = { file = "...", format = "jupedsim" }` replays. The
corridor runs along x from 0 to LENGTH m, WIDTH m wide, centred on y = 0; agents start at
its left end and walk to its right end with the collision-free speed model.

    python scripts/jupedsim_corridor.py --out walks.sqlite --agents 6 --seed 1
"""

import argparse
import pathlib
import random

import jupedsim as jps

LENGTH_M = 12.0
WIDTH_M = 4.0


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--out", type=pathlib.Path, required=True)
    p.add_argument("--agents", type=int, default=6)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--every-nth-frame", type=int, default=10)
    a = p.parse_args()
    rng = random.Random(a.seed)
    half = WIDTH_M / 2
    sim = jps.Simulation(
        model=jps.CollisionFreeSpeedModel(),
        geometry=[(0.0, -half), (LENGTH_M, -half), (LENGTH_M, half), (0.0, half)],
        trajectory_writer=jps.SqliteTrajectoryWriter(
            output_file=a.out, every_nth_frame=a.every_nth_frame
        ),
    )
    exit_id = sim.add_exit_stage(
        [(LENGTH_M - 0.5, -half), (LENGTH_M, -half), (LENGTH_M, half), (LENGTH_M - 0.5, half)]
    )
    journey = sim.add_journey(jps.JourneyDescription([exit_id]))
    for k in range(a.agents):
        x = 0.6 + 0.7 * (k // 3) + rng.uniform(-0.1, 0.1)
        y = -1.2 + 1.2 * (k % 3) + rng.uniform(-0.1, 0.1)
        sim.add_agent(
            jps.CollisionFreeSpeedModelAgentParameters(
                journey_id=journey, stage_id=exit_id, position=(x, y)
            )
        )
    while sim.agent_count() > 0 and sim.iteration_count() < 20000:
        sim.iterate()
    print(f"wrote {a.out}: {sim.iteration_count()} iterations")


if __name__ == "__main__":
    main()
