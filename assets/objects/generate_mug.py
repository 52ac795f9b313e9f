#!/usr/bin/env python3
"""Writes mug.obj: a closed, outward-oriented triangle mesh of a mug with a cavity and a handle.

Object frame: z up along the mug's axis, origin at the centre of its bottom face; the handle is
on the +x side, in the x-z plane. Units: metres. Two closed shells (genus 0 and genus 1) that
do not touch, one rigid object:
  body    a surface of revolution: outer radius 40 mm, height 95 mm, wall 6 mm (inner radius
          34 mm), floor 6 mm thick (inner floor at z = 6 mm); SEGMENTS vertices per ring.
  handle  a rectangular frame in the x-z plane (a square-section tube, 8 stations per side),
          12 mm deep in y: outer x in [41, 85] mm, z in
          [15, 90] mm, bars 7 mm thick, so its opening is x in [48, 78] mm, z in [22, 83] mm
          (30 mm x 61 mm); 1 mm clear of the wall.
Python 3 standard library only.

  generate_mug.py                regenerate the OBJ beside this script
  generate_mug.py --out DIR      write it into DIR
  generate_mug.py --check        regenerate into a temp dir, require byte equality with the
                                 checked-in file, and validate it (closed oriented 2-manifold,
                                 positive volume equal to the analytic one of the polyhedron)
"""

import argparse
import filecmp
import math
import os
import sys
import tempfile

SEGMENTS = 48
R_OUT, R_IN, HEIGHT, FLOOR = 0.040, 0.034, 0.095, 0.006
HANDLE_X, HANDLE_Z, HANDLE_BAR, HANDLE_DEPTH = (0.041, 0.085), (0.015, 0.090), 0.007, 0.012
HANDLE_STATIONS = 8


def body():
    """Rings (radius, z) from the bottom centre round to the inner floor centre."""
    verts, tris = [(0.0, 0.0, 0.0)], []
    profile = ((R_OUT, 0.0), (R_OUT, HEIGHT), (R_IN, HEIGHT), (R_IN, FLOOR))
    for r, z in profile:
        for k in range(SEGMENTS):
            a = 2.0 * math.pi * k / SEGMENTS
            verts.append((r * math.cos(a), r * math.sin(a), z))
    verts.append((0.0, 0.0, FLOOR))
    top = len(verts) - 1

    def ring(i, k):
        return 1 + i * SEGMENTS + k % SEGMENTS
    for k in range(SEGMENTS):
        tris.append((0, ring(0, k + 1), ring(0, k)))  # bottom, facing -z
        for i in range(3):  # outer wall, rim, inner wall: outward by the profile's direction
            a, b = ring(i, k), ring(i, k + 1)
            c, d = ring(i + 1, k + 1), ring(i + 1, k)
            tris += [(a, b, c), (a, c, d)]
        tris.append((top, ring(3, k), ring(3, k + 1)))  # inner floor, facing +z
    return verts, tris


def handle():
    """A rectangular frame: a tube of square section swept round the rectangle between the outer
    and inner outlines, HANDLE_STATIONS stations per side (so that the convex decomposition sees
    its long bars as bars), over y in [-d, d]."""
    (x0, x1), (z0, z1), t, d = HANDLE_X, HANDLE_Z, HANDLE_BAR, 0.5 * HANDLE_DEPTH
    outer = ((x0, z0), (x1, z0), (x1, z1), (x0, z1))
    inner = ((x0 + t, z0 + t), (x1 - t, z0 + t), (x1 - t, z1 - t), (x0 + t, z1 - t))
    verts = []
    for k in range(4):
        for s in range(HANDLE_STATIONS):
            f = s / HANDLE_STATIONS
            (ox, oz), (ox1, oz1) = outer[k], outer[(k + 1) % 4]
            (ix, iz), (ix1, iz1) = inner[k], inner[(k + 1) % 4]
            o = (ox + f * (ox1 - ox), oz + f * (oz1 - oz))
            i = (ix + f * (ix1 - ix), iz + f * (iz1 - iz))
            # Section corners, going round: outer -y, outer +y, inner +y, inner -y.
            verts += [(o[0], -d, o[1]), (o[0], d, o[1]), (i[0], d, i[1]), (i[0], -d, i[1])]
    n = 4 * HANDLE_STATIONS
    tris = []
    for s in range(n):
        a, b = 4 * s, 4 * ((s + 1) % n)
        for c in range(4):
            p, q = a + c, a + (c + 1) % 4
            r, w = b + (c + 1) % 4, b + c
            tris += [(p, r, w), (p, q, r)]
    return verts, tris


