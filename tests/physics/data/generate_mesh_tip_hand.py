#!/usr/bin/env python3
"""Writes tests/physics/data/leap_style_description/: a right hand in the style of public hand
descriptions whose fingertips are collision meshes (as the LEAP hand's robot.urdf is written).

  robot.urdf            every link has <inertial> and a binary STL collision mesh (relative
                        paths, no package://); every movable joint has a positive effort; no
                        sphere anywhere. Link names as in such descriptions: palm_lower,
                        mcp_joint, pip, dip, fingertip (index), the same with _2 (middle) and
                        _3 (ring), pip_4, thumb_pip, thumb_dip, thumb_fingertip; joints "0".."15".
  meshes/*.stl          boxes for the palm and phalanges; each fingertip mesh is two closed
                        shells: the phalanx box from its joint, and a spherical cap (the pad) of
                        radius PAD_RADIUS whose centre is off the link origin (PAD_CENTER).
  expected_pads.json    the pad spheres as constructed: link -> centre (m, link frame), radius.

The kinematics and the box sections are the public Allegro description's (as in
generate_fixtures.py), so that the rugby grasp of tests/scenario/allegro_style_pair.yaml applies.

  generate_mesh_tip_hand.py            rewrite the files
  generate_mesh_tip_hand.py --check    regenerate into a temp dir, require byte equality, validate
Python 3 standard library only.
"""

import argparse
import filecmp
import json
import math
import os
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.dont_write_bytecode = True
sys.path.insert(0, HERE)
import generate_fixtures as fx  # noqa: E402  (meshes, STL, URDF snippets, linear algebra)

la = fx.la
OUT = "leap_style_description"
W, SECTION_Y = fx.W, fx.SECTION_Y
FINGER_LENGTHS = fx.FINGER_LENGTHS
# The pad: a spherical cap of this radius, centred on the distal joint's far end, 1 mm towards
# the palm side (+x of the link), and reaching PAD_POLAR_DEG from the link's +z axis.
PAD_RADIUS = 0.012
PAD_OFFSET_X = 0.001
PAD_POLAR_DEG = 100.0
PAD_RINGS, PAD_SECTORS = 10, 24
EFFORT = 0.95  # N m, every movable joint
FINGERS = (("", (0.0, 0.0435, -0.001542), (-0.0872664626, 0.0, 0.0)),
           ("_2", (0.0, 0.0, 0.0007), (0.0, 0.0, 0.0)),
           ("_3", (0.0, -0.0435, -0.001542), (0.0872664626, 0.0, 0.0)))
FINGER_LINKS = ("mcp_joint", "pip", "dip", "fingertip")
THUMB_LINKS = ("pip_4", "thumb_pip", "thumb_dip", "thumb_fingertip")
FINGER_MASSES = (0.0119, 0.065, 0.0355, 0.0264)
THUMB_MASSES = (0.0176, 0.0119, 0.038, 0.0556)
PALM_MASS = 0.4154


def pad_center(length):
    return (PAD_OFFSET_X, 0.0, length)


def link_box(length):
    return (-0.5 * W, -0.5 * SECTION_Y, 0.0), (0.5 * W, 0.5 * SECTION_Y, length)


def cap_shell(center, radius):
    """A closed solid: the spherical cap around +z up to PAD_POLAR_DEG, closed by a fan to the
    centre of its rim circle. Outward counter-clockwise triangles."""
    verts = [la.add(center, (0.0, 0.0, radius))]
    for i in range(1, PAD_RINGS + 1):
        t = math.radians(PAD_POLAR_DEG) * i / PAD_RINGS
        for k in range(PAD_SECTORS):
            a = 2.0 * math.pi * k / PAD_SECTORS
            verts.append(la.add(center, (radius * math.sin(t) * math.cos(a), radius * math.sin(t) * math.sin(a),
                                         radius * math.cos(t))))
    rim_z = radius * math.cos(math.radians(PAD_POLAR_DEG))
    verts.append(la.add(center, (0.0, 0.0, rim_z)))
    bottom = len(verts) - 1

    def ring(i, k):
        return 1 + (i - 1) * PAD_SECTORS + k % PAD_SECTORS
    tris = [(0, ring(1, k), ring(1, k + 1)) for k in range(PAD_SECTORS)]
    for i in range(1, PAD_RINGS):
        for k in range(PAD_SECTORS):
            a, b, c, d = ring(i, k), ring(i + 1, k), ring(i + 1, k + 1), ring(i, k + 1)
            tris += [(a, b, c), (a, c, d)]
    tris += [(bottom, ring(PAD_RINGS, k + 1), ring(PAD_RINGS, k)) for k in range(PAD_SECTORS)]
    return verts, tris


