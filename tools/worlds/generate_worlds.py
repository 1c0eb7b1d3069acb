#!/usr/bin/env python3
"""Writes the project's farm worlds (DESIGN §4) from the layouts below.

The layouts are hand-designed: areas, waypoints along walkable paths, the objects a worker would
expect in each area, and trials whose targets sit where a farm worker would put them. Nothing here is
random, so the files are reproducible; run `python3 tools/worlds/generate_worlds.py` after editing.
"""
import json
import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def world(name, waypoints, edges, objects, trials, rooms=None):
    ids = [w[0] for w in waypoints]
    assert len(ids) == len(set(ids)), name
    pos = {w[0]: (w[1], w[2]) for w in waypoints}
    out = {"name": name, "waypoints": [], "edges": [], "objects": [], "rooms": [], "trials": []}
    for wid, x, y, room in waypoints:
        entry = {"id": wid, "x": x, "y": y}
        if room:
            entry["room"] = room
        out["waypoints"].append(entry)
    for edge in edges:
        a, b = edge[0], edge[1]
        assert a in pos and b in pos, edge
        entry = {"from": a, "to": b}
        if len(edge) > 2:  # a path that bends around something: longer than the straight line
            entry["length"] = round(edge[2], 2)
        out["edges"].append(entry)
    markers = {}
    for label, wid, dx, dy, z in objects:
        assert wid in pos, label
        if label not in markers:
            markers[label] = len(markers)
        x, y = pos[wid]
        out["objects"].append({"label": label, "waypoint": wid, "x": round(x + dx, 2),
                               "y": round(y + dy, 2), "z": z, "marker_id": markers[label]})
    seen = set(markers)
    for target, wid, dx, dy, z, start in trials:
        assert target not in seen, target
        assert wid in pos and (start == "random" or start in pos), target
        x, y = pos[wid]
        out["trials"].append({"target": target, "target_waypoint": wid,
                              "target_xyz": [round(x + dx, 2), round(y + dy, 2), z],
                              "start": start})
    for room_name, members in (rooms or {}).items():
        out["rooms"].append({"name": room_name, "waypoints": members})
    return out


