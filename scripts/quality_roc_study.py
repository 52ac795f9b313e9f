#!/usr/bin/env python3
"""How well each analytic grasp-quality metric predicts the Bullet verdict (docs/quality.md).

  quality_roc_study.py run BIGRASP CONFIG_DIR WORK_DIR OUT.csv [--jobs N] [--hold-s S]
                           [--settle-s S]
generates seeded grasp variants of the paper's six grasps (`bigrasp batch-generate`: contact
targets moved by +-ANGLE deg on the rugby ball, +-POINT m on the bottle), validates every one
with the robustness suite (`bigrasp batch --robustness`, which also writes the quality columns)
and writes the rows of all six, with a `scenario` column first, to OUT.csv. The sets are split
into chunks of consecutive grasps, run round robin, and OUT.csv is rewritten after every chunk, so an
interrupted study leaves a usable (smaller) CSV; a chunk whose CSV exists in WORK_DIR is not
run again.

  quality_roc_study.py analyse STUDY.csv OUT_DIR
reads such a CSV, prints two Markdown tables (the ROC AUC of each metric for the verdict, with a
95 % bootstrap interval, over all grasps, per object and per scenario; and how many grasps are
force closure and how many of them hold) and writes
OUT_DIR/figures/quality_roc.png (the ROC curves).

The ROC AUC is computed here with numpy, as the Mann-Whitney statistic: the probability that a
grasp that holds scores higher than one that fails, ties counting one half. Only grasps whose
scene was built (no `error`) are scored; a metric that is missing (NaN) on a row scores that row
lowest.
"""
import argparse
import csv
import math
import os
import subprocess
import sys

# (scenario, count, seed, generator flags, grasps per chunk): the paper's six grasps. The rugby
# targets are angles (azimuth, elevation); at 11 deg most rugby variants cannot be reached by a
# finger, so they move by 7 deg. The bottle targets are points, moved by the generator's
# default 10 mm. Every rugby variant of the study that could be built holds, so the bottle,
# where about 40 % fail and about one variant in seven cannot be built, has most of them: at
# least 500 must be built and at least a third of those must fail.
SETS = [
    ("rugby_symmetric", 35, 2001, ["--angle-spread", "7"], 35),
    ("rugby_semisymmetric", 35, 2002, ["--angle-spread", "7"], 35),
    ("rugby_irregular", 35, 2003, ["--angle-spread", "7"], 35),
    ("detergent_a", 175, 2004, ["--point-spread", "0.01"], 25),
    ("detergent_b", 175, 2005, ["--point-spread", "0.01"], 25),
    ("detergent_c", 175, 2006, ["--point-spread", "0.01"], 25),
]

# The metrics scored, as (CSV column, label). Higher is better for each.
METRICS = [
    ("epsilon_l1", "epsilon L1"),
    ("epsilon_linf", "epsilon Linf"),
    ("volume_l1", "volume L1"),
    ("epsilon_torque_limited", "epsilon torque-limited"),
    ("capacity", "capacity"),
]


def chunk_lines(lines, size):
    """Runs of `size` consecutive lines (the last one shorter)."""
    return [lines[k:k + size] for k in range(0, len(lines), size)]


