#!/usr/bin/env python3
"""Writes robots/fetch/fetch.urdf from the tables below: the published Fetch kinematics
(joint origins, axes, limits) and collision primitives for each link (capsules along the arm
links, boxes for torso and gripper, cylinders for the wheels). Where a coarser primitive
refused poses the robot takes, the primitives follow Fetch's published geometry: the bounds
of its collision meshes (fetch_description/meshes/*_collision.STL) and its published sphere
model (fetch_spherized.urdf). Deterministic: running it again gives the same file."""
from pathlib import Path

H = 1.5707963267948966
JOINTS = [
    # name, type, parent, child, xyz, rpy, axis, (lower, upper, effort, velocity)
    ("r_wheel_joint", "continuous", "base_link", "r_wheel_link", "0.0012914 -0.18738 0.055325", "-6.123E-17 0 0", "0 1 0", (None, None, 8.85, 17.4)),
    ("l_wheel_joint", "continuous", "base_link", "l_wheel_link", "0.0012914 0.18738 0.055325", "-6.123E-17 0 0", "0 1 0", (None, None, 8.85, 17.4)),
    ("torso_lift_joint", "prismatic", "base_link", "torso_lift_link", "-0.086875 0 0.37743", "-6.123E-17 0 0", "0 0 1", (0, 0.38615, 450.0, 0.1)),
    ("head_pan_joint", "revolute", "torso_lift_link", "head_pan_link", "0.053125 0 0.603001417713939", "0 0 0", "0 0 1", (-1.57, 1.57, 0.32, 1.57)),
    ("head_tilt_joint", "revolute", "head_pan_link", "head_tilt_link", "0.14253 0 0.057999", "0 0 0", "0 1 0", (-0.76, 1.45, 0.68, 1.57)),
    ("shoulder_pan_joint", "revolute", "torso_lift_link", "shoulder_pan_link", "0.119525 0 0.34858", "0 0 0", "0 0 1", (-1.6056, 1.6056, 33.82, 1.256)),
    ("shoulder_lift_joint", "revolute", "shoulder_pan_link", "shoulder_lift_link", "0.117 0 0.0599999999999999", "0 0 0", "0 1 0", (-1.221, 1.518, 131.76, 1.454)),
    ("upperarm_roll_joint", "continuous", "shoulder_lift_link", "upperarm_roll_link", "0.219 0 0", "0 0 0", "1 0 0", (None, None, 76.94, 1.571)),
    ("elbow_flex_joint", "revolute", "upperarm_roll_link", "elbow_flex_link", "0.133 0 0", "0 0 0", "0 1 0", (-2.251, 2.251, 66.18, 1.521)),
    ("forearm_roll_joint", "continuous", "elbow_flex_link", "forearm_roll_link", "0.197 0 0", "0 0 0", "1 0 0", (None, None, 29.35, 1.571)),
    ("wrist_flex_joint", "revolute", "forearm_roll_link", "wrist_flex_link", "0.1245 0 0", "0 0 0", "0 1 0", (-2.16, 2.16, 25.7, 2.268)),
    ("wrist_roll_joint", "continuous", "wrist_flex_link", "wrist_roll_link", "0.1385 0 0", "0 0 0", "1 0 0", (None, None, 7.36, 2.268)),
    ("gripper_axis", "fixed", "wrist_roll_link", "gripper_link", "0.16645 0 0", "0 0 0", None, None),
    ("r_gripper_finger_joint", "prismatic", "gripper_link", "r_gripper_finger_link", "0 0.015425 0", "0 0 0", "0 1 0", (0.0, 0.05, 60, 0.05)),
    ("l_gripper_finger_joint", "prismatic", "gripper_link", "l_gripper_finger_link", "0 -0.015425 0", "0 0 0", "0 -1 0", (0.0, 0.05, 60, 0.05)),
    ("bellows_joint", "prismatic", "torso_lift_link", "bellows_link", "0 0 0", "0 0 0", "0 0 -1", (0, 0.4, 5.0, 0.1)),
    ("bellows_joint2", "fixed", "torso_lift_link", "bellows_link2", "0 0 0", "0 0 0", None, None),
    ("estop_joint", "fixed", "base_link", "estop_link", "-0.12465 0.23892 0.31127", "1.5708 0 0", None, None),
    ("laser_joint", "fixed", "base_link", "laser_link", "0.235 0 0.2878", "3.14159265359 0 0", None, None),
    ("torso_fixed_joint", "fixed", "base_link", "torso_fixed_link", "-0.086875 0 0.377425", "-6.12303176911189E-17 0 0", None, None),
    ("head_camera_joint", "fixed", "head_tilt_link", "head_camera_link", "0.055 0 0.0225", "0 0 0", None, None),
    ("head_camera_rgb_joint", "fixed", "head_camera_link", "head_camera_rgb_frame", "0 0.02 0", "0 0 0", None, None),
    ("head_camera_rgb_optical_joint", "fixed", "head_camera_rgb_frame", "head_camera_rgb_optical_frame", "0 0 0", "-1.57079632679 0 -1.57079632679", None, None),
    ("head_camera_depth_joint", "fixed", "head_camera_link", "head_camera_depth_frame", "0 0.045 0", "0 0 0", None, None),
    ("head_camera_depth_optical_joint", "fixed", "head_camera_depth_frame", "head_camera_depth_optical_frame", "0 0 0", "-1.57079632679 0 -1.57079632679", None, None),
]
X = f"0 {H} 0"  # turns a primitive's z axis onto the link's x axis
Y = f"{H} 0 0"  # ... onto the link's y axis
# Arm capsules run from a link's joint towards the next joint and stop short of it, so two
# links with one link between them cannot touch while aligned (as on the real arm).
GEOMETRY = {
    # The base: its collision mesh's bounds, a cylinder of 0.288 m about the base frame's
    # origin from the floor to 0.359 m (one of 0.29 m about a point 3 cm back reached too far
    # back and 1 cm too high).
    "base_link": [("cylinder", 'radius="0.288" length="0.359"', "0 0 0.1795", "0 0 0")],
    "r_wheel_link": [("cylinder", 'radius="0.0613" length="0.0380"', "0 0 0", Y)],
    "l_wheel_link": [("cylinder", 'radius="0.0613" length="0.0380"', "0 0 0", Y)],
    "torso_fixed_link": [("box", 'size="0.22 0.32 0.50"', "-0.10 0 0.21", "0 0 0")],
    "torso_lift_link": [("box", 'size="0.26 0.32 0.58"', "-0.10 0 0.30", "0 0 0"),
                        ("sphere", 'radius="0.05"', "0.08 0 0.24", "0 0 0")],
    # The head: the pan link's mesh bounds as a cylinder (0.143 m, z -0.003..0.113; the box it
    # replaces, down to z -0.01 and up to 0.21, met the raised shoulder where the meshes are
    # 3 cm apart), then the published sphere model's camera row and side plates.
    "head_pan_link": [("cylinder", 'radius="0.143" length="0.116"', "0 0 0.055", "0 0 0"),
                      ("sphere", 'radius="0.05"', "0.145 0 0.058", "0 0 0"),
                      ("sphere", 'radius="0.05"', "0.145 -0.0425 0.058", "0 0 0"),
                      ("sphere", 'radius="0.05"', "0.145 0.0425 0.058", "0 0 0"),
                      ("sphere", 'radius="0.05"', "0.145 0.085 0.058", "0 0 0"),
                      ("sphere", 'radius="0.05"', "0.145 -0.085 0.058", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.0625 -0.115 0.03", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.088 -0.115 0.03", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.1135 -0.115 0.03", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.139 -0.115 0.03", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.0625 -0.115 0.085", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.088 -0.115 0.085", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.1135 -0.115 0.085", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.139 -0.115 0.085", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.16 -0.115 0.075", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.168 -0.115 0.0575", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.16 -0.115 0.04", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.0625 0.115 0.03", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.088 0.115 0.03", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.1135 0.115 0.03", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.139 0.115 0.03", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.0625 0.115 0.085", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.088 0.115 0.085", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.1135 0.115 0.085", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.139 0.115 0.085", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.16 0.115 0.075", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.168 0.115 0.0575", "0 0 0"),
                      ("sphere", 'radius="0.03"', "0.16 0.115 0.04", "0 0 0")],
    "shoulder_pan_link": [("capsule", 'radius="0.055" length="0.12"', "0.06 0 0", X),
                          ("sphere", 'radius="0.055"', "0 0 0.06", "0 0 0")],
    # The joint's housing (the mesh's bounds up to x 0.04), then the link to x 0.172.
    "shoulder_lift_link": [("box", 'size="0.10 0.1225 0.12"', "-0.01 0.00925 0", "0 0 0"),
                           ("capsule", 'radius="0.06" length="0.092"', "0.066 0 0", X)],
    # The arm's tube is 0.052 m in radius (its meshes' bounds across the link).
    "upperarm_roll_link": [("capsule", 'radius="0.052" length="0.133"', "0.0665 0 0", X)],
    "elbow_flex_link": [("capsule", 'radius="0.052" length="0.14"', "0.07 0 0", X)],
    "forearm_roll_link": [("capsule", 'radius="0.052" length="0.07"', "0.035 0 0", X)],
    "wrist_flex_link": [("capsule", 'radius="0.055" length="0.06"', "0.03 0 0", X)],
    "wrist_roll_link": [("sphere", 'radius="0.055"', "0 0 0", "0 0 0")],
    "gripper_link": [("box", 'size="0.13 0.13 0.10"', "-0.085 0 0", "0 0 0")],
    "r_gripper_finger_link": [("box", 'size="0.058 0.014 0.030"', "0 -0.008 0", "0 0 0")],
    "l_gripper_finger_link": [("box", 'size="0.058 0.014 0.030"', "0 0.008 0", "0 0 0")],
}


def main():
    links = ["base_link"] + [j[3] for j in JOINTS]
    out = ['<?xml version="1.0"?>',
           '<!-- Fetch, written for migu: the published Fetch kinematics (joint origins, axes and',
           '     limits) with primitive collision geometry (boxes, cylinders, capsules, spheres) sized',
           '     by the project to each link. No meshes. Regenerate: python3 robots/fetch/make_urdf.py -->',
           '<robot name="fetch">']
    for link in links:
        geoms = GEOMETRY.get(link, [])
        if not geoms:
            out.append(f'  <link name="{link}"/>')
            continue
        out.append(f'  <link name="{link}">')
        for kind, params, xyz, rpy in geoms:
            out.append(f'    <collision><origin xyz="{xyz}" rpy="{rpy}"/><geometry><{kind} {params}/></geometry></collision>')
        out.append('  </link>')
    for name, kind, parent, child, xyz, rpy, axis, lim in JOINTS:
        out.append(f'  <joint name="{name}" type="{kind}">')
        out.append(f'    <parent link="{parent}"/><child link="{child}"/>')
        out.append(f'    <origin xyz="{xyz}" rpy="{rpy}"/>')
        if axis:
            out.append(f'    <axis xyz="{axis}"/>')
        if lim:
            lo, hi, eff, vel = lim
            bounds = f' lower="{lo}" upper="{hi}"' if lo is not None else ''
            out.append(f'    <limit{bounds} effort="{eff}" velocity="{vel}"/>')
        out.append('  </joint>')
    out.append('</robot>')
    Path(__file__).with_name("fetch.urdf").write_text("\n".join(out) + "\n")


if __name__ == "__main__":
    main()
