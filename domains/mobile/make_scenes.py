#!/usr/bin/env python3
"""Writes the mobile domain's scenes (domains/mobile/scenes/*.json): rooms of at least
5 x 5 m with walls and furniture, Fetch starting in its carry configuration.
Run from the repository root: python3 domains/mobile/make_scenes.py"""
import json
import math
import os

# The arm's carry configuration: gripper above the base, every link inside the footprint,
# clear of any object up to 20 cm held in any grasp (found by sampling the arm group).
CARRY = {"torso_lift_joint": 0.05, "shoulder_pan_joint": 0.78, "shoulder_lift_joint": 1.49,
         "upperarm_roll_joint": 2.76, "elbow_flex_joint": -2.12, "forearm_roll_joint": 3.03,
         "wrist_flex_joint": 1.06, "wrist_roll_joint": -2.59}
GAP = 0.001  # objects stand 1 mm above their support


def box(name, x, y, z, hx, hy, hz, yaw=0.0):
    o = {"name": name, "shape": {"type": "box", "half_extents": [hx, hy, hz]},
         "pose": {"xyz": [x, y, z]}}
    if yaw:
        o["pose"]["rpy"] = [0.0, 0.0, yaw]
    return o


def walls(w, d, h=1.0, t=0.05):
    return [box("wall_south", 0, -d / 2, h / 2, w / 2, t, h / 2),
            box("wall_north", 0, d / 2, h / 2, w / 2, t, h / 2),
            box("wall_west", -w / 2, 0, h / 2, t, d / 2, h / 2),
            box("wall_east", w / 2, 0, h / 2, t, d / 2, h / 2)]


def table(name, x, y, hx=0.4, hy=0.6, top=0.74, yaw=0.0, margin=0.05):
    """A solid table (a box up to its top) and the surface on it."""
    ob = box(name, x, y, top / 2, hx, hy, top / 2, yaw)
    return [ob], [surface(name, hx, hy, margin)]


def surface(on, hx, hy, margin=0.05, name=None):
    return {"name": name or on + "_top", "on": on,
            "min": [-hx + margin, -hy + margin], "max": [hx - margin, hy - margin]}


def open_table(name, x, y, hx=0.45, hy=0.7, top=0.75, slab=0.02):
    """A table top on four legs: there is room under it."""
    obs = [box(name, x, y, top - slab, hx, hy, slab)]
    for i, (sx, sy) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)]):
        obs.append(box(f"{name}_leg{i}", x + sx * (hx - 0.03), y + sy * (hy - 0.03),
                       (top - 2 * slab) / 2, 0.025, 0.025, (top - 2 * slab) / 2))
    return obs, [surface(name, hx, hy)]


def shelf(name, x, y, yaw, boards=(0.35, 0.75, 1.15), hx=0.2, hy=0.45, height=1.5):
    """A bookcase open towards -x of its frame (rotated by yaw): side panels, a back, boards."""
    c, s = math.cos(yaw), math.sin(yaw)
    at = lambda lx, ly: (x + c * lx - s * ly, y + s * lx + c * ly)
    obs, surfs = [], []
    for side, ly in (("l", hy), ("r", -hy)):
        px, py = at(0, ly)
        obs.append(box(f"{name}_side_{side}", px, py, height / 2, hx, 0.015, height / 2, yaw))
    px, py = at(hx - 0.01, 0)
    obs.append(box(f"{name}_back", px, py, height / 2, 0.01, hy, height / 2, yaw))
    for k, z in enumerate(boards):
        bx, by = at(0, 0)
        bname = f"{name}_board{k}"
        obs.append(box(bname, bx, by, z - 0.01, hx, hy - 0.015, 0.01, yaw))
        surfs.append(surface(bname, hx, hy - 0.015, 0.04))
    return obs, surfs


def cyl(name, x, y, support_top, r, l, **attr):
    return {"name": name, "shape": {"type": "cylinder", "radius": r, "length": l},
            "pose": {"xyz": [x, y, support_top + l / 2 + GAP]}, "attributes": attr}


def cube(name, x, y, support_top, hx, hy, hz, **attr):
    return {"name": name, "shape": {"type": "box", "half_extents": [hx, hy, hz]},
            "pose": {"xyz": [x, y, support_top + hz + GAP]}, "attributes": attr}


def scene(robot, furniture, objects, goal, w=6.0, d=6.0, feasible=True, points=None,
          extra_walls=()):
    obs = walls(w, d) + list(extra_walls)
    surfs = []
    for o, s in furniture:
        obs += o
        surfs += s
    x, y, yaw = robot
    out = {"domain": "mobile",
           "robot": {"name": "fetch", "base": {"xyz": [x, y, 0.0], "rpy": [0.0, 0.0, yaw]},
                     "configuration": CARRY},
           "obstacles": obs, "surfaces": surfs, "objects": objects, "goal": goal}
    if points:
        out["points"] = points
    if not feasible:
        out["feasible"] = False
    return out


