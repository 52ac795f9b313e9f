#!/usr/bin/env python3
"""Writes right_hand.urdf and left_hand.urdf: two Allegro-sized four-digit hands.

One parametric description (below) is built once for the right hand; the left hand is derived
from it in code by reflecting through the palm's sagittal plane (the palm x-z plane, y -> -y).
Python 3 standard library only, so that any python3 can regenerate and check the files.

  generate_hands.py                 write both URDFs next to this script
  generate_hands.py --out DIR       write them into DIR
  generate_hands.py --check         regenerate into a temporary directory, require byte equality
                                    with the checked-in files, then validate the checked-in files
                                    (tree, limits, inertias, mirror relation by forward kinematics)

Frames (see README.md): the root link <side>_palm has its origin at the centre of the palm's
grasping face; +x points from the wrist towards the fingers, +z is the palm normal pointing out
of the grasping face (the side the digits close towards), +y = z cross x. On the right hand the
thumb and index are on the -y side; on the left hand on the +y side.
Every digit link frame has its origin on the joint axis, +x along the link towards the tip and
+z on the pad (palmar) side; flexion joints turn about -y so that positive flexion curls the
digit towards its pad. Units: m, kg, kg m^2, rad, N m, rad/s.
"""

import argparse
import difflib
import json
import math
import os
import random
import sys
import tempfile
import xml.etree.ElementTree as ET

# ---------------------------------------------------------------------------------------------
# Parameters (SI). Digit lengths are the published Allegro hand dimensions.
# ---------------------------------------------------------------------------------------------
PALM_SIZE = (0.105, 0.096, 0.040)  # x length, y width, z thickness (m); box below z = 0
PALM_SHELL_MASS = 0.300  # kg, spread uniformly over the palm box
# A denser block inside the palm (the thumb actuators) makes the palm's inertia tensor about its
# centre of mass non-diagonal in the palm frame, as it is on a real hand.
THUMB_ACTUATOR_MASS = 0.100  # kg
THUMB_ACTUATOR_SIZE = (0.040, 0.030, 0.025)  # m
THUMB_ACTUATOR_CENTER = (-0.025, -0.028, -0.022)  # m, palm frame (right hand)

LINK_WIDTH = 0.0196  # m, square cross-section of the knuckle box, diameter of the phalanges
KNUCKLE_LENGTH = 0.0164  # m, abduction axis to first flexion axis
PROXIMAL_LENGTH = 0.054  # m
MIDDLE_LENGTH = 0.0384  # m
DISTAL_LENGTH = 0.0267  # m, last flexion axis to the fingertip sphere centre
TIP_RADIUS = 0.012  # m

FINGER_BASE_X = 0.5 * PALM_SIZE[0]  # abduction axes sit on the palm's distal edge
FINGER_BASE_Z = -0.010  # finger centre line 10 mm below the grasping face
FINGER_SPACING = 0.038  # m between neighbouring finger centre lines
# name, y of the base, fixed splay about the palm normal (rad; spreads the outer fingers)
FINGERS = (("index", -FINGER_SPACING, -0.0872665), ("middle", 0.0, 0.0),
           ("ring", FINGER_SPACING, 0.0872665))
FINGER_MASSES = (0.020, 0.045, 0.030, 0.022)  # kg: knuckle, proximal, middle, distal
TIP_MASS = 0.010  # kg, the fingertip sphere link (every digit)

# Thumb: opposition about the palm's long axis, then abduction about the thumb's pad normal, then
# two flexions (a layout of its own, as on the Allegro hand).
THUMB_BASE = (-0.020, -0.034, -0.016)  # opposition axis position, palm frame (right hand)
THUMB_MOUNT_OFFSET = (0.008, -0.030, 0.0)  # opposition axis to abduction axis, thumb link_0 frame
THUMB_REST_ANGLE = 1.3089969  # rad (75 deg): thumb direction at zero abduction, from +x to -y
THUMB_KNUCKLE_LENGTH = 0.0177  # m, abduction axis to first flexion axis
THUMB_PROXIMAL_LENGTH = 0.0514  # m
THUMB_DISTAL_LENGTH = 0.0423  # m, last flexion axis to the fingertip sphere centre
THUMB_MASSES = (0.030, 0.020, 0.040, 0.030)  # kg: mount, knuckle, proximal, distal

EFFORT_LIMIT = 0.7  # N m, tau_max of every joint
VELOCITY_LIMIT = 7.0  # rad/s
# (lower, upper) in rad, after the Allegro hand's published ranges.
FINGER_LIMITS = ((-0.47, 0.47), (-0.196, 1.61), (-0.174, 1.709), (-0.227, 1.618))
THUMB_LIMITS = ((0.0, 1.5), (-0.105, 1.163), (-0.189, 1.644), (-0.162, 1.719))

# ---------------------------------------------------------------------------------------------
# Small 3-D linear algebra on tuples (row-major 3x3).
# ---------------------------------------------------------------------------------------------


def mat_mul(a, b):
    return tuple(tuple(sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)) for i in range(3))


def mat_vec(a, v):
    return tuple(sum(a[i][k] * v[k] for k in range(3)) for i in range(3))


def transpose(a):
    return tuple(tuple(a[j][i] for j in range(3)) for i in range(3))


def add(u, v):
    return tuple(x + y for x, y in zip(u, v))


def sub(u, v):
    return tuple(x - y for x, y in zip(u, v))


def scale(s, v):
    return tuple(s * x for x in v)


def dot(u, v):
    return sum(x * y for x, y in zip(u, v))


def norm(v):
    return math.sqrt(dot(v, v))


IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
MIRROR = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0))  # reflection y -> -y


def axis_angle(axis, angle):
    """Rotation matrix about `axis` (need not be unit) by `angle` (Rodrigues)."""
    n = norm(axis)
    x, y, z = (c / n for c in axis)
    c, s, t = math.cos(angle), math.sin(angle), 1.0 - math.cos(angle)
    return ((t * x * x + c, t * x * y - s * z, t * x * z + s * y),
            (t * x * y + s * z, t * y * y + c, t * y * z - s * x),
            (t * x * z - s * y, t * y * z + s * x, t * z * z + c))


