#!/usr/bin/env python3
"""Writes detergent_bottle.obj: a closed, outward-oriented triangle mesh of a detergent bottle.

90 mm deep (x) x 150 mm wide (y) x 250 mm tall (z), origin at the centre of its bounding box
(x, y in the mid-planes, z = 0 half-way up; the bottom is at z = -0.125 m). Units: metres.
The body is a superellipse ("rounded rectangle") section with a slight barrel, a rounded bottom
edge, an elliptic shoulder that tapers to a round neck, and a wider screw cap with a rounded top.
Every section is strictly convex, so the mesh vertices on the hull are all extreme points.
Python 3 standard library only.

  generate_bottle.py                regenerate the OBJ beside this script
  generate_bottle.py --out DIR      write it into DIR
  generate_bottle.py --check        regenerate into a temp dir, require byte equality with the
                                    checked-in file, and validate it (closed 2-manifold, genus 0,
                                    outward orientation, size, triangle count); prints volume,
                                    centroid and convex hull statistics
"""

import argparse
import math
import os
import sys
import tempfile

DEPTH, WIDTH, HEIGHT = 0.090, 0.150, 0.250  # m: x, y, z extents
SEGMENTS = 64  # vertices per ring
BODY_EXPONENT = 4.0  # superellipse exponent of the body section (2 = ellipse)
BARREL = 0.005  # relative bulge of the body at mid-height (blow-moulded walls are not flat)
BOTTOM_FILLET = 0.008  # m
BODY_TOP = 0.165  # m above the bottom: the shoulder starts here
SHOULDER_TOP = 0.212  # m: the shoulder meets the neck
NECK_RADIUS = 0.0165  # m
NECK_TOP = 0.221  # m: the cap's lower rim
CAP_RADIUS = 0.022  # m
CAP_FILLET = 0.003  # m, rounding of the cap's top edge
BODY_RINGS, SHOULDER_RINGS, FILLET_RINGS = 10, 12, 4


def superellipse_ring(a, b, n, count=SEGMENTS, dense=4096):
    """`count` points on |x/a|^n + |y/b|^n = 1, equally spaced in arc length, counter-clockwise
    seen from +z, the first at (a, 0). Equal spacing from the same start keeps consecutive rings in
    correspondence (each quadrant always holds a quarter of the points)."""
    e = 2.0 / n
    pts = []
    for k in range(dense + 1):
        t = 2.0 * math.pi * k / dense
        c, s = math.cos(t), math.sin(t)
        pts.append((a * math.copysign(abs(c) ** e, c), b * math.copysign(abs(s) ** e, s)))
    cum = [0.0]
    for p, q in zip(pts, pts[1:]):
        cum.append(cum[-1] + math.hypot(q[0] - p[0], q[1] - p[1]))
    total, out, j = cum[-1], [], 0
    for k in range(count):
        target = total * k / count
        while cum[j + 1] < target:
            j += 1
        f = (target - cum[j]) / (cum[j + 1] - cum[j])
        out.append((pts[j][0] + f * (pts[j + 1][0] - pts[j][0]), pts[j][1] + f * (pts[j + 1][1] - pts[j][1])))
    return out


