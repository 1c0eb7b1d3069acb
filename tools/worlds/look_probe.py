#!/usr/bin/env python3
"""A world that asks which bearings, heights and distances the exploration's views hold.

  look_probe.py world OUT.json       one waypoint per case, 30 m apart on a line (too far to see
                                     the next one's box), each with one box (a hammer) at its
                                     case's height and distance and at one of 24 bearings
  look_probe.py score OUT.json OBJECTS.json
                                     which of those boxes `losae objects --json` remembers
                                     (within 0.5 m), per height and distance

The robot walks the line along +x, so a bearing is from the direction it arrived in. Explore
the whole world (`tools/stack.sh up --world OUT.json`, `losae sim speed 0`, `losae explore`),
then score what the memory holds; the orchestrator's `--raised_rings`, `--headings` and
`--sweep_steps` say which views are probed.
"""
import json
import math
import sys

HEIGHTS_M = (0.0, 0.4, 0.8, 1.2, 1.5)
DISTANCES_M = (0.6, 0.75, 0.9)
BEARINGS_DEG = [5 + 15 * k for k in range(24)]
SPACING_M = 30.0


def cases():
    return [(h, d) for h in HEIGHTS_M for d in DISTANCES_M]


def world():
    waypoints, edges, objects = [], [], []
    i = 0
    for height, distance in cases():
        for bearing in BEARINGS_DEG:
            x = SPACING_M * i
            name = f"p{i:03d}"
            waypoints.append({"id": name, "x": x, "y": 0.0})
            if i:
                edges.append({"from": f"p{i - 1:03d}", "to": name})
            a = math.radians(bearing)
            objects.append({"label": "hammer", "waypoint": name,
                            "x": round(x + distance * math.cos(a), 3),
                            "y": round(distance * math.sin(a), 3), "z": height, "marker_id": 11})
            i += 1
    return {"name": "look_probe", "waypoints": waypoints, "edges": edges, "objects": objects,
            "rooms": [],
            "trials": [{"target": "nails", "target_waypoint": "p000",
                        "target_xyz": [0.5, 0.5, 0.0], "start": "p000"}]}


def score(world_doc, remembered):
    placed = world_doc["objects"]
    total = 0
    lines = []
    for c, (height, distance) in enumerate(cases()):
        missed = []
        for k, bearing in enumerate(BEARINGS_DEG):
            box = placed[c * len(BEARINGS_DEG) + k]
            if not any(math.hypot(m["position"]["x"] - box["x"], m["position"]["y"] - box["y"]) < 0.5
                       for m in remembered):
                missed.append(bearing)
        total += len(missed)
        lines.append(f"  {height:.1f} m up, {distance:.2f} m out: missed {len(missed):2d} of "
                     f"{len(BEARINGS_DEG)}" + (f" (bearings {missed})" if missed else ""))
    print(f"missed {total} of {len(placed)}")
    print("\n".join(lines))


def main(argv):
    if len(argv) == 3 and argv[1] == "world":
        with open(argv[2], "w") as out:
            json.dump(world(), out)
        return 0
    if len(argv) == 4 and argv[1] == "score":
        world_doc = json.load(open(argv[2]))
        remembered = json.load(open(argv[3])).get("objects", [])
        score(world_doc, remembered)
        return 0
    sys.stderr.write(__doc__)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv))
