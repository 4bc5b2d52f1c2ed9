#!/usr/bin/env python3
"""Writes this project's own problems in the format of the TAMP benchmark of Lagriffoul et
al. (2018): a scene XML with object poses as 3x4 row-major matrices, OBJ meshes, grasp
templates and stable-placement regions, a PDDL domain and PDDL problems laid out as the
benchmark lays out its own (`NAME.pddl`, `NAME_pb_TAG.pddl`, `NAME_xml/NAMETAG.xml`,
`NAME_meshes/`). They are small, so the tests plan them in seconds; the published problems
are read the same way from wherever the user keeps them.

    python3 domains/tmp_benchmark/make_problems.py   # rewrites domains/tmp_benchmark/
"""

import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))


def box_mesh(lo, hi):
    """The 8 vertices and 12 outward triangles of an axis-aligned box (1-based faces)."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    v = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    quads = [(1, 4, 3, 2), (5, 6, 7, 8), (1, 2, 6, 5), (2, 3, 7, 6), (3, 4, 8, 7), (4, 1, 5, 8)]
    f = []
    for a, b, c, d in quads:
        f += [(a, b, c), (a, c, d)]
    return v, f


def ring_mesh(r_in, r_out, z0, z1, n=16):
    """A ring (a cylinder with a coaxial hole) as a closed, outward-wound mesh."""
    v, f = [], []
    for z in (z0, z1):
        for r in (r_out, r_in):
            for k in range(n):
                a = 2 * math.pi * k / n
                v.append((r * math.cos(a), r * math.sin(a), z))
    idx = lambda top, inner, k: 1 + top * 2 * n + inner * n + (k % n)
    for k in range(n):
        o0, o1 = idx(0, 0, k), idx(0, 0, k + 1)
        O0, O1 = idx(1, 0, k), idx(1, 0, k + 1)
        i0, i1 = idx(0, 1, k), idx(0, 1, k + 1)
        I0, I1 = idx(1, 1, k), idx(1, 1, k + 1)
        f += [(o0, o1, O1), (o0, O1, O0)]          # outer wall
        f += [(i0, I1, i1), (i0, I0, I1)]          # inner wall, facing the hole
        f += [(O0, O1, I1), (O0, I1, I0)]          # top
        f += [(o0, i1, o1), (o0, i0, i1)]          # bottom
    return v, f


def cylinder_mesh(r, z0, z1, n=16):
    v, f = [], []
    for z in (z0, z1):
        for k in range(n):
            a = 2 * math.pi * k / n
            v.append((r * math.cos(a), r * math.sin(a), z))
    v += [(0.0, 0.0, z0), (0.0, 0.0, z1)]
    bc, tc = 2 * n + 1, 2 * n + 2
    for k in range(n):
        b0, b1 = 1 + k, 1 + (k + 1) % n
        t0, t1 = 1 + n + k, 1 + n + (k + 1) % n
        f += [(b0, b1, t1), (b0, t1, t0), (bc, b1, b0), (tc, t0, t1)]
    return v, f


def write_obj(path, parts):
    """Writes meshes (a list of (vertices, faces)) as the objects of one OBJ file."""
    lines = ["# written by domains/tmp_benchmark/make_problems.py"]
    offset = 0
    for k, (v, f) in enumerate(parts):
        lines.append(f"o part{k}")
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in v]
        lines += [f"f {a + offset} {b + offset} {c + offset}" for a, b, c in f]
        offset += len(v)
    with open(path, "w") as out:
        out.write("\n".join(lines) + "\n")


def matrix(x, y, z, yaw=0.0):
    c, s = math.cos(yaw), math.sin(yaw)
    return f"{c:.3f} {-s:.3f} 0.000 {x:.3f} {s:.3f} {c:.3f} 0.000 {y:.3f} 0.000 0.000 1.000 {z:.3f}"


def obj(name, geom, pose, moveable, grasps="", sssp=None, sop=True, attachments=()):
    out = [f"      <obj>", f"         <name>{name}</name>", f"         <geom>{geom}</geom>",
           f"         <pose>{pose}</pose>", f"         <moveable>{'true' if moveable else 'false'}</moveable>"]
    if grasps:
        out.append(f"         <grasps>{grasps}</grasps>")
    if sssp:
        (x0, x1), (y0, y1), (z0, z1) = sssp
        out.append(f"         <sssp><xmin>{x0}</xmin><xmax>{x1}</xmax><ymin>{y0}</ymin><ymax>{y1}</ymax>"
                   f"<zmin>{z0}</zmin><zmax>{z1}</zmax></sssp>")
    if moveable and sop:
        out.append("         <sop><template>1.0 0.0 0.0 0.0 1.0 0.0 0.0 0.0 1.0</template>"
                   "<axis>0.0 0.0 1.0</axis><distance>0.0</distance></sop>")
    if attachments:
        out.append("         <attachments>" + "".join(f"<name>{a}</name>" for a in attachments) + "</attachments>")
    out.append("      </obj>")
    return "\n".join(out)


def problem_xml(objects, base=(0.0, 0.0, 0.0)):
    return "\n".join([
        "<problem>", "   <objects>", *objects, "   </objects>", "   <robots>", "      <robot>",
        "         <name>fetch</name>", f"         <basepose>{matrix(*base)}</basepose>",
        "         <movebase>false</movebase>", "      </robot>", "   </robots>", "</problem>", ""])


TOP_GRASP = ('<gc type="top"><template>0.000 0.000 -1.000 0.000 0.000 -1.000 0.000 0.000 '
             '-1.000 0.000 0.000 {z:.3f}</template><axis>0.0 0.0 1.0</axis></gc>')
SIDE_GRASP = ('<gc type="side"><template>1.000 0.000 0.000 0.000 0.000 1.000 0.000 0.000 '
              '0.000 0.000 1.000 {z:.3f}</template><axis>0.0 0.0 1.0</axis></gc>')

# The benchmark's blocksworld domain, as its files write it: types used but not declared.
STACK_DOMAIN = """(define (domain stacking)
(:requirements :strips :equality)
(:predicates (clear ?x - objs) (on-surface ?x - objs ?surf - surface) (arm-empty)
             (holding ?x - objs) (on ?x - objs ?y - objs))
(:action pickup
  :parameters (?ob - objs ?surf - surface)
  :precondition (and (clear ?ob) (on-surface ?ob ?surf) (arm-empty))
  :effect (and (holding ?ob) (not (clear ?ob)) (not (on-surface ?ob ?surf)) (not (arm-empty))))
(:action putdown
  :parameters (?ob - objs ?surf - surface)
  :precondition (and (holding ?ob))
  :effect (and (clear ?ob) (arm-empty) (on-surface ?ob ?surf) (not (holding ?ob))))
(:action stack
  :parameters (?ob - objs ?underob - objs)
  :precondition (and (clear ?underob) (holding ?ob))
  :effect (and (arm-empty) (clear ?ob) (on ?ob ?underob) (not (clear ?underob)) (not (holding ?ob))))
(:action unstack
  :parameters (?ob - objs ?underob - objs)
  :precondition (and (on ?ob ?underob) (clear ?ob) (arm-empty))
  :effect (and (holding ?ob) (clear ?underob) (not (on ?ob ?underob)) (not (clear ?ob)) (not (arm-empty)))))
