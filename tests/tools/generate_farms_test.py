#!/usr/bin/python3
"""generate_farms.py writes every farm of a seed, and each target clear of the robot's footing.

Seed 7105's wide clutter once drew a target in front of an object 0.6 m from its waypoint: the
placing had no room that far from the robot and the generator drew for ever.
"""
import json
import math
import pathlib
import subprocess
import sys
import tempfile

GENERATOR = pathlib.Path(sys.argv[1]) / "tools" / "worlds" / "generate_farms.py"
CASES = [("wide", 7105), ("wide", 7001), ("varied", 8123), ("beside", 8123)]

failures = []
for clutter, seed in CASES:
    with tempfile.TemporaryDirectory() as out:
        try:
            subprocess.run([sys.executable, str(GENERATOR), "--seed", str(seed), "--clutter",
                            clutter, "--out", out], check=True, timeout=60,
                           stdout=subprocess.DEVNULL)
        except subprocess.TimeoutExpired:
            failures.append(f"--clutter {clutter} --seed {seed}: still drawing after 60 s")
            continue
        farms = sorted(pathlib.Path(out).glob("*.json"))
        if len(farms) != 4:
            failures.append(f"--clutter {clutter} --seed {seed}: {len(farms)} farms, not 4")
        for path in farms:
            world = json.loads(path.read_text())
            where = {w["id"]: (w["x"], w["y"]) for w in world["waypoints"]}
            if not world["trials"]:
                failures.append(f"{path.name}: no trials")
            for trial in world["trials"]:
                wx, wy = where[trial["target_waypoint"]]
                x, y, _ = trial["target_xyz"]
                if math.hypot(x - wx, y - wy) < 0.4 - 1e-6:
                    failures.append(f"{path.name}: {trial['target']} "
                                    f"{math.hypot(x - wx, y - wy):.2f} m from its waypoint")
for failure in failures:
    print(failure)
sys.exit(1 if failures else 0)
