"""bigrasp.solve / export_problem / validate give the CLI's JSON; bad input raises ValueError
with the CLI's message; the GIL is released."""

import json
import os
import threading
import time

import numpy as np
import pytest

import bigrasp
from conftest import RUGBY, SOURCE_DIR, run_cli

EXAMPLE = os.path.join(SOURCE_DIR, "examples", "bimanual_8.json")


def without_timing(value):
    """The JSON with its timings (wall_time_s, timing.median_us / min_us) removed: the only
    fields that differ between two identical runs."""
    if isinstance(value, dict):
        return {k: without_timing(v) for k, v in value.items()
                if k not in ("wall_time_s", "median_us", "min_us")}
    if isinstance(value, list):
        return [without_timing(v) for v in value]
    return value


@pytest.mark.parametrize("cost,method", [("linf", "exact"), ("l2", "exact"), ("l2", "paper")])
def test_solve_equals_cli(cost, method):
    cli = json.loads(run_cli("solve", EXAMPLE, "--cost", cost, "--method", method).stdout)
    assert without_timing(bigrasp.solve(EXAMPLE, cost=cost, method=method)) == without_timing(cli)


def test_solve_accepts_a_dict_with_numpy_arrays():
    problem = json.load(open(EXAMPLE))
    for contact in problem["contacts"]:
        for key in ("jacobian", "point", "normal"):
            contact[key] = np.asarray(contact[key], dtype=float)
    from_dict = bigrasp.solve(problem)
    assert from_dict["status"] == "optimal"
    assert without_timing(from_dict) == without_timing(bigrasp.solve(EXAMPLE))


def test_solve_and_validate_carry_the_quality_block(short_template):
    keys = {"status", "force_closure", "epsilon_l1", "epsilon_linf", "volume_l1",
            "epsilon_torque_limited", "characteristic_length", "length_source", "friction_edges"}
    answer = bigrasp.solve(EXAMPLE)
    assert keys <= set(answer["quality"])
    assert answer["quality"]["status"] == "ok"
    assert answer["quality"]["friction_edges"] == 8
    assert bigrasp.solve(EXAMPLE, quality_edges=4)["quality"]["friction_edges"] == 4
    assert "quality" not in bigrasp.solve(EXAMPLE, quality=False)
    report = bigrasp.validate(short_template)
    assert keys <= set(report["quality"])
    assert report["quality"]["status"] == "ok"
    assert report["quality"]["force_closure"] is True  # the symmetric rugby grasp
    assert report["quality"]["epsilon_l1"] > 0


def test_export_problem_equals_cli():
    assert bigrasp.export_problem(RUGBY) == json.loads(run_cli("export-problem", RUGBY).stdout)


def test_validate_equals_cli(short_template, tmp_path):
    out = tmp_path / "report.json"
    run_cli("validate", short_template, "--json", str(out))
    cli = json.loads(out.read_text())
    python = bigrasp.validate(short_template)
    assert python["verdict"] == "pass"
    assert without_timing(python) == without_timing(cli)
    # The report names the step settings it ran with (the defaults here).
    assert (python["time_step_s"], python["start_s"], python["start_max_step_s"]) == (
        0.002, 0.01, 0.001)
    # The same scenario as a dict, with the hold given as keywords, is the same validation.
    scenario = bigrasp.load_scenario(RUGBY)
    scenario.pop("expect")
    from_dict = bigrasp.validate(scenario, hold_s=0.2, settle_s=0.05)
    for report in (from_dict, python):
        report.pop("file")
    assert without_timing(from_dict) == without_timing(python)


def test_a_grasp_that_cannot_be_held_is_a_status(tmp_path):
    overload = os.path.join(SOURCE_DIR, "configs", "rugby_overload.yaml")
    report = bigrasp.validate(overload, hold_s=0.2, settle_s=0.05)
    assert report["verdict"] == "fail"
    assert report["solver"]["status"] == "infeasible"


def cli_message(*args):
    result = run_cli(*args, check=False)
    assert result.returncode == 2
    return result.stderr.strip().splitlines()


@pytest.mark.parametrize("case", ["not_json", "missing_field", "bad_jacobian"])
def test_bad_problem_raises_the_cli_message(case, tmp_path):
    problem = json.load(open(EXAMPLE))
    if case == "missing_field":
        del problem["mu"]
    elif case == "bad_jacobian":
        problem["contacts"][1]["jacobian"] = problem["contacts"][1]["jacobian"][:2]
    path = tmp_path / "problem.json"
    path.write_text("{not json" if case == "not_json" else json.dumps(problem))
    [line] = cli_message("solve", str(path))
    with pytest.raises(ValueError) as error:
        bigrasp.solve(str(path))
    assert line == "bigrasp solve: " + str(error.value)
    assert str(path) in str(error.value)