def campus_farm():
    # About 30 m x 30 m (900 m²), modelled on the paper's Campus Farm: tool storage (north-west) with
    # shelves and tables, a water station (north-east) with hose, well pump and tap, a wash station
    # next to it, a harvest station (south) by the field with bins and a farm cart.
    T, W, X, H, F = "tool storage", "water station", "wash station", "harvest station", "field"
    waypoints = [
        ("ts1", 2.0, 27.0, T), ("ts2", 6.0, 27.5, T), ("ts3", 10.0, 27.0, T),
        ("ts4", 2.5, 22.5, T), ("ts5", 6.5, 22.0, T), ("ts6", 10.5, 22.5, T),
        ("p1", 14.0, 24.0, None), ("p2", 14.5, 19.0, None), ("p3", 14.0, 14.0, None),
        ("p4", 14.5, 9.0, None), ("p5", 9.0, 14.5, None), ("p6", 4.0, 15.0, None),
        ("ws1", 19.5, 27.5, W), ("ws2", 24.0, 27.0, W), ("ws3", 28.0, 26.5, W),
        ("ws4", 23.5, 23.0, W),
        ("wa1", 20.0, 18.5, X), ("wa2", 24.5, 19.0, X), ("wa3", 28.5, 18.5, X),
        ("wa4", 24.0, 15.0, X),
        ("hs1", 12.0, 5.0, H), ("hs2", 16.5, 4.5, H), ("hs3", 21.0, 5.0, H),
        ("hs4", 17.0, 1.5, H), ("hs5", 25.0, 8.5, H),
        ("f1", 4.0, 8.0, F), ("f2", 4.5, 2.5, F), ("f3", 8.5, 1.5, F),
        ("p7", 28.5, 12.0, None), ("p8", 20.0, 11.0, None),
    ]
    edges = [
        ("ts1", "ts2"), ("ts2", "ts3"), ("ts1", "ts4"), ("ts2", "ts5"), ("ts3", "ts6"),
        ("ts4", "ts5"), ("ts5", "ts6"), ("ts3", "p1"), ("ts6", "p1"), ("ts6", "p2"),
        ("p1", "p2"), ("p2", "p3"), ("p3", "p4"), ("p3", "p5"), ("p5", "p6"), ("ts4", "p6"),
        ("p1", "ws1"), ("ws1", "ws2"), ("ws2", "ws3"), ("ws2", "ws4"), ("ws3", "ws4"),
        ("ws4", "wa2"), ("p2", "wa1"), ("wa1", "wa2"), ("wa2", "wa3"), ("wa2", "wa4"),
        ("wa3", "p7"), ("wa4", "p8"), ("p3", "p8"), ("p8", "p4"), ("p7", "hs5"),
        ("p4", "hs1"), ("p4", "hs2"), ("hs1", "hs2"), ("hs2", "hs3"), ("hs2", "hs4"),
        ("hs3", "hs5"), ("hs3", "hs4"), ("p6", "f1"), ("f1", "f2"), ("f2", "f3"), ("f3", "hs1"),
        # The well-pump housing sits between the tap and the wash tubs: the path bends around it.
        ("ws3", "wa3", 9.6),
        ("p5", "f1", 8.4),
    ]
    objects = [
        # Tool storage: shelves and tables with hand and power tools.
        ("tool shelf", "ts1", -0.8, 0.9, 0.0), ("toolbox", "ts1", 0.6, 0.8, 1.2),
        ("watering can", "ts1", -0.5, -0.7, 0.0),
        ("tool table", "ts2", 0.0, 1.0, 0.0), ("hammer", "ts2", 0.4, 0.9, 0.8),
        ("bolt cutters", "ts2", -0.6, 0.8, 0.8), ("water hose nozzle", "ts3", 0.5, 0.9, 0.8),
        ("workbench", "ts3", -0.4, 1.1, 0.0), ("extension cord", "ts3", 0.9, -0.4, 0.0),
        ("chisel", "ts4", -0.7, 0.5, 0.8), ("shovel", "ts4", -1.0, -0.6, 0.0),
        ("pitchfork", "ts4", -0.9, -1.1, 0.0), ("ladder", "ts5", 0.0, -1.2, 0.0),
        ("paint can", "ts5", 0.8, -0.8, 0.0), ("broom", "ts6", 0.9, -0.9, 0.0),
        ("tool shelf", "ts6", 0.7, 1.0, 0.0), ("fertilizer bag", "ts6", -0.8, -1.0, 0.0),
        # Water station: well pump, tap, pipes, hose.
        ("water tap", "ws1", 0.3, 1.0, 0.6), ("water pipe", "ws1", -0.8, 0.9, 0.2),
        ("screwdriver", "ws1", 0.9, 0.6, 0.6), ("hand rake", "ws2", 0.5, 1.0, 0.0),
        ("garden hose", "ws2", -0.7, 0.8, 0.0), ("well pump", "ws3", 0.6, 0.8, 0.0),
        ("water pipe", "ws3", 1.0, -0.5, 0.2), ("water tank", "ws4", 0.9, -0.6, 0.0),
        # Wash station: tubs and tables for washing the harvest.
        ("wash tub", "wa1", 0.4, 0.9, 0.7), ("wash table", "wa1", -0.8, 0.6, 0.0),
        ("wash tub", "wa2", 0.5, -0.9, 0.7), ("spray nozzle", "wa2", -0.6, -0.8, 0.9),
        ("drying rack", "wa3", 0.8, 0.7, 0.0), ("wash table", "wa3", 0.7, -0.9, 0.0),
        ("colander", "wa4", 0.6, 0.5, 0.9),
        # Harvest station by the field: bins, farm cart, and the tools left by the field.
        ("harvest bin", "hs1", -0.8, 0.7, 0.0), ("harvest bin", "hs2", 0.5, 0.9, 0.0),
        ("farm cart", "hs3", 0.9, 0.7, 0.0), ("drill", "hs3", 1.1, -0.4, 0.5),
        ("pliers", "hs3", 0.4, -0.9, 0.5), ("scale", "hs4", 0.8, -0.7, 0.8),
        ("wheelbarrow", "hs5", 0.9, 0.6, 0.0),
        # The field edge.
        ("trellis", "f1", -0.9, 0.8, 0.0), ("seed tray", "f2", -0.7, -0.7, 0.6),
        ("compost bin", "f3", 0.5, -1.0, 0.0), ("fence post", "p7", 1.0, 0.3, 0.0),
    ]
    trials = [
        ("nails", "ts2", 0.2, 1.1, 0.8, "hs4"),
        ("wrench", "ts3", 0.7, 1.0, 0.8, "wa3"),
        ("tape measure", "ts3", -0.2, 0.9, 0.8, "f2"),
        ("pipe wrench", "ws3", 0.8, -0.8, 0.2, "ts4"),
        ("hose reel", "ws2", -0.9, 0.5, 0.0, "hs1"),
        ("sprinkler", "ws2", -0.5, 1.2, 0.0, "p5"),
        ("scrub brush", "wa2", 0.7, -1.0, 0.7, "ts1"),
        ("harvest knife", "hs2", 0.3, 1.1, 0.0, "ws3"),
        ("trowel", "ws2", 0.8, 0.9, 0.0, "f3"),
        ("pruning shears", "hs3", 0.6, -1.1, 0.5, "ts5"),
        ("work gloves", "ts6", 0.5, 1.2, 0.6, "wa4"),
        ("hoe", "ts4", -1.1, -0.3, 0.0, "hs5"),
        ("bucket", "wa1", 0.8, 0.7, 0.0, "random"),
        ("vegetable crate", "hs1", -0.6, 1.0, 0.0, "ws4"),
        ("hand saw", "ts4", -0.5, 0.8, 0.8, "random"),
    ]
    return world("campus-farm", waypoints, edges, objects, trials)