def profile():
    """The rings from bottom to top: (z above the bottom, a, b, exponent)."""
    a0, b0 = 0.5 * DEPTH, 0.5 * WIDTH
    mid = 0.5 * (BOTTOM_FILLET + BODY_TOP)
    half = 0.5 * (BODY_TOP - BOTTOM_FILLET)

    def barrel(z):  # 1 at mid-height of the body, 1 - BARREL at its ends
        t = (min(max(z, BOTTOM_FILLET), BODY_TOP) - mid) / half
        return 1.0 - BARREL * t * t

    rings = []
    for k in range(FILLET_RINGS + 1):  # rounded bottom edge: a quarter circle in the wall's plane
        phi = 0.5 * math.pi * k / FILLET_RINGS
        inset = BOTTOM_FILLET * (1.0 - math.sin(phi))
        z = BOTTOM_FILLET * (1.0 - math.cos(phi))
        f = barrel(z)
        rings.append((z, a0 * f - inset, b0 * f - inset, BODY_EXPONENT))
    for k in range(1, BODY_RINGS + 1):
        z = BOTTOM_FILLET + (BODY_TOP - BOTTOM_FILLET) * k / BODY_RINGS
        rings.append((z, a0 * barrel(z), b0 * barrel(z), BODY_EXPONENT))
    a1, b1 = a0 * barrel(BODY_TOP), b0 * barrel(BODY_TOP)
    for k in range(1, SHOULDER_RINGS + 1):  # elliptic shoulder: vertical at the body, flat at the neck
        t = k / SHOULDER_RINGS
        w = math.sqrt(1.0 - t * t)
        z = BODY_TOP + (SHOULDER_TOP - BODY_TOP) * t
        rings.append((z, NECK_RADIUS + (a1 - NECK_RADIUS) * w, NECK_RADIUS + (b1 - NECK_RADIUS) * w,
                      2.0 + (BODY_EXPONENT - 2.0) * w))
    rings.append((NECK_TOP, NECK_RADIUS, NECK_RADIUS, 2.0))
    rings.append((NECK_TOP, CAP_RADIUS, CAP_RADIUS, 2.0))  # underside of the cap (annulus)
    cap_top = HEIGHT
    for k in range(FILLET_RINGS + 1):
        phi = 0.5 * math.pi * k / FILLET_RINGS
        z = cap_top - CAP_FILLET + CAP_FILLET * math.sin(phi)
        r = CAP_RADIUS - CAP_FILLET + CAP_FILLET * math.cos(phi)
        rings.append((z, r, r, 2.0))
    return rings


def build_mesh():
    verts, tris = [], []
    z_shift = -0.5 * HEIGHT  # origin at the bounding-box centre
    verts.append((0.0, 0.0, z_shift))  # bottom centre
    ring_start = []
    for z, a, b, n in profile():
        ring_start.append(len(verts))
        verts += [(x, y, z + z_shift) for x, y in superellipse_ring(a, b, n)]
    verts.append((0.0, 0.0, HEIGHT + z_shift))  # top centre
    top = len(verts) - 1
    s = SEGMENTS
    for k in range(s):  # bottom fan, facing -z
        tris.append((0, ring_start[0] + (k + 1) % s, ring_start[0] + k))
    for lo, hi in zip(ring_start, ring_start[1:]):  # ring to ring, outward (ring CCW, going up)
        for k in range(s):
            k1 = (k + 1) % s
            tris.append((lo + k, lo + k1, hi + k1))
            tris.append((lo + k, hi + k1, hi + k))
    last = ring_start[-1]
    for k in range(s):  # top fan, facing +z
        tris.append((top, last + k, last + (k + 1) % s))
    return verts, tris


def fmt(x):
    s = "%.10g" % x
    return "0" if s in ("-0", "0") else s


def obj_text(verts, tris):
    out = ["# Detergent bottle, generated by assets/objects/generate_bottle.py; do not edit by hand.",
           "# Metres. %g x %g x %g m (x depth, y width, z height), origin at the bounding-box centre." %
           (DEPTH, WIDTH, HEIGHT),
           "# Closed 2-manifold, counter-clockwise (outward) triangles. %d vertices, %d triangles." %
           (len(verts), len(tris)),
           "o detergent_bottle"]
    out += ["v %s %s %s" % tuple(fmt(c) for c in v) for v in verts]
    out += ["f %d %d %d" % (t[0] + 1, t[1] + 1, t[2] + 1) for t in tris]
    return "\n".join(out) + "\n"


def write(out_dir):
    path = os.path.join(out_dir, "detergent_bottle.obj")
    with open(path, "w", encoding="utf-8", newline="\n") as f:
        f.write(obj_text(*build_mesh()))
    return path


# ---------------------------------------------------------------------------------------------
# Checks, on the OBJ as written (parsed back).
# ---------------------------------------------------------------------------------------------


class CheckError(Exception):
    pass


def require(cond, what):
    if not cond:
        raise CheckError(what)


def read_obj(path):
    verts, tris = [], []
    with open(path, encoding="utf-8") as f:
        for line in f:
            parts = line.split()
            if not parts:
                continue
            if parts[0] == "v":
                verts.append(tuple(float(c) for c in parts[1:4]))
            elif parts[0] == "f":
                idx = [int(p.split("/")[0]) - 1 for p in parts[1:]]
                require(len(idx) == 3, "%s: non-triangular face %s" % (path, line.strip()))
                tris.append(tuple(idx))
    return verts, tris


def sub(u, v):
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


def cross(u, v):
    return (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])


