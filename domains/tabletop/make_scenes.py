#!/usr/bin/env python3
"""Writes the tabletop scenes 10-36: tables turned, beside and low or high, shelves built of
boxes, a low hood, flat objects, mixed shapes, several goals at once, unstacking and rebuilding, the edge
of reach, and infeasible scenes of six kinds (each must end "no plan" with its reason).

    python3 domains/tabletop/make_scenes.py [OUT_DIR]

Every scene is this script's own; none derives from scenes 01-09.
"""
import json
import math
import os
import sys

OUT = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(os.path.abspath(__file__)), "scenes")
START = {"torso_lift_joint": 0.2, "shoulder_pan_joint": 1.32, "shoulder_lift_joint": 1.4,
         "upperarm_roll_joint": -0.2, "elbow_flex_joint": 1.72, "forearm_roll_joint": 0.0,
         "wrist_flex_joint": 1.66, "wrist_roll_joint": 0.0}


def pose(x, y, z, yaw=0.0):
    p = {"xyz": [round(x, 4), round(y, 4), round(z, 4)]}
    if yaw:
        p["rpy"] = [0.0, 0.0, yaw]
    return p


def table(name, x, y, height, hx, hy, yaw=0.0):
    return {"name": name, "shape": {"type": "box", "half_extents": [hx, hy, height / 2]},
            "pose": pose(x, y, height / 2, yaw)}


def board(name, x, y, z_top, hx, hy, thick=0.02, yaw=0.0):
    return {"name": name, "shape": {"type": "box", "half_extents": [hx, hy, thick / 2]},
            "pose": pose(x, y, z_top - thick / 2, yaw)}


def surface(name, on, lo, hi):
    return {"name": name, "on": on, "min": lo, "max": hi}


def obj(name, shape, x, y, top, yaw=0.0, **attributes):
    half = {"box": lambda s: s["half_extents"][2], "cylinder": lambda s: s["length"] / 2,
            "capsule": lambda s: s["length"] / 2 + s["radius"], "sphere": lambda s: s["radius"]}
    o = {"name": name, "shape": shape, "pose": pose(x, y, top + half[shape["type"]](shape) + 0.001, yaw)}
    if attributes:
        o["attributes"] = attributes
    return o


def cyl(r, l):
    return {"type": "cylinder", "radius": r, "length": l}


def box(hx, hy, hz):
    return {"type": "box", "half_extents": [hx, hy, hz]}


def scene(name, obstacles, surfaces, objects, goal, feasible=True, points=None):
    s = {"robot": {"name": "fetch", "base": {"xyz": [0.0, 0.0, 0.0]}, "configuration": START},
         "obstacles": obstacles, "surfaces": surfaces, "objects": objects, "goal": goal,
         "feasible": feasible}
    if points:
        s["points"] = points
    with open(os.path.join(OUT, name + ".json"), "w") as f:
        json.dump(s, f, indent=1)
        f.write("\n")


FRONT = table("table", 0.95, 0.0, 0.74, 0.4, 0.6)
LEFT = surface("left", "table", [-0.38, 0.1], [-0.19, 0.4])
RIGHT = surface("right", "table", [-0.38, -0.4], [-0.19, -0.1])
MUG = cyl(0.04, 0.1)
BOTTLE = cyl(0.03, 0.2)
CAN = cyl(0.033, 0.12)


def side_table(yaw):
    # Beside the robot on its left, turned by `yaw`; its whole top is the surface.
    return table("side", 0.15, 0.95, 0.7, 0.3, 0.4, yaw)


SIDE = surface("side_top", "side", [-0.28, -0.38], [0.28, 0.38])

scene("10_side_table_turned", [FRONT, side_table(2.0)], [LEFT, RIGHT, SIDE],
      [obj("mug", MUG, 0.65, -0.25, 0.74)], ["(on mug side_top)"])
scene("11_side_table_two_mugs", [FRONT, side_table(2.0)], [LEFT, RIGHT, SIDE],
      [obj("mug_a", MUG, 0.65, -0.25, 0.74), obj("mug_b", MUG, 0.65, 0.25, 0.74)],
      ["(on mug_a side_top)", "(on mug_b side_top)"])
scene("12_from_the_side_table", [FRONT, side_table(0.4)], [LEFT, RIGHT, SIDE],
      [obj("can", CAN, 0.25, 0.7, 0.7)], ["(on can right)"])
COUNTER = table("counter", 0.9, 0.0, 0.9, 0.3, 0.8)
scene("13_counter", [COUNTER], [surface("c_left", "counter", [-0.28, 0.1], [-0.1, 0.45]),
                                 surface("c_right", "counter", [-0.28, -0.45], [-0.1, -0.1])],
      [obj("bottle", BOTTLE, 0.66, -0.25, 0.9)], ["(on bottle c_left)"])