def valley_market_garden():
    # A second, larger farm of a different shape: a long strip along a lane, with a barn, a
    # greenhouse, a packing shed, an orchard, a pump house, a chicken coop and a compost yard.
    # Rooms come from the `rooms` list here rather than from the waypoints, to exercise both forms.
    waypoints = []
    lane = [("l%d" % i, 6.0 * i, 0.0) for i in range(10)]  # the lane, west to east, 54 m
    waypoints += [(w, x, y, None) for w, x, y in lane]
    barn = [("b1", 2.0, 8.0), ("b2", 7.0, 8.5), ("b3", 2.5, 13.0), ("b4", 7.5, 13.5), ("b5", 5.0, 17.0)]
    greenhouse = [("g%d" % (i + 1), 14.0 + 4.0 * (i % 3), 7.0 + 4.5 * (i // 3)) for i in range(6)]
    packing = [("k1", 32.0, 7.0), ("k2", 37.0, 7.5), ("k3", 32.5, 12.0), ("k4", 37.5, 12.0)]
    orchard = [("o%d" % (i + 1), 42.0 + 5.0 * (i % 3), -8.0 - 5.0 * (i // 3)) for i in range(9)]
    pump = [("u1", 50.0, 7.0), ("u2", 54.0, 8.0)]
    coop = [("c1", 10.0, -8.0), ("c2", 15.0, -9.0), ("c3", 12.0, -13.0)]
    compost = [("m1", 24.0, -8.0), ("m2", 29.0, -8.5), ("m3", 26.0, -13.0)]
    beds = [("r%d" % (i + 1), 2.0 + 4.0 * i, -20.0) for i in range(5)]
    for group in (barn, greenhouse, packing, orchard, pump, coop, compost, beds):
        waypoints += [(w, x, y, None) for w, x, y in group]
    edges = [("l%d" % i, "l%d" % (i + 1)) for i in range(9)]
    edges += [("l0", "b1"), ("l1", "b2"), ("b1", "b2"), ("b1", "b3"), ("b2", "b4"), ("b3", "b4"),
              ("b3", "b5"), ("b4", "b5")]
    edges += [("l2", "g1"), ("g1", "g2"), ("g2", "g3"), ("g1", "g4"), ("g2", "g5"), ("g3", "g6"),
              ("g4", "g5"), ("g5", "g6"), ("l3", "g3")]
    edges += [("l5", "k1"), ("l6", "k2"), ("k1", "k2"), ("k1", "k3"), ("k2", "k4"), ("k3", "k4")]
    edges += [("l7", "o1"), ("o1", "o2"), ("o2", "o3"), ("o1", "o4"), ("o2", "o5"), ("o3", "o6"),
              ("o4", "o5"), ("o5", "o6"), ("o4", "o7"), ("o5", "o8"), ("o6", "o9"), ("o7", "o8"),
              ("o8", "o9"), ("l9", "o3")]
    edges += [("l8", "u1"), ("u1", "u2"), ("l9", "u2")]
    edges += [("l1", "c1"), ("c1", "c2"), ("c1", "c3"), ("c2", "c3"), ("l2", "c2")]
    edges += [("l4", "m1"), ("m1", "m2"), ("m1", "m3"), ("m2", "m3"), ("l5", "m2")]
    edges += [("r%d" % i, "r%d" % (i + 1)) for i in range(1, 5)]
    # A fence runs between the beds and the coop: the gate path is longer than it looks.
    edges += [("r3", "c3", 11.5), ("r5", "m3", 16.0)]
    rooms = {
        "barn": [w for w, _, _ in barn], "greenhouse": [w for w, _, _ in greenhouse],
        "packing shed": [w for w, _, _ in packing], "orchard": [w for w, _, _ in orchard],
        "pump house": [w for w, _, _ in pump], "chicken coop": [w for w, _, _ in coop],
        "compost yard": [w for w, _, _ in compost], "vegetable beds": [w for w, _, _ in beds],
    }
    objects = [
        ("tractor", "b1", -1.0, 0.5, 0.0), ("hay bale", "b1", 0.8, 0.9, 0.0),
        ("workbench", "b2", 0.9, 0.6, 0.0), ("hammer", "b2", 0.5, 0.8, 0.9),
        ("toolbox", "b2", -0.7, 0.9, 0.9), ("drill", "b4", 0.6, 0.7, 0.9),
        ("tool shelf", "b4", 0.9, -0.6, 0.0), ("chainsaw", "b3", -0.8, 0.6, 0.0),
        ("fuel can", "b3", -0.9, -0.5, 0.0), ("ladder", "b5", 0.0, 1.0, 0.0),
        ("pitchfork", "b5", -0.9, 0.3, 0.0),
        ("seed tray", "g1", 0.6, 0.6, 0.8), ("potting bench", "g1", -0.8, 0.7, 0.0),
        ("watering can", "g2", 0.5, -0.7, 0.0), ("plant pot", "g3", 0.7, 0.5, 0.8),
        ("potting soil bag", "g4", -0.6, 0.8, 0.0), ("thermometer", "g5", 0.3, 0.9, 1.2),
        ("spray bottle", "g6", 0.6, 0.6, 0.9), ("seedling rack", "g6", -0.8, 0.7, 0.0),
        ("harvest crate", "k1", 0.7, 0.8, 0.0), ("packing table", "k1", -0.8, 0.8, 0.0),
        ("scale", "k2", 0.6, 0.7, 0.9), ("tape dispenser", "k2", -0.6, 0.7, 0.9),
        ("cardboard box", "k3", 0.8, 0.6, 0.0), ("wash tub", "k4", 0.7, 0.8, 0.7),
        ("spray nozzle", "k4", -0.6, 0.9, 0.9),
        ("apple tree", "o1", 1.0, 1.0, 0.0), ("apple tree", "o5", 1.0, 1.0, 0.0),
        ("pruning ladder", "o2", -0.8, 0.6, 0.0), ("fruit picker", "o4", 0.6, -0.8, 0.0),
        ("apple bin", "o6", 0.9, 0.5, 0.0), ("pear tree", "o8", 1.0, -1.0, 0.0),
        ("irrigation valve", "o9", 0.6, 0.6, 0.2),
        ("well pump", "u1", 0.7, 0.7, 0.0), ("water pipe", "u1", -0.8, 0.6, 0.2),
        ("pressure gauge", "u2", 0.5, 0.8, 1.0), ("water tank", "u2", 1.0, -0.6, 0.0),
        ("feed bag", "c1", 0.7, 0.8, 0.0), ("water trough", "c2", 0.8, -0.6, 0.0),
        ("egg basket", "c3", 0.5, 0.7, 0.6), ("chicken feeder", "c3", -0.7, 0.8, 0.3),
        ("compost bin", "m1", 0.9, 0.7, 0.0), ("wheelbarrow", "m2", -0.8, 0.8, 0.0),
        ("compost fork", "m3", 0.6, -0.8, 0.0), ("shovel", "m3", -0.7, -0.7, 0.0),
        ("hand rake", "r1", 0.5, 0.8, 0.0), ("garden hose", "r2", -0.6, 0.7, 0.0),
        ("trellis", "r3", 0.0, 1.0, 0.0), ("hoe", "r4", 0.7, 0.6, 0.0),
        ("water tap", "r5", 0.6, 0.8, 0.6), ("mailbox", "l0", -0.5, -1.0, 1.1),
        ("fence post", "l5", 0.0, -1.2, 0.0), ("bench", "l8", 0.5, -1.0, 0.0),
    ]
    trials = [
        ("screwdriver", "b2", 0.7, 0.9, 0.9, "l9"),
        ("nails", "b2", 0.3, 1.0, 0.9, "o7"),
        ("chain oil", "b3", -0.7, 0.8, 0.0, "k4"),
        ("trowel", "g1", 0.4, 0.9, 0.8, "u2"),
        ("plant labels", "g3", 0.9, 0.3, 0.8, "c3"),
        ("packing tape", "k2", -0.4, 0.9, 0.9, "b5"),
        ("produce bags", "k1", 0.5, 1.0, 0.9, "r1"),
        ("apple picking bag", "o4", 0.8, -0.6, 0.0, "g4"),
        ("pruning saw", "o2", -0.6, 0.8, 0.0, "random"),
        ("pipe wrench", "u1", -0.6, 0.9, 0.2, "b1"),
        ("hose connector", "r2", -0.4, 0.9, 0.0, "k3"),
        ("egg carton", "c3", 0.7, 0.5, 0.6, "o9"),
        ("garden gloves", "r4", 0.5, 0.8, 0.0, "l4"),
        ("compost thermometer", "m1", 0.7, 0.9, 0.5, "random"),
        ("grain scoop", "c1", 0.5, 1.0, 0.0, "m2"),
    ]
    return world("valley-market-garden", waypoints, edges, objects, trials, rooms)


def tiny():
    # Five waypoints for unit tests: a square with a tail, one edge length overridden.
    waypoints = [("a", 0.0, 0.0, "shed"), ("b", 4.0, 0.0, "shed"), ("c", 4.0, 3.0, None),
                 ("d", 0.0, 3.0, None), ("e", 8.0, 3.0, "yard")]
    edges = [("a", "b"), ("b", "c"), ("c", "d"), ("d", "a", 5.0), ("c", "e")]
    objects = [("hammer", "b", 0.5, 0.5, 0.8), ("water tap", "c", 0.5, 0.5, 0.5),
               ("shovel", "e", 0.5, -0.5, 0.0), ("hammer", "e", -0.5, 0.5, 0.8)]
    trials = [("nails", "b", 0.6, 0.7, 0.8, "d"), ("bucket", "c", 0.4, 0.8, 0.0, "random")]
    return world("tiny", waypoints, edges, objects, trials, {"yard": ["d"]})


def main():
    for filename, make in (("campus_farm.json", campus_farm),
                           ("valley_market_garden.json", valley_market_garden),
                           ("tiny.json", tiny)):
        with open(os.path.join(HERE, filename), "w") as out:
            json.dump(make(), out, indent=2)
            out.write("\n")
        print("wrote", filename)


if __name__ == "__main__":
    main()