def rpy_matrix(rpy):
    """URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    return mat_mul(axis_angle((0, 0, 1), y), mat_mul(axis_angle((0, 1, 0), p), axis_angle((1, 0, 0), r)))


def rotation_yaw_of(v):
    """The rotation about z that takes +x to the direction of v (v has no z component)."""
    return math.atan2(v[1], v[0])


# ---------------------------------------------------------------------------------------------
# Inertia of primitives about their own centre, in their own frame (kg m^2).
# ---------------------------------------------------------------------------------------------


def box_inertia(m, size):
    x, y, z = size
    return ((m * (y * y + z * z) / 12.0, 0.0, 0.0), (0.0, m * (x * x + z * z) / 12.0, 0.0),
            (0.0, 0.0, m * (x * x + y * y) / 12.0))


def cylinder_inertia_x(m, radius, length):
    """Solid cylinder whose axis is x."""
    axial = 0.5 * m * radius * radius
    transverse = m * (3.0 * radius * radius + length * length) / 12.0
    return ((axial, 0.0, 0.0), (0.0, transverse, 0.0), (0.0, 0.0, transverse))


def sphere_inertia(m, radius):
    i = 0.4 * m * radius * radius
    return ((i, 0.0, 0.0), (0.0, i, 0.0), (0.0, 0.0, i))


def shifted_inertia(inertia_c, m, d):
    """Parallel-axis theorem: inertia about a point at -d from the centre of mass (d = c - o)."""
    dd = dot(d, d)
    return tuple(tuple(inertia_c[i][j] + m * ((dd if i == j else 0.0) - d[i] * d[j]) for j in range(3))
                 for i in range(3))


# ---------------------------------------------------------------------------------------------
# Model: plain dictionaries, built for the right hand without name prefix.
# ---------------------------------------------------------------------------------------------


def shape(kind, dims, xyz=(0.0, 0.0, 0.0), rpy=(0.0, 0.0, 0.0)):
    return {"kind": kind, "dims": tuple(dims), "xyz": tuple(xyz), "rpy": tuple(rpy)}


def link(name, mass, com, inertia, shapes, inertial_rpy=(0.0, 0.0, 0.0), material="grey"):
    return {"name": name, "mass": mass, "com": tuple(com), "inertial_rpy": tuple(inertial_rpy),
            "inertia": inertia, "shapes": shapes, "material": material}


def joint(name, kind, parent, child, xyz, rpy=(0.0, 0.0, 0.0), axis=None, limits=None):
    return {"name": name, "kind": kind, "parent": parent, "child": child, "xyz": tuple(xyz),
            "rpy": tuple(rpy), "axis": axis, "limits": limits}


CYLINDER_ALONG_X = (0.0, math.pi / 2.0, 0.0)  # rpy turning a URDF cylinder's z axis onto x


def phalanx_link(name, mass, length):
    """A cylinder of diameter LINK_WIDTH from the joint (x = 0) to x = length."""
    r = 0.5 * LINK_WIDTH
    return link(name, mass, (0.5 * length, 0.0, 0.0), cylinder_inertia_x(mass, r, length),
                [shape("cylinder", (r, length), (0.5 * length, 0.0, 0.0), CYLINDER_ALONG_X)])


def knuckle_link(name, mass, length):
    size = (length, LINK_WIDTH, LINK_WIDTH)
    return link(name, mass, (0.5 * length, 0.0, 0.0), box_inertia(mass, size),
                [shape("box", size, (0.5 * length, 0.0, 0.0))], material="dark")


def tip_link(name):
    return link(name, TIP_MASS, (0.0, 0.0, 0.0), sphere_inertia(TIP_MASS, TIP_RADIUS),
                [shape("sphere", (TIP_RADIUS,))], material="tip")


def limits(lower_upper):
    return {"lower": lower_upper[0], "upper": lower_upper[1], "effort": EFFORT_LIMIT,
            "velocity": VELOCITY_LIMIT}


def palm_link():
    m1, m2 = PALM_SHELL_MASS, THUMB_ACTUATOR_MASS
    c1 = (0.0, 0.0, -0.5 * PALM_SIZE[2])
    c2 = THUMB_ACTUATOR_CENTER
    m = m1 + m2
    com = scale(1.0 / m, add(scale(m1, c1), scale(m2, c2)))
    # The actuator block is extra mass inside the uniform shell (no cavity is subtracted).
    i1 = shifted_inertia(box_inertia(m1, PALM_SIZE), m1, sub(c1, com))
    i2 = shifted_inertia(box_inertia(m2, THUMB_ACTUATOR_SIZE), m2, sub(c2, com))
    inertia = tuple(tuple(i1[i][j] + i2[i][j] for j in range(3)) for i in range(3))
    return link("palm", m, com, inertia, [shape("box", PALM_SIZE, c1)], material="dark")


def finger(name, base_y, splay):
    prefix = name + "_"
    links = [knuckle_link(prefix + "link_0", FINGER_MASSES[0], KNUCKLE_LENGTH),
             phalanx_link(prefix + "link_1", FINGER_MASSES[1], PROXIMAL_LENGTH),
             phalanx_link(prefix + "link_2", FINGER_MASSES[2], MIDDLE_LENGTH),
             phalanx_link(prefix + "link_3", FINGER_MASSES[3], DISTAL_LENGTH),
             tip_link(name + "_tip")]
    # Abduction turns about -z (the palm normal): positive abduction turns the finger towards the
    # thumb side. Flexion turns about -y: positive flexion curls the finger towards +z.
    joints = [joint(prefix + "joint_0", "revolute", "palm", prefix + "link_0",
                    (FINGER_BASE_X, base_y, FINGER_BASE_Z), (0.0, 0.0, splay), (0.0, 0.0, -1.0),
                    limits(FINGER_LIMITS[0])),
              joint(prefix + "joint_1", "revolute", prefix + "link_0", prefix + "link_1",
                    (KNUCKLE_LENGTH, 0.0, 0.0), axis=(0.0, -1.0, 0.0), limits=limits(FINGER_LIMITS[1])),
              joint(prefix + "joint_2", "revolute", prefix + "link_1", prefix + "link_2",
                    (PROXIMAL_LENGTH, 0.0, 0.0), axis=(0.0, -1.0, 0.0), limits=limits(FINGER_LIMITS[2])),
              joint(prefix + "joint_3", "revolute", prefix + "link_2", prefix + "link_3",
                    (MIDDLE_LENGTH, 0.0, 0.0), axis=(0.0, -1.0, 0.0), limits=limits(FINGER_LIMITS[3])),
              joint(name + "_tip_joint", "fixed", prefix + "link_3", name + "_tip",
                    (DISTAL_LENGTH, 0.0, 0.0))]
    return links, joints


def thumb():
    prefix = "thumb_"
    # link_0: the mount from the opposition axis to the abduction axis; a box along that slanted
    # segment, so its inertial frame is rotated with respect to the link frame.
    mount_len = norm(THUMB_MOUNT_OFFSET)
    mount_yaw = rotation_yaw_of(THUMB_MOUNT_OFFSET)
    mount_size = (mount_len, LINK_WIDTH, LINK_WIDTH)
    mount_center = scale(0.5, THUMB_MOUNT_OFFSET)
    mount = link(prefix + "link_0", THUMB_MASSES[0], mount_center, box_inertia(THUMB_MASSES[0], mount_size),
                 [shape("box", mount_size, mount_center, (0.0, 0.0, mount_yaw))],
                 inertial_rpy=(0.0, 0.0, mount_yaw), material="dark")
    links = [mount,
             knuckle_link(prefix + "link_1", THUMB_MASSES[1], THUMB_KNUCKLE_LENGTH),
             phalanx_link(prefix + "link_2", THUMB_MASSES[2], THUMB_PROXIMAL_LENGTH),
             phalanx_link(prefix + "link_3", THUMB_MASSES[3], THUMB_DISTAL_LENGTH),
             tip_link("thumb_tip")]
    # Opposition turns about -x (the palm's long axis): positive opposition lifts the thumb from
    # the palm plane towards the palm normal, and turns its pad towards the fingers.
    # Abduction turns about the thumb's pad normal (+z of link_1): positive abduction swings the
    # thumb towards the fingers. Flexions turn about -y.
    joints = [joint(prefix + "joint_0", "revolute", "palm", prefix + "link_0", THUMB_BASE,
                    axis=(-1.0, 0.0, 0.0), limits=limits(THUMB_LIMITS[0])),
              joint(prefix + "joint_1", "revolute", prefix + "link_0", prefix + "link_1",
                    THUMB_MOUNT_OFFSET, (0.0, 0.0, -THUMB_REST_ANGLE), (0.0, 0.0, 1.0),
                    limits(THUMB_LIMITS[1])),
              joint(prefix + "joint_2", "revolute", prefix + "link_1", prefix + "link_2",
                    (THUMB_KNUCKLE_LENGTH, 0.0, 0.0), axis=(0.0, -1.0, 0.0), limits=limits(THUMB_LIMITS[2])),
              joint(prefix + "joint_3", "revolute", prefix + "link_2", prefix + "link_3",
                    (THUMB_PROXIMAL_LENGTH, 0.0, 0.0), axis=(0.0, -1.0, 0.0), limits=limits(THUMB_LIMITS[3])),
              joint("thumb_tip_joint", "fixed", prefix + "link_3", "thumb_tip",
                    (THUMB_DISTAL_LENGTH, 0.0, 0.0))]
    return links, joints


def right_hand_model():
    links, joints = [palm_link()], []
    for name, y, splay in FINGERS:
        l, j = finger(name, y, splay)
        links += l
        joints += j
    l, j = thumb()
    return {"links": links + l, "joints": joints + j}


def mirrored(model):
    """Reflection through the palm's x-z plane (M = diag(1, -1, 1)).

    Every frame X maps to M X M, so a point p maps to M p and with the SAME joint values the
    left hand is the mirror image of the right. Per element: xyz -> (x, -y, z); rpy (roll, pitch,
    yaw) -> (-roll, pitch, -yaw), because M Rz(a) M = Rz(-a), M Ry(a) M = Ry(a), M Rx(a) M =
    Rx(-a); a rotation axis is a pseudo-vector, a -> -M a = (-ax, ay, -az), which keeps positive
    flexion closing the digits; an inertia tensor I -> M I M (ixy and iyz change sign). Primitive
    shapes are symmetric in their own frames, so mirroring their poses mirrors them exactly.
    """
    def p(v):
        return (v[0], -v[1], v[2])

    def r(v):
        return (-v[0], v[1], -v[2])

    links = []
    for ln in model["links"]:
        i = ln["inertia"]
        inertia = tuple(tuple(i[a][b] * (MIRROR[a][a] * MIRROR[b][b]) for b in range(3)) for a in range(3))
        links.append(dict(ln, com=p(ln["com"]), inertial_rpy=r(ln["inertial_rpy"]), inertia=inertia,
                          shapes=[dict(s, xyz=p(s["xyz"]), rpy=r(s["rpy"])) for s in ln["shapes"]]))
    joints = [dict(jt, xyz=p(jt["xyz"]), rpy=r(jt["rpy"]), axis=None if jt["axis"] is None else r(jt["axis"]))
              for jt in model["joints"]]
    return {"links": links, "joints": joints}


# ---------------------------------------------------------------------------------------------
# URDF text. Deterministic formatting so that regeneration is byte-identical.
# ---------------------------------------------------------------------------------------------


def fmt(x):
    s = "%.12g" % x
    return "0" if s in ("-0", "0") else s


def vec(v):
    return " ".join(fmt(x) for x in v)


MATERIALS = {"grey": (0.75, 0.75, 0.78, 1.0), "dark": (0.2, 0.2, 0.22, 1.0), "tip": (0.95, 0.95, 0.95, 1.0)}


def geometry_xml(s):
    if s["kind"] == "box":
        return '<box size="%s"/>' % vec(s["dims"])
    if s["kind"] == "cylinder":
        return '<cylinder radius="%s" length="%s"/>' % (fmt(s["dims"][0]), fmt(s["dims"][1]))
    if s["kind"] == "sphere":
        return '<sphere radius="%s"/>' % fmt(s["dims"][0])
    raise ValueError("unknown shape kind " + s["kind"])


def urdf_text(model, side):
    pre = side + "_"
    out = ['<?xml version="1.0"?>',
           "<!-- Generated by assets/hands/generate_hands.py; do not edit by hand. -->",
           "<!-- %s hand: palm frame +x towards the fingers, +z palm normal out of the grasping face, -->" %
           side.capitalize(),
           "<!-- origin at the centre of the grasping face; SI units. See assets/hands/README.md. -->",
           '<robot name="%s_hand">' % side]
    for name, rgba in MATERIALS.items():
        out.append('  <material name="%s"><color rgba="%s"/></material>' % (name, vec(rgba)))
    for ln in model["links"]:
        i = ln["inertia"]
        out.append('  <link name="%s%s">' % (pre, ln["name"]))
        out.append("    <inertial>")
        out.append('      <origin xyz="%s" rpy="%s"/>' % (vec(ln["com"]), vec(ln["inertial_rpy"])))
        out.append('      <mass value="%s"/>' % fmt(ln["mass"]))
        out.append('      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>' %
                   (fmt(i[0][0]), fmt(i[0][1]), fmt(i[0][2]), fmt(i[1][1]), fmt(i[1][2]), fmt(i[2][2])))
        out.append("    </inertial>")
        for tag in ("visual", "collision"):
            for s in ln["shapes"]:
                out.append("    <%s>" % tag)
                out.append('      <origin xyz="%s" rpy="%s"/>' % (vec(s["xyz"]), vec(s["rpy"])))
                out.append("      <geometry>%s</geometry>" % geometry_xml(s))
                if tag == "visual":
                    out.append('      <material name="%s"/>' % ln["material"])
                out.append("    </%s>" % tag)
        out.append("  </link>")
    for jt in model["joints"]:
        out.append('  <joint name="%s%s" type="%s">' % (pre, jt["name"], jt["kind"]))
        out.append('    <parent link="%s%s"/>' % (pre, jt["parent"]))
        out.append('    <child link="%s%s"/>' % (pre, jt["child"]))
        out.append('    <origin xyz="%s" rpy="%s"/>' % (vec(jt["xyz"]), vec(jt["rpy"])))
        if jt["axis"] is not None:
            out.append('    <axis xyz="%s"/>' % vec(jt["axis"]))
        if jt["limits"] is not None:
            lim = jt["limits"]
            out.append('    <limit lower="%s" upper="%s" effort="%s" velocity="%s"/>' %
                       (fmt(lim["lower"]), fmt(lim["upper"]), fmt(lim["effort"]), fmt(lim["velocity"])))
        out.append("  </joint>")
    out.append("</robot>")
    return "\n".join(out) + "\n"


def describe(side):
    """What the generator states about one hand, in the terms of `bigrasp hand-info --json`:
    fingers (name, tip link, tip radius, the movable joints to the tip), movable joints (limits,
    effort), link masses and the total mass. Taken from the model, not from the written file."""
    model = right_hand_model() if side == "right" else mirrored(right_hand_model())
    pre = side + "_"
    parent_joint = {jt["child"]: jt for jt in model["joints"]}
    fingers = []
    for name in [f[0] for f in FINGERS] + ["thumb"]:
        chain, link_name = [], name + "_tip"
        while link_name in parent_joint:
            jt = parent_joint[link_name]
            if jt["kind"] != "fixed":
                chain.insert(0, pre + jt["name"])
            link_name = jt["parent"]
        fingers.append({"name": name, "link": pre + name + "_tip", "tip_radius_m": TIP_RADIUS,
                        "joints": chain})
    joints = [{"name": pre + jt["name"], "lower": jt["limits"]["lower"], "upper": jt["limits"]["upper"],
               "effort": jt["limits"]["effort"]} for jt in model["joints"] if jt["kind"] != "fixed"]
    links = {pre + ln["name"]: ln["mass"] for ln in model["links"]}
    return {"fingers": fingers, "joints": joints, "links": links,
            "total_mass_kg": sum(ln["mass"] for ln in model["links"])}


def write_all(out_dir):
    right = right_hand_model()
    files = {"right_hand.urdf": urdf_text(right, "right"), "left_hand.urdf": urdf_text(mirrored(right), "left")}
    for name, text in files.items():
        with open(os.path.join(out_dir, name), "w", encoding="utf-8", newline="\n") as f:
            f.write(text)
    return sorted(files)


# ---------------------------------------------------------------------------------------------
# Checks on the written files, parsed back with xml.etree (independent of the model above).
# ---------------------------------------------------------------------------------------------


class CheckError(Exception):
    pass


def require(cond, what):
    if not cond:
        raise CheckError(what)


def floats(text, n):
    vals = [float(t) for t in text.split()]
    require(len(vals) == n, "expected %d numbers in %r" % (n, text))
    return tuple(vals)


def parse_origin(elem):
    o = elem.find("origin") if elem is not None else None
    if o is None:
        return (0.0, 0.0, 0.0), IDENTITY
    return floats(o.get("xyz", "0 0 0"), 3), rpy_matrix(floats(o.get("rpy", "0 0 0"), 3))


def symmetric_eigenvalues(a):
    """Eigenvalues of a symmetric 3x3 matrix, ascending (cyclic Jacobi rotations)."""
    m = [list(row) for row in a]
    for _ in range(50):
        off = m[0][1] ** 2 + m[0][2] ** 2 + m[1][2] ** 2
        if off <= 1e-30 * (m[0][0] ** 2 + m[1][1] ** 2 + m[2][2] ** 2):
            break
        for p, q in ((0, 1), (0, 2), (1, 2)):
            if m[p][q] == 0.0:
                continue
            theta = (m[q][q] - m[p][p]) / (2.0 * m[p][q])
            t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
            c = 1.0 / math.sqrt(t * t + 1.0)
            s = t * c
            for k in range(3):  # columns
                mkp, mkq = m[k][p], m[k][q]
                m[k][p], m[k][q] = c * mkp - s * mkq, s * mkp + c * mkq
            for k in range(3):  # rows
                mpk, mqk = m[p][k], m[q][k]
                m[p][k], m[q][k] = c * mpk - s * mqk, s * mpk + c * mqk
    return sorted(m[i][i] for i in range(3))


def check_inertia(name, mass, inertia):
    """Positive definite and the principal moments satisfy the triangle inequality."""
    require(mass > 0.0, "link %s: mass %g is not positive" % (name, mass))
    i = inertia
    minors = (i[0][0], i[0][0] * i[1][1] - i[0][1] ** 2,
              i[0][0] * (i[1][1] * i[2][2] - i[1][2] ** 2) - i[0][1] * (i[0][1] * i[2][2] - i[1][2] * i[0][2]) +
              i[0][2] * (i[0][1] * i[1][2] - i[1][1] * i[0][2]))
    require(all(m > 0.0 for m in minors), "link %s: inertia not positive definite (minors %s)" % (name, minors))
    l1, l2, l3 = symmetric_eigenvalues(i)
    # A rigid body has l1 + l2 >= l3 exactly (equality for a lamina); the slack is the rounding of
    # the 12 significant digits the URDF stores, relative to the moments.
    require(l1 + l2 >= l3 * (1.0 - 1e-9), "link %s: principal moments %g %g %g violate the triangle "
            "inequality" % (name, l1, l2, l3))


def load_urdf(path):
    """Parses a URDF into links / joints dictionaries and checks that it is one tree."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise CheckError("%s: malformed XML: %s" % (path, e))
    require(root.tag == "robot", "%s: root element is <%s>, not <robot>" % (path, root.tag))
    links, joints = {}, {}
    for le in root.findall("link"):
        name = le.get("name")
        require(name not in links, "%s: duplicate link %s" % (path, name))
        ie = le.find("inertial")
        require(ie is not None, "%s: link %s has no <inertial>" % (path, name))
        com, r_in = parse_origin(ie)
        t = ie.find("inertia")
        i = {k: float(t.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        inertia = ((i["ixx"], i["ixy"], i["ixz"]), (i["ixy"], i["iyy"], i["iyz"]), (i["ixz"], i["iyz"], i["izz"]))
        mass = float(ie.find("mass").get("value"))
        check_inertia(name, mass, inertia)
        shapes = []
        for ce in le.findall("collision"):
            xyz, rot = parse_origin(ce)
            g = list(ce.find("geometry"))
            require(len(g) == 1, "%s: link %s collision needs exactly one geometry" % (path, name))
            dims = [float(v) for k in ("size", "radius", "length") if g[0].get(k) for v in g[0].get(k).split()]
            require(dims and all(d > 0.0 for d in dims), "%s: link %s has a degenerate %s" % (path, name, g[0].tag))
            shapes.append((g[0].tag, tuple(dims), xyz, rot))
        require(shapes, "%s: link %s has no collision geometry" % (path, name))
        links[name] = {"mass": mass, "com": com, "R_in": r_in, "inertia": inertia, "shapes": shapes}
    children = set()
    for je in root.findall("joint"):
        name = je.get("name")
        require(name not in joints, "%s: duplicate joint %s" % (path, name))
        parent, child = je.find("parent").get("link"), je.find("child").get("link")
        require(parent in links and child in links, "%s: joint %s names a missing link" % (path, name))
        require(child not in children, "%s: link %s has two parent joints" % (path, child))
        children.add(child)
        xyz, rot = parse_origin(je)
        kind = je.get("type")
        jt = {"name": name, "type": kind, "parent": parent, "child": child, "xyz": xyz, "R": rot}
        if kind == "revolute":
            jt["axis"] = floats(je.find("axis").get("xyz"), 3)
            lim = je.find("limit")
            require(lim is not None, "%s: joint %s has no <limit>" % (path, name))
            jt["lower"], jt["upper"] = float(lim.get("lower")), float(lim.get("upper"))
            jt["effort"], jt["velocity"] = float(lim.get("effort")), float(lim.get("velocity"))
        else:
            require(kind == "fixed", "%s: joint %s has unexpected type %s" % (path, name, kind))
        joints[name] = jt
    roots = [n for n in links if n not in children]
    require(len(roots) == 1, "%s: expected one root link, found %s" % (path, roots))
    # Every link reachable from the root (no cycles, no islands).
    seen, stack = set(), [roots[0]]
    while stack:
        n = stack.pop()
        require(n not in seen, "%s: cycle at link %s" % (path, n))
        seen.add(n)
        stack += [j["child"] for j in joints.values() if j["parent"] == n]
    require(len(seen) == len(links), "%s: links not connected to the root: %s" % (path, set(links) - seen))
    return {"root": roots[0], "links": links, "joints": joints}


def forward_kinematics(urdf, q):
    """World (= root link frame) pose (R, p) of every link for joint values q (dict by name)."""
    poses = {urdf["root"]: (IDENTITY, (0.0, 0.0, 0.0))}
    stack = [urdf["root"]]
    while stack:
        parent = stack.pop()
        r_wp, p_wp = poses[parent]
        for jt in urdf["joints"].values():
            if jt["parent"] != parent:
                continue
            r = mat_mul(r_wp, jt["R"])
            p = add(p_wp, mat_vec(r_wp, jt["xyz"]))
            if jt["type"] == "revolute":
                r = mat_mul(r, axis_angle(jt["axis"], q[jt["name"]]))
            poses[jt["child"]] = (r, p)
            stack.append(jt["child"])
    return poses


def world_features(urdf, q):
    """Per link: frame pose, world centre of mass, world inertia, world collision shape poses."""
    feats = {}
    for name, (r, p) in forward_kinematics(urdf, q).items():
        ln = urdf["links"][name]
        r_in = mat_mul(r, ln["R_in"])
        inertia_w = mat_mul(r_in, mat_mul(ln["inertia"], transpose(r_in)))
        shapes = [(kind, dims, mat_mul(r, rot), add(p, mat_vec(r, xyz))) for kind, dims, xyz, rot in ln["shapes"]]
        feats[name] = {"R": r, "p": p, "com": add(p, mat_vec(r, ln["com"])), "I": inertia_w, "shapes": shapes}
    return feats


def mirror_pose(r, p):
    return mat_mul(MIRROR, mat_mul(r, MIRROR)), mat_vec(MIRROR, p)


def max_abs_diff(a, b):
    if isinstance(a, (tuple, list)):
        return max(max_abs_diff(x, y) for x, y in zip(a, b))
    return abs(a - b)


DIGITS = ("index", "middle", "ring", "thumb")


def check_hand(urdf, side):
    pre = side + "_"
    revolute = [j for j in urdf["joints"].values() if j["type"] == "revolute"]
    require(len(revolute) == 16, "%s hand: %d revolute joints, expected 16" % (side, len(revolute)))
    require(urdf["root"] == pre + "palm", "%s hand: root link is %s" % (side, urdf["root"]))
    for j in revolute:
        require(j["name"].startswith(pre), "joint %s lacks the %s prefix" % (j["name"], pre))
        require(j["effort"] == EFFORT_LIMIT, "joint %s: effort %g != %g" % (j["name"], j["effort"], EFFORT_LIMIT))
        require(j["velocity"] > 0.0 and j["lower"] < j["upper"], "joint %s: bad limits" % j["name"])
    for d in DIGITS:
        tip = urdf["links"].get(pre + d + "_tip")
        require(tip is not None, "%s hand: no link %s_tip" % (side, pre + d))
        kinds = [s[0] for s in tip["shapes"]]
        require(kinds == ["sphere"] and abs(tip["shapes"][0][1][0] - TIP_RADIUS) < 1e-15,
                "%s_tip must carry one sphere of radius %g" % (pre + d, TIP_RADIUS))
        # The tip sphere is centred on the tip link's origin.
        require(norm(tip["shapes"][0][2]) == 0.0, "%s_tip: sphere not at the link origin" % (pre + d))
        for k in range(4):
            require(pre + d + "_joint_%d" % k in urdf["joints"], "missing joint %s_joint_%d" % (pre + d, k))


def random_q(urdf, rng):
    return {n: rng.uniform(j["lower"], j["upper"]) for n, j in sorted(urdf["joints"].items())
            if j["type"] == "revolute"}


def check_mirror(right, left, seed=7, samples=20):
    """left(q) == M right(q) M for every link frame, centre of mass, inertia and collision shape."""
    rng = random.Random(seed)
    worst = 0.0
    for s in range(samples):
        q_r = random_q(right, rng) if s else {n: 0.0 for n in random_q(right, rng)}
        q_l = {"left_" + n[len("right_"):]: v for n, v in q_r.items()}
        fr, fl = world_features(right, q_r), world_features(left, q_l)
        require(sorted("left_" + n[len("right_"):] for n in fr) == sorted(fl), "link names do not mirror")
        for name, a in fr.items():
            b = fl["left_" + name[len("right_"):]]
            rm, pm = mirror_pose(a["R"], a["p"])
            im = mat_mul(MIRROR, mat_mul(a["I"], MIRROR))
            worst = max(worst, max_abs_diff(rm, b["R"]), max_abs_diff(pm, b["p"]),
                        max_abs_diff(mat_vec(MIRROR, a["com"]), b["com"]), max_abs_diff(im, b["I"]) / 1e-4)
            for sa, sb in zip(a["shapes"], b["shapes"]):
                rs, ps = mirror_pose(sa[2], sa[3])
                require(sa[0] == sb[0] and sa[1] == sb[1], "shape of %s does not mirror" % name)
                worst = max(worst, max_abs_diff(rs, sb[2]), max_abs_diff(ps, sb[3]))
    # The files store 12 significant digits; a chain of 6 frames amplifies the rounding of ~1e-13 m
    # and ~1e-12 rad by at most a few link lengths, far below 1e-10. Inertias (~1e-5 kg m^2) are
    # compared relative to 1e-4 kg m^2.
    require(worst < 1e-10, "mirror relation violated by %g" % worst)
    return worst


def check_closing(urdf, side):
    """Positive flexion curls every finger towards the palm normal; thumb flexion towards the
    palm's sagittal plane once the thumb is opposed; positive opposition lifts the thumb."""
    pre = side + "_"
    h = 1e-6
    q0 = {n: 0.0 for n in random_q(urdf, random.Random(0))}
    q0[pre + "thumb_joint_0"] = 1.2
    q0[pre + "thumb_joint_1"] = 0.5
    base = world_features(urdf, q0)
    for d in DIGITS:
        tip = pre + d + "_tip"
        for k in (1, 2, 3) if d != "thumb" else (0, 2, 3):
            q = dict(q0)
            q[pre + d + "_joint_%d" % k] += h
            moved = sub(world_features(urdf, q)[tip]["p"], base[tip]["p"])
            if d != "thumb" or k == 0:
                require(moved[2] > 0.0, "%s_joint_%d: positive motion does not move the tip to +z" % (pre + d, k))
            else:
                require(abs(base[tip]["p"][1] + moved[1]) < abs(base[tip]["p"][1]),
                        "%s_joint_%d: thumb flexion does not close towards the fingers" % (pre + d, k))


def check_files(directory):
    right = load_urdf(os.path.join(directory, "right_hand.urdf"))
    left = load_urdf(os.path.join(directory, "left_hand.urdf"))
    check_hand(right, "right")
    check_hand(left, "left")
    check_closing(right, "right")
    check_closing(left, "left")
    return check_mirror(right, left)


def compare_regenerated(directory):
    with tempfile.TemporaryDirectory() as tmp:
        names = write_all(tmp)
        for name in names:
            with open(os.path.join(tmp, name), encoding="utf-8") as f:
                fresh = f.read()
            path = os.path.join(directory, name)
            require(os.path.exists(path), "%s is missing; run %s" % (path, sys.argv[0]))
            with open(path, encoding="utf-8") as f:
                old = f.read()
            if fresh != old:
                diff = "".join(list(difflib.unified_diff(old.splitlines(True), fresh.splitlines(True), path,
                                                         "regenerated"))[:40])
                raise CheckError("%s differs from the generator's output; rerun %s\n%s" % (path, sys.argv[0], diff))


# ---------------------------------------------------------------------------------------------
# Design check: can one hand touch the task objects with all four digits? (--grasp-check)
# Each digit closes from a few abduction/opposition settings along fixed joint-space directions
# until its tip sphere touches the object, while sample points on its phalanx axes stay at least
# half a link width (9.8 mm) outside it; the contact is bisected to 0.05 mm along the closing
# path. The left hand needs no search of its own: mirroring a right-hand placement through the
# world x-z plane gives the left hand's placement with the same joint values, and both objects
# are symmetric under that mirror.
# ---------------------------------------------------------------------------------------------

RUGBY_SEMI_AXES = (0.14, 0.09, 0.09)  # m, long axis x
# The bottle's body (assets/objects: 165 mm of its 250 mm, below the shoulder) as a rounded box in
# the bottle's frame (origin at the bounding-box centre); the shoulder, neck and cap above it
# are left out, so placements keep every contact on the body (z <= BOTTLE_BODY_TOP).
BOTTLE_HALF, BOTTLE_EDGE_RADIUS = (0.045, 0.075, 0.0825), 0.02  # m
BOTTLE_BODY_CENTER_Z, BOTTLE_BODY_TOP = -0.0425, 0.040  # m


def ellipsoid_distance(p, axes=RUGBY_SEMI_AXES):
    """Exact distance outside (the root t >= 0 of sum (a x / (a^2 + t))^2 = 1 by bisection);
    inside, the first-order estimate g / |grad g| (only its sign is used)."""
    g = sum((x / a) ** 2 for x, a in zip(p, axes))
    if g <= 1.0:
        s = math.sqrt(g)
        grad = norm(tuple(x / (a * a) / max(s, 1e-12) for x, a in zip(p, axes)))
        return (s - 1.0) / grad
    lo, hi = 0.0, math.sqrt(sum((a * x) ** 2 for x, a in zip(p, axes)))
    for _ in range(80):
        t = 0.5 * (lo + hi)
        if sum((a * x / (a * a + t)) ** 2 for x, a in zip(p, axes)) > 1.0:
            lo = t
        else:
            hi = t
    t = 0.5 * (lo + hi)
    return norm(tuple(x - a * a * x / (a * a + t) for x, a in zip(p, axes)))


def rounded_box_distance(p, half=BOTTLE_HALF, r=BOTTLE_EDGE_RADIUS):
    p = (p[0], p[1], p[2] - BOTTLE_BODY_CENTER_Z)
    q = tuple(abs(x) - h + r for x, h in zip(p, half))
    return norm(tuple(max(c, 0.0) for c in q)) + min(max(q), 0.0) - r


def placement(x_w, z_w, p_w):
    """Palm pose from the world directions of the palm's +x (fingers) and +z (normal)."""
    y_w = (z_w[1] * x_w[2] - z_w[2] * x_w[1], z_w[2] * x_w[0] - z_w[0] * x_w[2], z_w[0] * x_w[1] - z_w[1] * x_w[0])
    return tuple(tuple(v[i] for v in (x_w, y_w, z_w)) for i in range(3)), p_w


S2 = math.sqrt(0.5)
# (label, distance function, R_WP, p_WP): right hand, object at the world origin.
GRASP_PLACEMENTS = (
    ("rugby: palm 10 mm off the side, fingers around the round section", ellipsoid_distance,
     *placement((0.0, 0.0, 1.0), (0.0, -1.0, 0.0), (0.0, 0.10, 0.0))),
    ("rugby: palm 10 mm off the side, fingers along the long axis", ellipsoid_distance,
     *placement((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.10, 0.0))),
    ("rugby: palm 10 mm off the side, fingers diagonal", ellipsoid_distance,
     *placement((S2, 0.0, S2), (0.0, -1.0, 0.0), (0.0, 0.10, 0.0))),
    ("bottle: palm 6 mm off the 90 mm side, fingers diagonal over the edge", rounded_box_distance,
     *placement((S2, 0.0, -S2), (0.0, -1.0, 0.0), (0.0, 0.081, -0.03))),
    ("bottle: palm 6 mm off the 90 mm side, fingers across the depth", rounded_box_distance,
     *placement((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (-0.01, 0.081, -0.0425))),
    ("bottle: palm 6 mm off the 150 mm side, fingers across the width", rounded_box_distance,
     *placement((0.0, -1.0, 0.0), (-1.0, 0.0, 0.0), (0.051, 0.0, -0.0425))),
)


def digit_chain(urdf, pre, digit):
    """Joints from the palm to the digit's tip, in order."""
    chain, link = [], pre + digit + "_tip"
    while link != urdf["root"]:
        jt = next(j for j in urdf["joints"].values() if j["child"] == link)
        chain.append(jt)
        link = jt["parent"]
    return chain[::-1]


def chain_points(chain, q, r_wp, p_wp):
    """World tip centre and sample points on the phalanx axes (links after the first joint)."""
    r, p = r_wp, p_wp
    samples = []
    for k, jt in enumerate(chain):
        p_next = add(p, mat_vec(r, jt["xyz"]))
        if k >= 2:  # the segment of the link between joints k-1 and k (the palm-side mount excluded)
            samples += [add(scale(1.0 - f, p), scale(f, p_next)) for f in (0.0, 0.5, 1.0)]
        r, p = mat_mul(r, jt["R"]), p_next
        if jt["type"] == "revolute":
            r = mat_mul(r, axis_angle(jt["axis"], q[jt["name"]]))
    return p, samples


def close_digit(urdf, pre, digit, distance, r_wp, p_wp, accept=lambda tip: True):
    chain = digit_chain(urdf, pre, digit)
    joints = [j for j in chain if j["type"] == "revolute"]
    clearance = 0.5 * LINK_WIDTH
    if digit == "thumb":
        settings = [(a0, a1) for a0 in (0.3, 0.6, 0.9, 1.2, 1.5) for a1 in (0.0, 0.4, 0.8)]
        directions = [(0.0, 0.0, 1.0, 1.0), (0.0, 0.0, 1.0, 0.5), (0.0, 0.0, 0.5, 1.0)]
    else:
        settings = [(a0, None) for a0 in (0.0, -0.25, 0.25, -0.47, 0.47)]
        directions = [(0.0, 1.0, 1.0, 1.0), (0.0, 1.0, 0.5, 0.3), (0.0, 0.5, 1.0, 1.0), (0.0, 1.0, 0.2, 0.2)]

    def q_at(base, w, s):
        q = {}
        for k, j in enumerate(joints):
            v = base[k] + s * w[k]
            q[j["name"]] = min(j["upper"], max(j["lower"], v))
        return q

    def state(base, w, s):
        tip, samples = chain_points(chain, q_at(base, w, s), r_wp, p_wp)
        blocked = min(distance(x) for x in samples) < clearance
        return distance(tip) - TIP_RADIUS, blocked, tip

    for a0, a1 in settings:
        base = [a0, 0.0 if a1 is None else a1, 0.0, 0.0]
        for w in directions:
            steps = 48
            s_prev = 0.0
            gap, blocked, _ = state(base, w, 0.0)
            if blocked or gap <= 0.0:
                continue
            for n in range(1, steps + 1):
                s = 1.8 * n / steps
                gap, blocked, _ = state(base, w, s)
                if blocked:
                    break
                if gap <= 0.0:
                    lo, hi = s_prev, s
                    while True:  # bisect the first touch along the path
                        mid = 0.5 * (lo + hi)
                        g_mid, b_mid, tip = state(base, w, mid)
                        if g_mid > 0.0:
                            lo = mid
                        else:
                            hi = mid
                        g_hi, b_hi, tip = state(base, w, hi)
                        if abs(g_hi) < 5e-5 or hi - lo < 1e-9:
                            break
                    if not b_hi and accept(tip):
                        return q_at(base, w, hi), tip
                    break
                s_prev = s
    return None, None


def grasp_check(directory):
    urdf = load_urdf(os.path.join(directory, "right_hand.urdf"))
    failures = 0
    for label, distance, r_wp, p_wp in GRASP_PLACEMENTS:
        print(label)
        print("  palm x_W %s  z_W %s  p_WP %s" % (vec(tuple(r_wp[i][0] for i in range(3))),
                                                 vec(tuple(r_wp[i][2] for i in range(3))), vec(p_wp)))
        for d in DIGITS:
            # On the bottle, a tip centre above the body's top would touch where the real bottle
            # has its shoulder, which the rounded box leaves out.
            accept = (lambda tip: tip[2] <= BOTTLE_BODY_TOP) if distance is rounded_box_distance else (lambda tip: True)
            q, tip = close_digit(urdf, "right_", d, distance, r_wp, p_wp, accept)
            if q is None:
                failures += 1
                print("  %-6s NO CONTACT" % d)
            else:
                print("  %-6s tip centre %s  q %s" % (d, " ".join("%.4f" % c for c in tip),
                                                      " ".join("%.3f" % q[k] for k in sorted(q))))
    return failures


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=here, help="directory to write the URDFs into (default: beside this script)")
    ap.add_argument("--check", action="store_true",
                    help="regenerate into a temp dir, compare with the files in --out, validate them")
    ap.add_argument("--grasp-check", action="store_true",
                    help="design check: all four digits of the right hand reach the rugby ball and the bottle "
                         "from each placement in GRASP_PLACEMENTS (exit 1 otherwise)")
    ap.add_argument("--describe", choices=("right", "left"),
                    help="print what the generator states about that hand as JSON (fingers, joints, "
                         "link masses, total mass), to compare with `bigrasp hand-info --json`")
    args = ap.parse_args()
    if args.describe:
        print(json.dumps(describe(args.describe), indent=1, sort_keys=True))
        return 0
    if args.grasp_check:
        failures = grasp_check(args.out)
        print("grasp check: %s" % ("all digits touch in every placement" if not failures else
                                   "%d digit(s) without contact" % failures))
        return 1 if failures else 0
    if not args.check:
        for name in write_all(args.out):
            print("wrote", os.path.join(args.out, name))
        return 0
    try:
        compare_regenerated(args.out)
        worst = check_files(args.out)
    except CheckError as e:
        print("generate_hands.py --check FAILED: %s" % e, file=sys.stderr)
        return 1
    print("generate_hands.py --check: files up to date; trees, limits and inertias valid; "
          "mirror relation holds to %.1e" % worst)
    return 0


if __name__ == "__main__":
    sys.exit(main())
