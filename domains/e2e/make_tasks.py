#!/usr/bin/env python3
"""Writes the shipped end-to-end task set: eight scenes (six tabletop, two mobile) with
semantic ambiguity (several bottles), geometric ambiguity (different objects close
together) and region goals, each observed three times by `migu render` (three seeds: the
person stands and aims differently, the simulated VLM scores differently).

    cargo build --release && python3 domains/e2e/make_tasks.py [path/to/migu]

Every scene is this script's own; the mobile ones start from the shipped mobile scenes.
"""
import copy
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
MIGU = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "target", "release", "migu")
START = {
    "torso_lift_joint": 0.2, "shoulder_pan_joint": 1.32, "shoulder_lift_joint": 1.4,
    "upperarm_roll_joint": -0.2, "elbow_flex_joint": 1.72, "forearm_roll_joint": 0.0,
    "wrist_flex_joint": 1.66, "wrist_roll_joint": 0.0,
}
TOP = 0.74
SHAPES = {
    "bottle": {"type": "cylinder", "radius": 0.03, "length": 0.2},
    "cup": {"type": "cylinder", "radius": 0.04, "length": 0.1},
    "can": {"type": "cylinder", "radius": 0.033, "length": 0.12},
    "apple": {"type": "sphere", "radius": 0.035},
    "box": {"type": "box", "half_extents": [0.03, 0.03, 0.04]},
    "tray": {"type": "box", "half_extents": [0.07, 0.07, 0.01]},
    "plate": {"type": "box", "half_extents": [0.065, 0.065, 0.008]},
}


def half_height(shape):
    if shape["type"] in ("cylinder", "capsule"):
        return shape["length"] / 2
    if shape["type"] == "sphere":
        return shape["radius"]
    return shape["half_extents"][2]


def thing(name, category, colour, x, y, top=TOP, **extra):
    shape = SHAPES[category]
    attrs = {"category": category, "color": colour}
    attrs.update(extra)
    return {"name": name, "shape": shape, "pose": {"xyz": [x, y, top + half_height(shape)]},
            "attributes": attrs}


def table_scene(objects, goal, points=None):
    surface = lambda name, y0, y1: {"name": name, "on": "table", "min": [-0.38, y0], "max": [-0.17, y1]}
    return {
        "robot": {"name": "fetch", "base": {"xyz": [0.0, 0.0, 0.0]}, "configuration": START},
        "obstacles": [{"name": "table", "shape": {"type": "box", "half_extents": [0.4, 0.6, 0.37]},
                       "pose": {"xyz": [0.95, 0.0, 0.37]}}],
        "surfaces": [surface("left", 0.2, 0.45), surface("middle", -0.09, 0.09),
                     surface("right", -0.45, -0.2)],
        "objects": objects,
        "goal": goal,
        "points": points or {},
    }


def mobile(name):
    with open(os.path.join(ROOT, "domains", "mobile", "scenes", name)) as f:
        return json.load(f)


TASKS = []

# 1. Several bottles: pick up the one pointed at.
TASKS.append(("tabletop_bottles", "semantic/pick/tabletop", table_scene([
    thing("bottle_green", "bottle", "green", 0.64, 0.28),
    thing("bottle_blue", "bottle", "blue", 0.66, 0.0),
    thing("bottle_red", "bottle", "red", 0.63, -0.27),
    thing("cup", "cup", "white", 0.7, 0.14),
], ["(holding bottle_blue)"]), ["--target", "bottle_blue"]))

# 2. Different objects close together: the cup between a can and a box.
TASKS.append(("tabletop_cup_among", "geometric/pick/tabletop", table_scene([
    thing("can", "can", "red", 0.65, 0.09),
    thing("cup", "cup", "white", 0.65, 0.0),
    thing("box", "box", "yellow", 0.66, -0.09),
    thing("bottle", "bottle", "green", 0.62, -0.3),
], ["(holding cup)"]), ["--target", "cup"]))

