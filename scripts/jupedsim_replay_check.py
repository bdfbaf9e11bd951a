#!/usr/bin/env python3
"""A real JuPedSim crowd replayed by proxemic: runs scripts/jupedsim_corridor.py, writes a
world that replays its SQLite file as a crowd (`motion = "replay"`), runs `proxemic check`
and `proxemic run`, and checks that every replayed agent in trace.csv stands where JuPedSim
put them at each of JuPedSim's frames (to the trace's 6 decimals).

Needs jupedsim (`pip install jupedsim==1.4.2`) and a built proxemic binary:

    python scripts/jupedsim_replay_check.py --proxemic target/debug/proxemic

Exits 0 when every sample matches; written so the Python test suite can call `main()`.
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


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--proxemic", default="target/debug/proxemic")
    a = p.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = pathlib.Path(tmp)
        db = tmp / "corridor.sqlite"
        subprocess.run(
            [sys.executable, str(HERE / "jupedsim_corridor.py"), "--out", str(db)], check=True
        )
        con = sqlite3.connect(db)
        fps = float(con.execute("SELECT value FROM metadata WHERE key = 'fps'").fetchone()[0])
        rows = con.execute("SELECT frame, id, pos_x, pos_y FROM trajectory_data").fetchall()
        first = min(r[0] for r in rows)
        last = max(r[0] for r in rows)
        duration_s = (last - first) / fps
        world = tmp / "world.toml"
        world.write_text(WORLD.format(duration_s=duration_s))
        subprocess.run([a.proxemic, "check", str(world)], check=True)
        out = tmp / "out"
        subprocess.run([a.proxemic, "run", str(world), "--out", str(out)], check=True)
        with open(out / "trace.csv") as f:
            # The rows at JuPedSim's frame times (ticks fall on every frame: 50 Hz, 10 fps).
            trace = {}
            for r in csv.DictReader(f):
                k = float(r["time_s"]) * fps
                if abs(k - round(k)) < 1e-6:
                    trace[round(k)] = r
        checked = 0
        for frame, agent, x, y in rows:
            row = trace.get(frame - first)
            if row is None:
                continue
            got = (float(row[f"jps_{agent}_x_m"]), float(row[f"jps_{agent}_y_m"]))
            if abs(got[0] - x) > 1e-6 or abs(got[1] - y) > 1e-6:
                print(f"frame {frame}, agent {agent}: JuPedSim ({x}, {y}), replayed {got}")
                return 1
            checked += 1
        print(f"{checked} JuPedSim samples replayed in place ({len(rows)} in the file)")
        return 0 if checked > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
