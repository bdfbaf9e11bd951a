"""A Python controller in the benchmark table beside the built-in ones: a plain proportional
follower (swap in a trained policy: any callable observation -> (v_d, w_d)) runs the default suite
with impedance_plus and pid, and the success rates come back with their Wilson intervals.

    python examples/python/bench_policy.py [SEEDS] [OUT]
"""

from __future__ import annotations

import math
import sys

import proxemic.bench


class Proportional:
    """Keep `desired_distance_m` from the target: v from the distance error, w from the
    bearing, both handed to the robot as its references (v_d, w_d). The scores use each
    scenario's rho_d, so in the 1.5 m and 2.5 m formations this 1 m follower shows its error."""

    def __init__(self, desired_distance_m: float = 1.0, gain_v: float = 1.0,
                 gain_w: float = 2.0, max_v: float = 1.2):
        self.desired_distance_m = desired_distance_m
        self.gain_v, self.gain_w, self.max_v = gain_v, gain_w, max_v

    def tick(self, obs):
        if obs.target is None:
            return 0.0, 0.0
        rx, ry = obs.robot.x_m, obs.robot.y_m
        tx, ty = obs.target.x_m, obs.target.y_m
        rho = math.hypot(tx - rx, ty - ry)
        bearing = math.atan2(ty - ry, tx - rx) - obs.robot.theta_rad
        bearing = math.atan2(math.sin(bearing), math.cos(bearing))
        v = max(-0.3, min(self.max_v, self.gain_v * (rho - self.desired_distance_m)))
        return v * max(0.0, math.cos(bearing)), self.gain_w * bearing


def main() -> None:
    seeds = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    out = sys.argv[2] if len(sys.argv) > 2 else "bench-policy-out"
    result = proxemic.bench.run_suite(
        controllers={"proportional": Proportional(), "impedance_plus": None, "pid": None},
        seeds=seeds,
        out=out,
    )
    print(f"{len(result.episodes)} episodes ({len(result.failed())} failed) in {out}/")
    for scenario in ["open-10", "corridor-2.0", "behind-1.5"]:
        cells = []
        for c in ["proportional", "impedance_plus", "pid"]:
            p, lo, hi = result.success(scenario, c)
            cells.append(f"{c} {p:.2f} [{lo:.2f}, {hi:.2f}]")
        print(f"{scenario:>14}: " + "; ".join(cells))


if __name__ == "__main__":
    main()