def combine(work_dir, plan, out_csv):
    """The rows of every finished chunk, scenario by scenario in chunk order, into out_csv."""
    header, rows = None, []
    for scenario, chunk_csvs in plan:
        for path in chunk_csvs:
            if not os.path.exists(path):
                continue
            with open(path, newline="") as f:
                reader = csv.reader(f)
                file_header = next(reader)
                header = header or ["scenario"] + file_header
                rows.extend([scenario] + r for r in reader)
    if header is None:
        return 0
    with open(out_csv, "w", newline="") as f:
        writer = csv.writer(f, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(rows)
    return len(rows)


def run(args):
    os.makedirs(args.work_dir, exist_ok=True)
    plan, jobs = [], []
    for scenario, count, seed, flags, chunk_size in SETS:
        template = os.path.join(args.config_dir, scenario + ".yaml")
        grasps = os.path.join(args.work_dir, f"{scenario}.jsonl")
        subprocess.run([args.bigrasp, "batch-generate", template, "--count", str(count),
                        "--seed", str(seed), "--out", grasps] + flags, check=True)
        with open(grasps) as f:
            lines = [line for line in f if line.strip()]
        chunk_csvs = []
        for k, part in enumerate(chunk_lines(lines, chunk_size)):
            part_file = os.path.join(args.work_dir, f"{scenario}.{k}.jsonl")
            with open(part_file, "w") as f:
                f.writelines(part)
            chunk_csv = os.path.join(args.work_dir, f"{scenario}.{k}.csv")
            chunk_csvs.append(chunk_csv)
            jobs.append((k, template, part_file, chunk_csv))
        plan.append((scenario, chunk_csvs))
    jobs.sort(key=lambda j: j[0])  # round robin: chunk 0 of every scenario first
    for _, template, part_file, chunk_csv in jobs:
        if os.path.exists(chunk_csv):
            continue
        partial = chunk_csv + ".partial"
        command = [args.bigrasp, "batch", template, part_file, "--csv", partial, "--robustness",
                   "--jobs", str(args.jobs)]
        if args.hold_s:
            command += ["--hold-s", repr(args.hold_s)]
        if args.settle_s:
            command += ["--settle-s", repr(args.settle_s)]
        print(" ".join(command), file=sys.stderr, flush=True)
        subprocess.run(command, check=True, stderr=subprocess.DEVNULL)
        os.replace(partial, chunk_csv)
        n = combine(args.work_dir, plan, args.out_csv)
        print(f"quality_roc_study: {n} rows in {args.out_csv}", file=sys.stderr, flush=True)
    return 0


def auc(scores, labels):
    """ROC AUC of `scores` for the boolean `labels` (Mann-Whitney: ties count one half); NaN
    when either class is empty. NaN scores rank lowest."""
    import numpy as np

    scores = np.where(np.isnan(scores), -np.inf, np.asarray(scores, dtype=float))
    labels = np.asarray(labels, dtype=bool)
    n_pos, n_neg = labels.sum(), (~labels).sum()
    if n_pos == 0 or n_neg == 0:
        return float("nan")
    # Average 1-based ranks over ties: a value's rank is the mean of the positions it spans.
    _, inverse, counts = np.unique(scores, return_inverse=True, return_counts=True)
    ranks = (np.cumsum(counts) - (counts - 1) / 2.0)[inverse]
    return float((ranks[labels].sum() - n_pos * (n_pos + 1) / 2.0) / (n_pos * n_neg))


def auc_interval(scores, labels, resamples=1000, seed=0):
    """A 95 % bootstrap interval (2.5th and 97.5th percentiles) of auc(), from `resamples`
    resamples of the rows drawn by numpy's PCG64 seeded with `seed`."""
    import numpy as np

    rng = np.random.default_rng(seed)
    scores, labels = np.asarray(scores, dtype=float), np.asarray(labels, dtype=bool)
    values = []
    for _ in range(resamples):
        k = rng.integers(0, len(scores), len(scores))
        values.append(auc(scores[k], labels[k]))
    values = np.asarray(values)
    values = values[~np.isnan(values)]
    if len(values) == 0:
        return (float("nan"), float("nan"))
    return (float(np.percentile(values, 2.5)), float(np.percentile(values, 97.5)))


def roc_curve(scores, labels):
    """(false positive rates, true positive rates) of every threshold, from (0, 0) to (1, 1)."""
    import numpy as np

    scores = np.where(np.isnan(scores), -np.inf, np.asarray(scores, dtype=float))
    labels = np.asarray(labels, dtype=bool)
    thresholds = np.unique(scores)[::-1]
    fpr, tpr = [0.0], [0.0]
    for t in thresholds:
        predicted = scores >= t
        tpr.append((predicted & labels).sum() / max(labels.sum(), 1))
        fpr.append((predicted & ~labels).sum() / max((~labels).sum(), 1))
    return np.asarray(fpr), np.asarray(tpr)


def read_study(path):
    """The built rows of a study CSV: (scenario names, {column: float array}, passed)."""
    import numpy as np

    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        needed = ["scenario", "verdict", "error"] + [c for c, _ in METRICS]
        missing = [c for c in needed if c not in (reader.fieldnames or [])]
        if missing:
            raise SystemExit(f"{path}: missing column {missing[0]}")
        rows = [r for r in reader if not r["error"]]
    columns = {c: np.array([float(r[c]) if r[c] not in ("", "nan") else np.nan for r in rows])
               for c, _ in METRICS}
    passed = np.array([r["verdict"] == "pass" for r in rows])
    return [r["scenario"] for r in rows], columns, passed


def groups_of(scenarios):
    """(label, row mask) of every group the table scores: all grasps, each object, each
    scenario."""
    import numpy as np

    scenarios = np.asarray(scenarios)
    groups = [("all", np.ones(len(scenarios), dtype=bool))]
    for family in ("rugby", "detergent"):
        mask = np.char.startswith(scenarios.astype(str), family)
        if mask.any():
            groups.append((family + "_*", mask))
    for name in sorted(set(scenarios.tolist())):
        groups.append((name, scenarios == name))
    return groups


def format_auc(value):
    return "-" if math.isnan(value) else f"{value:.3f}"


def table(scenarios, columns, passed):
    lines = ["| grasps | n | fail | " + " | ".join(label for _, label in METRICS) + " |",
             "|---|---|---|" + "---|" * len(METRICS)]
    for group, mask in groups_of(scenarios):
        cells = []
        for column, _ in METRICS:
            value = auc(columns[column][mask], passed[mask])
            cell = format_auc(value)
            if not math.isnan(value):
                low, high = auc_interval(columns[column][mask], passed[mask])
                cell += f" [{low:.3f}, {high:.3f}]"
            cells.append(cell)
        lines.append(f"| {group} | {mask.sum()} | {(~passed[mask]).sum()} | " +
                     " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def closure_table(scenarios, columns, passed):
    """Markdown: per group, how many grasps are force closure (epsilon_l1 > 0) and how many of
    those and of the others hold."""
    lines = ["| grasps | force closure | of which hold | not force closure | of which hold |",
             "|---|---|---|---|---|"]
    closure = columns["epsilon_l1"] > 0
    for group, mask in groups_of(scenarios):
        yes, no = mask & closure, mask & ~closure
        lines.append(f"| {group} | {yes.sum()} | {(passed & yes).sum()} | {no.sum()} | "
                     f"{(passed & no).sum()} |")
    return "\n".join(lines) + "\n"


def write_figure(scenarios, columns, passed, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    panels = [(g, m) for g, m in groups_of(scenarios) if g in ("all", "detergent_*")]
    fig, axes = plt.subplots(1, len(panels), figsize=(5.2 * len(panels), 4.8), squeeze=False)
    for ax, (group, mask) in zip(axes[0], panels):
        for column, label in METRICS:
            fpr, tpr = roc_curve(columns[column][mask], passed[mask])
            ax.plot(fpr, tpr, label=f"{label} ({format_auc(auc(columns[column][mask], passed[mask]))})")
        ax.plot([0, 1], [0, 1], color="0.7", linestyle=":", linewidth=1)
        ax.set_xlabel("false positive rate (fails predicted to hold)")
        ax.set_ylabel("true positive rate (holds predicted to hold)")
        ax.set_title(f"{group}: {mask.sum()} grasps, {(~passed[mask]).sum()} fail")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1.01)
        ax.legend(loc="lower right", fontsize=8, title="metric (ROC AUC)", title_fontsize=8)
    fig.tight_layout()
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def analyse_command(args):
    scenarios, columns, passed = read_study(args.study_csv)
    if len(passed) == 0:
        print(f"quality_roc_study: {args.study_csv}: no built grasps", file=sys.stderr)
        return 2
    figure = os.path.join(args.out_dir, "figures", "quality_roc.png")
    write_figure(scenarios, columns, passed, figure)
    sys.stdout.write(table(scenarios, columns, passed) + "\n" +
                     closure_table(scenarios, columns, passed))
    print(f"quality_roc_study: {len(passed)} grasps, {(~passed).sum()} fail; {figure}",
          file=sys.stderr)
    return 0


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    r = sub.add_parser("run", help="generate and validate the grasp variants")
    r.add_argument("bigrasp")
    r.add_argument("config_dir")
    r.add_argument("work_dir")
    r.add_argument("out_csv")
    r.add_argument("--jobs", type=int, default=1)
    r.add_argument("--hold-s", type=float)
    r.add_argument("--settle-s", type=float)
    a = sub.add_parser("analyse", help="the AUC table and the ROC figure of a study CSV")
    a.add_argument("study_csv")
    a.add_argument("out_dir")
    args = parser.parse_args(argv)
    if args.command == "run":
        return run(args)
    return analyse_command(args)


if __name__ == "__main__":
    sys.exit(main())
