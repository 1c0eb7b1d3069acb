#!/usr/bin/env python3
"""Writes seeded farms of shapes unlike the hand-designed ones, for measuring search quality on
farms the code was never tuned on (issue "Search that follows its probabilities").

Shapes: a long strip along a track with yards on spurs, a ring road round a barn with spokes, an
orchard lattice whose rows meet only at the headlands, and far-apart yards joined by long tracks.
Each area is a place with a purpose (a workshop, an irrigation point, a livestock pen, ...) holding
the objects a worker would leave there; each trial's target sits next to the object it belongs with
(nails by the hammer, a nozzle by the hose) — pairs written from farm practice, not from any
scorer's output. Nothing here is tuned: the figures reported on these farms are held-out figures.

    python3 tools/worlds/generate_farms.py [--seed N] [--out DIR] [--clutter beside|varied|wide]
"""
import argparse
import itertools
import json
import math
import os
import random
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from generate_worlds import world  # noqa: E402  (the same writer and checks as the shipped farms)

PLACES = {
    "workshop": ["hammer", "screwdriver", "wrench", "saw", "toolbox", "workbench", "drill"],
    "irrigation": ["hose", "water tap", "sprinkler", "watering can", "bucket", "pump"],
    "harvest": ["crate", "basket", "pruning shears", "wheelbarrow", "scale"],
    "livestock": ["feed bag", "hay bale", "water trough", "pitchfork", "bridle"],
    "garden": ["shovel", "rake", "hoe", "trowel", "seed tray", "plant pot"],
    "garage": ["tractor", "fuel can", "tire", "jack", "oil can"],
    "office": ["desk", "computer", "clipboard", "telephone"],
}
# target → the object it is left next to.
BELONGS_WITH = {
    "nails": "hammer", "screws": "screwdriver", "bolts": "wrench", "drill bit": "drill",
    "sandpaper": "saw", "tape measure": "toolbox", "nozzle": "hose", "sponge": "bucket",
    "gloves": "pruning shears", "apples": "basket", "seeds": "seed tray", "fertilizer": "plant pot",
    "compost": "wheelbarrow", "twine": "hay bale", "feed scoop": "feed bag", "saddle": "bridle",
    "spark plug": "tractor", "funnel": "fuel can", "tire gauge": "tire", "grease": "oil can",
    "pencil": "clipboard", "stapler": "desk", "keyboard": "computer", "glasses": "desk",
}


