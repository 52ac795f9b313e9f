"""Shared fixtures of the Python tests: the repository, the CLI, a short-hold template and a
generated grasp set. ctest sets BIGRASP_SOURCE_DIR, BIGRASP_CLI and PYTHONPATH."""

import json
import os
import subprocess

import pytest

import bigrasp

SOURCE_DIR = os.environ.get("BIGRASP_SOURCE_DIR",
                            os.path.abspath(os.path.join(os.path.dirname(__file__), "..", "..")))
CLI = os.environ.get("BIGRASP_CLI", os.path.join(SOURCE_DIR, "build", "bin", "bigrasp"))
RUGBY = os.path.join(SOURCE_DIR, "configs", "rugby_symmetric.yaml")


def run_cli(*args, check=True):
    return subprocess.run([CLI, *args], capture_output=True, text=True, check=check)


@pytest.fixture(scope="session")
def short_template(tmp_path_factory):
    """configs/rugby_symmetric.yaml with a 0.05 s settle and a 0.2 s hold (a batch of 40
    grasps then takes ~20 s of CPU), written as a scenario file (JSON is YAML)."""
    scenario = bigrasp.load_scenario(RUGBY)
    scenario.pop("expect", None)
    scenario["validate"] = {"hold_s": 0.2, "settle_s": 0.05}
    path = tmp_path_factory.mktemp("template") / "rugby_short.yaml"
    path.write_text(json.dumps(scenario))
    return str(path)


@pytest.fixture(scope="session")
def grasp_set(short_template, tmp_path_factory):
    """40 seeded variants, targets moved by up to 11 deg (most hold, some cannot be built: a
    finger cannot reach its target), and two more that must fail: the nominal grasp with
    5 kg, beyond its capacity of 14.9 x 0.218 kg = 3.25 kg (configs/rugby_symmetric.yaml),
    so the GFO is infeasible and the verdict fail."""
    path = tmp_path_factory.mktemp("grasps") / "grasps.jsonl"
    run_cli("batch-generate", short_template, "--count", "40", "--seed", "1",
            "--angle-spread", "11", "--out", str(path))
    with open(path, "a") as f:
        f.write('{"id": "overload-a", "mass_kg": 5.0}\n\n{"id": "overload-b", "mass_kg": 6.0}\n')
    return str(path)


@pytest.fixture(scope="session")
def cli_batch_csv(short_template, grasp_set, tmp_path_factory):
    """`bigrasp batch --jobs 2` of the grasp set: the reference the Python backends must equal."""
    out = tmp_path_factory.mktemp("cli") / "batch.csv"
    run_cli("batch", short_template, grasp_set, "--csv", str(out), "--jobs", "2")
    return out.read_text()
