#!/usr/bin/python3
"""`bigrasp hand-info`: what it lists for the shipped hands and the public-style fixture.

Usage: hand_info_cli.py BIGRASP SOURCE_DIR
- assets/hands/{right,left}_hand.urdf: fingers (tip link, radius, joints), joint limits and
  effort, link masses and the total mass equal what generate_hands.py --describe states from its
  model (the URDF stores 12 significant digits, so values agree to 1e-11 relative).
- tests/physics/data/allegro_style_description/urdf/allegro_style_public_right.urdf (no
  <inertial>, effort 0): exit 2 naming the file and the first link without <inertial>, while still
  listing four fingers of four joints; with a density but no effort limit, exit 2 naming a finger
  joint's effort; with both, exit 0 and box / sphere masses equal to density x volume; with a total
  mass, the masses add up to it; --fingertip names the fingers.
- tests/physics/data/leap_style_description/robot.urdf (mesh fingertips): no finger without
  --fit-fingertips; with it, the four pads' spheres as its generator built them.
- bad flags: exit 2 and one line naming the flag.
"""
import json
import math
import os
import subprocess
import sys

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)


def close(a, b, rel=1e-11):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def run(bigrasp, *args):
    proc = subprocess.run([bigrasp, "hand-info", *args], capture_output=True, text=True, timeout=60)
    return proc.returncode, proc.stdout, proc.stderr


def error_line(stderr):
    """The last stderr line (urdfdom may print warnings before it)."""
    lines = [ln for ln in stderr.splitlines() if ln.startswith("bigrasp hand-info:")]
    return lines[-1] if len(lines) == 1 else "(%d error lines) %r" % (len(lines), stderr)


def shipped(bigrasp, source):
    generator = os.path.join(source, "assets", "hands", "generate_hands.py")
    for side in ("right", "left"):
        stated = json.loads(subprocess.run([sys.executable, generator, "--describe", side], check=True,
                                           capture_output=True, text=True).stdout)
        code, out, err = run(bigrasp, os.path.join(source, "assets", "hands", side + "_hand.urdf"), "--json")
        check(code == 0, "%s: exit %d: %s" % (side, code, err))
        info = json.loads(out)
        got = {f["name"]: f for f in info["fingers"]}
        check(sorted(got) == sorted(f["name"] for f in stated["fingers"]), "%s: fingers %s" % (side, sorted(got)))
        for f in stated["fingers"]:
            g = got.get(f["name"], {})
            check(g.get("link") == f["link"] and g.get("joints") == f["joints"] and
                  close(g.get("tip_radius_m", 0.0), f["tip_radius_m"]), "%s: finger %s: %s" % (side, f["name"], g))
        joints = {j["name"]: j for j in info["joints"]}
        check(sorted(joints) == sorted(j["name"] for j in stated["joints"]), "%s: joint names" % side)
        for j in stated["joints"]:
            g = joints.get(j["name"], {})
            check(close(g.get("lower", 1e9), j["lower"]) and close(g.get("upper", 1e9), j["upper"]) and
                  close(g.get("effort", 0.0), j["effort"]) and g.get("effort_source") == "urdf",
                  "%s: joint %s: %s vs %s" % (side, j["name"], g, j))
        masses = {ln["name"]: ln for ln in info["links"]}
        check(sorted(masses) == sorted(stated["links"]), "%s: link names" % side)
        for name, mass in stated["links"].items():
            g = masses.get(name, {})
            check(close(g.get("mass_kg", 0.0), mass) and g.get("mass_source") == "urdf",
                  "%s: link %s mass %s vs %s" % (side, name, g.get("mass_kg"), mass))
        check(close(info["total_mass_kg"], stated["total_mass_kg"], 1e-10),
              "%s: total mass %s vs %s" % (side, info["total_mass_kg"], stated["total_mass_kg"]))
        check(info["mass_source"] == "urdf" and info["missing"] == [], "%s: %s %s" % (side, info["mass_source"],
                                                                                      info["missing"]))