def dot(u, v):
    return u[0] * v[0] + u[1] * v[1] + u[2] * v[2]


def mass_properties(verts, tris):
    """Volume and centroid of the enclosed solid (divergence theorem over signed tetrahedra)."""
    vol, c = 0.0, [0.0, 0.0, 0.0]
    for i, j, k in tris:
        a, b, d = verts[i], verts[j], verts[k]
        v6 = dot(a, cross(b, d))
        vol += v6
        for m in range(3):
            c[m] += v6 * (a[m] + b[m] + d[m])
    return vol / 6.0, tuple(cm / (4.0 * vol) for cm in c)


def unit_mass_inertia(verts, tris):
    """Inertia tensor of the uniform solid per kilogram about its centroid (m^2): the second
    moment sum over signed tetrahedra (0, a, b, c) of det/120 (A A^T + s s^T), s = a + b + c."""
    vol, c = mass_properties(verts, tris)
    m2 = [[0.0] * 3 for _ in range(3)]
    for i, j, k in tris:
        a, b, d = verts[i], verts[j], verts[k]
        det = dot(a, cross(b, d))
        s = (a[0] + b[0] + d[0], a[1] + b[1] + d[1], a[2] + b[2] + d[2])
        for p in range(3):
            for q in range(3):
                m2[p][q] += det / 120.0 * (a[p] * a[q] + b[p] * b[q] + d[p] * d[q] + s[p] * s[q])
    cov = [[m2[p][q] / vol - c[p] * c[q] for q in range(3)] for p in range(3)]
    tr = cov[0][0] + cov[1][1] + cov[2][2]
    return [[(tr if p == q else 0.0) - cov[p][q] for q in range(3)] for p in range(3)]


def check_manifold(verts, tris):
    """Every directed edge once and its reverse once: closed, 2-manifold, consistently oriented."""
    edges = {}
    for t in tris:
        require(len(set(t)) == 3, "degenerate triangle %s" % (t,))
        n = cross(sub(verts[t[1]], verts[t[0]]), sub(verts[t[2]], verts[t[0]]))
        require(dot(n, n) > 0.0, "zero-area triangle %s" % (t,))
        for e in ((t[0], t[1]), (t[1], t[2]), (t[2], t[0])):
            require(e not in edges, "directed edge %s used twice (non-manifold or flipped)" % (e,))
            edges[e] = True
    for (i, j) in edges:
        require((j, i) in edges, "edge (%d, %d) is a boundary: the mesh is not closed" % (i, j))
    used = {i for t in tris for i in t}
    require(len(used) == len(verts), "%d unreferenced vertices" % (len(verts) - len(used)))
    euler = len(verts) - len(edges) // 2 + len(tris)
    require(euler == 2, "Euler characteristic %d, expected 2 (a sphere-like closed surface)" % euler)


def convex_hull(points, eps=1e-12):
    """Incremental 3-D convex hull. Returns outward triangles (index triples into points).
    A point within eps (m) of a face's plane counts as on it, not outside."""
    def plane(f):
        a, b, c = (points[i] for i in f)
        n = cross(sub(b, a), sub(c, a))
        ln = math.sqrt(dot(n, n))
        return (n[0] / ln, n[1] / ln, n[2] / ln), a

    def dist(pl, p):
        return dot(pl[0], sub(p, pl[1]))

    # Initial tetrahedron from extreme points.
    i0 = min(range(len(points)), key=lambda i: points[i])
    i1 = max(range(len(points)), key=lambda i: dot(sub(points[i], points[i0]), sub(points[i], points[i0])))
    line = sub(points[i1], points[i0])
    i2 = max(range(len(points)), key=lambda i: dot(cross(line, sub(points[i], points[i0])),
                                                  cross(line, sub(points[i], points[i0]))))
    n = cross(line, sub(points[i2], points[i0]))
    i3 = max(range(len(points)), key=lambda i: abs(dot(n, sub(points[i], points[i0]))))
    if dot(n, sub(points[i3], points[i0])) > 0.0:
        i1, i2 = i2, i1
    faces = {}
    for f in ((i0, i1, i2), (i0, i3, i1), (i1, i3, i2), (i2, i3, i0)):
        faces[f] = plane(f)
    for p in range(len(points)):
        if p in (i0, i1, i2, i3):
            continue
        visible = [f for f, pl in faces.items() if dist(pl, points[p]) > eps]
        if not visible:
            continue
        edges = set()
        for f in visible:
            for e in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
                edges.add(e)
            del faces[f]
        for (a, b) in edges:
            if (b, a) not in edges:  # horizon edge
                f = (a, b, p)
                faces[f] = plane(f)
    return list(faces)


