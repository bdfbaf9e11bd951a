#!/usr/bin/env python3
"""A real JuPedSim crowd replayed by proxemic: runs scripts/jupedsim_corridor.py, writes a
world that replays its SQLite file as a crowd (`motion = "replay"`), runs `proxemic check`
and `proxemic run`, and checks that every replayed agent in trace.csv stands where JuPedSim
put them at each of JuPedSim's frames (to the trace's 6 decimals).

Needs jupedsim (`pip install jupedsim==1.4.2`) and a built proxemic binary:

    python scripts/jupedsim_replay_check.py --proxemic target/debug/proxemic

Exits 0 when every sample matches. `replay_check` is the check itself, with the run handed
in: the Python test suite (crates/proxemic-py/tests/test_jupedsim.py) runs the world with
`proxemic.run` instead of the binary.
"""

import argparse
import csv
import pathlib
import sqlite3
import subprocess
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent

WORLD = """
name = "jupedsim_corridor"
description = "A JuPedSim crowd walks down a corridor past a robot standing in it."

[run]
duration_s = {duration_s}
dt_s = 0.01
control_hz = 50

[arena]
walls = [ {{ from = [0, -2], to = [12, -2] }}, {{ from = [0, 2], to = [12, 2] }} ]

[[people]]
id = "jps"
motion = "replay"
replay = {{ file = "corridor.sqlite" }}

[robot]
start = {{ x_m = 6.0, y_m = 1.6, theta_rad = 0.0 }}
footprint = {{ disc = {{ radius_m = 0.3 }} }}

[controller]
kind = "open_loop"
[controller.open_loop]
v_mps = 0.0
w_radps = 0.0
"""


#: The trace's positions have 6 decimals: a replayed sample is off by at most half of 1e-6.
TOLERANCE_M = 1e-6


def replay_check(run_world, tolerance_m=TOLERANCE_M):
    """Makes a JuPedSim corridor file, runs the world that replays it with
    `run_world(world_path, out_dir)` (which writes out_dir/trace.csv), and compares.

    Returns `(checked, total, mismatches)`: the JuPedSim samples compared (those at a
    trace row's time), the samples in the file, and `(frame, agent, jupedsim_xy,
    replayed_xy)` for each one off by more than `tolerance_m`."""
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        db = tmp / "corridor.sqlite"
        subprocess.run(
            [sys.executable, str(HERE / "jupedsim_corridor.py"), "--out", str(db)], check=True
        )
        con = sqlite3.connect(db)
        fps = float(con.execute("SELECT value FROM metadata WHERE key = 'fps'").fetchone()[0])
        rows = con.execute("SELECT frame, id, pos_x, pos_y FROM trajectory_data").fetchall()
        con.close()
        first = min(r[0] for r in rows)
        last = max(r[0] for r in rows)
        duration_s = (last - first) / fps
        world = tmp / "world.toml"
        world.write_text(WORLD.format(duration_s=duration_s))
        out = tmp / "out"
        run_world(world, out)
        with open(out / "trace.csv") as f:
            # The rows at JuPedSim's frame times (ticks fall on every frame: 50 Hz, 10 fps).
            trace = {}
            for r in csv.DictReader(f):
                k = float(r["time_s"]) * fps
                if abs(k - round(k)) < 1e-6:
                    trace[round(k)] = r
        checked, mismatches = 0, []
        for frame, agent, x, y in rows:
            row = trace.get(frame - first)
            if row is None:
                continue
            got = (float(row[f"jps_{agent}_x_m"]), float(row[f"jps_{agent}_y_m"]))
            if abs(got[0] - x) > tolerance_m or abs(got[1] - y) > tolerance_m:
                mismatches.append((frame, agent, (x, y), got))
            checked += 1
        return checked, len(rows), mismatches


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--proxemic", default="target/debug/proxemic")
    a = p.parse_args(argv)

    def run_binary(world, out):
        subprocess.run([a.proxemic, "check", str(world)], check=True)
        subprocess.run([a.proxemic, "run", str(world), "--out", str(out)], check=True)

    checked, total, mismatches = replay_check(run_binary)
    for frame, agent, want, got in mismatches:
        print(f"frame {frame}, agent {agent}: JuPedSim {want}, replayed {got}")
    if mismatches:
        return 1
    print(f"{checked} JuPedSim samples replayed in place ({total} in the file)")
    return 0 if checked > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