"""

STACK_PROBLEM = """(define (problem stack2)
   (:domain stacking)
   (:objects table green-tray - surface a b - objs)
   (:init (on-surface a table) (on-surface b green-tray) (clear a) (clear b) (arm-empty))
   (:goal (or (and (on-surface a table) (on b a))
              (and (on-surface a green-tray) (on b a)))))
"""

HANOI_DOMAIN = """;; Towers of Hanoi (Geffner's formalisation, as the benchmark uses it).
(define (domain hanoi)
  (:requirements :strips)
  (:predicates (clear ?x) (on ?x ?y) (smaller ?x ?y))
  (:action move
    :parameters (?disc ?from ?to)
    :precondition (and (smaller ?to ?disc) (on ?disc ?from) (clear ?disc) (clear ?to))
    :effect (and (clear ?from) (on ?disc ?to) (not (on ?disc ?from)) (not (clear ?to)))))
"""

HANOI_PROBLEM = """(define (problem rings2)
  (:domain hanoi)
  (:objects peg1 peg2 peg3 d1 d2)
  (:init (smaller peg1 d1) (smaller peg1 d2) (smaller peg2 d1) (smaller peg2 d2)
         (smaller peg3 d1) (smaller peg3 d2)
         (smaller d2 d1) (clear peg2) (clear peg3) (clear d1) (on d2 peg1) (on d1 d2))
  (:goal (and (on d2 peg3) (on d1 d2))))
"""


def table_parts():
    """A table 0.72 m high: a top and four legs, each a box (the frame at the floor)."""
    parts = [box_mesh((-0.30, -0.40, 0.68), (0.30, 0.40, 0.72))]
    for x in (-0.27, 0.27):
        for y in (-0.37, 0.37):
            parts.append(box_mesh((x - 0.02, y - 0.02, 0.0), (x + 0.02, y + 0.02, 0.68)))
    return parts


def write(rel, text):
    path = os.path.join(HERE, rel)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as out:
        out.write(text)


def stack():
    d = os.path.join(HERE, "stack")
    os.makedirs(os.path.join(d, "stack_meshes"), exist_ok=True)
    write_obj(os.path.join(d, "stack_meshes", "table.obj"), table_parts())
    write_obj(os.path.join(d, "stack_meshes", "tray.obj"), [box_mesh((-0.1, -0.1, 0.0), (0.1, 0.1, 0.005))])
    write_obj(os.path.join(d, "stack_meshes", "cube.obj"), [box_mesh((-0.025, -0.025, 0.0), (0.025, 0.025, 0.05))])
    grasp = TOP_GRASP.format(z=0.03)
    objects = [
        obj("table", "table.obj", matrix(0.75, 0.0, 0.0), False,
            sssp=((-0.2, 0.0), (-0.3, 0.0), (0.72, 0.72))),
        obj("green_tray", "tray.obj", matrix(0.65, 0.25, 0.72), False,
            sssp=((-0.06, 0.06), (-0.06, 0.06), (0.005, 0.005))),
        obj("block_a", "cube.obj", matrix(0.65, -0.15, 0.722), True, grasps=grasp,
            sssp=((0.0, 0.0), (0.0, 0.0), (0.05, 0.05))),
        obj("block_b", "cube.obj", matrix(0.65, 0.25, 0.726), True, grasps=grasp,
            sssp=((0.0, 0.0), (0.0, 0.0), (0.05, 0.05))),
    ]
    write("stack/stack.pddl", STACK_DOMAIN)
    write("stack/stack_pb_2.pddl", STACK_PROBLEM)
    write("stack/stack_xml/stack2.xml", problem_xml(objects))


def rings():
    d = os.path.join(HERE, "rings")
    os.makedirs(os.path.join(d, "rings_meshes"), exist_ok=True)
    write_obj(os.path.join(d, "rings_meshes", "table.obj"), table_parts())
    # A disc: a ring 6.5 cm high with a 2.5 cm hole 6.25 cm deep, closed on top, and a handle
    # 6 cm long above it that fits the hole of the disc stacked on it; the fingers take the
    # handle 5 mm below its top, the palm (10 cm tall) clear of the disc.
    for name, r in (("disc1.obj", 0.04), ("disc2.obj", 0.05)):
        write_obj(os.path.join(d, "rings_meshes", name), [
            ring_mesh(0.025, r, 0.0, 0.0625),
            cylinder_mesh(r, 0.0625, 0.065),
            cylinder_mesh(0.015, 0.065, 0.125),
        ])
    write_obj(os.path.join(d, "rings_meshes", "rod.obj"), [cylinder_mesh(0.015, 0.0, 0.06)])
    grasp = SIDE_GRASP.format(z=0.12)
    objects = [
        obj("table", "table.obj", matrix(0.75, 0.0, 0.0), False),
        obj("peg1", "rod.obj", matrix(0.62, 0.2, 0.72), False, sssp=((0, 0), (0, 0), (0, 0)),
            attachments=("disc2",)),
        obj("peg2", "rod.obj", matrix(0.62, 0.0, 0.72), False, sssp=((0, 0), (0, 0), (0, 0))),
        obj("peg3", "rod.obj", matrix(0.62, -0.2, 0.72), False, sssp=((0, 0), (0, 0), (0, 0))),
        obj("disc2", "disc2.obj", matrix(0.62, 0.2, 0.72), True, grasps=grasp,
            sssp=((0, 0), (0, 0), (0.065, 0.065)), attachments=("disc1",)),
        obj("disc1", "disc1.obj", matrix(0.62, 0.2, 0.786), True, grasps=grasp),
    ]
    write("rings/rings.pddl", HANOI_DOMAIN)
    write("rings/rings_pb_2.pddl", HANOI_PROBLEM)
    write("rings/rings_xml/rings2.xml", problem_xml(objects))


if __name__ == "__main__":
    stack()
    rings()
