#!/usr/bin/python3
"""A computed convex decomposition through the CLI: only where Bullet needs it, cached on disk.

Usage: decomposition_cli.py BIGRASP SOURCE_DIR WORK_DIR
- export-problem of tests/scenario/scanned_bottle_decomposed.yaml (bullet_shape:
  convex_decomposition on the 15,616-triangle scan) exits 0, writes no cache entry into
  BIGRASP_CACHE_DIR and uses under 3 s of CPU (decomposing takes longer than that).
- hand-info never builds an object: it writes no entry either.
- validate of the same scenario with object.decomposition.max_pieces: 1 computes the
  decomposition (an error naming object.decomposition.max_pieces, exit 2) and, the limit being
  part of the key, leaves no entry; XDG_CACHE_HOME/bigrasp is used when BIGRASP_CACHE_DIR is unset.
"""
import os
import resource
import shutil
import subprocess
import sys

FAILURES = []


def check(cond, what):
    if not cond:
        FAILURES.append(what)


def run(bigrasp, args, env):
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    proc = subprocess.run([bigrasp, *args], capture_output=True, text=True, timeout=600, env=env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu_s = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return proc.returncode, proc.stdout, proc.stderr, cpu_s


def entries(directory):
    return sorted(os.listdir(directory)) if os.path.isdir(directory) else []


def main():
    bigrasp, source, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    cache = os.path.join(work, "cache")
    env = dict(os.environ, BIGRASP_CACHE_DIR=cache)
    scenario = os.path.join(source, "tests/scenario/scanned_bottle_decomposed.yaml")

    code, out, err, cpu_s = run(bigrasp, ["export-problem", scenario], env)
    check(code == 0, f"export-problem: exit {code}: {err}")
    check('"contacts"' in out or '"W"' in out or len(out) > 100, "export-problem: no problem JSON")
    check(entries(cache) == [], f"export-problem wrote cache entries {entries(cache)}")
    check("convex decomposition" not in err, f"export-problem decomposed: {err}")
    check(cpu_s < 3.0, f"export-problem took {cpu_s:.2f} s of CPU")
    print(f"[ measured ] export-problem: {cpu_s:.2f} s CPU, cache entries {entries(cache)}")

    urdf = os.path.join(source, "assets/hands/right_hand.urdf")
    code, _, err, _ = run(bigrasp, ["hand-info", urdf], env)
    check(code == 0, f"hand-info: exit {code}: {err}")
    check(entries(cache) == [], f"hand-info wrote cache entries {entries(cache)}")

    # The same scenario with a limit it exceeds, its paths made absolute.
    with open(scenario) as f:
        text = f.read()
    text = text.replace("data/scanned_bottle/", os.path.join(source, "tests/scenario/data/scanned_bottle/"))
    text = text.replace("../../assets/", os.path.join(source, "assets/"))
    limited = text.replace("  bullet_shape: convex_decomposition\n",
                           "  bullet_shape: convex_decomposition\n"
                           "  decomposition: {max_pieces: 1, simplify_to_triangles: 1000}\n")
    check(limited != text, "scenario has no bullet_shape line to extend")
    path = os.path.join(work, "limited.yaml")
    with open(path, "w") as f:
        f.write(limited)
    xdg = os.path.join(work, "xdg")
    env_xdg = {k: v for k, v in os.environ.items() if k != "BIGRASP_CACHE_DIR"}
    env_xdg["XDG_CACHE_HOME"] = xdg
    code, _, err, _ = run(bigrasp, ["validate", path], env_xdg)
    lines = [ln for ln in err.splitlines() if ln.startswith("bigrasp validate:")]
    check(code == 2, f"validate with max_pieces 1: exit {code}: {err}")
    check(len(lines) == 1 and "object.decomposition.max_pieces (1)" in lines[0]
          and "visual.obj" in lines[0], f"validate with max_pieces 1: {err}")
    check(entries(os.path.join(xdg, "bigrasp")) == [], "a failed decomposition was cached")
    check(os.path.isdir(xdg) is False or entries(os.path.join(xdg, "bigrasp")) == [],
          "unexpected entries")

    for failure in FAILURES:
        print("FAIL:", failure)
    return 1 if FAILURES else 0


if __name__ == "__main__":
    sys.exit(main())
