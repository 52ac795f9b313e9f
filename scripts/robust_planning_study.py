#!/usr/bin/env python3
"""The robust-planning trade-off: effort, capacity and robustness against the planning margin.

For each paper grasp and each (friction margin, minimum normal force) setting this runs
  bigrasp export-problem SCENARIO --friction-margin M --min-normal-force F   (piped to)
  bigrasp solve /dev/stdin                                                   -> Phi_0, capacity
  bigrasp validate SCENARIO --robustness --friction-margin M --min-normal-force F --json R
and writes OUT/robust_planning.csv, OUT/robust_planning.md (the table) and
OUT/robust_planning.png (the figure). Every number comes from those commands' JSON.

usage: robust_planning_study.py BIGRASP CONFIG_DIR OUT_DIR
           [--settings M:F[:anchors],...] [--scenarios a,b] [--jobs N]
A setting is a friction margin M and a minimum normal force F (N); ":anchors" adds
--friction-anchors (Bullet's static-friction anchors) to the validation.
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


def run_one(bigrasp, config_dir, out_dir, scenario, margin, min_force, anchors):
    path = os.path.join(config_dir, scenario + ".yaml")
    flags = planning_flags(margin, min_force)
    exported = subprocess.run([bigrasp, "export-problem", path] + flags, check=True,
                              capture_output=True, text=True).stdout
    answer = json.loads(subprocess.run([bigrasp, "solve", "/dev/stdin"], input=exported,
                                       check=True, capture_output=True, text=True).stdout)
    tag = "_anchors" if anchors else ""
    report_file = os.path.join(out_dir, "reports",
                               f"{scenario}_m{margin}_f{min_force}{tag}.json")
    # Exit 1 is a grasp that does not hold: a result, not an error.
    done = subprocess.run([bigrasp, "validate", path, "--robustness", "--json", report_file]
                          + flags + (["--friction-anchors"] if anchors else []),
                          capture_output=True, text=True)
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
        "anchors": int(anchors),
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
            if r["friction_margin"] == 0 and r["min_normal_force_n"] == 0 and not r["anchors"]}
    with open(path, "w") as f:
        f.write("| scenario | margin | f_min (N) | anchors | Phi_0 | Phi_0 / margin-0 | capacity | "
                "Kp | robustness passed | failed cases | gravity drift (mm) |\n")
        f.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
        for r in rows:
            ref = base.get(r["scenario"])
            ratio = (r["phi0"] / ref["phi0"]) if ref and ref["phi0"] else float("nan")
            f.write(f"| {r['scenario']} | {r['friction_margin']:g} | "
                    f"{r['min_normal_force_n']:g} | {'yes' if r['anchors'] else 'no'} | "
                    f"{r['phi0']:.4f} | {ratio:.3f} | {r['capacity']:.3f} | {r['kp']:.3g} | "
                    f"{r['robustness_passed']}/{r['robustness_judged']} | "
                    f"{r['robustness_failed'] or '-'} | {r['gravity_translation_mm']:.2g} |\n")


def write_figure(rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    settings = []
    for r in rows:
        key = (r["friction_margin"], r["min_normal_force_n"], r["anchors"])
        if key not in settings:
            settings.append(key)
    labels = [f"m {m:g}\nf {f:g} N" + ("\nanchors" if a else "") for m, f, a in settings]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.5))
    for scenario in SCENARIOS:
        mine = {(r["friction_margin"], r["min_normal_force_n"], r["anchors"]): r
                for r in rows if r["scenario"] == scenario}
        if not mine:
            continue
        base = mine.get((0.0, 0.0, 0))
        xs = [k for k, key in enumerate(settings) if key in mine]
        pick = [mine[settings[k]] for k in xs]
        if base:
            axes[0].plot(xs, [r["phi0"] / base["phi0"] for r in pick], marker="o", label=scenario)
        axes[1].plot(xs, [r["capacity"] for r in pick], marker="o", label=scenario)
        axes[2].plot(xs, [r["robustness_passed"] / max(1, r["robustness_judged"]) for r in pick],
                     marker="o", label=scenario)
    axes[0].set_ylabel("Phi_0 / Phi_0 of the paper's optimum")
    axes[0].axhline(1.15, color="grey", linestyle="--", linewidth=1)
    axes[1].set_ylabel("capacity (x weight)")
    axes[2].set_ylabel("robustness cases passed (fraction)")
    for ax in axes:
        ax.set_xticks(range(len(settings)))
        ax.set_xticklabels(labels, fontsize=7)
        ax.grid(True, alpha=0.3)
    axes[2].legend(fontsize=7)
    fig.suptitle("Robust planning: what the margin (m) and the minimum normal force (f) cost and buy")
    fig.tight_layout()
    fig.savefig(path, dpi=100)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("bigrasp")
    parser.add_argument("config_dir")
    parser.add_argument("out_dir")
    parser.add_argument("--settings",
                        default="0:0,0.05:0,0.1:0,0.1:0.1,0.1:0.2,0.15:0.2,0.1:0.1:anchors")
    parser.add_argument("--scenarios", default=",".join(SCENARIOS))
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    settings = []
    for spec in args.settings.split(","):
        parts = spec.split(":")
        settings.append((float(parts[0]), float(parts[1]), len(parts) > 2 and parts[2] == "anchors"))
    os.makedirs(os.path.join(args.out_dir, "reports"), exist_ok=True)
    work = [(s, m, f, a) for s in args.scenarios.split(",") for m, f, a in settings]
    rows = [None] * len(work)
    with concurrent.futures.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {pool.submit(run_one, args.bigrasp, args.config_dir, args.out_dir, *w): i
                   for i, w in enumerate(work)}
        for done, future in enumerate(concurrent.futures.as_completed(futures), 1):
            i = futures[future]
            rows[i] = future.result()
            r = rows[i]
            print(f"[{done}/{len(work)}] {r['scenario']} margin {r['friction_margin']:g} "
                  f"f_min {r['min_normal_force_n']:g} anchors {r['anchors']}: Phi_0 {r['phi0']:.4f}, robustness "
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