COFFEE = table("coffee", 0.85, 0.0, 0.45, 0.35, 0.5)
scene("14_coffee_table", [COFFEE], [surface("k_left", "coffee", [-0.33, 0.1], [-0.1, 0.45]),
                                     surface("k_right", "coffee", [-0.33, -0.45], [-0.1, -0.1])],
      [obj("cup", MUG, 0.58, -0.25, 0.45)], ["(on cup k_left)"])
scene("15_counter_to_coffee_table",
      [table("counter", 0.85, 0.55, 0.9, 0.25, 0.35), table("coffee", 0.85, -0.55, 0.45, 0.25, 0.35)],
      [surface("counter_top", "counter", [-0.23, -0.33], [0.0, 0.33]),
       surface("coffee_top", "coffee", [-0.23, -0.33], [0.0, 0.33])],
      [obj("can", CAN, 0.68, 0.45, 0.9)], ["(on can coffee_top)"])
# A shelf of boxes: two boards 30 cm apart between side panels, in front of the robot.
SHELF = [board("shelf_low", 0.8, 0.0, 0.55, 0.2, 0.45), board("shelf_high", 0.8, 0.0, 0.85, 0.2, 0.45),
         {"name": "panel_l", "shape": box(0.2, 0.01, 0.3), "pose": pose(0.8, 0.46, 0.55 + 0.3)},
         {"name": "panel_r", "shape": box(0.2, 0.01, 0.3), "pose": pose(0.8, -0.46, 0.55 + 0.3)},
         {"name": "shelf_legs", "shape": box(0.2, 0.45, 0.26), "pose": pose(0.8, 0.0, 0.27)}]
scene("16_shelf_of_boxes", SHELF,
      [surface("bay_left", "shelf_low", [-0.18, 0.1], [0.0, 0.4]),
       surface("bay_right", "shelf_low", [-0.18, -0.4], [0.0, -0.1]),
       surface("top_shelf", "shelf_high", [-0.18, -0.4], [0.0, 0.4])],
      [obj("can", CAN, 0.68, -0.25, 0.55)], ["(on can bay_left)"])
scene("17_book_flat", [FRONT], [LEFT, RIGHT], [obj("book", box(0.04, 0.07, 0.0125), 0.66, -0.25, 0.74)],
      ["(on book left)"])
scene("18_phone_flat", [FRONT], [LEFT, RIGHT], [obj("phone", box(0.035, 0.075, 0.01), 0.66, -0.25, 0.74, 0.5)],
      ["(on phone left)"])
BIN = surface("bin", "table", [-0.38, 0.05], [-0.15, 0.45])
scene("19_mixed_shapes_into_one_bin", [FRONT], [BIN, RIGHT],
      [obj("ball", {"type": "sphere", "radius": 0.035}, 0.64, -0.15, 0.74),
       obj("capsule", {"type": "capsule", "radius": 0.025, "length": 0.08}, 0.66, -0.3, 0.74),
       obj("carton", box(0.03, 0.04, 0.06), 0.74, -0.22, 0.74),
       obj("can", cyl(0.033, 0.09), 0.6, -0.38, 0.74)],
      ["(on ball bin)", "(on capsule bin)", "(on carton bin)", "(on can bin)"])
MIDDLE = surface("middle", "table", [-0.38, -0.08], [-0.22, 0.08])
scene("20_three_goals", [FRONT], [LEFT, RIGHT, MIDDLE],
      [obj("red", MUG, 0.62, -0.25, 0.74), obj("green", BOTTLE, 0.62, 0.0, 0.74), obj("blue", CAN, 0.62, 0.25, 0.74)],
      ["(on red left)", "(on green right)", "(on blue middle)"])
BLOCK = box(0.03, 0.03, 0.03)
scene("21_unstack_and_rebuild", [FRONT], [LEFT, RIGHT],
      [obj("a", BLOCK, 0.64, -0.2, 0.74, stackable=True), obj("b", BLOCK, 0.64, -0.2, 0.801, stackable=True),
       obj("c", BLOCK, 0.64, 0.2, 0.74, stackable=True)],
      ["(on a c)", "(on b a)"])
scene("22_near_the_edge_of_reach", [FRONT], [surface("top", "table", [-0.38, -0.5], [0.1, 0.5])],
      [obj("cup", MUG, 0.62, 0.0, 0.74)], ["(near cup far_spot)"],
      points={"far_spot": {"xyz": [0.82, -0.25, 0.79], "radius": 0.08, "on": "top"}})
scene("23_table_turned_in_front", [table("table", 0.95, 0.0, 0.74, 0.4, 0.6, 0.35)],
      [surface("left", "table", [-0.38, 0.1], [-0.15, 0.4]), surface("right", "table", [-0.38, -0.4], [-0.15, -0.1])],
      [obj("bottle", BOTTLE, 0.72, -0.05, 0.74)], ["(on bottle left)"])
# A roofed nook: a low roof over the object's spot, open toward the robot.
NOOK = [FRONT, board("roof", 0.75, -0.25, 0.98, 0.12, 0.1), {"name": "nook_wall", "shape": box(0.12, 0.01, 0.12),
        "pose": pose(0.75, -0.36, 0.86)}]
