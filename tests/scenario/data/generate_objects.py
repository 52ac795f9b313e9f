#!/usr/bin/env python3
"""Writes the user-object fixtures under tests/scenario/data/, in the layout object datasets use.

  scanned_bottle/model.urdf            one link `scanned_bottle`: an <inertial> whose centre of mass
                                       is off the surface's centroid and whose inertia tensor is
                                       not diagonal, a visual and a collision mesh both placed by
                                       <origin rpy="pi/2 0 0"> (the meshes are y-up, as scans often
                                       are; the link frame is z-up), and
                                       <contact><lateral_friction value="0.6"/>.
  scanned_bottle/meshes/visual.obj     the exact surface: a bottle-like solid, 90 x 150 x 250 mm
                                       (a superellipse section on a rounded-rectangle profile),
                                       with a concave waist (a grip groove 14 % deep at 85 mm above
                                       the middle), seeded radial noise of +-0.05 mm on every
                                       vertex as a scan has, 15,616 triangles (written as quads; 1 um digits).
  scanned_bottle/meshes/collision.obj  its decomposition for Bullet: 144 convex pieces (12 bands
                                       in height x 12 sectors around the axis), one `o` group
                                       each, as V-HACD and CoACD write them; each piece is the
                                       hull of its vertices (its faces only reference them;
                                       10 um digits).

Frames: O is the URDF link frame (z up, origin at the bounding-box centre of the solid); M is the
meshes' frame, X_OM = rotation of +90 deg about x: p_O = (x_M, -z_M, y_M). Units: metres.
Deterministic: the noise comes from random.Random(SEED). Python 3 standard library only.

  generate_objects.py           rewrite everything
  generate_objects.py --check   regenerate into a temp dir, require byte equality with the
                                checked-in files, and validate them (closed oriented 2-manifold,
                                triangle and piece counts, a physical inertia); prints the mass
                                properties in O and in M (the frame of the mesh-file scenario)
"""

import argparse
import filecmp
import math
import os
import random
import sys
import tempfile

SEED = 26
HALF_X, HALF_Y, HALF_Z = 0.045, 0.075, 0.125  # m, the solid's half extents in O
SECTION_EXPONENT = 4.0  # superellipse |x/a|^n + |y/b|^n = 1
PROFILE_EXPONENT = 12.0  # section scale s(z) = (1 - |z/H|^m)^(1/m): flat ends, rounded edges
WAIST_DEPTH, WAIST_Z, WAIST_WIDTH = 0.14, 0.085, 0.014  # relative depth, centre (m), width (m)
NOISE_M = 0.00005  # radial noise amplitude (m)
SEGMENTS, LATITUDES = 128, 61  # vertices per ring; rings between the poles
BANDS, SECTORS = 12, 12  # pieces of the decomposition
MASS_KG = 0.31
COM_OFFSET_O = (0.004, -0.006, -0.028)  # m, from the surface's centroid: the liquid settled
INERTIA_TURN_DEG = (8.0, -5.0, 20.0)  # rotation (rpy) of the uniform-density principal axes
LATERAL_FRICTION = 0.6


def fmt(x):
    s = "%.12g" % x
    return "0" if s in ("-0", "0") else s


def section_point(t):
    """The unit-scale superellipse point at parameter angle t (counter-clockwise from +x)."""
    e = 2.0 / SECTION_EXPONENT
    c, s = math.cos(t), math.sin(t)
    return HALF_X * math.copysign(abs(c) ** e, c), HALF_Y * math.copysign(abs(s) ** e, s)


def scale_at(z):
    u = min(1.0, abs(z) / HALF_Z)
    s = (1.0 - u ** PROFILE_EXPONENT) ** (1.0 / PROFILE_EXPONENT)
    return s * (1.0 - WAIST_DEPTH * math.exp(-((z - WAIST_Z) / WAIST_WIDTH) ** 2))


def ring_z(i):
    """z of ring i (1..LATITUDES), denser near the ends where the profile turns."""
    theta = math.pi * i / (LATITUDES + 1)
    return -HALF_Z * math.cos(theta)


