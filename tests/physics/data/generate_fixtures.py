#!/usr/bin/env python3
"""Writes the URDF-loader and mesh-loader test fixtures under tests/physics/data/.

  allegro_style_description/   a ROS-style hand description package (package.xml, urdf/, meshes/)
                               written the way public hand descriptions are: base_link,
                               link_0.0 ... link_15.0, link_3.0_tip ..., joint_0.0 ... joint_15.0,
                               package:// visual and collision meshes (binary and ASCII STL, one
                               in millimetres with a scale), rpy inertial frames, non-unit axes,
                               <transmission> and <gazebo> blocks. Allegro hand dimensions.
  urdf/                        good models: pendulum_rotated_inertia.urdf, prismatic_slider.urdf
  bad/                         one defect per file, for error-message tests
  meshes/                      tetrahedron (OBJ, binary STL, ASCII STL), a quad cube OBJ in the
                               v/vt/vn syntax, an OBJ without triangles, a non-manifold OBJ and
                               an open one
  expected.json                reference values for the good models, computed here from the
                               URDF text as written: per link mass, centre of mass, inertia about
                               it in link axes and principal moments; per joint unit axis and
                               limits; link frame poses (URDF link frames, not centre-of-mass
                               frames) in the root frame at several joint vectors.

  generate_fixtures.py             rewrite everything
  generate_fixtures.py --check     regenerate into a temp dir, require byte equality with the
                                   checked-in files, and validate the good files
Python 3 standard library only; the small linear algebra comes from assets/hands/generate_hands.py.
"""

import argparse
import filecmp
import json
import math
import os
import struct
import sys
import tempfile
import xml.etree.ElementTree as ET

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True  # keep the source tree clean of __pycache__
sys.path.insert(0, os.path.join(HERE, "..", "..", "..", "assets", "hands"))
import generate_hands as la  # noqa: E402  (linear algebra, inertia checks)

PACKAGE = "allegro_style_description"


def fmt(x):
    s = "%.12g" % x
    return "0" if s in ("-0", "0") else s


def vec(v):
    return " ".join(fmt(x) for x in v)


def rounded(x):
    """12 significant digits: regenerated numbers stay byte-identical across libm versions."""
    if isinstance(x, (list, tuple)):
        return [rounded(v) for v in x]
    if isinstance(x, dict):
        return {k: rounded(v) for k, v in x.items()}
    if isinstance(x, float):
        v = float("%.12g" % x)
        return 0.0 if v == 0.0 else v
    return x


# ---------------------------------------------------------------------------------------------
# Triangle meshes: (vertices, triangles) with outward counter-clockwise triangles.
# ---------------------------------------------------------------------------------------------


def box_mesh(lo, hi):
    v = [(x, y, z) for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])]
    # vertex index = 4 ix + 2 iy + iz
    quads = ((0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3))
    tris = []
    for a, b, c, d in quads:
        tris += [(a, b, c), (a, c, d)]
    return v, tris