def scenes():
    out = {}
    out["01_shelf_across_room"] = scene(
        (-2.0, -1.5, 0.0),
        [shelf("shelf", 2.6, 1.0, 0.0), table("table", -2.0, 1.8, hx=0.6, hy=0.35)],
        [cyl("can", 2.55, 1.1, 0.75, 0.033, 0.12, category="can")],
        ["(on can table_top)"])
    out["02_table_to_table"] = scene(
        (-2.0, -2.0, 0.0),
        [table("table_a", 2.0, 0.0), table("table_b", -1.5, 2.0, hx=0.6, hy=0.4)],
        [cyl("bottle", 1.75, 0.1, 0.74, 0.03, 0.2, category="bottle")],
        ["(on bottle table_b_top)"])
    out["03_cup_near_left_table"] = scene(
        (0.0, -1.8, math.pi / 2),
        [table("counter", 1.9, -0.5, hx=0.35, hy=0.9, top=0.9),
         table("left_table", -1.9, 0.8, hx=0.45, hy=0.7)],
        [cyl("cup", 1.75, -0.3, 0.9, 0.04, 0.1, category="cup")],
        ["(near cup r_g)"],
        points={"r_g": {"xyz": [-1.8, 0.9, 0.74], "radius": 0.15}})
    out["04_toy_under_table"] = scene(
        (-2.0, -2.0, 0.0),
        [open_table("table", 1.0, 0.5, top=0.9), table("bin_table", -2.1, 1.5, hx=0.4, hy=0.4),
         ([box("rug", 1.0, 0.5, 0.005, 0.6, 0.9, 0.005)], [surface("rug", 0.6, 0.9, 0.05, "floor")])],
        [cube("toy", 0.68, 0.5, 0.01, 0.035, 0.035, 0.05, category="toy")],
        ["(on toy bin_table_top)"])
    out["05_blocked_on_far_table"] = scene(
        (-2.0, -2.0, 0.0),
        [table("far_table", 2.1, 1.5, hx=0.35, hy=0.6), table("side_table", -2.0, 1.8, hx=0.5, hy=0.35)],
        [cyl("target", 2.2, 1.5, 0.74, 0.03, 0.2, category="bottle"),
         cube("blocker", 1.95, 1.5, 0.74, 0.04, 0.25, 0.15, category="box")],
        ["(on target side_table_top)"])
    out["06_pick_and_place_apart"] = scene(
        (0.0, 0.0, 0.0),
        [table("kitchen", 2.3, -2.0, hx=0.4, hy=0.6, top=0.9), table("desk", -2.3, 2.1, hx=0.5, hy=0.4)],
        [cyl("mug", 2.1, -2.0, 0.9, 0.04, 0.1, category="mug")],
        ["(on mug desk_top)"])
    # Two rooms: the wall at x = 0 has a 1.1 m doorway.
    door = [box("divider_south", 0.0, -1.85, 0.5, 0.05, 1.15, 0.5),
            box("divider_north", 0.0, 2.15, 0.5, 0.05, 0.85, 0.5)]
    out["07_through_the_doorway"] = scene(
        (-2.0, 0.0, 0.0),
        [table("table_east", 2.2, 1.5, hx=0.4, hy=0.5), table("table_west", -2.2, -1.8, hx=0.5, hy=0.4)],
        [cyl("bottle", 2.0, 1.4, 0.74, 0.03, 0.2, category="bottle")],
        ["(on bottle table_west_top)"], extra_walls=door)
    out["08_two_objects_one_table"] = scene(
        (-2.0, 0.0, 0.0),
        [table("table_a", 2.0, -1.5, hx=0.4, hy=0.6), table("table_b", 1.8, 2.0, hx=0.6, hy=0.4),
         table("goal_table", -2.0, 2.0, hx=0.6, hy=0.4)],
        [cyl("bottle", 1.8, -1.4, 0.74, 0.03, 0.2, category="bottle"),
         cube("box", 1.7, 1.85, 0.74, 0.03, 0.04, 0.06, category="box")],
        ["(on bottle goal_table_top)", "(on box goal_table_top)"])
    out["09_into_the_shelf_bay"] = scene(
        (-1.5, -1.5, 0.0),
        [table("table", -2.0, 1.5, hx=0.5, hy=0.4), shelf("shelf", 2.6, -0.5, 0.0)],
        [cyl("can", -2.0, 1.5, 0.74, 0.033, 0.12, category="can")],
        ["(on can shelf_board1_top)"])
    # A can on a stand walled in on every side, the walls higher than the arm reaches over.
    pen = [box("pen_n", 1.5, 1.9, 1.0, 0.45, 0.05, 1.0), box("pen_s", 1.5, 1.1, 1.0, 0.45, 0.05, 1.0),
           box("pen_e", 1.9, 1.5, 1.0, 0.05, 0.35, 1.0), box("pen_w", 1.1, 1.5, 1.0, 0.05, 0.35, 1.0)]
    out["10_infeasible_walled_in"] = scene(
        (-2.0, -2.0, 0.0),
        [table("stand", 1.5, 1.5, hx=0.2, hy=0.2, top=0.7, margin=0.02), table("table", -2.0, 1.8, hx=0.5, hy=0.35)],
        [cyl("can", 1.5, 1.5, 0.7, 0.033, 0.12, category="can")],
        ["(on can table_top)"], feasible=False, extra_walls=pen)
    out["11_infeasible_out_of_reach"] = scene(
        (-2.0, -2.0, 0.0),
        [table("big_table", 1.0, 0.5, hx=1.3, hy=1.3, margin=0.05), table("table", -2.3, 2.0, hx=0.4, hy=0.5)],
        [cyl("bottle", 1.0, 0.5, 0.74, 0.03, 0.2, category="bottle")],
        ["(on bottle table_top)"], w=7.0, d=7.0, feasible=False)
    return out


if __name__ == "__main__":
    here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenes")
    os.makedirs(here, exist_ok=True)
    for name, s in scenes().items():
        with open(os.path.join(here, name + ".json"), "w") as f:
            json.dump(s, f, indent=1)
            f.write("\n")
