#!/usr/bin/env python3
"""The step-size study (docs/step_size.md): drift against Bullet's step for the joint impedance
laws, in `bigrasp validate` and in a user's world (examples/embed_in_bullet.cpp).

  scripts/step_size_study.py [--build build] [--csv docs/step_size.csv]

validate: the six paper grasps and the two mug grasps, gravity hold, at 1, 2, 3 and 4 ms and
1/240 s, with the explicit law and the auto law (the default: explicit up to 0.9 of the explicit
law's stable step, implicit beyond). Embedded: the README's rugby grasp in the example's world
and in a world at Bullet's defaults (its GJK contacts, 10 iterations), one internal step per
stepSimulation call or 1/60 s frames of those steps, with the explicit and the auto law.
Writes one CSV row per run and prints the tables of docs/step_size.md.
"""
import argparse
import csv
import json
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SCENARIOS = ["configs/rugby_symmetric.yaml", "configs/rugby_semisymmetric.yaml",
             "configs/rugby_irregular.yaml", "configs/detergent_a.yaml",
             "configs/detergent_b.yaml", "configs/detergent_c.yaml",
             "tests/scenario/mug_cavity_spread.yaml", "tests/scenario/mug_handle_cavity.yaml"]
STEPS = [("1 ms", 1e-3), ("2 ms", 2e-3), ("3 ms", 3e-3), ("4 ms", 4e-3),
         ("1/240 s", 1.0 / 240.0)]
LAWS = ["explicit", "auto"]


def run_validate(bigrasp, scenario, step_s, law):
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "r.json")
        subprocess.run([bigrasp, "validate", os.path.join(ROOT, scenario), "--time-step-s",
                        repr(step_s), "--impedance-law", law, "--json", out],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False)
        with open(out) as f:
            report = json.load(f)
    hold = report["hold"]
    return {"verdict": hold["verdict"], "translation_mm": hold["translation_mm"]["max"],
            "rotation_deg": hold["rotation_deg"]["max"], "contacts_lost": hold["contacts_lost"],
            "implicit_steps": hold["impedance"]["implicit_steps"], "steps": hold["steps"]}


def run_embedded(example, step_s, frame_s, plain, law):
    args = [example, os.path.join(ROOT, "assets/hands"), "--step", repr(step_s), "--frame",
            repr(frame_s), "--impedance-law", law]
    if plain:
        args.append("--plain-world")
    p = subprocess.run(args, capture_output=True, text=True, check=False)
    text = p.stdout
    drift = re.search(r"drift: [-\d.e+]+ mm \(max ([-\d.e+]+|nan|inf)\), [-\d.e+]+ deg \(max "
                      r"([-\d.e+]+|nan|inf)\)", text)
    lost = re.search(r"contacts lost (\d+) of (\d+)", text)
    state = re.search(r"controller (\w+)", text)
    use = re.search(r"friction use: max ([\d.e+-]+)", text)
    return {"verdict": "pass" if p.returncode == 0 else "fail",
            "translation_mm": float(drift.group(1)) if drift else float("nan"),
            "rotation_deg": float(drift.group(2)) if drift else float("nan"),
            "contacts_lost": int(lost.group(1)) if lost else -1,
            "state": state.group(1) if state else "?",
            "max_friction_use": float(use.group(1)) if use else float("nan")}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--csv", default=os.path.join(ROOT, "docs/step_size.csv"))
    a = ap.parse_args()
    bigrasp = os.path.join(a.build, "bin/bigrasp")
    example = os.path.join(a.build, "bin/embed_in_bullet")
    rows = []
    for scenario in SCENARIOS:
        name = os.path.splitext(os.path.basename(scenario))[0]
        for label, step in STEPS:
            for law in LAWS:
                r = run_validate(bigrasp, scenario, step, law)
                rows.append({"where": "validate", "case": name, "step": label, "frame": "",
                             "world": "", "law": law, **r})
                print(f"validate {name:20s} {label:8s} {law:8s} {r['verdict']} "
                      f"{r['translation_mm']:.4g} mm", file=sys.stderr)
    for plain in (False, True):
        for label, step in STEPS:
            for frame_label, frame in (("one step", step), ("1/60 s", 1.0 / 60.0)):
                for law in LAWS:
                    r = run_embedded(example, step, frame, plain, law)
                    rows.append({"where": "embedded", "case": "rugby_symmetric", "step": label,
                                 "frame": frame_label, "world": "plain" if plain else "example",
                                 "law": law, **r})
                    print(f"embedded {'plain' if plain else 'example':8s} {label:8s} "
                          f"{frame_label:9s} {law:8s} {r['verdict']} {r['translation_mm']:.4g} mm",
                          file=sys.stderr)
    keys = ["where", "case", "step", "frame", "world", "law", "verdict", "translation_mm",
            "rotation_deg", "contacts_lost", "implicit_steps", "steps", "state",
            "max_friction_use"]
    os.makedirs(os.path.dirname(a.csv), exist_ok=True)
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow(r)
    # The tables: one row per case, a column per step, "drift mm (verdict)" for each law.
    def cell(r):
        mark = "" if r["verdict"] == "pass" else " **fail**"
        t = r["translation_mm"]
        return (f"{t:.2g}" if t < 1e3 else f"{t / 1e3:.3g} m") + mark
    print("| case | law | " + " | ".join(l for l, _ in STEPS) + " |")
    print("|---|---|" + "---|" * len(STEPS))
    for scenario in SCENARIOS:
        name = os.path.splitext(os.path.basename(scenario))[0]
        for law in LAWS:
            cells = [cell(r) for r in rows if r["where"] == "validate" and r["case"] == name
                     and r["law"] == law]
            print(f"| {name} | {law} | " + " | ".join(cells) + " |")
    print()
    print("| world | calls | law | " + " | ".join(l for l, _ in STEPS) + " |")
    print("|---|---|---|" + "---|" * len(STEPS))
    for world in ("example", "plain"):
        for frame in ("one step", "1/60 s"):
            for law in LAWS:
                cells = [cell(r) for r in rows if r["where"] == "embedded" and r["world"] == world
                         and r["frame"] == frame and r["law"] == law]
                print(f"| {world} | {frame} | {law} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