def icosphere(radius, center=(0.0, 0.0, 0.0), subdivisions=1):
    t = (1.0 + math.sqrt(5.0)) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t), (0, -1, -t), (0, 1, -t),
             (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    verts = [la.scale(1.0 / la.norm(v), v) for v in verts]
    tris = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
            (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5), (2, 4, 11),
            (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        cache, new = {}, []

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = la.scale(0.5, la.add(verts[a], verts[b]))
                verts.append(la.scale(1.0 / la.norm(m), m))
                cache[key] = len(verts) - 1
            return cache[key]
        for a, b, c in tris:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        tris = new
    return [la.add(center, la.scale(radius, v)) for v in verts], tris


def facet_normal(a, b, c):
    n = cross(la.sub(b, a), la.sub(c, a))
    ln = la.norm(n)
    return la.scale(1.0 / ln, n)


def cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def binary_stl(verts, tris, header):
    out = [header.encode("ascii").ljust(80, b" ")[:80], struct.pack("<I", len(tris))]
    for t in tris:
        a, b, c = (verts[i] for i in t)
        out.append(struct.pack("<12fH", *(facet_normal(a, b, c) + a + b + c), 0))
    return b"".join(out)


def ascii_stl(verts, tris, name):
    out = ["solid %s" % name]
    for t in tris:
        a, b, c = (verts[i] for i in t)
        out.append("  facet normal %s" % " ".join("%.6e" % x for x in facet_normal(a, b, c)))
        out.append("    outer loop")
        for p in (a, b, c):
            out.append("      vertex %s" % " ".join("%.6e" % x for x in p))
        out.append("    endloop")
        out.append("  endfacet")
    out.append("endsolid %s" % name)
    return ("\n".join(out) + "\n").encode("ascii")


def obj_bytes(verts, tris, comment):
    out = ["# %s" % line for line in comment.split("\n")]
    out += ["v %s" % vec(v) for v in verts]
    out += ["f %d %d %d" % (a + 1, b + 1, c + 1) for a, b, c in tris]
    return ("\n".join(out) + "\n").encode("ascii")


# ---------------------------------------------------------------------------------------------
# The Allegro-style package.
# ---------------------------------------------------------------------------------------------

W = 0.0196  # m, finger link thickness
FINGER_LENGTHS = (0.0164, 0.054, 0.0384, 0.0267)  # knuckle, proximal, middle, distal (Allegro)
TIP_RADIUS = 0.012
# Thumb joint offsets of the Allegro hand: joint_13 in link_12, joint_14 in link_13, ...
THUMB_OFFSETS = ((-0.027, 0.005, 0.0399), (0.0, 0.0, 0.0177), (0.0, 0.0, 0.0514), (0.0, 0.0, 0.0423))
FINGER_LIMITS = ((-0.47, 0.47), (-0.196, 1.61), (-0.174, 1.709), (-0.227, 1.618))
THUMB_LIMITS = ((0.263, 1.396), (-0.105, 1.163), (-0.189, 1.644), (-0.162, 1.719))
# Palm box of the description (m): centre and size; its mesh is stored in millimetres.
PALM_CENTER, PALM_SIZE = (-0.0093, 0.0, -0.0475), (0.0408, 0.113, 0.095)


def segment_box(offset, pad=0.5 * W):
    """Axis-aligned box around the segment from the origin to `offset`, padded by `pad`."""
    lo = tuple(min(0.0, o) - pad for o in offset)
    hi = tuple(max(0.0, o) + pad for o in offset)
    return lo, hi


def allegro_meshes():
    """name -> (bytes, box (lo, hi) in metres or None for a sphere)."""
    meshes = {}
    lo = tuple(c - 0.5 * s for c, s in zip(PALM_CENTER, PALM_SIZE))
    hi = tuple(c + 0.5 * s for c, s in zip(PALM_CENTER, PALM_SIZE))
    v, t = box_mesh(tuple(1000.0 * x for x in lo), tuple(1000.0 * x for x in hi))
    meshes["base_link.stl"] = binary_stl(v, t, "allegro_style base_link, millimetres")
    for k, length in enumerate(FINGER_LENGTHS):
        v, t = box_mesh(*segment_box((0.0, 0.0, length)))
        meshes["link_%d.0.stl" % k] = binary_stl(v, t, "allegro_style link_%d.0, metres" % k)
    for name in ("link_3.0_tip.stl", "link_15.0_tip.stl"):
        v, t = icosphere(TIP_RADIUS)
        meshes[name] = ascii_stl(v, t, name[:-4])
    for k, offset in enumerate(THUMB_OFFSETS):
        v, t = box_mesh(*segment_box(offset))
        name = "link_12.0_right.stl" if k == 0 else "link_%d.0.stl" % (12 + k)
        meshes[name] = binary_stl(v, t, "allegro_style %s, metres" % name[:-4])
        if k == 0:
            # The left hand's thumb base: the mirror image (y -> -y, winding reversed).
            mv = [(x, -y, z) for x, y, z in v]
            mt = [(a, c, b) for a, b, c in t]
            meshes["link_12.0_left.stl"] = binary_stl(mv, mt, "allegro_style link_12.0_left, metres")
    return meshes


def box_inertia(m, lo, hi):
    size = tuple(h - l for h, l in zip(hi, lo))
    return la.box_inertia(m, size), tuple(0.5 * (h + l) for h, l in zip(hi, lo))


def rotate_tensor(r, i):
    return la.mat_mul(r, la.mat_mul(i, la.transpose(r)))


def inertial_xml(mass, com, inertia, rpy=(0.0, 0.0, 0.0)):
    """`inertia` is the tensor in link axes; the URDF stores it in the inertial frame (rpy)."""
    r = la.rpy_matrix(rpy)
    i = rotate_tensor(la.transpose(r), inertia)
    return ['    <inertial>',
            '      <origin xyz="%s" rpy="%s"/>' % (vec(com), vec(rpy)),
            '      <mass value="%s"/>' % fmt(mass),
            '      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>' %
            (fmt(i[0][0]), fmt(i[0][1]), fmt(i[0][2]), fmt(i[1][1]), fmt(i[1][2]), fmt(i[2][2])),
            '    </inertial>']


def mesh_geometry(name, scale=None):
    s = ' scale="%s"' % scale if scale else ""
    return '<mesh filename="package://%s/meshes/%s"%s/>' % (PACKAGE, name, s)


def allegro_link(name, mesh, mass, lo_hi=None, sphere=False, inertial_rpy=(0.0, 0.0, 0.0),
                 visual_rpy=(0.0, 0.0, 0.0), scale=None, material="black"):
    if sphere:
        inertia, com = la.sphere_inertia(mass, TIP_RADIUS), (0.0, 0.0, 0.0)
    else:
        inertia, com = box_inertia(mass, *lo_hi)
    out = ['  <link name="%s">' % name]
    out += ['    <visual>',
            '      <geometry>',
            '        %s' % mesh_geometry(mesh, scale),
            '      </geometry>',
            '      <material name="%s"/>' % material,
            '      <origin rpy="%s" xyz="0 0 0"/>' % vec(visual_rpy),
            '    </visual>',
            '    <collision>',
            '      <geometry>',
            '        %s' % mesh_geometry(mesh, scale),
            '      </geometry>',
            '      <origin rpy="%s" xyz="0 0 0"/>' % vec(visual_rpy),
            '    </collision>']
    out += inertial_xml(mass, com, inertia, inertial_rpy)
    out.append('  </link>')
    return out


def allegro_joint(name, parent, child, xyz, rpy=(0.0, 0.0, 0.0), axis=None, limit=None, kind="revolute"):
    out = ['  <joint name="%s" type="%s">' % (name, kind)]
    if axis is not None:
        out.append('    <axis xyz="%s"/>' % axis)
    if limit is not None:
        out.append('    <limit effort="0.7" lower="%s" upper="%s" velocity="7"/>' % (fmt(limit[0]), fmt(limit[1])))
    out += ['    <parent link="%s"/>' % parent,
            '    <child link="%s"/>' % child,
            '    <origin rpy="%s" xyz="%s"/>' % (vec(rpy), vec(xyz))]
    if kind == "revolute":
        out.append('    <dynamics damping="0.003" friction="0.0"/>')
    out.append('  </joint>')
    return out


def transmission(joint):
    return ['  <transmission name="%s_transmission">' % joint,
            '    <type>transmission_interface/SimpleTransmission</type>',
            '    <joint name="%s">' % joint,
            '      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>',
            '    </joint>',
            '    <actuator name="%s_motor">' % joint,
            '      <mechanicalReduction>1</mechanicalReduction>',
            '    </actuator>',
            '  </transmission>']


def allegro_urdf():
    out = ['<?xml version="1.0" ?>',
           '<!-- =================================================================================== -->',
           '<!-- allegro_style_description: a right hand written in the style of public ROS hand      -->',
           '<!-- descriptions (test fixture of bigrasp, generated by tests/physics/data/              -->',
           '<!-- generate_fixtures.py). Fingers extend along +z of their links; kinematic dimensions  -->',
           '<!-- after the published Allegro hand. Meshes are resolved through package://.            -->',
           '<!-- =================================================================================== -->',
           '<robot name="allegro_style_hand_right">',
           '  <material name="black">',
           '    <color rgba="0.2 0.2 0.2 1"/>',
           '  </material>',
           '  <material name="white">',
           '    <color rgba="0.9 0.9 0.9 1"/>',
           '  </material>',
           '  <!-- ======================== BASE PARAMS ========================= -->']
    palm_lo = tuple(c - 0.5 * s for c, s in zip(PALM_CENTER, PALM_SIZE))
    palm_hi = tuple(c + 0.5 * s for c, s in zip(PALM_CENTER, PALM_SIZE))
    # The palm's inertial frame is rotated: its tensor in the file is non-diagonal.
    out += allegro_link("base_link", "base_link.stl", 0.4154, (palm_lo, palm_hi), inertial_rpy=(0.1, -0.05, 0.2),
                        scale="0.001 0.001 0.001")
    fingers = (("index", 0, (0.0, 0.0435, -0.001542), (-0.0872664626, 0.0, 0.0)),
               ("middle", 4, (0.0, 0.0, 0.0007), (0.0, 0.0, 0.0)),
               ("ring", 8, (0.0, -0.0435, -0.001542), (0.0872664626, 0.0, 0.0)))
    masses = (0.0119, 0.065, 0.0355, 0.0096)
    for label, first, xyz, rpy in fingers:
        out.append('  <!-- ======================== %s FINGER ========================= -->' % label.upper())
        parent = "base_link"
        for k in range(4):
            n = first + k
            child = "link_%d.0" % n
            lo_hi = segment_box((0.0, 0.0, FINGER_LENGTHS[k]))
            # Proximal links carry a rotated inertial frame (yaw only: a square section, so the
            # tensor is the same; pitch-and-yaw on the middle links makes it non-diagonal).
            irpy = (0.0, 0.0, 0.0)
            if k == 1:
                irpy = (0.0, 0.0, 0.7853981634)
            elif k == 2:
                irpy = (0.0, 0.3, 0.6)
            out += allegro_link(child, "link_%d.0.stl" % k, masses[k], lo_hi, inertial_rpy=irpy)
            if k == 0:
                axis = "0 0 0.5" if n == 4 else "0 0 1"  # a non-unit axis on the middle finger
                jxyz, jrpy = xyz, rpy
            else:
                axis = "0 1.5 0" if n == 6 else "0 1 0"
                jxyz, jrpy = (0.0, 0.0, FINGER_LENGTHS[k - 1]), (0.0, 0.0, 0.0)
            out += allegro_joint("joint_%d.0" % n, parent, child, jxyz, jrpy, axis, FINGER_LIMITS[k])
            parent = child
        tip = "link_%d.0_tip" % (first + 3)
        out += allegro_link(tip, "link_3.0_tip.stl", 0.0168, sphere=True, material="white")
        out += allegro_joint("joint_%d.0_tip" % (first + 3), parent, tip, (0.0, 0.0, FINGER_LENGTHS[3]),
                             kind="fixed")
    out.append('  <!-- ======================== THUMB ========================= -->')
    thumb_masses = (0.0176, 0.0119, 0.038, 0.0388)
    parent = "base_link"
    joint_xyz = [(-0.0182, 0.019333, -0.045987)] + list(THUMB_OFFSETS[:3])
    joint_rpy = [(3.14159265359, -1.48352986419, 1.57079632679)] + [(0.0, 0.0, 0.0)] * 3
    axes = ("-2 0 0", "0 0 1", "0 1 0", "0 1 0")  # joint_12.0: a non-unit axis
    for k in range(4):
        n = 12 + k
        child = "link_%d.0" % n
        mesh = "link_12.0_right.stl" if k == 0 else "link_%d.0.stl" % n
        vrpy = (0.0, 0.0, 0.0)
        out += allegro_link(child, mesh, thumb_masses[k], segment_box(THUMB_OFFSETS[k]),
                            inertial_rpy=(0.2, 0.1, -0.4) if k == 0 else (0.0, 0.0, 0.0), visual_rpy=vrpy)
        out += allegro_joint("joint_%d.0" % n, parent, child, joint_xyz[k], joint_rpy[k], axes[k], THUMB_LIMITS[k])
        parent = child
    out += allegro_link("link_15.0_tip", "link_15.0_tip.stl", 0.0168, sphere=True, material="white")
    out += allegro_joint("joint_15.0_tip", parent, "link_15.0_tip", THUMB_OFFSETS[3], kind="fixed")
    for n in range(16):
        out += transmission("joint_%d.0" % n)
    for tip in ("link_3.0_tip", "link_7.0_tip", "link_11.0_tip", "link_15.0_tip"):
        out += ['  <gazebo reference="%s">' % tip, '    <mu1>1.0</mu1>', '    <mu2>1.0</mu2>', '  </gazebo>']
    out.append('</robot>')
    return ("\n".join(out) + "\n").encode("ascii")


# ---------------------------------------------------------------------------------------------
# The same hand as the public description writes it: no <inertial> anywhere, effort="0" on every
# joint, package:// STL meshes for the visuals only, boxes (and the tip spheres) for collision,
# unit axes. A right hand and its mirror image, the left hand.
# ---------------------------------------------------------------------------------------------


# The public description's colliders (m): finger and thumb links are boxes of a W x SECTION_Y
# cross-section from the joint to the next joint (or the tip centre); the thumb base link_12.0 is
# its own box (centre, size); the palm is PALM_CENTER, PALM_SIZE; the tips are TIP_RADIUS spheres.
SECTION_Y = 0.0275
THUMB_BASE_CENTER, THUMB_BASE_SIZE = (-0.0179, 0.009, 0.0145), (0.0358, 0.034, 0.0455)


def link_box(offset):
    """A public description's collider of a link along +z (see SECTION_Y); link_12.0, whose
    next joint is off its z axis, is THUMB_BASE_CENTER, THUMB_BASE_SIZE."""
    if offset[0] == 0.0 and offset[1] == 0.0:
        return ("box", (-0.5 * W, -0.5 * SECTION_Y, 0.0), (0.5 * W, 0.5 * SECTION_Y, offset[2]))
    lo = tuple(c - 0.5 * s for c, s in zip(THUMB_BASE_CENTER, THUMB_BASE_SIZE))
    hi = tuple(c + 0.5 * s for c, s in zip(THUMB_BASE_CENTER, THUMB_BASE_SIZE))
    return ("box", lo, hi)


def public_model():
    """The right hand: links {name: (visual mesh, collision)} and joints, in file order.
    collision: ("box", lo, hi) or ("sphere",)."""
    palm_lo = tuple(c - 0.5 * s for c, s in zip(PALM_CENTER, PALM_SIZE))
    palm_hi = tuple(c + 0.5 * s for c, s in zip(PALM_CENTER, PALM_SIZE))
    links = [("base_link", "base_link.stl", ("box", palm_lo, palm_hi))]
    joints = []
    fingers = ((0, (0.0, 0.0435, -0.001542), (-0.0872664626, 0.0, 0.0)),
               (4, (0.0, 0.0, 0.0007), (0.0, 0.0, 0.0)),
               (8, (0.0, -0.0435, -0.001542), (0.0872664626, 0.0, 0.0)))
    for first, xyz, rpy in fingers:
        parent = "base_link"
        for k in range(4):
            child = "link_%d.0" % (first + k)
            links.append((child, "link_%d.0.stl" % k, link_box((0.0, 0.0, FINGER_LENGTHS[k]))))
            if k == 0:
                joints.append(("joint_%d.0" % first, "revolute", parent, child, xyz, rpy, (0.0, 0.0, 1.0),
                               FINGER_LIMITS[0]))
            else:
                joints.append(("joint_%d.0" % (first + k), "revolute", parent, child,
                               (0.0, 0.0, FINGER_LENGTHS[k - 1]), (0.0, 0.0, 0.0), (0.0, 1.0, 0.0), FINGER_LIMITS[k]))
            parent = child
        tip = "link_%d.0_tip" % (first + 3)
        links.append((tip, "link_3.0_tip.stl", ("sphere",)))
        joints.append(("joint_%d.0_tip" % (first + 3), "fixed", parent, tip, (0.0, 0.0, FINGER_LENGTHS[3]),
                       (0.0, 0.0, 0.0), None, None))
    parent = "base_link"
    joint_xyz = [(-0.0182, 0.019333, -0.045987)] + list(THUMB_OFFSETS[:3])
    joint_rpy = [(3.14159265359, -1.48352986419, 1.57079632679)] + [(0.0, 0.0, 0.0)] * 3
    axes = ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0))
    for k in range(4):
        child = "link_%d.0" % (12 + k)
        mesh = "link_12.0_right.stl" if k == 0 else "link_%d.0.stl" % (12 + k)
        links.append((child, mesh, link_box(THUMB_OFFSETS[k])))
        joints.append(("joint_%d.0" % (12 + k), "revolute", parent, child, joint_xyz[k], joint_rpy[k], axes[k],
                       THUMB_LIMITS[k]))
        parent = child
    links.append(("link_15.0_tip", "link_15.0_tip.stl", ("sphere",)))
    joints.append(("joint_15.0_tip", "fixed", parent, "link_15.0_tip", THUMB_OFFSETS[3], (0.0, 0.0, 0.0),
                   None, None))
    return links, joints


