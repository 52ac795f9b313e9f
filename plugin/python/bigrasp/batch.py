"""Grasp sets validated in parallel: in local processes, or on a Dask distributed cluster.

    import bigrasp.batch
    rows = bigrasp.batch.validate("configs/rugby_symmetric.yaml", "grasps.jsonl")  # DataFrame
    from distributed import Client
    rows = bigrasp.batch.validate(template, grasps, client=Client("tcp://host:8786"))

The grasp set is split into chunks of consecutive grasps; every chunk runs the C++ batch runner
(the one `bigrasp batch` runs) in a worker, and the rows come back in input order. Each grasp
owns its scene and Bullet world, so the rows are the same bit for bit whatever the backend, the
chunking and the number of workers (only wall_s is a timing). A Dask worker that dies loses no
grasp: the scheduler runs its chunk again (and `retries` covers a chunk that raises).

Command line: python3 -m bigrasp.batch [--scheduler ADDRESS] TEMPLATE GRASPS --csv OUT.csv
"""

import argparse
import concurrent.futures
import io
import math
import os
import sys
import time
import uuid

from . import _bigrasp
from . import _scenario_source, _to_json

__all__ = ["COLUMNS", "validate", "validate_csv", "read_csv", "generate", "run_chunk", "main"]

#: The CSV's (and the DataFrame's) columns, in order (docs/formats.md, "Grasp batch CSV").
COLUMNS = list(_bigrasp.batch_csv_columns())

#: The DataFrame's column types, the same whatever the rows hold: text (empty -> NaN), counts
#: as pandas' nullable integers (empty on error rows and without the robustness suite), and
#: the rest (the quality metrics too) as float64.
DTYPES = {c: "float64" for c in COLUMNS}
DTYPES.update({c: "string" for c in ("id", "status", "reason", "verdict", "error",
                                      "quality_status")})
DTYPES.update({c: "Int64" for c in ("contacts_lost", "robustness_passed", "robustness_judged",
                                     "quality_force_closure")})


def _template_source(template):
    """The template as text, so that workers on other machines need none of its files but the
    hands and meshes it names."""
    if isinstance(template, (str, os.PathLike)):
        path = os.fspath(template)
        # Parsed by C++ under the file's name and directory: the messages and the scenario are
        # those of the file itself.
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise ValueError(f"{path}: cannot read the file: {e.strerror}") from None
        return (path, text, os.path.dirname(os.path.abspath(path)))
    return _scenario_source(template)


def _grasp_lines(grasps):
    """(file name, lines) of a grasp set given as a path, or as a list of dicts / JSON lines."""
    if isinstance(grasps, (str, os.PathLike)):
        path = os.fspath(grasps)
        try:
            with open(path, encoding="utf-8") as f:
                return path, f.read().splitlines()
        except OSError as e:
            raise ValueError(f"{path}: cannot read the file: {e.strerror}") from None
    lines = [g if isinstance(g, str) else _to_json(g) for g in grasps]
    return "<grasps>", lines


def _chunks(lines, chunk_size):
    """(first line number, text) of runs of consecutive lines with chunk_size grasps each."""
    chunks, start, count = [], 0, 0
    for i, line in enumerate(lines):
        if line.strip():
            count += 1
        if count == chunk_size:
            chunks.append((start + 1, "\n".join(lines[start:i + 1])))
            start, count = i + 1, 0
    if count:
        chunks.append((start + 1, "\n".join(lines[start:])))
    return chunks


def run_chunk(source, file, first_line, text, robustness, quality=True):
    """One chunk in a worker: the CSV rows (no header) of the C++ batch runner, one thread;
    quality=False leaves the quality columns empty."""
    return _bigrasp.run_batch(source, text, file, first_line, robustness, 1, quality)


