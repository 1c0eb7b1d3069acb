#!/usr/bin/python3
"""look_probe.py: one box per waypoint, each at its case's height, distance and bearing; a box
counts as remembered when the memory holds something within 0.5 m of it.
"""
import json
import math
import pathlib
import subprocess
import sys
import tempfile

PROBE = pathlib.Path(sys.argv[1]) / "tools" / "worlds" / "look_probe.py"
failures = []
with tempfile.TemporaryDirectory() as out:
    world_path = pathlib.Path(out) / "probe.json"
    subprocess.run([sys.executable, str(PROBE), "world", str(world_path)], check=True)
    world = json.loads(world_path.read_text())
    waypoints = {w["id"]: w for w in world["waypoints"]}
    if len(world["objects"]) != 360 or len(waypoints) != 360:
        failures.append(f"{len(world['objects'])} boxes at {len(waypoints)} waypoints, not 360")
    for box in world["objects"]:
        w = waypoints[box["waypoint"]]
        d = math.hypot(box["x"] - w["x"], box["y"] - w["y"])
        if not 0.59 <= d <= 0.91:
            failures.append(f"{box['waypoint']}: box {d:.2f} m out")

    def score(objects):
        memory = pathlib.Path(out) / "objects.json"
        memory.write_text(json.dumps({"objects": objects}))
        return subprocess.run([sys.executable, str(PROBE), "score", str(world_path), str(memory)],
                              check=True, capture_output=True, text=True).stdout

    every = [{"position": {"x": b["x"] + 0.1, "y": b["y"], "z": b["z"]}} for b in world["objects"]]
    if not score(every).startswith("missed 0 of 360"):
        failures.append("every box remembered does not score 0 missed")
    # The first box of each case is left out; a sighting 0.6 m off does not count.
    some = [o for i, o in enumerate(every) if i % 24 != 0]
    some.append({"position": {"x": world["objects"][0]["x"] + 0.6, "y": world["objects"][0]["y"]}})
    text = score(some)
    if not text.startswith("missed 15 of 360") or "missed  1 of 24 (bearings [5])" not in text:
        failures.append("one box per case left out does not score 15:\n" + text)

for f in failures:
    print("FAIL", f)
sys.exit(1 if failures else 0)