def public_mirrored(links, joints):
    """The left hand: every frame X -> M X M with M = diag(1, -1, 1) (as generate_hands.py's
    mirrored()): points (x, -y, z), rpy (-roll, pitch, -yaw), axes (-ax, ay, -az); boxes mirror
    into boxes (lo, hi) -> ((lo_x, -hi_y, lo_z), (hi_x, -lo_y, hi_z)); the thumb base visual is
    the mirrored mesh link_12.0_left.stl."""
    def p(v):
        return (v[0], -v[1], v[2])

    def box(c):
        if c[0] != "box":
            return c
        lo, hi = c[1], c[2]
        return ("box", (lo[0], -hi[1], lo[2]), (hi[0], -lo[1], hi[2]))
    out_links = [(n, "link_12.0_left.stl" if m == "link_12.0_right.stl" else m, box(c)) for n, m, c in links]
    out_joints = [(n, kind, parent, child, p(xyz), (-rpy[0], rpy[1], -rpy[2]),
                   None if axis is None else (-axis[0], axis[1], -axis[2]), lim)
                  for n, kind, parent, child, xyz, rpy, axis, lim in joints]
    return out_links, out_joints


def public_urdf(side):
    links, joints = public_model()
    if side == "left":
        links, joints = public_mirrored(links, joints)
    out = ['<?xml version="1.0" ?>',
           '<!-- allegro_style_description, public-description style (%s hand): no <inertial>, effort 0, -->' % side,
           '<!-- package:// STL visuals, box and sphere colliders. Test fixture of bigrasp, generated by -->',
           '<!-- tests/physics/data/generate_fixtures.py.                                               -->',
           '<robot name="allegro_style_public_%s">' % side,
           '  <material name="black">',
           '    <color rgba="0.2 0.2 0.2 1"/>',
           '  </material>',
           '  <material name="white">',
           '    <color rgba="0.9 0.9 0.9 1"/>',
           '  </material>']
    parents = {j[3]: j for j in joints}
    for name, mesh, collision in links:
        scale = "0.001 0.001 0.001" if name == "base_link" else None
        if collision[0] == "box":
            lo, hi = collision[1], collision[2]
            geom = '<box size="%s"/>' % vec(tuple(h - l for h, l in zip(hi, lo)))
            origin = vec(tuple(0.5 * (h + l) for h, l in zip(hi, lo)))
        else:
            geom, origin = '<sphere radius="%s"/>' % fmt(TIP_RADIUS), "0 0 0"
        out += ['  <link name="%s">' % name,
                '    <visual>',
                '      <geometry>',
                '        %s' % mesh_geometry(mesh, scale),
                '      </geometry>',
                '      <material name="%s"/>' % ("white" if collision[0] == "sphere" else "black"),
                '    </visual>',
                '    <collision>',
                '      <geometry>',
                '        %s' % geom,
                '      </geometry>',
                '      <origin rpy="0 0 0" xyz="%s"/>' % origin,
                '    </collision>',
                '  </link>']
        if name in parents:
            n, kind, parent, child, xyz, rpy, axis, lim = parents[name]
            out.append('  <joint name="%s" type="%s">' % (n, kind))
            if axis is not None:
                out.append('    <axis xyz="%s"/>' % vec(axis))
            if lim is not None:
                out.append('    <limit effort="0" lower="%s" upper="%s" velocity="7"/>' % (fmt(lim[0]), fmt(lim[1])))
            out += ['    <parent link="%s"/>' % parent,
                    '    <child link="%s"/>' % child,
                    '    <origin rpy="%s" xyz="%s"/>' % (vec(rpy), vec(xyz)),
                    '  </joint>']
    out.append('</robot>')
    return ("\n".join(out) + "\n").encode("ascii")