class _Progress:
    def __init__(self, total, enabled):
        self.total, self.done, self.enabled, self.start = total, 0, enabled, time.monotonic()

    def add(self, grasps):
        self.done += grasps
        if self.enabled:
            rate = self.done / max(time.monotonic() - self.start, 1e-9)
            line = f"bigrasp.batch: {self.done}/{self.total} grasps ({rate:.2f}/s)"
            if sys.stderr.isatty():  # one line, rewritten
                end = "\n" if self.done == self.total else ""
                print("\r" + line + "   ", end=end, file=sys.stderr, flush=True)
            else:
                print(line, file=sys.stderr, flush=True)


def _grasps_in(text):
    return sum(1 for line in text.split("\n") if line.strip())


def _run_dask(client, jobs, function, retries, progress):
    from distributed import as_completed

    token = uuid.uuid4().hex[:8]
    keys = [f"bigrasp-batch-{token}-{k}" for k in range(len(jobs))]
    futures = client.map(function, *zip(*jobs), key=keys, retries=retries, pure=False)
    index = {f.key: k for k, f in enumerate(futures)}
    results = [None] * len(jobs)
    for future in as_completed(futures):
        k = index[future.key]
        results[k] = future.result()
        progress.add(_grasps_in(jobs[k][3]))
    return results


def _run_local(workers, jobs, function, retries, progress):
    results = [None] * len(jobs)
    pending = list(range(len(jobs)))
    for attempt in range(retries + 1):
        with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
            futures = {pool.submit(function, *jobs[k]): k for k in pending}
            failed = []
            for future in concurrent.futures.as_completed(futures):
                k = futures[future]
                try:
                    results[k] = future.result()
                    progress.add(_grasps_in(jobs[k][3]))
                except concurrent.futures.process.BrokenProcessPool:
                    failed.append(k)  # a worker died: run the chunk again in a fresh pool
        pending = sorted(failed)
        if not pending:
            return results
    raise RuntimeError(f"bigrasp.batch: {len(pending)} chunks lost their worker "
                       f"{retries + 1} times")


def validate_csv(template, grasps, client=None, workers=None, chunk_size=None,
                 robustness=False, retries=3, progress=True, chunk_function=None, quality=True):
    """As validate(), but returns the CSV text (header and rows) that `bigrasp batch --csv`
    writes, byte for byte but wall_s."""
    source = _template_source(template)
    file, lines = _grasp_lines(grasps)
    n = len(_bigrasp.check_grasp_set(source, "\n".join(lines), file))  # bad input raises here
    if client is not None:
        workers = workers or max(1, len(client.scheduler_info().get("workers", {})))
    else:
        workers = workers or os.cpu_count() or 1
    if chunk_size is None:
        chunk_size = max(1, min(50, math.ceil(n / (4 * workers))))
    if chunk_size < 1:
        raise ValueError(f"chunk_size: must be >= 1, got {chunk_size}")
    function = chunk_function or run_chunk
    jobs = [(source, file, first, text, bool(robustness), bool(quality))
            for first, text in _chunks(lines, chunk_size)]
    meter = _Progress(n, progress)
    if not jobs:
        results = []
    elif client is not None:
        results = _run_dask(client, jobs, function, retries, meter)
    else:
        results = _run_local(workers, jobs, function, retries, meter)
    return ",".join(COLUMNS) + "\n" + "".join(results)


def read_csv(source):
    """A grasp batch CSV (a path or its text) as a DataFrame with COLUMNS."""
    import pandas

    if isinstance(source, str) and "\n" in source:
        source = io.StringIO(source)
    return pandas.read_csv(source, dtype=DTYPES)


def validate(template, grasps, client=None, workers=None, chunk_size=None, robustness=False,
             retries=3, progress=True, chunk_function=None, quality=True):
    """Validates every grasp of a grasp set against a scenario template.

    template: a scenario path or dict; grasps: a grasp-set path (JSON Lines, docs/formats.md)
    or a list of grasp dicts. client: a distributed.Client (the chunks run on its workers);
    None runs them in `workers` local processes (default: one per core). chunk_size: grasps
    per chunk (default: about four chunks per worker, at most 50 grasps). retries: times a
    chunk is run again after it raised (Dask) or lost its process (local). chunk_function:
    replaces run_chunk (same arguments), for instrumentation and tests. quality=False leaves
    the quality columns empty (they cost about 0.25 s of CPU per grasp, docs/formats.md).
    Returns a pandas DataFrame with COLUMNS, one row per grasp in input order."""
    return read_csv(validate_csv(template, grasps, client=client, workers=workers,
                                 chunk_size=chunk_size, robustness=robustness, retries=retries,
                                 progress=progress, chunk_function=chunk_function,
                                 quality=quality))