def obj_text():
    out = ["# mug.obj: written by assets/objects/generate_mug.py; do not edit by hand.",
           "# Body (revolution, %d segments) and handle (rectangular frame), metres, z up." % SEGMENTS]
    offset = 0
    for verts, tris in (body(), handle()):
        out += ["v %.9f %.9f %.9f" % v for v in verts]
        out += ["f %d %d %d" % (a + 1 + offset, b + 1 + offset, c + 1 + offset) for a, b, c in tris]
        offset += len(verts)
    return "\n".join(out) + "\n"


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            p = line.split()
            if p and p[0] == "v":
                verts.append(tuple(float(x) for x in p[1:4]))
            elif p and p[0] == "f":
                faces.append(tuple(int(x) - 1 for x in p[1:4]))
    return verts, faces


def check(path):
    verts, faces = read_obj(path)
    edges = {}
    for f in faces:
        for k in range(3):
            e = (f[k], f[(k + 1) % 3])
            edges[e] = edges.get(e, 0) + 1
    for (a, b), n in edges.items():
        if n != 1 or edges.get((b, a)) != 1:
            raise SystemExit("mug.obj: edge %d-%d is not shared by exactly two opposite triangles" % (a, b))
    vol = 0.0
    for a, b, c in faces:
        pa, pb, pc = verts[a], verts[b], verts[c]
        vol += (pa[0] * (pb[1] * pc[2] - pb[2] * pc[1]) - pa[1] * (pb[0] * pc[2] - pb[2] * pc[0]) +
                pa[2] * (pb[0] * pc[1] - pb[1] * pc[0])) / 6.0
    # The polyhedron's volume: regular SEGMENTS-gon areas times heights, plus the handle frame.
    polygon = 0.5 * SEGMENTS * math.sin(2.0 * math.pi / SEGMENTS)
    body_v = polygon * (R_OUT ** 2 * HEIGHT - R_IN ** 2 * (HEIGHT - FLOOR))
    (x0, x1), (z0, z1), t = HANDLE_X, HANDLE_Z, HANDLE_BAR
    handle_v = ((x1 - x0) * (z1 - z0) - (x1 - x0 - 2 * t) * (z1 - z0 - 2 * t)) * HANDLE_DEPTH
    # Vertices are written to 9 decimals (1e-9 m), about 1e-7 of the volume.
    if abs(vol - body_v - handle_v) > 1e-7 * (body_v + handle_v):
        raise SystemExit("mug.obj: volume %.12g, expected %.12g" % (vol, body_v + handle_v))
    return vol


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=here)
    ap.add_argument("--check", action="store_true")
    args = ap.parse_args()
    if not args.check:
        path = os.path.join(args.out, "mug.obj")
        with open(path, "w", encoding="ascii", newline="\n") as f:
            f.write(obj_text())
        print("wrote", path)
        return 0
    with tempfile.TemporaryDirectory() as tmp:
        fresh = os.path.join(tmp, "mug.obj")
        with open(fresh, "w", encoding="ascii", newline="\n") as f:
            f.write(obj_text())
        mine = os.path.join(args.out, "mug.obj")
        if not os.path.exists(mine) or not filecmp.cmp(mine, fresh, shallow=False):
            print("generate_mug.py --check FAILED: %s differs; rerun generate_mug.py" % mine, file=sys.stderr)
            return 1
    vol = check(mine)
    print("generate_mug.py --check: mug.obj up to date, closed and oriented; volume %.6g m^3" % vol)
    return 0


if __name__ == "__main__":
    sys.exit(main())