PACKAGE_XML = """<?xml version="1.0"?>
<package format="2">
  <name>allegro_style_description</name>
  <version>0.1.0</version>
  <description>Test fixture of bigrasp: a right-hand description package in the layout of public ROS
    hand descriptions (urdf/, meshes/, package:// URIs), with the Allegro hand's dimensions.</description>
  <maintainer email="bigrasp@example.invalid">bigrasp</maintainer>
  <license>BSD-3-Clause</license>
  <buildtool_depend>catkin</buildtool_depend>
  <exec_depend>urdf</exec_depend>
  <export/>
</package>
"""

# ---------------------------------------------------------------------------------------------
# Small good models.
# ---------------------------------------------------------------------------------------------


def link_xml(name, mass, com, rpy, inertia_in_frame, geometry):
    i = inertia_in_frame
    return ['  <link name="%s">' % name,
            '    <inertial>',
            '      <origin xyz="%s" rpy="%s"/>' % (vec(com), vec(rpy)),
            '      <mass value="%s"/>' % fmt(mass),
            '      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>' %
            (fmt(i[0][0]), fmt(i[0][1]), fmt(i[0][2]), fmt(i[1][1]), fmt(i[1][2]), fmt(i[2][2])),
            '    </inertial>',
            '    <collision>',
            '      <origin xyz="%s" rpy="0 0 0"/>' % vec(com),
            '      <geometry>%s</geometry>' % geometry,
            '    </collision>',
            '  </link>']


def diagonal(p):
    return ((p[0], 0.0, 0.0), (0.0, p[1], 0.0), (0.0, 0.0, p[2]))


def pendulum_urdf():
    """A fixed base and two revolute links. Each link's tensor is R_a diag(p) R_a^T in an inertial
    frame rotated by rpy: non-diagonal in the file and in the link frame."""
    out = ['<?xml version="1.0"?>',
           '<!-- Test fixture (tests/physics/data/generate_fixtures.py): a double pendulum whose link',
           '     inertias are non-diagonal in rotated inertial frames. Expected values: expected.json. -->',
           '<robot name="pendulum_rotated_inertia">']
    out += link_xml("base", 1.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), diagonal((1e-3, 1e-3, 1e-3)),
                    '<box size="0.05 0.05 0.05"/>')
    out += link_xml("upper_arm", 0.5, (0.0, 0.01, -0.15), (0.3, -0.2, 0.5),
                    rotate_tensor(la.rpy_matrix((0.2, 0.4, -0.3)), diagonal((0.004, 0.0035, 0.0009))),
                    '<cylinder radius="0.015" length="0.3"/>')
    out += link_xml("forearm", 0.3, (0.005, 0.0, -0.1), (-0.4, 0.25, 1.1),
                    rotate_tensor(la.rpy_matrix((-0.7, 0.1, 0.9)), diagonal((0.0011, 0.0013, 0.0004))),
                    '<sphere radius="0.03"/>')
    out += ['  <joint name="shoulder" type="revolute">',
            '    <parent link="base"/>',
            '    <child link="upper_arm"/>',
            '    <origin xyz="0 0 -0.03" rpy="0 0 0"/>',
            '    <axis xyz="0 1 0"/>',
            '    <limit lower="-3" upper="3" effort="5" velocity="10"/>',
            '  </joint>',
            '  <joint name="elbow" type="revolute">',
            '    <parent link="upper_arm"/>',
            '    <child link="forearm"/>',
            '    <origin xyz="0 0 -0.3" rpy="0.1 0 0"/>',
            '    <axis xyz="1 1 0"/>',
            '    <limit lower="-2.5" upper="2.5" effort="3" velocity="10"/>',
            '  </joint>',
            '</robot>']
    return ("\n".join(out) + "\n").encode("ascii")


