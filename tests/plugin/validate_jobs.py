#!/usr/bin/env python3
"""`bigrasp validate A B --jobs 2` gives the same reports as --jobs 1, and one summary table;
with the robustness suite (every hold a job of its own) --jobs 1, 2 and 3 agree too.

Usage: validate_jobs.py BIGRASP SOURCE_DIR WORK_DIR
One scenario that holds (rugby_symmetric) and its negative control (rugby_pd_only), so the
exit code must be 1 (one fails) and the table must name both. The reports are compared
exactly, after removing the wall-clock fields, which are the only ones allowed to differ.
"""
import json
import os
import subprocess
import sys


def without_wall_times(value):
    if isinstance(value, dict):
        return {k: without_wall_times(v) for k, v in value.items() if "wall" not in k}
    if isinstance(value, list):
        return [without_wall_times(v) for v in value]
    return value


def run(bigrasp, scenarios, jobs, report, extra=()):
    proc = subprocess.run([bigrasp, "validate", *scenarios, "--jobs", str(jobs), "--json", report,
                           *extra], capture_output=True, text=True, timeout=600)
    if proc.returncode != 1:
        sys.exit(f"--jobs {jobs}: exit {proc.returncode}, expected 1 (pd_only fails)\n{proc.stderr}")
    table = proc.stdout[proc.stdout.rfind("\nscenario "):]
    for name in ("rugby_symmetric", "rugby_pd_only"):
        if name not in table:
            sys.exit(f"--jobs {jobs}: the summary table lacks {name}:\n{proc.stdout}")
    with open(report) as f:
        return without_wall_times(json.load(f))


def main():
    bigrasp, source, work = sys.argv[1:4]
    os.makedirs(work, exist_ok=True)
    scenarios = [os.path.join(source, "configs", n + ".yaml")
                 for n in ("rugby_symmetric", "rugby_pd_only")]
    one = run(bigrasp, scenarios, 1, os.path.join(work, "jobs1.json"))
    two = run(bigrasp, scenarios, 2, os.path.join(work, "jobs2.json"))
    if [r["scenario"] for r in two] != ["rugby_symmetric", "rugby_pd_only"]:
        sys.exit("--jobs 2: reports are not in the order of the arguments")
    if one != two:
        sys.exit("--jobs 1 and --jobs 2 reports differ beyond wall times")
    # 2 x 19 holds (gravity, six directions, the robustness suite), 0.2 s each: the holds of one
    # scenario run on different threads, each in its own copy of the scene.
    suite = ("--robustness", "--duration", "0.2")
    reports = [run(bigrasp, scenarios, jobs, os.path.join(work, f"robust{jobs}.json"), suite)
               for jobs in (1, 2, 3)]
    if len(reports[0][0]["robustness"]) == 0:
        sys.exit("--robustness: no robustness cases in the report")
    if reports[1] != reports[0] or reports[2] != reports[0]:
        sys.exit("--robustness: --jobs 1, 2 and 3 reports differ beyond wall times")
    print("validate --jobs 1 and 2: identical reports, one summary table, exit 1; "
          "with --robustness, --jobs 1, 2, 3 identical")


if __name__ == "__main__":
    main()