def generate(template, count, seed=1, angle_spread_deg=11.0, point_spread_m=0.01,
             joint_spread_rad=0.05, mass_spread=0.0):
    """The grasp set of `bigrasp batch-generate` as JSON Lines text."""
    return _bigrasp.generate_grasp_set(_template_source(template), count, seed, angle_spread_deg,
                                       point_spread_m, joint_spread_rad, mass_spread)


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m bigrasp.batch",
        description="Validate a grasp set against a scenario template on a Dask cluster "
                    "(--scheduler) or in local processes; the CSV of `bigrasp batch`.")
    parser.add_argument("template", help="scenario file (configs/*.yaml)")
    parser.add_argument("grasps", help="grasp set, JSON Lines (docs/formats.md)")
    parser.add_argument("--csv", required=True, help="write the rows to this CSV file")
    parser.add_argument("--scheduler", help="Dask scheduler address, e.g. tcp://10.0.0.1:8786")
    parser.add_argument("--local-cluster", type=int, metavar="N",
                        help="start a Dask LocalCluster of N worker processes on this machine")
    parser.add_argument("--hold-s", type=float, help="override the template's validate.hold_s")
    parser.add_argument("--settle-s", type=float,
                        help="override the template's validate.settle_s")
    parser.add_argument("--workers", type=int, help="local processes (default: one per core)")
    parser.add_argument("--chunk-size", type=int, help="grasps per chunk")
    parser.add_argument("--robustness", action="store_true",
                        help="also run the robustness suite on every grasp")
    parser.add_argument("--no-quality", action="store_true",
                        help="leave the quality columns empty (faster)")
    parser.add_argument("--retries", type=int, default=3,
                        help="times a failed chunk is run again (default 3)")
    args = parser.parse_args(argv)
    if args.scheduler and args.local_cluster:
        print("bigrasp.batch: give at most one of --scheduler and --local-cluster", file=sys.stderr)
        return 2
    client = cluster = None
    try:
        template = args.template
        overrides = {k: v for k, v in (("hold_s", args.hold_s), ("settle_s", args.settle_s))
                     if v is not None}
        if overrides:
            from . import load_scenario

            template = load_scenario(args.template)
            template["validate"] = {**(template.get("validate") or {}), **overrides}
        if args.scheduler or args.local_cluster:
            from distributed import Client, LocalCluster

            if args.local_cluster:
                cluster = LocalCluster(n_workers=args.local_cluster, threads_per_worker=1,
                                       processes=True, dashboard_address=None)
            client = Client(args.scheduler or cluster)
        text = validate_csv(template, args.grasps, client=client, workers=args.workers,
                            chunk_size=args.chunk_size, robustness=args.robustness,
                            retries=args.retries, quality=not args.no_quality)
    except ValueError as e:
        print(f"bigrasp.batch: {e}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    try:
        with open(args.csv, "w", encoding="utf-8", newline="") as f:
            f.write(text)
    except OSError as e:
        print(f"bigrasp.batch: --csv: cannot write {args.csv}: {e.strerror}", file=sys.stderr)
        return 2
    rows = read_csv(text)
    errors = int(rows["error"].notna().sum())
    passed = int((rows["verdict"] == "pass").sum())
    print(f"bigrasp.batch: {len(rows)} grasps: {passed} pass, {len(rows) - passed - errors} fail, "
          f"{errors} not built; {args.csv}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    # Run as the module bigrasp.batch (not __main__), so that chunks pickle by reference.
    from bigrasp.batch import main as _main

    sys.exit(_main())