def prismatic_urdf():
    out = ['<?xml version="1.0"?>',
           '<!-- Test fixture (tests/physics/data/generate_fixtures.py): a prismatic slider carrying a',
           '     revolute finger. Expected values: expected.json. -->',
           '<robot name="prismatic_slider">']
    out += link_xml("rail", 2.0, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), diagonal((2e-3, 1e-2, 1e-2)),
                    '<box size="0.3 0.04 0.02"/>')
    out += link_xml("carriage", 0.2, (0.0, 0.0, 0.01), (0.0, 0.0, 0.0), box_inertia(0.2, (-0.02, -0.02, 0.0),
                                                                                     (0.02, 0.02, 0.02))[0],
                    '<box size="0.04 0.04 0.02"/>')
    out += link_xml("finger", 0.05, (0.0, 0.0, 0.03), (0.0, 0.0, 0.0), la.box_inertia(0.05, (0.01, 0.01, 0.06)),
                    '<box size="0.01 0.01 0.06"/>')
    out += ['  <joint name="slide" type="prismatic">',
            '    <parent link="rail"/>',
            '    <child link="carriage"/>',
            '    <origin xyz="0 0 0.01" rpy="0 0 0.3"/>',
            '    <axis xyz="2 0 0"/>',
            '    <limit lower="-0.1" upper="0.2" effort="20" velocity="0.5"/>',
            '  </joint>',
            '  <joint name="finger_hinge" type="revolute">',
            '    <parent link="carriage"/>',
            '    <child link="finger"/>',
            '    <origin xyz="0.01 0 0.02" rpy="0 0 0"/>',
            '    <axis xyz="0 1 0"/>',
            '    <limit lower="-1" upper="1" effort="0.7" velocity="5"/>',
            '  </joint>',
            '</robot>']
    return ("\n".join(out) + "\n").encode("ascii")


# ---------------------------------------------------------------------------------------------
# Bad models: each valid except for the one defect in its name.
# ---------------------------------------------------------------------------------------------

GOOD_LINK = """  <link name="{name}">
    <inertial>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <mass value="0.05"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="4e-6"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry>{geometry}</geometry>
    </collision>
  </link>
"""

GOOD_JOINT = """  <joint name="{name}" type="{kind}">
    <parent link="{parent}"/>
    <child link="{child}"/>
    <origin xyz="0 0 0.04" rpy="0 0 0"/>
    <axis xyz="0 1 0"/>
    <limit lower="-1" upper="1" effort="0.7" velocity="5"/>
  </joint>
"""


def bad_urdf(robot, comment, links, joints):
    text = '<?xml version="1.0"?>\n<!-- Test fixture (generate_fixtures.py): %s -->\n<robot name="%s">\n' % (comment, robot)
    return (text + "".join(links) + "".join(joints) + "</robot>\n").encode("ascii")


BOX = '<box size="0.02 0.02 0.04"/>'


def bad_files():
    files = {}
    no_inertial = """  <link name="proximal">
    <collision>
      <origin xyz="0 0 0.02" rpy="0 0 0"/>
      <geometry><box size="0.02 0.02 0.04"/></geometry>
    </collision>
  </link>
"""
    files["missing_inertial.urdf"] = bad_urdf(
        "missing_inertial", "link 'proximal' has no <inertial>",
        [GOOD_LINK.format(name="palm", geometry=BOX), no_inertial],
        [GOOD_JOINT.format(name="knuckle", kind="revolute", parent="palm", child="proximal")])
    files["unsupported_joint_type.urdf"] = bad_urdf(
        "unsupported_joint_type", "joint 'wrist_slide' is planar (valid URDF, not supported by the loader)",
        [GOOD_LINK.format(name="palm", geometry=BOX), GOOD_LINK.format(name="proximal", geometry=BOX)],
        [GOOD_JOINT.format(name="wrist_slide", kind="planar", parent="palm", child="proximal")])
    files["missing_mesh.urdf"] = bad_urdf(
        "missing_mesh", "link 'proximal' refers to meshes/does_not_exist.stl, which does not exist",
        [GOOD_LINK.format(name="palm", geometry=BOX),
         GOOD_LINK.format(name="proximal", geometry='<mesh filename="meshes/does_not_exist.stl"/>')],
        [GOOD_JOINT.format(name="knuckle", kind="revolute", parent="palm", child="proximal")])
    files["unknown_package.urdf"] = bad_urdf(
        "unknown_package", "link 'proximal' refers to package://no_such_package/..., a package nobody provides",
        [GOOD_LINK.format(name="palm", geometry=BOX),
         GOOD_LINK.format(name="proximal", geometry='<mesh filename="package://no_such_package/meshes/link.stl"/>')],
        [GOOD_JOINT.format(name="knuckle", kind="revolute", parent="palm", child="proximal")])
    files["zero_size_geometry.urdf"] = bad_urdf(
        "zero_size_geometry", "link 'proximal' has a box of zero width",
        [GOOD_LINK.format(name="palm", geometry=BOX),
         GOOD_LINK.format(name="proximal", geometry='<box size="0.02 0 0.04"/>')],
        [GOOD_JOINT.format(name="knuckle", kind="revolute", parent="palm", child="proximal")])
    # Malformed XML: the <link> element for "proximal" is never closed.
    good = bad_urdf("malformed", "XML error: the second <link> is not closed",
                    [GOOD_LINK.format(name="palm", geometry=BOX), GOOD_LINK.format(name="proximal", geometry=BOX)],
                    [GOOD_JOINT.format(name="knuckle", kind="revolute", parent="palm", child="proximal")])
    text = good.decode("ascii")
    cut = text.rindex("  </link>")
    files["malformed.urdf"] = (text[:cut] + text[cut + len("  </link>\n"):]).encode("ascii")
    return files


# ---------------------------------------------------------------------------------------------
# Small meshes.
# ---------------------------------------------------------------------------------------------

TET_LEG = 0.1  # m: tetrahedron (0,0,0), (L,0,0), (0,L,0), (0,0,L)


