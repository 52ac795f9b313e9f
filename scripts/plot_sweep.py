#!/usr/bin/env python3
"""Figures after the paper's Fig. 5 from the CSV of `bigrasp sweep`.

Usage: scripts/plot_sweep.py SWEEP.csv OUT_DIR

Writes, as PNG and SVG, into OUT_DIR:
  fig5_paper.*           the paper method: per-hand force H_left / H_right against the weight
                         step for both costs (panels a-c rugby ball, g-i bottle) and the FDI
                         against the step for both costs (d-f rugby ball, j-l bottle);
  fig5_exact.*           the same for the exact method;
  fig5_paper_vs_exact.*  both methods on one axis: total force H_left + H_right and FDI,
                         per cost (paper dashed, exact solid).
Lines follow the paper: Phi_0 (linf) left red / right blue, solid; Phi_1 (l2) left magenta /
right cyan, dotted; in the FDI panels Phi_0 red, Phi_1 blue. A point whose solve did not end
`optimal` is marked with a black cross (its forces are plotted as the solver returned them).

Uses Debian's python3-matplotlib (scripts/reproduce runs it with the Python CMake found),
the Agg backend, and no network.
"""
import csv
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

OBJECTS = [("rugby", "Rugby ball"), ("detergent", "Detergent bottle")]
COST_LABEL = {"linf": r"$\Phi_0$", "l2": r"$\Phi_1$"}
HAND_STYLE = {  # (cost, hand) -> colour, line style, as in the paper's Fig. 5
    ("linf", "left"): ("red", "-"),
    ("linf", "right"): ("blue", "-"),
    ("l2", "left"): ("magenta", ":"),
    ("l2", "right"): ("cyan", ":"),
}
FDI_COLOUR = {"linf": "red", "l2": "blue"}
METHOD_STYLE = {"paper": "--", "exact": "-"}


def number(text):
    try:
        return float(text)
    except ValueError:
        return math.nan


def read_rows(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    required = {"scenario", "step", "cost", "method", "status", "h_left", "h_right", "fdi"}
    missing = required - set(rows[0].keys() if rows else required)
    if not rows or missing:
        sys.exit(f"plot_sweep.py: {path}: no rows or missing columns {sorted(missing)}")
    return rows


def scenarios_of(rows, prefix):
    names = []
    for r in rows:
        if r["scenario"].startswith(prefix) and r["scenario"] not in names:
            names.append(r["scenario"])
    return names[:3]


def series(rows, scenario, method, cost, column):
    pts = [(int(r["step"]), number(r[column]), r["status"] == "optimal") for r in rows
           if r["scenario"] == scenario and r["method"] == method and r["cost"] == cost]
    pts.sort()
    return ([p[0] + 1 for p in pts], [p[1] for p in pts], [p[2] for p in pts])


def mark_non_optimal(ax, xs, ys, ok):
    bad = [(x, y) for x, y, o in zip(xs, ys, ok) if not o and math.isfinite(y)]
    if bad:
        ax.plot([b[0] for b in bad], [b[1] for b in bad], "kx", ms=6, mew=1.5, zorder=5)


def panel_letter(i):
    return "abcdefghijkl"[i]


def figure_for_method(rows, method, costs):
    fig, axes = plt.subplots(4, 3, figsize=(13, 13), squeeze=False)
    for obj_index, (prefix, title) in enumerate(OBJECTS):
        names = scenarios_of(rows, prefix)
        for col in range(3):
            ax_h = axes[2 * obj_index][col]
            ax_f = axes[2 * obj_index + 1][col]
            letter_h = panel_letter(6 * obj_index + col)
            letter_f = panel_letter(6 * obj_index + 3 + col)
            if col >= len(names):
                for ax in (ax_h, ax_f):
                    ax.text(0.5, 0.5, "not run", ha="center", va="center",
                            transform=ax.transAxes)
                    ax.set_axis_off()
                continue
            name = names[col]
            for cost in costs:
                for hand in ("left", "right"):
                    xs, ys, ok = series(rows, name, method, cost, "h_" + hand)
                    colour, style = HAND_STYLE[(cost, hand)]
                    ax_h.plot(xs, ys, color=colour, linestyle=style, marker=".",
                              label=f"{COST_LABEL[cost]} {hand}")
                    mark_non_optimal(ax_h, xs, ys, ok)
                xs, ys, ok = series(rows, name, method, cost, "fdi")
                ax_f.plot(xs, ys, color=FDI_COLOUR[cost], marker=".", label=COST_LABEL[cost])
                mark_non_optimal(ax_f, xs, ys, ok)
            ax_h.set_title(f"{letter_h}) {name}: force per hand")
            ax_h.set_ylabel("H (N)")
            ax_f.set_title(f"{letter_f}) {name}: FDI")
            ax_f.set_ylabel("FDI")
            ax_f.set_ylim(0.0, 1.05)
            for ax in (ax_h, ax_f):
                ax.set_xlabel("weight step (+0.1 kg each)")
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize=7, loc="best")
    fig.suptitle(f"Load sweep, method = {method} (after the paper's Fig. 5)")
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    return fig