def surface_o():
    """Vertices (O) and triangles of the exact surface: south pole, rings, north pole."""
    rng = random.Random(SEED)
    verts = [(0.0, 0.0, -HALF_Z)]
    for i in range(1, LATITUDES + 1):
        z = ring_z(i)
        s = scale_at(z)
        for k in range(SEGMENTS):
            x, y = section_point(2.0 * math.pi * k / SEGMENTS)
            r = math.hypot(x, y) * s
            n = 1.0 + rng.uniform(-NOISE_M, NOISE_M) / r
            verts.append((x * s * n, y * s * n, z))
    verts.append((0.0, 0.0, HALF_Z))
    north = len(verts) - 1
    ring = lambda i, k: 1 + (i - 1) * SEGMENTS + (k % SEGMENTS)
    faces = []  # quads and triangles, counter-clockwise seen from outside
    for k in range(SEGMENTS):
        faces.append((0, ring(1, k + 1), ring(1, k)))
    for i in range(1, LATITUDES):
        for k in range(SEGMENTS):
            faces.append((ring(i, k), ring(i, k + 1), ring(i + 1, k + 1), ring(i + 1, k)))
    for k in range(SEGMENTS):
        faces.append((north, ring(LATITUDES, k), ring(LATITUDES, k + 1)))
    return verts, faces


def pieces_o(verts):
    """The decomposition: per band of rings and sector of segments, surface vertices there and
    the axis points at the band's ends (each piece is the hull of these; like V-HACD's pieces
    they bridge the waist's groove and cut a little into the barrel between their rings)."""
    rows = [0] + [round(LATITUDES * b / BANDS) for b in range(1, BANDS)] + [LATITUDES + 1]
    ring = lambda i, k: 1 + (i - 1) * SEGMENTS + (k % SEGMENTS)
    out = []
    for b in range(BANDS):
        lo, hi = rows[b], rows[b + 1]
        for s in range(SECTORS):
            k0, k1 = s * SEGMENTS // SECTORS, (s + 1) * SEGMENTS // SECTORS
            # The band's end rings and its middle one; every other segment and the sector's ends.
            segments = sorted(set(range(k0, k1 + 1, 2)) | {k1})
            pts = []
            for i in sorted({lo, (lo + hi) // 2, hi}):
                if i == 0:
                    pts.append(verts[0])
                elif i == LATITUDES + 1:
                    pts.append(verts[-1])
                else:
                    pts += [verts[ring(i, k)] for k in segments]
            z_lo = verts[0][2] if lo == 0 else ring_z(lo)
            z_hi = verts[-1][2] if hi == LATITUDES + 1 else ring_z(hi)
            pts += [(0.0, 0.0, z_lo), (0.0, 0.0, z_hi)]
            out.append(pts)
    return out


def o_to_m(p):
    """p_M from p_O for X_OM = Rx(+90 deg): p_O = (x_M, -z_M, y_M)."""
    return (p[0], p[2], -p[1])


def mass_properties(verts, tris):
    """Volume, centroid and inertia per unit mass about the centroid of a closed outward mesh."""
    vol, c = 0.0, [0.0, 0.0, 0.0]
    second = [[0.0] * 3 for _ in range(3)]  # integral of x_i x_j dV
    for a, b, d in tris:
        p, q, r = verts[a], verts[b], verts[d]
        v6 = (p[0] * (q[1] * r[2] - q[2] * r[1]) - p[1] * (q[0] * r[2] - q[2] * r[0]) +
              p[2] * (q[0] * r[1] - q[1] * r[0]))
        vol += v6 / 6.0
        for i in range(3):
            c[i] += v6 / 24.0 * (p[i] + q[i] + r[i])
            for j in range(3):
                second[i][j] += v6 / 120.0 * (p[i] * p[j] + q[i] * q[j] + r[i] * r[j] +
                                              (p[i] + q[i] + r[i]) * (p[j] + q[j] + r[j]))
    c = [x / vol for x in c]
    cov = [[second[i][j] / vol - c[i] * c[j] for j in range(3)] for i in range(3)]
    tr = cov[0][0] + cov[1][1] + cov[2][2]
    unit_inertia = [[(tr if i == j else 0.0) - cov[i][j] for j in range(3)] for i in range(3)]
    return vol, c, unit_inertia


def rot_rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr]]