def tetrahedron():
    v = [(0.0, 0.0, 0.0), (TET_LEG, 0.0, 0.0), (0.0, TET_LEG, 0.0), (0.0, 0.0, TET_LEG)]
    t = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3)]
    return v, t


def mesh_files():
    files = {}
    v, t = tetrahedron()
    note = "Test fixture (generate_fixtures.py): corner tetrahedron, legs %g m, outward triangles." % TET_LEG
    files["tetrahedron.obj"] = obj_bytes(v, t, note)
    files["tetrahedron.stl"] = binary_stl(v, t, "bigrasp fixture: corner tetrahedron, legs 0.1 m")
    files["tetrahedron_ascii.stl"] = ascii_stl(v, t, "tetrahedron")
    # A cube (edge 0.04 m, centred at (0.1, 0, 0)) as user OBJ files are written: quads, texture
    # coordinates and normals (v/vt/vn), a negative (relative) index, a group and a material line.
    files["cube_quads.obj"] = b"""# Test fixture (generate_fixtures.py): a 0.04 m cube centred at (0.1, 0, 0), quad faces,
# v/vt/vn indices, one face with negative (relative) indices.
mtllib cube.mtl
o cube
v 0.08 -0.02 -0.02
v 0.12 -0.02 -0.02
v 0.12 0.02 -0.02
v 0.08 0.02 -0.02
v 0.08 -0.02 0.02
v 0.12 -0.02 0.02
v 0.12 0.02 0.02
v 0.08 0.02 0.02
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 -1
vn 0 0 1
vn 0 -1 0
vn 1 0 0
vn 0 1 0
vn -1 0 0
g cube
usemtl grey
s off
f 1/1/1 4/4/1 3/3/1 2/2/1
f 5/1/2 6/2/2 7/3/2 8/4/2
f 1/1/3 2/2/3 6/3/3 5/4/3
f 2/1/4 3/2/4 7/3/4 6/4/4
f 3/1/5 4/2/5 8/3/5 7/4/5
f -4/1/6 -1/2/6 -5/3/6 -8/4/6
"""
    files["empty.obj"] = b"""# Test fixture (generate_fixtures.py): vertices but no faces, so no triangles.
o empty
v 0 0 0
v 0.1 0 0
v 0 0.1 0
"""
    # Two closed tetrahedra sharing the edge (0, 1): that edge has four incident triangles.
    v = [(0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.05, 0.08, 0.0), (0.05, 0.03, 0.08), (0.05, -0.08, 0.0),
         (0.05, -0.03, -0.08)]
    t = [(0, 2, 1), (0, 1, 3), (0, 3, 2), (1, 2, 3), (0, 4, 1), (0, 1, 5), (0, 5, 4), (1, 4, 5)]
    files["non_manifold.obj"] = obj_bytes(v, t, "Test fixture (generate_fixtures.py): two tetrahedra sharing one edge\n"
                                                "(a non-manifold edge with four triangles).")
    v, t = box_mesh((0.0, 0.0, 0.0), (0.05, 0.05, 0.05))
    files["open_box.obj"] = obj_bytes(v, t[:-2], "Test fixture (generate_fixtures.py): a 0.05 m cube without its +x face\n"
                                                 "(not closed: four boundary edges).")
    return files


# ---------------------------------------------------------------------------------------------
# Parsing back, forward kinematics, expected values.
# ---------------------------------------------------------------------------------------------


class CheckError(Exception):
    pass


def require(cond, what):
    if not cond:
        raise CheckError(what)


