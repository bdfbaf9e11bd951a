#!/usr/bin/env python3
"""JuPedSim's SocialForceModel on the scenario of `proxemic bench crowd`.

N agents in a walled square room of side L, started on a jittered grid, each walking to a
uniform random goal in the room that is redrawn once the agent is within 0.5 m of it; desired
speed 1.34 m/s, dt 0.01 s, one thread. Prints one JSON line: agent-steps per CPU second of
JuPedSim's own step (`Simulation.iterate`), the same including this script's goal redraws,
and the peak resident memory of the process.

Run one case per process (peak memory is per process):
    python scripts/jupedsim_room.py --agents 1000 --room 40 --steps 300 --repeats 3
"""

import argparse
import json
import math
import random
import resource
import sys
import time

import jupedsim as jps

RADIUS_M = 0.2
GOAL_REACHED_M = 0.5
DESIRED_SPEED_MPS = 1.34
DT_S = 0.01
WARMUP_STEPS = 50


def jittered_grid(n, side_m, rng):
    """n starts on a grid over the room, each jittered within its cell, clear of the walls."""
    margin = 0.3
    usable = side_m - 2 * margin
    per_row = math.ceil(math.sqrt(n))
    pitch = usable / per_row
    if pitch < 2 * RADIUS_M + 0.05:
        sys.exit(f"{n} agents of radius {RADIUS_M} m do not fit in a {side_m} m room")
    slack = (pitch - 2 * RADIUS_M - 0.05) / 2
    spots = []
    for k in range(n):
        i, j = k % per_row, k // per_row
        x = margin + (i + 0.5) * pitch + rng.uniform(-slack, slack)
        y = margin + (j + 0.5) * pitch + rng.uniform(-slack, slack)
        spots.append((x, y))
    return spots


def random_goal(side_m, rng):
    m = 0.5
    return (rng.uniform(m, side_m - m), rng.uniform(m, side_m - m))


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agents", type=int, required=True)
    p.add_argument("--room", type=float, default=40.0, help="room side, m")
    p.add_argument("--steps", type=int, default=300, help="steps per timed run")
    p.add_argument("--repeats", type=int, default=3, help="timed runs (median reported)")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()

    rng = random.Random(a.seed)
    L = a.room
    sim = jps.Simulation(
        model=jps.SocialForceModel(),
        geometry=[(0.0, 0.0), (L, 0.0), (L, L), (0.0, L)],
        dt=DT_S,
    )
    stage = sim.add_direct_steering_stage()
    journey = sim.add_journey(jps.JourneyDescription([stage]))
    ids = []
    for pos in jittered_grid(a.agents, L, rng):
        ids.append(
            sim.add_agent(
                jps.SocialForceModelAgentParameters(
                    journey_id=journey,
                    stage_id=stage,
                    position=pos,
                    orientation=(1.0, 0.0),
                    desired_speed=DESIRED_SPEED_MPS,
                    radius=RADIUS_M,
                )
            )
        )
    for agent in sim.agents():
        agent.target = random_goal(L, rng)

    def redraw_goals():
        for agent in sim.agents():
            (x, y), (gx, gy) = agent.position, agent.target
            if (x - gx) ** 2 + (y - gy) ** 2 < GOAL_REACHED_M**2:
                agent.target = random_goal(L, rng)

    for _ in range(WARMUP_STEPS):
        sim.iterate()
        redraw_goals()

    engine, total = [], []
    for _ in range(a.repeats):
        engine_s = 0.0
        start = time.process_time()
        for _ in range(a.steps):
            t0 = time.process_time()
            sim.iterate()
            engine_s += time.process_time() - t0
            redraw_goals()
        total.append(time.process_time() - start)
        engine.append(engine_s)
    engine.sort()
    total.sort()
    agent_steps = a.agents * a.steps
    print(
        json.dumps(
            {
                "agents": a.agents,
                "room_m": L,
                "steps": a.steps,
                "engine_agent_steps_per_cpu_s": agent_steps / engine[len(engine) // 2],
                "with_goal_redraws_agent_steps_per_cpu_s": agent_steps / total[len(total) // 2],
                # Linux reports kilobytes.
                "peak_rss_mib": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                "jupedsim": jps.__version__,
            }
        )
    )


if __name__ == "__main__":
    main()