def tip_mesh(length):
    bv, bt = fx.box_mesh(*link_box(length))
    cv, ct = cap_shell(pad_center(length), PAD_RADIUS)
    return bv + cv, bt + [(a + len(bv), b + len(bv), c + len(bv)) for a, b, c in ct]


def meshes():
    out = {}
    lo = tuple(c - 0.5 * s for c, s in zip(fx.PALM_CENTER, fx.PALM_SIZE))
    hi = tuple(c + 0.5 * s for c, s in zip(fx.PALM_CENTER, fx.PALM_SIZE))
    out["palm_lower.stl"] = fx.binary_stl(*fx.box_mesh(lo, hi), "leap_style palm_lower, metres")
    for k, length in enumerate(FINGER_LENGTHS[:3]):
        out["%s.stl" % FINGER_LINKS[k]] = fx.binary_stl(*fx.box_mesh(*link_box(length)),
                                                        "leap_style %s, metres" % FINGER_LINKS[k])
    out["fingertip.stl"] = fx.binary_stl(*tip_mesh(FINGER_LENGTHS[3]), "leap_style fingertip, metres")
    lo = tuple(c - 0.5 * s for c, s in zip(fx.THUMB_BASE_CENTER, fx.THUMB_BASE_SIZE))
    hi = tuple(c + 0.5 * s for c, s in zip(fx.THUMB_BASE_CENTER, fx.THUMB_BASE_SIZE))
    out["pip_4.stl"] = fx.binary_stl(*fx.box_mesh(lo, hi), "leap_style pip_4, metres")
    for k in (1, 2):
        out["%s.stl" % THUMB_LINKS[k]] = fx.binary_stl(*fx.box_mesh(*link_box(fx.THUMB_OFFSETS[k][2])),
                                                       "leap_style %s, metres" % THUMB_LINKS[k])
    out["thumb_fingertip.stl"] = fx.binary_stl(*tip_mesh(fx.THUMB_OFFSETS[3][2]),
                                               "leap_style thumb_fingertip, metres")
    return out


def link_xml(name, mesh, mass, lo, hi):
    inertia, com = fx.box_inertia(mass, lo, hi)
    geometry = '<mesh filename="meshes/%s"/>' % mesh
    return (['  <link name="%s">' % name,
             '    <visual>',
             '      <origin xyz="0 0 0" rpy="0 0 0"/>',
             '      <geometry>',
             '        %s' % geometry,
             '      </geometry>',
             '    </visual>',
             '    <collision>',
             '      <origin xyz="0 0 0" rpy="0 0 0"/>',
             '      <geometry>',
             '        %s' % geometry,
             '      </geometry>',
             '    </collision>'] + fx.inertial_xml(mass, com, inertia) + ['  </link>'])


def joint_xml(name, parent, child, xyz, rpy, axis, limit):
    return ['  <joint name="%s" type="revolute">' % name,
            '    <origin xyz="%s" rpy="%s"/>' % (fx.vec(xyz), fx.vec(rpy)),
            '    <parent link="%s"/>' % parent,
            '    <child link="%s"/>' % child,
            '    <axis xyz="%s"/>' % fx.vec(axis),
            '    <limit effort="%s" velocity="8.48" lower="%s" upper="%s"/>' %
            (fx.fmt(EFFORT), fx.fmt(limit[0]), fx.fmt(limit[1])),
            '  </joint>']


def robot_urdf():
    out = ['<?xml version="1.0" ?>',
           '<!-- leap_style_description: a right hand with mesh fingertips, in the style of public hand -->',
           '<!-- descriptions. Test fixture of bigrasp, generated by                                    -->',
           '<!-- tests/physics/data/generate_mesh_tip_hand.py.                                          -->',
           '<robot name="leap_style_right">']
    lo = tuple(c - 0.5 * s for c, s in zip(fx.PALM_CENTER, fx.PALM_SIZE))
    hi = tuple(c + 0.5 * s for c, s in zip(fx.PALM_CENTER, fx.PALM_SIZE))
    out += link_xml("palm_lower", "palm_lower.stl", PALM_MASS, lo, hi)
    joint = 0
    for suffix, xyz, rpy in FINGERS:
        parent = "palm_lower"
        for k in range(4):
            child = FINGER_LINKS[k] + suffix
            out += link_xml(child, "%s.stl" % FINGER_LINKS[k], FINGER_MASSES[k], *link_box(FINGER_LENGTHS[k]))
            if k == 0:
                out += joint_xml(str(joint), parent, child, xyz, rpy, (0.0, 0.0, 1.0), fx.FINGER_LIMITS[0])
            else:
                out += joint_xml(str(joint), parent, child, (0.0, 0.0, FINGER_LENGTHS[k - 1]), (0.0, 0.0, 0.0),
                                 (0.0, 1.0, 0.0), fx.FINGER_LIMITS[k])
            parent, joint = child, joint + 1
    parent = "palm_lower"
    joint_xyz = [(-0.0182, 0.019333, -0.045987)] + list(fx.THUMB_OFFSETS[:3])
    joint_rpy = [(3.14159265359, -1.48352986419, 1.57079632679)] + [(0.0, 0.0, 0.0)] * 3
    axes = ((-1.0, 0.0, 0.0), (0.0, 0.0, 1.0), (0.0, 1.0, 0.0), (0.0, 1.0, 0.0))
    for k in range(4):
        child = THUMB_LINKS[k]
        if k == 0:
            lo = tuple(c - 0.5 * s for c, s in zip(fx.THUMB_BASE_CENTER, fx.THUMB_BASE_SIZE))
            hi = tuple(c + 0.5 * s for c, s in zip(fx.THUMB_BASE_CENTER, fx.THUMB_BASE_SIZE))
        else:
            lo, hi = link_box(fx.THUMB_OFFSETS[k][2])
        out += link_xml(child, "%s.stl" % child, THUMB_MASSES[k], lo, hi)
        out += joint_xml(str(joint), parent, child, joint_xyz[k], joint_rpy[k], axes[k], fx.THUMB_LIMITS[k])
        parent, joint = child, joint + 1
    out.append('</robot>')
    return ("\n".join(out) + "\n").encode("ascii")