def fixture(bigrasp, source):
    package = os.path.join(source, "tests", "physics", "data", "allegro_style_description")
    urdf = os.path.join(package, "urdf", "allegro_style_public_right.urdf")
    pkg = "allegro_style_description=" + package
    code, out, err = run(bigrasp, urdf, "--package-path", pkg, "--json")
    line = error_line(err)
    check(code == 2, "no flags: exit %d" % code)
    check(urdf in line and "link 'base_link'" in line and "<inertial>" in line, "no flags: %s" % line)
    info = json.loads(out)
    check(len(info["fingers"]) == 4 and all(len(f["joints"]) == 4 for f in info["fingers"]),
          "no flags: fingers %s" % [(f["name"], f["joints"]) for f in info["fingers"]])
    check(info["mass_source"] == "missing" and info["total_mass_kg"] is None, "no flags: masses are listed")

    code, out, err = run(bigrasp, urdf, "--package-path", pkg, "--inertia-density", "1100")
    line = error_line(err)
    check(code == 2 and "joint 'joint_0.0'" in line and "effort" in line, "density only: %d %s" % (code, line))

    density = 1100.0
    code, out, err = run(bigrasp, urdf, "--package-path", pkg, "--inertia-density", str(density),
                         "--effort-limit", "0.7", "--json")
    check(code == 0, "density + effort: exit %d: %s" % (code, err))
    info = json.loads(out)
    check(len(info["fingers"]) == 4 and all(len(f["joints"]) == 4 for f in info["fingers"]),
          "density + effort: fingers")
    check(all(j["effort"] == 0.7 and j["effort_source"] == "effort_limits_nm" and j["urdf_effort"] == 0.0
              for j in info["joints"]) and len(info["joints"]) == 16, "density + effort: joints")
    masses = {ln["name"]: ln["mass_kg"] for ln in info["links"]}
    # Box colliders of the 19.6 x 27.5 mm link section from joint to joint (proximal 54 mm) and
    # the tip spheres of radius 12 mm: mass = density x volume.
    check(close(masses["link_1.0"], density * 0.0196 * 0.0275 * 0.054, 1e-12), "link_1.0 %s" % masses["link_1.0"])
    check(close(masses["link_3.0_tip"], density * 4.0 / 3.0 * math.pi * 0.012 ** 3, 1e-12),
          "link_3.0_tip %s" % masses["link_3.0_tip"])
    check(close(masses["base_link"], density * 0.0408 * 0.113 * 0.095, 1e-12), "base_link %s" % masses["base_link"])

    code, out, err = run(bigrasp, urdf, "--package-path", pkg, "--mass", "1.08", "--effort-limit", "0.7",
                         "--fingertip", "index=link_3.0_tip:0.012", "--fingertip", "thumb=link_15.0_tip:0.012",
                         "--json")
    check(code == 0, "mass + fingertips: exit %d: %s" % (code, err))
    info = json.loads(out)
    check(close(info["total_mass_kg"], 1.08, 1e-12) and info["mass_source"] == "mass_kg",
          "mass: total %s" % info["total_mass_kg"])
    check([(f["name"], f["link"], f["source"]) for f in info["fingers"]] ==
          [("index", "link_3.0_tip", "fingertips"), ("thumb", "link_15.0_tip", "fingertips")],
          "fingertips: %s" % info["fingers"])

    for args, needle in ((["--package-path", "nodir"], "--package-path"),
                         (["--package-path", pkg, "--inertia-density", "-1"], "--inertia-density"),
                         (["--package-path", pkg, "--inertia-density", "1", "--mass", "1"], "--mass"),
                         (["--package-path", pkg, "--fingertip", "index=link_3.0_tip"], "--fingertip"),
                         (["--package-path", pkg, "--mass", "1", "--effort-limit", "1", "--fingertip",
                           "index=no_such_link:0.01"], "fingertips.index.link")):
        code, out, err = run(bigrasp, urdf, *args)
        line = error_line(err)
        check(code == 2 and needle in line, "%s: exit %d: %s" % (args, code, line))
    # Collision meshes through package:// need the package's directory (visual meshes are not read).
    mesh_urdf = os.path.join(package, "urdf", "allegro_style_right.urdf")
    code, out, err = run(bigrasp, mesh_urdf)
    line = error_line(err)
    check(code == 2 and "unknown package 'allegro_style_description'" in line, "mesh URDF: %s" % line)
    code, out, err = run(bigrasp, mesh_urdf, "--package-path", pkg, "--json")
    check(code == 0 and len(json.loads(out)["fingers"]) == 4, "mesh URDF with its package: %d %s" % (code, err))


def mesh_tips(bigrasp, source):
    """--fit-fingertips on the mesh-fingertip fixture: the fitted spheres are the pads its
    generator built (expected_pads.json; STL stores float32, so 1e-6 m, far below any wrong
    choice of pad or centre); without it the hand has no finger."""
    root = os.path.join(source, "tests", "physics", "data", "leap_style_description")
    urdf = os.path.join(root, "robot.urdf")
    pads = json.load(open(os.path.join(root, "expected_pads.json")))
    code, out, err = run(bigrasp, urdf, "--json")
    check(code == 2 and json.loads(out)["fingers"] == [] and "no fingertip" in error_line(err),
          "mesh tips without the fit: exit %d: %s" % (code, err))
    code, out, err = run(bigrasp, urdf, "--fit-fingertips", "--json")
    check(code == 0, "--fit-fingertips: exit %d: %s" % (code, err))
    fingers = json.loads(out)["fingers"] if code == 0 else []
    check(sorted(f["link"] for f in fingers) == sorted(k for k in pads if not k.startswith("_")),
          "--fit-fingertips: links %s" % [f["link"] for f in fingers])
    for f in fingers:
        pad = pads.get(f["link"], {"center_m": [math.inf] * 3, "radius_m": math.inf})
        error = max(abs(a - b) for a, b in zip(f["center_m"], pad["center_m"]))
        check(error < 1e-6 and abs(f["tip_radius_m"] - pad["radius_m"]) < 1e-6 and
              f["source"] == "fit_fingertips" and f["name"] == f["link"] and len(f["joints"]) == 4,
              "--fit-fingertips: %s" % f)
    code, out, err = run(bigrasp, urdf, "--fit-fingertips", "--fingertip", "index=fingertip:0.012")
    check(code == 2 and "--fit-fingertips" in error_line(err), "--fit-fingertips with --fingertip: %s" % err)


def main():
    bigrasp, source = sys.argv[1:3]
    shipped(bigrasp, source)
    fixture(bigrasp, source)
    mesh_tips(bigrasp, source)
    for f in FAILURES:
        print("FAIL:", f)
    print("hand_info_cli: %d failures" % len(FAILURES))
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
