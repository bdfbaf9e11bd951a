"""A hand-written Python follower: the `pid` baseline (PID on distance and bearing) ported
to Python, driving a robot whose world says kind = "external".

Its trace matches the built-in `kind = "pid"` run of the same world to 1e-9 (the package's
tests check this), so it is also a template for controllers of your own.

    python examples/python/pid_follower.py worlds/straight_follow.toml
"""

from __future__ import annotations

import math
import sys

import proxemic


def wrap_angle(a: float) -> float:
    """`a` in (-pi, pi], as the sandbox's own `math::wrap_angle` computes it."""
    turn = 2.0 * math.pi
    size = abs(a)
    if size < turn:
        pass
    elif turn < size < 2.0 * turn:
        a = a - math.copysign(turn, a)
    else:
        a = math.fmod(a, turn)
    if a <= -math.pi:
        a += 2.0 * math.pi
    elif a > math.pi:
        a -= 2.0 * math.pi
    return a


class PidFollower:
    """PID on distance and bearing to the target, with the built-in `pid`'s defaults.

    `model` is the world's `[robot.model]` (psi1..psi4): the follower asks for velocities
    and turns them into the references v_d, w_d that model (2) needs.
    """

    def __init__(self, model: dict, desired_distance_m: float = 1.0,
                 distance_pid=(1.0, 0.1, 0.1), bearing_pid=(2.0, 0.0, 0.1),
                 feedforward: bool = True, max_speed_mps: float = 1.5,
                 max_reverse_mps: float = 0.5, max_turn_rate_radps: float = 2.0,
                 integral_limit: float = 0.5, response_time_s: float = 0.2):
        self.model = model
        self.desired_distance_m = desired_distance_m
        self.distance_pid = distance_pid
        self.bearing_pid = bearing_pid
        self.feedforward = feedforward
        self.max_speed_mps = max_speed_mps
        self.max_reverse_mps = max_reverse_mps
        self.max_turn_rate_radps = max_turn_rate_radps
        self.integral_limit = integral_limit
        self.response_time_s = response_time_s
        self.integral = [0.0, 0.0]
        self.last_error = None

    def tick(self, obs: proxemic.Observation) -> tuple[float, float]:
        target = obs.target
        if target is None:
            self.integral = [0.0, 0.0]
            self.last_error = None
            return (0.0, 0.0)
        robot = obs.robot
        dx, dy = target.x_m - robot.x_m, target.y_m - robot.y_m
        error = [
            math.hypot(dx, dy) - self.desired_distance_m,
            wrap_angle(math.atan2(dy, dx) - robot.theta_rad),
        ]
        dt = max(obs.period_s, 1e-6)
        ki = [self.distance_pid[1], self.bearing_pid[1]]
        for k in range(2):
            self.integral[k] += error[k] * dt
            if ki[k] > 0.0:
                bound = self.integral_limit / ki[k]
                self.integral[k] = min(max(self.integral[k], -bound), bound)
        if self.last_error is None:
            rate = [0.0, 0.0]
        else:
            last = self.last_error
            rate = [(error[0] - last[0]) / dt, wrap_angle(error[1] - last[1]) / dt]
        self.last_error = error
        along = 0.0
        if self.feedforward:
            along = (target.vx_mps * math.cos(robot.theta_rad)
                     + target.vy_mps * math.sin(robot.theta_rad))
        kp, ki_d, kd = self.distance_pid
        push = kp * error[0] + ki_d * self.integral[0] + kd * rate[0]
        v = min(max(math.cos(error[1]) * push + along, -self.max_reverse_mps), self.max_speed_mps)
        kp, ki_b, kd = self.bearing_pid
        w = min(max(kp * error[1] + ki_b * self.integral[1] + kd * rate[1],
                    -self.max_turn_rate_radps), self.max_turn_rate_radps)
        # Command::tracking: the steady-state reference plus a push towards v, w.
        m, tau = self.model, self.response_time_s
        v_d = m["psi2"] * v + m["psi1"] * (v - robot.v_mps) / tau
        w_d = m["psi4"] * w + m["psi3"] * (w - robot.w_radps) / tau
        return (v_d, w_d)


def main() -> None:
    path = sys.argv[1] if len(sys.argv) > 1 else "worlds/straight_follow.toml"
    world = proxemic.load_world(path).with_controller("external")
    follower = PidFollower(world.spec["robot"]["model"])
    result = proxemic.run(world, controllers={"robot": follower})
    m = result.metrics
    print(f"{path} with the Python pid follower: {len(result.trace)} ticks, "
          f"{m['target_zone_time']['intimate_s']:.2f} s in the intimate zone, "
          f"outcome {result.outcome}")


if __name__ == "__main__":
    main()
