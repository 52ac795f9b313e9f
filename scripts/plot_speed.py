#!/usr/bin/env python3
"""Grasps validated per core-hour against the real-time factor, before and after (docs/speed.md).

Reads docs/speed_rtf.csv (scripts/speed_study: validator_bench's cpu_real_time_factor on one
core, each build in three alternating rounds) and writes docs/figures/speed_throughput.png.
A grasp's validation is the gravity hold, the six directions and the robustness suite: 19 holds
of 2.2 s simulated (0.2 s settle + 2 s hold), so one core validates 3600 x RTF / 41.8 grasps an
hour (the GFO solves, about 1 ms a grasp, are left out).
"""
import csv
import os
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

HOLDS_PER_GRASP = 1 + 6 + 12  # gravity, six directions, robustness (friction, mass, 4 poses, 6 pushes)
SIMULATED_S_PER_HOLD = 2.2
TARGETS = {"rugby_symmetric": 20.0, "detergent_a": 10.0, "detergent_b": 10.0, "detergent_c": 10.0}


def grasps_per_core_hour(rtf):
    return 3600.0 * rtf / (HOLDS_PER_GRASP * SIMULATED_S_PER_HOLD)


def main():
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    source = os.path.join(root, "docs", "speed_rtf.csv")
    out = os.path.join(root, "docs", "figures", "speed_throughput.png")
    medians = {}
    with open(source) as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{source}: no rows")
    for build in ("before", "after"):
        for name in TARGETS:
            v = [float(r["cpu_real_time_factor"]) for r in rows
                 if r["build"] == build and r["benchmark"] == name]
            if v:
                medians[(build, name)] = statistics.median(v)

    fig, ax = plt.subplots(figsize=(7.0, 4.2))
    xs = [1.0, 40.0]
    ax.plot(xs, [grasps_per_core_hour(x) for x in xs], color="0.75", lw=1, zorder=1,
            label=f"{HOLDS_PER_GRASP} holds of {SIMULATED_S_PER_HOLD} s per grasp")
    colours = {"rugby_symmetric": "tab:blue", "detergent_a": "tab:orange",
               "detergent_b": "tab:green", "detergent_c": "tab:red"}
    for name, colour in colours.items():
        after = medians.get(("after", name))
        before = medians.get(("before", name))
        if after is None:
            continue
        ax.scatter([after], [grasps_per_core_hour(after)], color=colour, marker="o", zorder=3,
                   label=f"{name}: {after:.1f}x")
        if before is not None:
            ax.scatter([before], [grasps_per_core_hour(before)], color=colour, marker="x",
                       zorder=3)
            ax.annotate("", xy=(after, grasps_per_core_hour(after)),
                        xytext=(before, grasps_per_core_hour(before)),
                        arrowprops=dict(arrowstyle="->", color=colour, lw=1))
        ax.axvline(TARGETS[name], color=colour, ls=":", lw=0.8)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("real-time factor on one core (validator_bench, cpu_real_time_factor)")
    ax.set_ylabel("grasps validated per core-hour")
    ax.set_title("Before (x: 1 ms steps, FCL mesh query) and after (o: 2 ms steps, exact collision levers)\n"
                 "dotted: the targets (20x rugby, 10x bottles)", fontsize=9)
    ax.legend(fontsize=8, loc="upper left")
    ax.grid(True, which="both", lw=0.3)
    fig.tight_layout()
    os.makedirs(os.path.dirname(out), exist_ok=True)
    fig.savefig(out, dpi=120)
    print(f"wrote {out}")
    for (build, name), v in sorted(medians.items()):
        print(f"{build:6s} {name:16s} {v:6.2f}x  {grasps_per_core_hour(v):7.0f} grasps/core-hour")


if __name__ == "__main__":
    main()