def strip(rng):
    """A 130 m track with yards on short spurs either side."""
    waypoints, edges, areas = [], [], []
    previous = None
    for i in range(22):
        wid = f"t{i:02d}"
        waypoints.append((wid, 6.0 * i, rng.uniform(-0.8, 0.8), None))
        if previous:
            edges.append((previous, wid))
        previous = wid
        if i % 3 == 1:
            side = 1 if (i // 3) % 2 else -1
            spur = f"s{i:02d}"
            waypoints.append((spur, 6.0 * i + rng.uniform(-1, 1), side * rng.uniform(7, 10), None))
            edges.append((wid, spur))
            areas.append([spur])
    return waypoints, edges, areas


def ring(rng):
    """A ring road of 18 waypoints (radius 24 m) round a barn hub reached by four spokes."""
    waypoints, edges, areas = [("hub", 0.0, 0.0, None)], [], [["hub"]]
    n = 18
    for i in range(n):
        a = 2 * math.pi * i / n
        waypoints.append((f"r{i:02d}", 24 * math.cos(a), 24 * math.sin(a), None))
        edges.append((f"r{i:02d}", f"r{(i + 1) % n:02d}"))
    for k, i in enumerate(range(0, n, n // 4)):
        mid = f"k{k}"
        a = 2 * math.pi * i / n
        waypoints.append((mid, 12 * math.cos(a), 12 * math.sin(a), None))
        edges += [("hub", mid), (mid, f"r{i:02d}")]
    for i in range(1, n, 3):
        areas.append([f"r{i:02d}", f"r{(i + 1) % n:02d}"])
    return waypoints, edges, areas


def orchard(rng):
    """Six rows of five trees, 7 m apart; rows are joined only at the two headlands."""
    waypoints, edges, areas = [], [], []
    rows, cols = 6, 5
    for r in range(rows):
        for c in range(cols):
            waypoints.append((f"o{r}{c}", 7.0 * c, 6.0 * r, None))
            if c > 0:
                edges.append((f"o{r}{c - 1}", f"o{r}{c}"))
        if r > 0:
            edges += [(f"o{r - 1}0", f"o{r}0"), (f"o{r - 1}{cols - 1}", f"o{r}{cols - 1}")]
    for r in range(rows):
        c = rng.randrange(cols)
        areas.append([f"o{r}{c}"])
        if r % 2 == 0:
            areas.append([f"o{r}{(c + 2) % cols}"])
    return waypoints, edges, areas


def yards(rng):
    """Four yards of five waypoints, 40-50 m apart, joined by tracks of three waypoints."""
    waypoints, edges, areas = [], [], []
    centres = [(0, 0), (45, 5), (40, 48), (-5, 42)]
    for y, (cx, cy) in enumerate(centres):
        ids = [f"y{y}{k}" for k in range(5)]
        offsets = [(0, 0), (4, 0), (0, 4), (-4, 0), (0, -4)]
        for wid, (dx, dy) in zip(ids, offsets):
            waypoints.append((wid, cx + dx, cy + dy, None))
        edges += [(ids[0], other) for other in ids[1:]]
        areas += [[ids[1], ids[2]], [ids[3], ids[4]]]
    for y in range(4):
        a, b = centres[y], centres[(y + 1) % 4]
        start, end = f"y{y}1" if y % 2 == 0 else f"y{y}2", f"y{(y + 1) % 4}3"
        previous = start
        for k in range(1, 4):
            wid = f"p{y}{k}"
            waypoints.append((wid, a[0] + (b[0] - a[0]) * k / 4, a[1] + (b[1] - a[1]) * k / 4, None))
            edges.append((previous, wid))
            previous = wid
        edges.append((previous, end))
    return waypoints, edges, areas


SHAPES = {"strip": strip, "ring": ring, "orchard": orchard, "yards": yards}


# --clutter varied: how a target lies by its object, each trial one of these (the first is the
# default's). Written from what a worker leaves where, not from what the looks were chosen on.
PLACINGS = ("beside", "behind", "under", "other_height", "flat_far")


# --clutter wide: the objects stand at more heights (up to a high shelf) and reaches (0.6-3 m from
# the waypoint), and a target may also lie in front of its object (between it and the path), on
# the shelf above it, a step away at its height, or beside it on the ground right by the path.
# Written after the varied farms ran ahead of farms made elsewhere: what a worker does that the
# varied ones leave out.
WIDE_PLACINGS = PLACINGS + ("in_front", "above", "step_away", "by_the_path")
WIDE_HEIGHTS = (0.0, 0.0, 0.4, 0.8, 1.2, 1.5)


def place_target(rng, placing, dx, dy, z):
    """The target's offset from its waypoint and height, by its object at (dx, dy, z)."""
    out = math.atan2(dy, dx)  # from the waypoint through the object
    if placing == "in_front":  # between the object and the path, on the ground
        a, near = out + math.pi + rng.uniform(-0.6, 0.6), rng.uniform(0.3, 0.6)
        return dx + near * math.cos(a), dy + near * math.sin(a), 0.0
    if placing == "above":  # on the shelf above it
        a, near = rng.uniform(0, 2 * math.pi), rng.uniform(0.0, 0.3)
        shelf = round(min(1.9, z + rng.uniform(0.4, 0.7)), 2)
        return dx + near * math.cos(a), dy + near * math.sin(a), shelf
    if placing == "step_away":  # a step from it, at its height
        a, near = rng.uniform(0, 2 * math.pi), rng.uniform(0.6, 1.0)
        return dx + near * math.cos(a), dy + near * math.sin(a), z
    if placing == "by_the_path":  # on the ground beside it, on the path's side
        a, near = out + math.pi + rng.uniform(-1.2, 1.2), rng.uniform(0.3, 0.9)
        return dx + near * math.cos(a), dy + near * math.sin(a), 0.0
    if placing == "behind":  # on the far side of the object, on the ground
        a, near = out + rng.uniform(-0.35, 0.35), rng.uniform(0.3, 0.45)
        return dx + near * math.cos(a), dy + near * math.sin(a), 0.0
    if placing == "under" and z >= 0.4:  # under a raised object (a table, a shelf)
        a, near = rng.uniform(0, 2 * math.pi), rng.uniform(0.0, 0.15)
        return dx + near * math.cos(a), dy + near * math.sin(a), 0.0
    if placing == "other_height":  # beside it, a level up or down
        a, near = rng.uniform(0, 2 * math.pi), rng.uniform(0.3, 0.6)
        return dx + near * math.cos(a), dy + near * math.sin(a), 0.0 if z > 0 else 0.8
    if placing == "flat_far":  # dropped on the ground a little way off
        a, near = rng.uniform(0, 2 * math.pi), rng.uniform(0.7, 1.2)
        return dx + near * math.cos(a), dy + near * math.sin(a), 0.0
    a, near = rng.uniform(0, 2 * math.pi), rng.uniform(0.3, 0.6)
    return dx + near * math.cos(a), dy + near * math.sin(a), z


def farm(name, shape, seed, clutter="beside", lookalikes=0):
    rng = random.Random(f"{name}/{seed}")
    waypoints, edges, areas = SHAPES[shape](rng)
    place_names = list(PLACES)
    objects, anchors = [], []
    for k, area in enumerate(areas):
        place = place_names[(k + rng.randrange(len(place_names))) % len(place_names)]
        for wid in area:
            for label in rng.sample(PLACES[place], rng.randint(1, 3)):
                # Beside the path, not under the robot: 0.8-2.0 m from where it stands (wide:
                # 0.6-3.0 m).
                angle = rng.uniform(0, 2 * math.pi)
                reach = rng.uniform(0.6, 3.0) if clutter == "wide" else rng.uniform(0.8, 2.0)
                dx, dy = reach * math.cos(angle), reach * math.sin(angle)
                z = round(rng.choice(WIDE_HEIGHTS if clutter == "wide" else [0.0, 0.0, 0.4, 0.8]), 2)
                objects.append((label, wid, round(dx, 2), round(dy, 2), z))
                anchors.append((label, wid, dx, dy, z))
    seen = {o[0] for o in objects}
    candidates = [(t, a) for t, a in BELONGS_WITH.items() if a in seen and t not in seen]
    rng.shuffle(candidates)
    ids = [w[0] for w in waypoints]
    trials = []
    for target, anchor in candidates[:8]:
        label, wid, dx, dy, z = rng.choice([a for a in anchors if a[0] == anchor])
        placing = "beside"
        if clutter == "varied":
            placing = rng.choice(PLACINGS)
        elif clutter == "wide":
            placing = rng.choice(WIDE_PLACINGS)
        # Next to its object, and (as that one) not under the robot: 0.6 m off; by the path 0.4.
        clear = 0.4 if placing == "by_the_path" else 0.6
        for attempt in itertools.count():
            if attempt == 100:
                # No room for this placing (in front of an object 0.6 m from the waypoint is under
                # the robot): beside it then, which there always is.
                placing, clear = "beside", 0.6
            tx, ty, tz = place_target(rng, placing, dx, dy, z)
            if math.hypot(tx, ty) >= clear:
                break
        trials.append((target, wid, round(tx, 2), round(ty, 2), tz, rng.choice(ids)))
    result = world(name, waypoints, edges, objects, trials)
    if lookalikes:
        # Each of that many trial targets looks like an object remembered at another waypoint than
        # the target's: a detector that takes one for the other sends the robot to the wrong place.
        pairs = []
        for target, wid, *_ in rng.sample(trials, min(lookalikes, len(trials))):
            others = sorted({o[0] for o in objects if o[1] != wid and o[0] != target})
            if others:
                pairs.append([target, rng.choice(others)])
        result["lookalikes"] = pairs
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                      "generated"))
    parser.add_argument("--clutter", choices=["beside", "varied", "wide"], default="beside",
                        help="varied: targets behind, under, a level above or below their object, "
                             "or on the ground a little way off (PLACINGS); wide: objects at more "
                             "heights and reaches, and targets also in front of, above, a step "
                             "from their object or by the path (WIDE_PLACINGS)")
    parser.add_argument("--lookalikes", type=int, default=0,
                        help="this many look-alike pairs per farm (a trial target and an object "
                             "remembered elsewhere; the simulator's --lookalike_rate)")
    args = parser.parse_args()
    os.makedirs(args.out, exist_ok=True)
    infix = {"varied": "-clutter", "wide": "-wide"}.get(args.clutter, "")
    for shape in SHAPES:
        name = f"{shape}{infix}-farm-{args.seed}"
        path = os.path.join(args.out, f"{shape}{infix.replace('-', '_')}_farm_{args.seed}.json")
        with open(path, "w") as f:
            json.dump(farm(name, shape, args.seed, args.clutter, args.lookalikes), f, indent=1)
            f.write("\n")
        print(path)


if __name__ == "__main__":
    main()
