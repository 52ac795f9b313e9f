#!/usr/bin/env python3
"""The robust-planning trade-off: effort, capacity and robustness against the planning margin.

For each paper grasp and each (friction margin, minimum normal force) setting this runs
  bigrasp export-problem SCENARIO --friction-margin M --min-normal-force F   (piped to)
  bigrasp solve /dev/stdin                                                   -> Phi_0, capacity
  bigrasp validate SCENARIO --robustness --friction-margin M --min-normal-force F --json R
and writes OUT/robust_planning.csv, OUT/robust_planning.md (the table) and
OUT/robust_planning.png (the figure). Every number comes from those commands' JSON.

usage: robust_planning_study.py BIGRASP CONFIG_DIR OUT_DIR [--margins 0,0.02,...]
                                [--min-forces 0,...] [--jobs N]
"""
import argparse
import concurrent.futures
import csv
import json
import os
import subprocess
import sys

SCENARIOS = ["rugby_symmetric", "rugby_semisymmetric", "rugby_irregular",
             "detergent_a", "detergent_b", "detergent_c"]


def planning_flags(margin, min_force):
    return ["--friction-margin", repr(margin), "--min-normal-force", repr(min_force)]


def run_one(bigrasp, config_dir, out_dir, scenario, margin, min_force):
    path = os.path.join(config_dir, scenario + ".yaml")
    flags = planning_flags(margin, min_force)
    exported = subprocess.run([bigrasp, "export-problem", path] + flags, check=True,
                              capture_output=True, text=True).stdout
    answer = json.loads(subprocess.run([bigrasp, "solve", "/dev/stdin"], input=exported,
                                       check=True, capture_output=True, text=True).stdout)
    report_file = os.path.join(out_dir, "reports", f"{scenario}_m{margin}_f{min_force}.json")
    # Exit 1 is a grasp that does not hold: a result, not an error.
    done = subprocess.run([bigrasp, "validate", path, "--robustness", "--json", report_file]
                          + flags, capture_output=True, text=True)
    if done.returncode not in (0, 1):
        raise RuntimeError(f"{scenario}: bigrasp validate exited {done.returncode}: "
                           f"{done.stderr.strip()}")
    with open(report_file) as f:
        report = json.load(f)
    judged = [c for c in report["robustness"] if c["judged"]]
    failed = [c["case"] for c in judged if c["verdict"] != "pass"]
    not_judged = [c["case"] for c in report["robustness"] if not c["judged"]]
    return {
        "scenario": scenario,
        "friction_margin": margin,
        "min_normal_force_n": min_force,
        "status": answer["status"],
        "phi0": answer["phi0"],
        "capacity": answer["capacity"],
        "achieved_friction_margin": answer["achieved_friction_margin"],
        "gravity_verdict": report["hold"]["verdict"],
        "gravity_translation_mm": report["hold"]["translation_mm"]["max"],
        "kp": report["hold"]["gains"]["kp"],
        "robustness_passed": report["robustness_passed"],
        "robustness_judged": report["robustness_judged"],
        "robustness_failed": " ".join(failed),
        "not_judged": " ".join(not_judged),
        "max_robust_translation_mm": max(
            (c["hold"]["translation_mm"]["max"] for c in judged), default=float("nan")),
    }


def write_table(rows, path):
    base = {r["scenario"]: r for r in rows
            if r["friction_margin"] == 0 and r["min_normal_force_n"] == 0}
    with open(path, "w") as f:
        f.write("| scenario | margin | f_min (N) | Phi_0 | Phi_0 / margin-0 | capacity | "
                "robustness passed | failed cases | gravity drift (mm) |\n")
        f.write("|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            ref = base.get(r["scenario"])
            ratio = (r["phi0"] / ref["phi0"]) if ref and ref["phi0"] else float("nan")
            f.write(f"| {r['scenario']} | {r['friction_margin']:g} | "
                    f"{r['min_normal_force_n']:g} | {r['phi0']:.4f} | {ratio:.3f} | "
                    f"{r['capacity']:.3f} | {r['robustness_passed']}/{r['robustness_judged']} | "
                    f"{r['robustness_failed'] or '-'} | {r['gravity_translation_mm']:.2g} |\n")


def write_figure(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(14, 4))
    for scenario in SCENARIOS:
        mine = sorted((r for r in rows if r["scenario"] == scenario
                       and r["min_normal_force_n"] == rows[0]["min_normal_force_n"]),
                      key=lambda r: r["friction_margin"])
        if not mine:
            continue
        m = [r["friction_margin"] for r in mine]
        ref = mine[0]["phi0"]
        axes[0].plot(m, [r["phi0"] / ref for r in mine], marker="o", label=scenario)
        axes[1].plot(m, [r["capacity"] for r in mine], marker="o", label=scenario)
        axes[2].plot(m, [r["robustness_passed"] / max(1, r["robustness_judged"]) for r in mine],
                     marker="o", label=scenario)
    axes[0].set_ylabel("Phi_0 / Phi_0 at margin 0")
    axes[1].set_ylabel("capacity (x weight)")
    axes[2].set_ylabel("robustness cases passed (fraction)")
    for ax in axes:
        ax.set_xlabel("friction margin")
        ax.grid(True, alpha=0.3)
    axes[0].axhline(1.15, color="grey", linestyle="--", linewidth=1)
    axes[2].legend(fontsize=7)
    fig.suptitle("Robust planning: what the friction margin costs and buys")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bigrasp")
    parser.add_argument("config_dir")
    parser.add_argument("out_dir")
    parser.add_argument("--margins", default="0,0.01,0.02,0.05,0.1")
    parser.add_argument("--min-forces", default="0")
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    margins = [float(x) for x in args.margins.split(",")]
    forces = [float(x) for x in args.min_forces.split(",")]
    os.makedirs(os.path.join(args.out_dir, "reports"), exist_ok=True)
    work = [(s, m, f) for s in args.scenarios.split(",") for f in forces for m in margins]
    rows = [None] * len(work)
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_one, args.bigrasp, args.config_dir, args.out_dir, *w): i
                   for i, w in enumerate(work)}
        for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
            i = futures[future]
            rows[i] = future.result()
            r = rows[i]
            print(f"[{done}/{len(work)}] {r['scenario']} margin {r['friction_margin']:g} "
                  f"f_min {r['min_normal_force_n']:g}: Phi_0 {r['phi0']:.4f}, robustness "
                  f"{r['robustness_passed']}/{r['robustness_judged']} {r['robustness_failed']}",
                  file=sys.stderr, flush=True)
    with open(os.path.join(args.out_dir, "robust_planning.csv"), "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        writer.writeheader()
        writer.writerows(rows)
    write_table(rows, os.path.join(args.out_dir, "robust_planning.md"))
    write_figure(rows, os.path.join(args.out_dir, "robust_planning.png"))


if __name__ == "__main__":
    main()