def expected_pads():
    pads = {"_comment": "The pad spheres as generate_mesh_tip_hand.py builds them: centre in the "
                        "fingertip link's frame (m) and radius (m)."}
    for suffix, _, _ in FINGERS:
        pads["fingertip" + suffix] = {"center_m": list(pad_center(FINGER_LENGTHS[3])), "radius_m": PAD_RADIUS}
    pads["thumb_fingertip"] = {"center_m": list(pad_center(fx.THUMB_OFFSETS[3][2])), "radius_m": PAD_RADIUS}
    return (json.dumps(fx.rounded(pads), indent=1, sort_keys=True) + "\n").encode("ascii")


def build_all():
    files = {OUT + "/robot.urdf": robot_urdf(), OUT + "/expected_pads.json": expected_pads()}
    for name, data in meshes().items():
        files[OUT + "/meshes/" + name] = data
    return files


def check(root):
    """Every link's mesh is closed and outward (each shell), no sphere anywhere, and the pad
    vertices of each fingertip lie on its expected sphere (to float32 rounding)."""
    urdf = open(os.path.join(root, OUT, "robot.urdf")).read()
    fx.require("<sphere" not in urdf, "robot.urdf has a sphere")
    fx.require(urdf.count("<inertial>") == urdf.count("<link ") == 17, "robot.urdf: every link has <inertial>")
    pads = json.load(open(os.path.join(root, OUT, "expected_pads.json")))
    for name in sorted(os.listdir(os.path.join(root, OUT, "meshes"))):
        tris = fx.read_stl(os.path.join(root, OUT, "meshes", name))
        fx.require(fx.signed_volume(tris) > 0.0, "%s is inward or empty" % name)
        if name.endswith("fingertip.stl"):
            fx.require(fx.signed_volume(tris[:12]) > 0.0 and fx.signed_volume(tris[12:]) > 0.0,
                       "%s: a shell is inward" % name)
            pad = pads[name[:-4]]
            on = [p for t in tris[12:] for p in t
                  if abs(la.norm(la.sub(p, pad["center_m"])) - pad["radius_m"]) < 1e-7]
            fx.require(len(on) > 3 * PAD_RINGS * PAD_SECTORS, "%s: pad vertices off the sphere" % name)
            fx.require(la.norm(pad["center_m"]) > 0.02, "%s: the pad is not off the link origin" % name)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=HERE, help="directory (default: beside this script)")
    ap.add_argument("--check", action="store_true", help="regenerate into a temp dir, compare, validate")
    args = ap.parse_args()
    files = build_all()
    if not args.check:
        fx.write_tree(args.out, files, with_expected=False)
        print("wrote %d files under %s" % (len(files), os.path.join(args.out, OUT)))
        return 0
    try:
        with tempfile.TemporaryDirectory() as tmp:
            for rel in fx.write_tree(tmp, files, with_expected=False):
                mine = os.path.join(args.out, rel)
                fx.require(os.path.exists(mine), "%s is missing; run generate_mesh_tip_hand.py" % mine)
                fx.require(filecmp.cmp(mine, os.path.join(tmp, rel), shallow=False),
                           "%s differs from the generator's output; rerun generate_mesh_tip_hand.py" % mine)
        check(args.out)
    except (fx.CheckError, la.CheckError) as e:
        print("generate_mesh_tip_hand.py --check FAILED: %s" % e, file=sys.stderr)
        return 1
    print("generate_mesh_tip_hand.py --check: %d files up to date and valid" % len(files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