def parse_urdf(path, inertials=True):
    root = ET.parse(path).getroot()
    links, joints = {}, {}
    for le in root.findall("link"):
        ie = le.find("inertial")
        if not inertials:
            require(ie is None, "%s: link %s has an inertial" % (path, le.get("name")))
            links[le.get("name")] = {"meshes": [m.get("filename") for m in le.iter("mesh")],
                                     "collisions": [g[0].tag for g in le.iter("geometry")
                                                    if g in [c.find("geometry") for c in le.iter("collision")]]}
            continue
        require(ie is not None, "%s: link %s has no inertial" % (path, le.get("name")))
        com, r_in = la.parse_origin(ie)
        t = ie.find("inertia")
        i = {k: float(t.get(k)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
        tensor = ((i["ixx"], i["ixy"], i["ixz"]), (i["ixy"], i["iyy"], i["iyz"]), (i["ixz"], i["iyz"], i["izz"]))
        mass = float(ie.find("mass").get("value"))
        la.check_inertia(le.get("name"), mass, tensor)
        meshes = [m.get("filename") for m in le.iter("mesh")]
        i_link = rotate_tensor(r_in, tensor)
        i_link = tuple(tuple(0.5 * (i_link[a][b] + i_link[b][a]) for b in range(3)) for a in range(3))
        links[le.get("name")] = {"mass": mass, "com": com, "inertia_link": i_link,
                                 "meshes": meshes}
    children = set()
    for je in root.findall("joint"):
        xyz, r = la.parse_origin(je)
        child = je.find("child").get("link")
        require(child not in children, "%s: link %s has two parents" % (path, child))
        children.add(child)
        jt = {"type": je.get("type"), "parent": je.find("parent").get("link"), "child": child, "xyz": xyz, "R": r}
        if jt["type"] in ("revolute", "prismatic"):
            a = la.floats(je.find("axis").get("xyz"), 3)
            jt["axis"] = la.scale(1.0 / la.norm(a), a)
            lim = je.find("limit")
            jt["limit"] = {k: float(lim.get(k)) for k in ("lower", "upper", "effort", "velocity")}
        joints[je.get("name")] = jt
    roots = [n for n in links if n not in children]
    require(len(roots) == 1, "%s: roots %s" % (path, roots))
    reached, stack = set(), [roots[0]]
    while stack:
        n = stack.pop()
        reached.add(n)
        stack += [j["child"] for j in joints.values() if j["parent"] == n]
    require(reached == set(links), "%s: links not connected to the root" % path)
    return {"root": roots[0], "links": links, "joints": joints}


def link_poses(model, q):
    poses = {model["root"]: (la.IDENTITY, (0.0, 0.0, 0.0))}
    stack = [model["root"]]
    while stack:
        parent = stack.pop()
        r_wp, p_wp = poses[parent]
        for name, jt in sorted(model["joints"].items()):
            if jt["parent"] != parent:
                continue
            r = la.mat_mul(r_wp, jt["R"])
            p = la.add(p_wp, la.mat_vec(r_wp, jt["xyz"]))
            if jt["type"] == "revolute":
                r = la.mat_mul(r, la.axis_angle(jt["axis"], q.get(name, 0.0)))
            elif jt["type"] == "prismatic":
                p = la.add(p, la.mat_vec(r, la.scale(q.get(name, 0.0), jt["axis"])))
            poses[jt["child"]] = (r, p)
            stack.append(jt["child"])
    return poses


def expected_for(model, joint_vectors):
    links = {}
    for name, ln in sorted(model["links"].items()):
        links[name] = {"mass": ln["mass"], "com_in_link": list(ln["com"]),
                       "inertia_about_com_in_link_axes": [list(r) for r in ln["inertia_link"]],
                       "principal_moments_ascending": la.symmetric_eigenvalues(ln["inertia_link"])}
    joints = {}
    for name, jt in sorted(model["joints"].items()):
        j = {"type": jt["type"], "parent": jt["parent"], "child": jt["child"]}
        if "axis" in jt:
            j["unit_axis_in_child"] = list(jt["axis"])
            j.update(jt["limit"])
        joints[name] = j
    fk = []
    for q in joint_vectors:
        poses = link_poses(model, q)
        fk.append({"q": dict(sorted(q.items())),
                   "link_frames_in_root": {n: {"p": list(p), "R": [list(row) for row in r]}
                                           for n, (r, p) in sorted(poses.items())}})
    return {"root": model["root"], "links": links, "joints": joints, "forward_kinematics": fk}


def joint_vectors(model, count, seed):
    """Zero, then `count` seeded vectors: joint k of the sorted names at lower + (upper - lower) * f
    with f from a fixed linear congruential sequence (no dependence on Python's random module)."""
    names = sorted(n for n, j in model["joints"].items() if "limit" in j)
    out = [{n: 0.0 for n in names}]
    state = seed
    for _ in range(count):
        q = {}
        for n in names:
            state = (1103515245 * state + 12345) % 2 ** 31
            lim = model["joints"][n]["limit"]
            q[n] = round(lim["lower"] + (lim["upper"] - lim["lower"]) * state / 2 ** 31, 6)
        out.append(q)
    return out


def read_stl(path):
    data = open(path, "rb").read()
    if data[:5] == b"solid" and b"facet" in data[:400]:
        verts = [tuple(float(x) for x in line.split()[1:4]) for line in data.decode("ascii").splitlines()
                 if line.strip().startswith("vertex")]
    else:
        n = struct.unpack("<I", data[80:84])[0]
        require(len(data) == 84 + 50 * n, "%s: binary STL size does not match %d triangles" % (path, n))
        verts = []
        for k in range(n):
            vals = struct.unpack("<12fH", data[84 + 50 * k:134 + 50 * k])
            verts += [vals[3:6], vals[6:9], vals[9:12]]
    return [tuple(verts[3 * k:3 * k + 3]) for k in range(len(verts) // 3)]


def read_obj(path):
    """Triangles (as vertex triples) and index triples of an OBJ; polygons are fanned, indices may
    be v, v/vt, v//vn, v/vt/vn, and negative (relative to the vertices read so far)."""
    verts, faces = [], []
    for line in open(path, encoding="ascii"):
        parts = line.split()
        if parts and parts[0] == "v":
            verts.append(tuple(float(x) for x in parts[1:4]))
        elif parts and parts[0] == "f":
            idx = []
            for p in parts[1:]:
                k = int(p.split("/")[0])
                idx.append(k - 1 if k > 0 else len(verts) + k)
            faces += [(idx[0], idx[m], idx[m + 1]) for m in range(1, len(idx) - 1)]
    return [tuple(verts[i] for i in f) for f in faces], faces


def edge_use(faces):
    """Undirected edge -> number of incident triangles; and whether directed edges repeat."""
    use, directed, repeated = {}, set(), False
    for f in faces:
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
            use[(min(a, b), max(a, b))] = use.get((min(a, b), max(a, b)), 0) + 1
            repeated = repeated or (a, b) in directed
            directed.add((a, b))
    return use, repeated


def signed_volume(triangles):
    return sum(la.dot(a, cross(b, c)) for a, b, c in triangles) / 6.0


def build_all():
    """relative path -> bytes, for every fixture file."""
    files = {}
    pkg = PACKAGE + "/"
    files[pkg + "package.xml"] = PACKAGE_XML.encode("ascii")
    files[pkg + "urdf/allegro_style_right.urdf"] = allegro_urdf()
    files[pkg + "urdf/allegro_style_public_right.urdf"] = public_urdf("right")
    files[pkg + "urdf/allegro_style_public_left.urdf"] = public_urdf("left")
    for name, data in allegro_meshes().items():
        files[pkg + "meshes/" + name] = data
    files["urdf/pendulum_rotated_inertia.urdf"] = pendulum_urdf()
    files["urdf/prismatic_slider.urdf"] = prismatic_urdf()
    for name, data in bad_files().items():
        files["bad/" + name] = data
    for name, data in mesh_files().items():
        files["meshes/" + name] = data
    return files


def write_tree(root, files, with_expected=True):
    for rel, data in files.items():
        path = os.path.join(root, rel)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "wb") as f:
            f.write(data)
    if with_expected:
        expected = {"_comment": "Reference values computed by generate_fixtures.py from the URDF text as written. "
                                "SI units; link frames are URDF link frames (not centre-of-mass frames) in the "
                                "root link's frame; inertia about the centre of mass in link axes.",
                    "tetrahedron": {"volume": TET_LEG ** 3 / 6.0, "centroid": [TET_LEG / 4.0] * 3,
                                    "inertia_per_kg_about_centroid": [
                                        [3 * TET_LEG ** 2 / 40, TET_LEG ** 2 / 80, TET_LEG ** 2 / 80],
                                        [TET_LEG ** 2 / 80, 3 * TET_LEG ** 2 / 40, TET_LEG ** 2 / 80],
                                        [TET_LEG ** 2 / 80, TET_LEG ** 2 / 80, 3 * TET_LEG ** 2 / 40]]},
                    "cube_quads": {"volume": 0.04 ** 3, "centroid": [0.1, 0.0, 0.0], "triangles": 12}}
        for key, rel, count in (("allegro_style_right", PACKAGE + "/urdf/allegro_style_right.urdf", 2),
                                ("pendulum_rotated_inertia", "urdf/pendulum_rotated_inertia.urdf", 2),
                                ("prismatic_slider", "urdf/prismatic_slider.urdf", 2)):
            model = parse_urdf(os.path.join(root, rel))
            expected[key] = expected_for(model, joint_vectors(model, count, seed=2026))
        with open(os.path.join(root, "expected.json"), "w", encoding="utf-8", newline="\n") as f:
            json.dump(rounded(expected), f, indent=1, sort_keys=True)
            f.write("\n")
    return sorted(files) + (["expected.json"] if with_expected else [])


def check(root):
    """Validates the good fixtures and that each bad one has its defect (and only that one)."""
    model = parse_urdf(os.path.join(root, PACKAGE, "urdf", "allegro_style_right.urdf"))
    revolute = [n for n, j in model["joints"].items() if j["type"] == "revolute"]
    require(sorted(revolute) == sorted("joint_%d.0" % k for k in range(16)), "allegro_style: joint names")
    for name, ln in model["links"].items():
        for uri in ln["meshes"]:
            require(uri.startswith("package://%s/" % PACKAGE), "%s: mesh URI %s" % (name, uri))
            path = os.path.join(root, uri[len("package://"):])
            tris = read_stl(path)
            scale = 0.001 if name == "base_link" else 1.0
            vol = signed_volume(tris) * scale ** 3
            require(vol > 0.0, "%s: mesh %s is inward or empty" % (name, path))
    # The tip meshes are icospheres of radius 12 mm: their vertices lie on the sphere.
    tips = read_stl(os.path.join(root, PACKAGE, "meshes", "link_3.0_tip.stl"))
    require(all(abs(la.norm(p) - TIP_RADIUS) < 1e-8 for t in tips for p in t), "tip mesh radius")
    # Forward kinematics sanity: with zero joints the index tip is 135.5 mm out along the finger.
    poses = link_poses(model, {})
    d = la.norm(la.sub(poses["link_3.0_tip"][1], poses["link_0.0"][1]))
    require(abs(d - sum(FINGER_LENGTHS)) < 1e-12, "index finger length %g" % d)
    for rel in ("urdf/pendulum_rotated_inertia.urdf", "urdf/prismatic_slider.urdf"):
        parse_urdf(os.path.join(root, rel))
    # The public-style pair: no inertials, effort 0, package:// visual meshes only, box colliders
    # except the four tip spheres; the left hand is the right one's mirror image (link frames
    # M X M) at the same joint values.
    pub = {side: parse_urdf(os.path.join(root, PACKAGE, "urdf", "allegro_style_public_%s.urdf" % side),
                            inertials=False) for side in ("right", "left")}
    for side, model in pub.items():
        require(sorted(n for n, j in model["joints"].items() if j["type"] == "revolute") ==
                sorted("joint_%d.0" % k for k in range(16)), "public %s: joint names" % side)
        require(all(j["limit"]["effort"] == 0.0 for j in model["joints"].values() if "limit" in j),
                "public %s: effort 0" % side)
        for name, ln in model["links"].items():
            want = ["sphere"] if name.endswith("_tip") else ["box"]
            require(ln["collisions"] == want, "public %s: %s colliders %s" % (side, name, ln["collisions"]))
            for uri in ln["meshes"]:
                require(uri.startswith("package://%s/" % PACKAGE), "public %s: %s" % (side, uri))
                require(os.path.exists(os.path.join(root, uri[len("package://"):])), "public %s: %s" % (side, uri))
    mirror = ((1.0, 0.0, 0.0), (0.0, -1.0, 0.0), (0.0, 0.0, 1.0))
    for q in joint_vectors(pub["right"], 3, seed=7):
        right, left = link_poses(pub["right"], q), link_poses(pub["left"], q)
        for name, (r, p) in right.items():
            r_m = la.mat_mul(mirror, la.mat_mul(r, mirror))
            p_m = la.mat_vec(mirror, p)
            lr, lp = left[name]
            worst = max(max(abs(a - b) for a, b in zip(ra, rb)) for ra, rb in zip(r_m, lr))
            worst = max(worst, max(abs(a - b) for a, b in zip(p_m, lp)))
            require(worst < 1e-9, "public left %s is not the mirror of right (%g)" % (name, worst))
    # Each bad file: parses (except malformed) and shows its defect.
    bad = os.path.join(root, "bad")
    try:
        ET.parse(os.path.join(bad, "malformed.urdf"))
        raise CheckError("malformed.urdf parses")
    except ET.ParseError:
        pass
    r = ET.parse(os.path.join(bad, "missing_inertial.urdf")).getroot()
    require([le.get("name") for le in r.findall("link") if le.find("inertial") is None] == ["proximal"],
            "missing_inertial.urdf")
    r = ET.parse(os.path.join(bad, "unsupported_joint_type.urdf")).getroot()
    require([j.get("type") for j in r.findall("joint")] == ["planar"], "unsupported_joint_type.urdf")
    r = ET.parse(os.path.join(bad, "missing_mesh.urdf")).getroot()
    require(not os.path.exists(os.path.join(bad, r.find(".//mesh").get("filename"))), "missing_mesh.urdf")
    r = ET.parse(os.path.join(bad, "zero_size_geometry.urdf")).getroot()
    require(any(0.0 in la.floats(b.get("size"), 3) for b in r.iter("box")), "zero_size_geometry.urdf")
    # Meshes: the good ones are closed, oriented and have their stated volume; the bad ones have
    # their defect. Volumes of float32 STL vertices agree to ~1e-7 relative.
    for name, volume in (("tetrahedron.obj", TET_LEG ** 3 / 6.0), ("cube_quads.obj", 0.04 ** 3)):
        tris, faces = read_obj(os.path.join(root, "meshes", name))
        use, repeated = edge_use(faces)
        require(set(use.values()) == {2} and not repeated, "%s is not a closed oriented 2-manifold" % name)
        require(abs(signed_volume(tris) - volume) < 1e-12, "%s volume %g" % (name, signed_volume(tris)))
    require(read_obj(os.path.join(root, "meshes", "empty.obj"))[1] == [], "empty.obj has faces")
    tris, faces = read_obj(os.path.join(root, "meshes", "non_manifold.obj"))
    use, _ = edge_use(faces)
    require(sorted(use.values()) == [2] * 10 + [4], "non_manifold.obj: edge use %s" % sorted(use.values()))
    require(all(signed_volume(tris[k:k + 4]) > 0.0 for k in (0, 4)), "non_manifold.obj: a tetrahedron is inward")
    use, _ = edge_use(read_obj(os.path.join(root, "meshes", "open_box.obj"))[1])
    require(sorted(use.values()).count(1) == 4, "open_box.obj: expected four boundary edges")
    tris = read_stl(os.path.join(root, "meshes", "tetrahedron.stl"))
    require(abs(signed_volume(tris) - TET_LEG ** 3 / 6.0) < 1e-10, "tetrahedron.stl volume")
    tris = read_stl(os.path.join(root, "meshes", "tetrahedron_ascii.stl"))
    require(abs(signed_volume(tris) - TET_LEG ** 3 / 6.0) < 1e-10, "tetrahedron_ascii.stl volume")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=HERE, help="directory (default: beside this script)")
    ap.add_argument("--check", action="store_true", help="regenerate into a temp dir, compare, validate")
    args = ap.parse_args()
    if not args.check:
        names = write_tree(args.out, build_all())
        print("wrote %d files under %s" % (len(names), args.out))
        return 0
    try:
        with tempfile.TemporaryDirectory() as tmp:
            names = write_tree(tmp, build_all())
            for rel in names:
                mine = os.path.join(args.out, rel)
                require(os.path.exists(mine), "%s is missing; run generate_fixtures.py" % mine)
                require(filecmp.cmp(mine, os.path.join(tmp, rel), shallow=False),
                        "%s differs from the generator's output; rerun generate_fixtures.py" % mine)
        check(args.out)
    except (CheckError, la.CheckError) as e:
        print("generate_fixtures.py --check FAILED: %s" % e, file=sys.stderr)
        return 1
    print("generate_fixtures.py --check: %d files up to date and valid" % len(names))
    return 0


if __name__ == "__main__":
    sys.exit(main())
