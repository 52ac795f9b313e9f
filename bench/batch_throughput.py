#!/usr/bin/env python3
"""Grasps per second of a grasp batch: `bigrasp batch --jobs 1`, `--jobs 2`, and
bigrasp.batch.validate on a Dask LocalCluster of 2 worker processes (and on 2 local processes),
on the same grasp set; the Dask path's overhead against the C++ path. Writes a small Markdown
table (stdout, and --out).

    PYTHONPATH=build/python /usr/bin/python3 bench/batch_throughput.py --count 60 --hold-s 0.2

Each configuration runs --repeats times (default 3) in turn, and the table gives the median
wall time. The cluster's start-up (~2 s) is outside the timed run and reported on its own.
Throughput on a 2-core machine shared with other jobs depends on their load: compare numbers
from the same run only.
"""

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import bigrasp
import bigrasp.batch

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--template", default=os.path.join(ROOT, "configs", "rugby_symmetric.yaml"))
    parser.add_argument("--cli", default=os.path.join(ROOT, "build", "bin", "bigrasp"))
    parser.add_argument("--count", type=int, default=60, help="grasps (default 60)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--hold-s", type=float, default=0.2, help="validate.hold_s (default 0.2)")
    parser.add_argument("--settle-s", type=float, default=0.05, help="validate.settle_s")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", help="also write the table here")
    args = parser.parse_args()

    work = tempfile.mkdtemp(prefix="bigrasp_bench_")
    scenario = bigrasp.load_scenario(args.template)
    scenario.pop("expect", None)
    scenario["validate"] = {**(scenario.get("validate") or {}), "hold_s": args.hold_s,
                            "settle_s": args.settle_s}
    template = os.path.join(work, "template.yaml")
    with open(template, "w") as f:
        json.dump(scenario, f)
    grasps = os.path.join(work, "grasps.jsonl")
    subprocess.run([args.cli, "batch-generate", template, "--count", str(args.count), "--seed",
                    str(args.seed), "--out", grasps], check=True)

    def cli(jobs):
        out = os.path.join(work, f"cli{jobs}.csv")
        subprocess.run([args.cli, "batch", template, grasps, "--csv", out, "--jobs", str(jobs)],
                       check=True, stderr=subprocess.DEVNULL)

    from distributed import Client, LocalCluster

    start = time.perf_counter()
    cluster = LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                           dashboard_address=None)
    client = Client(cluster)
    startup = time.perf_counter() - start

    runs = {
        "bigrasp batch --jobs 1": lambda: cli(1),
        "bigrasp batch --jobs 2": lambda: cli(2),
        "bigrasp.batch, Dask LocalCluster, 2 workers": lambda: bigrasp.batch.validate_csv(
            template, grasps, client=client, progress=False),
        "bigrasp.batch, 2 local processes": lambda: bigrasp.batch.validate_csv(
            template, grasps, workers=2, progress=False),
    }
    times = {name: [] for name in runs}
    for _ in range(args.repeats):
        for name, run in runs.items():
            start = time.perf_counter()
            run()
            times[name].append(time.perf_counter() - start)
    client.close()
    cluster.close()

    median = {name: statistics.median(t) for name, t in times.items()}
    cpp2 = median["bigrasp batch --jobs 2"]
    lines = [
        f"{args.count} grasps of {os.path.basename(args.template)} (hold {args.hold_s} s, settle "
        f"{args.settle_s} s), median of {args.repeats}; {platform.node()}, {os.cpu_count()} "
        f"cores, load average {os.getloadavg()[0]:.1f}",
        "",
        "| run | wall s (median) | grasps/s | vs --jobs 2 |",
        "|---|---|---|---|",
    ]
    for name, t in median.items():
        lines.append(f"| {name} | {t:.2f} | {args.count / t:.2f} | {100 * (t - cpp2) / cpp2:+.0f} % |")
    lines.append("")
    lines.append(f"Dask cluster start-up (2 worker processes): {startup:.2f} s, not in the runs.")
    table = "\n".join(lines)
    print(table)
    if args.out:
        with open(args.out, "w") as f:
            f.write(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