def mat_mul(a, b):
    return [[sum(a[i][k] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def transpose(a):
    return [[a[j][i] for j in range(3)] for i in range(3)]


def urdf_inertial(verts, tris):
    """The URDF's mass, centre of mass and inertia (O): the uniform-density principal moments at
    MASS_KG, turned by INERTIA_TURN_DEG (so not diagonal in O), about a centre of mass moved by
    COM_OFFSET_O from the centroid."""
    _, centroid, unit = mass_properties(verts, tris)
    diag = [[MASS_KG * unit[i][i] if i == j else 0.0 for j in range(3)] for i in range(3)]
    R = rot_rpy(*[math.radians(a) for a in INERTIA_TURN_DEG])
    inertia = mat_mul(mat_mul(R, diag), transpose(R))
    com = [centroid[i] + COM_OFFSET_O[i] for i in range(3)]
    return com, inertia


def write_obj(path, header, groups, digits):
    """groups: [(name or None, vertices, faces)], faces 0-based into the group's vertices."""
    lines = ["# " + h for h in header]
    base = 1
    for name, verts, faces in groups:
        if name:
            lines.append("o " + name)
        lines += [("v %.{0}f %.{0}f %.{0}f".format(digits)) % v for v in verts]
        lines += ["f " + " ".join(str(base + i) for i in f) for f in faces]
        base += len(verts)
    with open(path, "w", encoding="ascii", newline="\n") as f:
        f.write("\n".join(lines) + "\n")


def urdf_text(com, inertia):
    I = inertia
    return """<?xml version="1.0"?>
<!-- model.urdf: written by tests/scenario/data/generate_objects.py; do not edit by hand. -->
<robot name="scanned_bottle">
  <link name="scanned_bottle">
    <contact>
      <lateral_friction value="%s"/>
    </contact>
    <inertial>
      <origin xyz="%s %s %s" rpy="0 0 0"/>
      <mass value="%s"/>
      <inertia ixx="%s" ixy="%s" ixz="%s" iyy="%s" iyz="%s" izz="%s"/>
    </inertial>
    <visual>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry>
        <mesh filename="meshes/visual.obj" scale="1 1 1"/>
      </geometry>
    </visual>
    <collision>
      <origin xyz="0 0 0" rpy="1.5707963267949 0 0"/>
      <geometry>
        <mesh filename="meshes/collision.obj" scale="1 1 1"/>
      </geometry>
    </collision>
  </link>
</robot>
""" % (fmt(LATERAL_FRICTION), fmt(com[0]), fmt(com[1]), fmt(com[2]), fmt(MASS_KG), fmt(I[0][0]),
       fmt(I[0][1]), fmt(I[0][2]), fmt(I[1][1]), fmt(I[1][2]), fmt(I[2][2]))


def triangles(faces):
    return [t for f in faces for t in [(f[0], f[k], f[k + 1]) for k in range(1, len(f) - 1)]]


def fan(n):
    """Faces that reference every one of n points (the reader takes the hull of each piece)."""
    return [(0, k, k + 1) for k in range(1, n - 1)]


def write_all(out):
    verts, faces = surface_o()
    com, inertia = urdf_inertial(verts, triangles(faces))
    root = os.path.join(out, "scanned_bottle")
    os.makedirs(os.path.join(root, "meshes"), exist_ok=True)
    header = ["written by tests/scenario/data/generate_objects.py; do not edit by hand.",
              "Frame M (y up): p_O = (x_M, -z_M, y_M) in the URDF link frame O. Metres."]
    write_obj(os.path.join(root, "meshes", "visual.obj"), header + ["The exact surface."],
              [(None, [o_to_m(v) for v in verts], faces)], 6)
    pieces = [[o_to_m(p) for p in piece] for piece in pieces_o(verts)]
    write_obj(os.path.join(root, "meshes", "collision.obj"),
              header + ["%d convex pieces, one `o` group each." % len(pieces)],
              [("convex_%d" % i, p, fan(len(p))) for i, p in enumerate(pieces)], 5)
    with open(os.path.join(root, "model.urdf"), "w", encoding="ascii", newline="\n") as f:
        f.write(urdf_text(com, inertia))
    return verts, faces, com, inertia


def check(out):
    verts, faces = surface_o()
    tris = triangles(faces)
    assert len(tris) == 2 * SEGMENTS * LATITUDES == 15616, len(tris)
    edges = {}
    for t in tris:
        for k in range(3):
            e = (t[k], t[(k + 1) % 3])
            assert e not in edges, "non-manifold edge %s" % (e,)
            edges[e] = 1
    assert all((b, a) in edges for a, b in edges), "open or mis-oriented"
    vol, centroid, _ = mass_properties(verts, tris)
    assert vol > 0.0
    com, inertia = urdf_inertial(verts, tris)
    d = sorted(_eigenvalues(inertia))
    assert d[0] > 0 and d[2] <= d[0] + d[1], d
    assert abs(inertia[0][1]) > 1e-6 * d[2], "inertia is diagonal"
    assert len(pieces_o(verts)) == BANDS * SECTORS > 100
    R = [[1, 0, 0], [0, 0, 1], [0, -1, 0]]  # R_MO
    I_M = mat_mul(mat_mul(R, inertia), transpose(R))
    print("volume %.6g m^3, centroid (O) %s" % (vol, " ".join(fmt(x) for x in centroid)))
    print("centre of mass (O) [%s], (M) [%s]" % (", ".join(fmt(x) for x in com),
                                                ", ".join(fmt(x) for x in o_to_m(com))))
    print("inertia (M) {ixx: %s, iyy: %s, izz: %s, ixy: %s, ixz: %s, iyz: %s}" % (
        fmt(I_M[0][0]), fmt(I_M[1][1]), fmt(I_M[2][2]), fmt(I_M[0][1]), fmt(I_M[0][2]), fmt(I_M[1][2])))


def _eigenvalues(a):
    """Eigenvalues of a symmetric 3x3 matrix (the trigonometric closed form)."""
    p1 = a[0][1] ** 2 + a[0][2] ** 2 + a[1][2] ** 2
    q = (a[0][0] + a[1][1] + a[2][2]) / 3.0
    p2 = sum((a[i][i] - q) ** 2 for i in range(3)) + 2 * p1
    p = math.sqrt(p2 / 6.0)
    b = [[(a[i][j] - (q if i == j else 0.0)) / p for j in range(3)] for i in range(3)]
    det = (b[0][0] * (b[1][1] * b[2][2] - b[1][2] * b[2][1]) - b[0][1] * (b[1][0] * b[2][2] - b[1][2] * b[2][0]) +
           b[0][2] * (b[1][0] * b[2][1] - b[1][1] * b[2][0]))
    phi = math.acos(max(-1.0, min(1.0, det / 2.0))) / 3.0
    e1 = q + 2 * p * math.cos(phi)
    e3 = q + 2 * p * math.cos(phi + 2 * math.pi / 3)
    return [e1, 3 * q - e1 - e3, e3]


FILES = ["scanned_bottle/model.urdf", "scanned_bottle/meshes/visual.obj",
         "scanned_bottle/meshes/collision.obj"]


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=here)
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    if not args.check:
        write_all(args.out)
        print("wrote", ", ".join(FILES))
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        write_all(tmp)
        for name in FILES:
            mine = os.path.join(args.out, name)
            if not os.path.exists(mine) or not filecmp.cmp(mine, os.path.join(tmp, name), shallow=False):
                print("generate_objects.py --check FAILED: %s differs; rerun generate_objects.py" % mine,
                      file=sys.stderr)
                return 1
    check(args.out)
    print("generate_objects.py --check: fixtures up to date and valid")
    return 0


if __name__ == "__main__":
    sys.exit(main())