def test_bad_option_raises_the_cli_message():
    [line] = cli_message("solve", EXAMPLE, "--cost", "l3")
    with pytest.raises(ValueError) as error:
        bigrasp.solve(EXAMPLE, cost="l3")
    assert line == "bigrasp solve: " + str(error.value)


@pytest.mark.parametrize("text", ["mu: [1", "mu: 0.4\nobject: {shape: cube}\n",
                                  "mu: -1\nhands: []\n"])
def test_bad_scenario_raises_the_cli_message(text, tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    [line] = cli_message("validate", str(path))
    with pytest.raises(ValueError) as error:
        bigrasp.validate(str(path))
    assert line == "bigrasp validate: " + str(error.value)
    [line] = cli_message("export-problem", str(path))
    with pytest.raises(ValueError) as error:
        bigrasp.export_problem(str(path))
    assert line == "bigrasp export-problem: " + str(error.value)


def test_bad_override_names_the_field():
    with pytest.raises(ValueError, match=r"validate\.hold_s: must be > 0"):
        bigrasp.validate(RUGBY, hold_s=-1.0)


def test_threads_run_in_parallel(short_template):
    """Two threads calling validate both execute its C++ at the same time.

    The machine has 2 cores shared by other jobs (and Linux's autogroup gives this session one
    share however many threads it runs), so wall time alone cannot tell a released GIL from a
    held one. The threads' own CPU clocks can: sampled every 50 ms, both clocks advance in
    nearly every window while the two calls overlap if the GIL is released; with it held, the
    second thread waits for the first call to end and only one clock moves (fraction ~0).
    The wall time against the same two calls made serially is measured too, and reported."""
    scenario = bigrasp.load_scenario(short_template)
    scenario["validate"]["hold_s"] = 6.0  # ~0.5 s of CPU per call: about ten windows

    def call():
        bigrasp.validate(scenario)

    call()  # warm caches (URDF parsing, page faults) before timing
    start = time.perf_counter()
    call()
    call()
    serial = time.perf_counter() - start

    threads = [threading.Thread(target=call) for _ in range(2)]
    start = time.perf_counter()
    for t in threads:
        t.start()
    clocks = [time.pthread_getcpuclockid(t.ident) for t in threads]
    windows = both = 0
    last = [time.clock_gettime(c) for c in clocks]
    while all(t.is_alive() for t in threads):
        time.sleep(0.05)
        try:
            now = [time.clock_gettime(c) for c in clocks]
        except OSError:  # a thread ended between the check and the read
            break
        advanced = [n - l > 1e-3 for n, l in zip(now, last)]
        last = now
        if any(advanced):
            windows += 1
            both += all(advanced)
    for t in threads:
        t.join()
    parallel = time.perf_counter() - start
    report = (f"both threads ran in {both} of {windows} 50 ms windows; wall: two threads "
              f"{parallel:.2f} s, serial {serial:.2f} s")
    print(report)
    assert windows >= 5, report
    assert both >= 0.6 * windows, report


def test_gil_is_released_during_validate(short_template):
    """While one thread validates, the main thread keeps running Python: no pause longer than a
    quarter of the call (with the GIL held, one pause as long as the call)."""
    scenario = bigrasp.load_scenario(short_template)
    worker = threading.Thread(target=lambda: bigrasp.validate(scenario))
    stamps = [time.perf_counter()]
    worker.start()
    while worker.is_alive():
        stamps.append(time.perf_counter())
    worker.join()
    duration = stamps[-1] - stamps[0]
    gap = max(b - a for a, b in zip(stamps, stamps[1:]))
    assert gap < 0.25 * duration, f"the main thread paused {gap:.3f} s of a {duration:.3f} s call"


def test_load_scenario_is_a_dict_usable_anywhere(tmp_path, monkeypatch):
    scenario = bigrasp.load_scenario(RUGBY)
    assert isinstance(scenario, dict) and scenario["name"] == "rugby_symmetric"
    assert all(os.path.isabs(h["urdf"]) for h in scenario["hands"])
    monkeypatch.chdir(tmp_path)  # relative paths were resolved against the file, not the cwd
    from_dict, from_file = bigrasp.export_problem(scenario), bigrasp.export_problem(RUGBY)
    assert from_dict["contacts"] == from_file["contacts"]
    assert from_dict["wrench"] == from_file["wrench"]


def test_load_scenario_resolves_the_object_urdf(tmp_path, monkeypatch):
    path = os.path.join(SOURCE_DIR, "tests", "scenario", "scanned_bottle_urdf.yaml")
    scenario = bigrasp.load_scenario(path)
    assert os.path.isabs(scenario["object"]["urdf"])
    monkeypatch.chdir(tmp_path)
    from_dict, from_file = bigrasp.export_problem(scenario), bigrasp.export_problem(path)
    assert from_dict["reference_point"] == from_file["reference_point"]
    assert from_dict["wrench"] == from_file["wrench"]