scene("24_roofed_nook", NOOK, [LEFT, RIGHT], [obj("can", CAN, 0.7, -0.25, 0.74)], ["(on can left)"])
scene("25_table_to_table",
      [table("t_left", 0.85, 0.5, 0.74, 0.3, 0.3), table("t_right", 0.85, -0.5, 0.74, 0.3, 0.3)],
      [surface("left_top", "t_left", [-0.28, -0.25], [-0.05, 0.25]),
       surface("right_top", "t_right", [-0.28, -0.25], [-0.05, 0.25])],
      [obj("mug", MUG, 0.66, 0.4, 0.74)], ["(on mug right_top)"])
scene("32_swap_with_the_side_table", [FRONT, side_table(2.0)], [LEFT, RIGHT, SIDE],
      [obj("mug_a", MUG, 0.65, -0.25, 0.74), obj("mug_b", MUG, 0.2, 0.75, 0.7)],
      ["(on mug_a side_top)", "(on mug_b right)"])
BAYS = [board("b_low", 0.78, 0.0, 0.6, 0.18, 0.4), board("b_high", 0.78, 0.0, 0.8, 0.18, 0.4),
        {"name": "b_legs", "shape": box(0.18, 0.4, 0.29), "pose": pose(0.78, 0.0, 0.3)}]
scene("33_shelf_with_20cm_bays", BAYS,
      [surface("low_left", "b_low", [-0.16, 0.05], [0.0, 0.38]),
       surface("low_right", "b_low", [-0.16, -0.38], [0.0, -0.05])],
      [obj("can", cyl(0.03, 0.09), 0.66, -0.2, 0.6)], ["(on can low_left)"])
scene("34_nook_behind_a_bottle", NOOK + [], [LEFT, RIGHT],
      [obj("can", CAN, 0.72, -0.25, 0.74), obj("bottle", BOTTLE, 0.6, -0.25, 0.74)],
      ["(on can left)"])
# The spot asked for lies between two cans: the arm reaching it, or the can put there, touches
# one of them wherever in the spot it goes; moving a neighbour first is the quick way.
scene("35_spot_between_cans", [FRONT],
      [surface("left", "table", [-0.38, 0.2], [-0.17, 0.45]), MIDDLE, RIGHT],
      [obj("can_2", CAN, 0.645, 0.215, 0.74), obj("can_0", CAN, 0.658, 0.327, 0.74),
       obj("can_1", CAN, 0.672, -0.243, 0.74)],
      ["(near can_1 spot)"], points={"spot": {"xyz": [0.573, 0.256, 0.74], "radius": 0.098}})
# A block under a low hood: a board 43 cm over its top leaves the hand too little room to come
# down from the usual 11 cm above it; a short way in (4 cm) fits.
scene("36_block_under_a_low_hood", [FRONT, board("hood", 0.78, -0.25, 0.80 + 0.43, 0.2, 0.14)], [LEFT, RIGHT],
      [obj("block", box(0.03, 0.03, 0.03), 0.65, -0.25, 0.74)], ["(on block left)"])
# Infeasible, each of another kind.
scene("26_infeasible_out_of_reach", [table("dining", 1.9, 0.0, 0.74, 0.4, 0.6)],
      [surface("dining_near", "dining", [-0.38, -0.3], [-0.2, 0.3])],
      [obj("mug", MUG, 1.95, 0.0, 0.74)], ["(holding mug)"], feasible=False)
scene("27_infeasible_region_covered", [FRONT, {"name": "microwave", "shape": box(0.15, 0.2, 0.15),
                                                 "pose": pose(0.7, 0.25, 0.74 + 0.15)}],
      [LEFT, RIGHT], [obj("bottle", BOTTLE, 0.65, -0.25, 0.74)], ["(on bottle left)"], feasible=False)
scene("28_infeasible_too_wide_to_grasp", [FRONT], [LEFT, RIGHT],
      [obj("tray", box(0.12, 0.09, 0.015), 0.7, -0.25, 0.74)], ["(on tray left)"], feasible=False)
scene("29_infeasible_surface_out_of_reach",
      [FRONT, table("far_table", 2.2, 0.0, 0.74, 0.3, 0.3)],
      [RIGHT, surface("far_top", "far_table", [-0.28, -0.28], [0.28, 0.28])],
      [obj("can", CAN, 0.65, -0.25, 0.74)], ["(on can far_top)"], feasible=False)
scene("30_infeasible_not_stackable", [FRONT], [LEFT, RIGHT],
      [obj("cup", MUG, 0.65, -0.25, 0.74), obj("bottle", BOTTLE, 0.65, 0.25, 0.74)],
      ["(on cup bottle)"], feasible=False)
scene("31_infeasible_two_in_one_hand", [FRONT], [LEFT, RIGHT],
      [obj("cup", MUG, 0.65, -0.25, 0.74), obj("can", CAN, 0.65, 0.25, 0.74)],
      ["(holding cup)", "(holding can)"], feasible=False)
print(f"wrote 26 scenes to {OUT}")