# 3. The apple near here: a region of the table.
TASKS.append(("tabletop_apple_near_here", "region/tabletop", table_scene([
    thing("apple", "apple", "red", 0.64, -0.05),
    thing("bowl_box", "box", "blue", 0.66, -0.3),
], ["(on apple left)"]), ["--target", "left", "--moved", "apple"]))

# 4. Two apples close together, both pointed: "put this there".
TASKS.append(("tabletop_this_there", "geometric/region/tabletop", table_scene([
    thing("apple_red", "apple", "red", 0.65, 0.3),
    thing("apple_green", "apple", "green", 0.66, 0.21),
    thing("can", "can", "blue", 0.63, 0.0),
], ["(on apple_green right)"]), ["--target", "right", "--moved", "apple_green", "--point-moved"]))

# 5. Two bottles and a tray: the pointed bottle onto the tray.
TASKS.append(("tabletop_bottle_on_tray", "semantic/tray/tabletop", table_scene([
    thing("bottle_a", "bottle", "green", 0.64, 0.3),
    thing("bottle_b", "bottle", "red", 0.66, 0.18),
    thing("tray", "tray", "grey", 0.66, -0.25, stackable=True),
], ["(on bottle_b tray)"]), ["--target", "tray", "--moved", "bottle_b", "--point-moved"]))

# 6. The cup next to the plate, a can beside the cup.
TASKS.append(("tabletop_cup_next_to_plate", "geometric/next_to/tabletop", table_scene([
    thing("cup", "cup", "white", 0.65, 0.22),
    thing("can", "can", "white", 0.64, 0.31),
    thing("plate", "plate", "white", 0.66, -0.22, stackable=False),
], ["(near cup r_true)"], {"r_true": {"xyz": [0.66, -0.22, 0.748], "radius": 0.182}}),
    ["--target", "plate", "--moved", "cup", "--point-moved"]))

# 7. Mobile: three bottles on a shelf across the room; fetch the pointed one.
shelf = mobile("01_shelf_across_room.json")
board = next(o for o in shelf["obstacles"] if o["name"] == "shelf_board1")
bz = board["pose"]["xyz"][2] + board["shape"]["half_extents"][2]
shelf["objects"] = [
    thing("bottle_left", "bottle", "green", 2.55, 1.25, top=bz),
    thing("bottle_mid", "bottle", "blue", 2.55, 1.0, top=bz),
    thing("bottle_right", "bottle", "red", 2.55, 0.75, top=bz),
]
shelf["goal"] = ["(holding bottle_mid)"]
TASKS.append(("mobile_shelf_bottles", "semantic/pick/mobile", shelf, ["--target", "bottle_mid"]))

# 8. Mobile: the red cup (one of two on the counter) onto the left table's region.
room = mobile("03_cup_near_left_table.json")
counter = next(o for o in room["obstacles"] if o["name"] == "counter")
cz = counter["pose"]["xyz"][2] + counter["shape"]["half_extents"][2]
room["objects"] = [thing("cup_red", "cup", "red", 1.75, -0.3, top=cz),
                   thing("cup_white", "cup", "white", 1.75, -0.75, top=cz)]
room["goal"] = ["(on cup_red left_table_top)"]
room["points"] = {}
TASKS.append(("mobile_cup_to_left_table", "semantic/region/mobile", room, ["--target", "left_table_top", "--moved", "cup_red"]))


def main():
    os.makedirs(os.path.join(HERE, "scenes"), exist_ok=True)
    for name, kind, scene, args in TASKS:
        path = os.path.join(HERE, "scenes", name + ".json")
        with open(path, "w") as f:
            json.dump(scene, f, indent=1)
            f.write("\n")
        for repeat in (1, 2, 3):
            out = os.path.join(HERE, name, f"r{repeat}")
            subprocess.run([MIGU, "render", path, *args, "--seed", str(repeat), "--out", out], check=True)
            truth_path = os.path.join(out, "truth.json")
            with open(truth_path) as f:
                truth = json.load(f)
            truth["kind"] = kind  # for the bench's table by kind
            with open(truth_path, "w") as f:
                json.dump(truth, f)


if __name__ == "__main__":
    main()