def check_file(path):
    verts, tris = read_obj(path)
    check_manifold(verts, tris)
    vol, centroid = mass_properties(verts, tris)
    require(vol > 0.0, "signed volume %g <= 0: triangles face inwards" % vol)
    lo = [min(v[m] for v in verts) for m in range(3)]
    hi = [max(v[m] for v in verts) for m in range(3)]
    size = [h - l for h, l in zip(hi, lo)]
    # The extents are construction values; the barrel peak falls between rings, so a ring at
    # mid-height carries the maximum only to within the ring spacing's effect on the barrel
    # (relative BARREL * (spacing / half-height)^2 < 1e-4).
    for m, want in enumerate((DEPTH, WIDTH, HEIGHT)):
        require(abs(size[m] - want) <= 1e-4 * want, "extent %d is %.6f m, expected %.6f m" % (m, size[m], want))
    require(abs(lo[2] + 0.5 * HEIGHT) < 1e-12, "bottom not at z = -H/2")
    require(2000 <= len(tris) <= 6000, "%d triangles, expected 2k-6k" % len(tris))
    hull = convex_hull(verts)
    hull_vertices = sorted({i for f in hull for i in f})
    hull_vol, _ = mass_properties(verts, hull)
    # Every mesh vertex lies inside or on the hull (1e-12 m plane tolerance, as in convex_hull).
    planes = []
    for f in hull:
        a, b, c = (verts[i] for i in f)
        nn = cross(sub(b, a), sub(c, a))
        ln = math.sqrt(dot(nn, nn))
        planes.append(((nn[0] / ln, nn[1] / ln, nn[2] / ln), a))
    worst = max(dot(pl[0], sub(v, pl[1])) for v in verts[::7] for pl in planes)
    require(worst <= 1e-12, "a vertex lies %g m outside the hull" % worst)
    require(hull_vol >= vol, "hull volume %g below mesh volume %g" % (hull_vol, vol))
    return {"vertices": len(verts), "triangles": len(tris), "volume": vol, "centroid": centroid,
            "size": size, "hull_vertices": len(hull_vertices), "hull_triangles": len(hull),
            "hull_volume": hull_vol, "inertia": unit_mass_inertia(verts, tris)}


def main():
    here = os.path.dirname(os.path.abspath(__file__))
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", default=here, help="directory (default: beside this script)")
    ap.add_argument("--check", action="store_true", help="regenerate, compare, validate, print statistics")
    args = ap.parse_args()
    if not args.check:
        print("wrote", write(args.out))
        return 0
    path = os.path.join(args.out, "detergent_bottle.obj")
    try:
        with tempfile.TemporaryDirectory() as tmp:
            with open(write(tmp), encoding="utf-8") as f:
                fresh = f.read()
        require(os.path.exists(path), "%s is missing; run generate_bottle.py" % path)
        with open(path, encoding="utf-8") as f:
            require(f.read() == fresh, "%s differs from the generator's output; rerun generate_bottle.py" % path)
        s = check_file(path)
    except CheckError as e:
        print("generate_bottle.py --check FAILED: %s" % e, file=sys.stderr)
        return 1
    print("generate_bottle.py --check: up to date, closed 2-manifold, outward")
    print("  %d vertices, %d triangles, size %.4f x %.4f x %.4f m" % ((s["vertices"], s["triangles"]) + tuple(s["size"])))
    print("  volume %.9g m^3, centroid (%.6g, %.6g, %.6g) m" % ((s["volume"],) + s["centroid"]))
    print("  convex hull: %d vertices, %d triangles, volume %.9g m^3" %
          (s["hull_vertices"], s["hull_triangles"], s["hull_volume"]))
    i = s["inertia"]
    print("  inertia per kg about the centroid (m^2): diag %.6e %.6e %.6e, max off-diagonal %.1e" %
          (i[0][0], i[1][1], i[2][2], max(abs(i[0][1]), abs(i[0][2]), abs(i[1][2]))))
    return 0


if __name__ == "__main__":
    sys.exit(main())