def figure_paper_vs_exact(rows, costs):
    fig, axes = plt.subplots(4, 3, figsize=(13, 13), squeeze=False)
    for obj_index, (prefix, title) in enumerate(OBJECTS):
        names = scenarios_of(rows, prefix)
        for col in range(3):
            ax_h = axes[2 * obj_index][col]
            ax_f = axes[2 * obj_index + 1][col]
            if col >= len(names):
                for ax in (ax_h, ax_f):
                    ax.text(0.5, 0.5, "not run", ha="center", va="center",
                            transform=ax.transAxes)
                    ax.set_axis_off()
                continue
            name = names[col]
            for method in ("paper", "exact"):
                for cost in costs:
                    xs, left, ok = series(rows, name, method, cost, "h_left")
                    _, right, _ = series(rows, name, method, cost, "h_right")
                    total = [a + b for a, b in zip(left, right)]
                    ax_h.plot(xs, total, color=FDI_COLOUR[cost], linestyle=METHOD_STYLE[method],
                              marker=".", label=f"{method} {COST_LABEL[cost]}")
                    mark_non_optimal(ax_h, xs, total, ok)
                    xs, fdi, ok = series(rows, name, method, cost, "fdi")
                    ax_f.plot(xs, fdi, color=FDI_COLOUR[cost], linestyle=METHOD_STYLE[method],
                              marker=".", label=f"{method} {COST_LABEL[cost]}")
                    mark_non_optimal(ax_f, xs, fdi, ok)
            ax_h.set_title(f"{name}: H_left + H_right")
            ax_h.set_ylabel("total fingertip force (N)")
            ax_f.set_title(f"{name}: FDI")
            ax_f.set_ylabel("FDI")
            ax_f.set_ylim(0.0, 1.05)
            for ax in (ax_h, ax_f):
                ax.set_xlabel("weight step (+0.1 kg each)")
                ax.grid(True, alpha=0.3)
                ax.legend(fontsize=7, loc="best")
    fig.suptitle("Paper method (dashed) against the exact method (solid)")
    fig.tight_layout(rect=(0, 0, 1, 0.98))
    return fig


def main(argv):
    if len(argv) != 3:
        sys.exit(__doc__.strip().splitlines()[2])
    rows = read_rows(argv[1])
    out_dir = argv[2]
    os.makedirs(out_dir, exist_ok=True)
    costs = [c for c in ("linf", "l2") if any(r["cost"] == c for r in rows)]
    methods = [m for m in ("paper", "exact") if any(r["method"] == m for r in rows)]
    written = []
    figures = [(f"fig5_{m}", figure_for_method(rows, m, costs)) for m in methods]
    if len(methods) == 2:
        figures.append(("fig5_paper_vs_exact", figure_paper_vs_exact(rows, costs)))
    for stem, fig in figures:
        for ext in ("png", "svg"):
            path = os.path.join(out_dir, f"{stem}.{ext}")
            # A fixed hash salt and no date keep the SVG identical between runs.
            fig.savefig(path, dpi=110, metadata={"Date": None} if ext == "svg" else None)
            written.append(path)
        plt.close(fig)
    for p in written:
        print(p)


if __name__ == "__main__":
    plt.rcParams["svg.hashsalt"] = "bigrasp"
    main(sys.argv)
