"""bigrasp.batch: local processes and a Dask LocalCluster give `bigrasp batch`'s rows, whatever
the chunking; a worker that dies loses no grasp; bad grasp sets raise with the CLI's message."""

import functools
import io
import os
import subprocess
import sys

import pandas
import pytest

import batch_faults
import bigrasp.batch
from conftest import run_cli

TIMING = ["wall_s"]


def without_timing(csv_text):
    """CSV lines without the wall_s column: the rows must be equal bit for bit otherwise."""
    column = bigrasp.batch.COLUMNS.index("wall_s")
    frame = pandas.read_csv(io.StringIO(csv_text), dtype=str, keep_default_na=False)
    assert list(frame.columns) == bigrasp.batch.COLUMNS
    return frame.drop(columns=frame.columns[column]).to_csv(index=False)


@pytest.fixture(scope="module")
def cluster():
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as local_cluster, Client(local_cluster) as client:
        yield client


def test_the_grasp_set_has_passes_failures_and_errors(cli_batch_csv):
    rows = bigrasp.batch.read_csv(cli_batch_csv)
    assert len(rows) == 42
    assert (rows["verdict"] == "pass").sum() > 0
    assert rows["error"].notna().sum() > 0  # the scene cannot be built
    overloaded = rows[rows["id"].str.startswith("overload")]
    assert list(overloaded["status"]) == ["infeasible"] * 2
    assert list(overloaded["verdict"]) == ["fail"] * 2


def test_rows_carry_the_quality_of_their_contacts(cli_batch_csv):
    rows = bigrasp.batch.read_csv(cli_batch_csv)
    built = rows[rows["error"].isna()]
    # qhull can fail on the torque-limited set (a dupridge topology error, about 1 grasp in 40):
    # that metric is then NaN and the status says so; the L1 metrics are always there.
    assert set(built["quality_status"]) <= {"ok", "numerical_error"}
    assert (built["quality_status"] == "ok").sum() > 0.9 * len(built)
    assert built[["epsilon_l1", "volume_l1", "epsilon_linf"]].notna().all().all()
    failed = built[built["quality_status"] == "numerical_error"]
    assert failed["epsilon_torque_limited"].isna().all()
    # The ellipsoid's largest semi-axis, about its centre (docs/quality.md).
    assert (built["characteristic_length"] == 0.14).all()
    closure = built["quality_force_closure"] == 1
    assert closure.sum() > 0
    assert (built.loc[closure, "epsilon_l1"] > 0).all()
    assert (built.loc[~closure, "epsilon_l1"] == -1).all()
    # The L-infinity set contains the L1 set; each bracket is ordered.
    assert (built.loc[closure, "epsilon_linf"] >= built.loc[closure, "epsilon_l1"] - 1e-9).all()
    assert (built["epsilon_linf_lower"] <= built["epsilon_linf"]).all()
    ok = built[built["quality_status"] == "ok"]
    assert (ok["epsilon_torque_limited_lower"] <= ok["epsilon_torque_limited"]).all()
    errors = rows[rows["error"].notna()]
    assert errors["quality_status"].isna().all() and errors["epsilon_l1"].isna().all()


def test_no_quality_leaves_the_columns_empty_as_the_cli_does(short_template, grasp_set,
                                                               tmp_path):
    few = tmp_path / "few.jsonl"
    with open(grasp_set) as f:
        few.write_text("".join(f.readlines()[:6]))
    out = tmp_path / "few.csv"
    run_cli("batch", short_template, str(few), "--csv", str(out), "--no-quality")
    text = bigrasp.batch.validate_csv(short_template, str(few), workers=1, quality=False)
    assert without_timing(text) == without_timing(out.read_text())
    rows = bigrasp.batch.read_csv(text)
    quality = bigrasp.batch.COLUMNS[bigrasp.batch.COLUMNS.index("quality_status"):]
    assert rows[quality].isna().all().all()
    assert rows["verdict"].notna().any()


def test_cli_rows_do_not_depend_on_jobs(short_template, grasp_set, cli_batch_csv, tmp_path):
    out = tmp_path / "one.csv"
    run_cli("batch", short_template, grasp_set, "--csv", str(out), "--jobs", "1")
    assert without_timing(out.read_text()) == without_timing(cli_batch_csv)


@pytest.mark.parametrize("workers,chunk_size", [(2, 7), (1, 40)])
def test_local_processes_equal_the_cli(short_template, grasp_set, cli_batch_csv, workers,
                                       chunk_size):
    text = bigrasp.batch.validate_csv(short_template, grasp_set, workers=workers,
                                      chunk_size=chunk_size)
    assert without_timing(text) == without_timing(cli_batch_csv)


def test_dask_local_cluster_equals_the_cli(cluster, short_template, grasp_set, cli_batch_csv):
    frame = bigrasp.batch.validate(short_template, grasp_set, client=cluster, chunk_size=3)
    assert list(frame.columns) == bigrasp.batch.COLUMNS
    reference = bigrasp.batch.read_csv(cli_batch_csv)
    pandas.testing.assert_frame_equal(frame.drop(columns=TIMING), reference.drop(columns=TIMING),
                                      check_exact=True)
    text = bigrasp.batch.validate_csv(short_template, grasp_set, client=cluster, chunk_size=11)
    assert without_timing(text) == without_timing(cli_batch_csv)


def test_a_dask_worker_that_dies_loses_no_grasp(cluster, short_template, grasp_set,
                                                cli_batch_csv, tmp_path):
    marker = tmp_path / "killed"
    text = bigrasp.batch.validate_csv(
        short_template, grasp_set, client=cluster, chunk_size=5,
        chunk_function=functools.partial(batch_faults.exit_once, str(marker)))
    assert marker.exists()  # a worker did die
    assert without_timing(text) == without_timing(cli_batch_csv)


def test_a_local_process_that_dies_loses_no_grasp(short_template, grasp_set, cli_batch_csv,
                                                  tmp_path):
    marker = tmp_path / "killed"
    text = bigrasp.batch.validate_csv(
        short_template, grasp_set, workers=2, chunk_size=10,
        chunk_function=functools.partial(batch_faults.exit_once, str(marker)))
    assert marker.exists()
    assert without_timing(text) == without_timing(cli_batch_csv)


def test_grasps_as_dicts(short_template, grasp_set, cli_batch_csv):
    import json

    grasps = [json.loads(line) for line in open(grasp_set) if line.strip()][:6]
    frame = bigrasp.batch.validate(short_template, grasps, workers=2, progress=False)
    reference = bigrasp.batch.read_csv(cli_batch_csv).head(6)
    pandas.testing.assert_frame_equal(frame.drop(columns=TIMING), reference.drop(columns=TIMING),
                                      check_exact=True)


BAD_LINES = {
    "invalid_json": '{"id": "a", ',
    "unknown_field": '{"id": "a", "mas_kg": 1}',
    "unknown_hand": '{"id": "a", "hands": {"middle": {}}}',
    "bad_angles": '{"id": "a", "hands": {"right": {"targets": {"index": {"angles_deg": [1]}}}}}',
    "bad_mass": '{"id": "a", "mass_kg": -1}',
    "missing_id": '{"mass_kg": 1}',
}


@pytest.mark.parametrize("case", sorted(BAD_LINES))
def test_bad_grasp_set_line_names_file_line_and_field(case, short_template, tmp_path):
    path = tmp_path / "bad.jsonl"
    path.write_text('{"id": "ok"}\n\n' + BAD_LINES[case] + "\n")
    result = run_cli("batch", short_template, str(path), "--csv", str(tmp_path / "x.csv"),
                     check=False)
    assert result.returncode == 2
    [line] = result.stderr.strip().splitlines()
    assert line.startswith(f"bigrasp batch: {path}:3: ")
    with pytest.raises(ValueError) as error:
        bigrasp.batch.validate(short_template, str(path))
    assert line == "bigrasp batch: " + str(error.value)
    module = subprocess.run([sys.executable, "-m", "bigrasp.batch", short_template, str(path),
                             "--csv", str(tmp_path / "y.csv")], capture_output=True, text=True)
    assert module.returncode == 2
    assert module.stderr.strip() == "bigrasp.batch: " + str(error.value)


def test_duplicate_id_is_bad_input(short_template, tmp_path):
    path = tmp_path / "dup.jsonl"
    path.write_text('{"id": 1}\n{"id": "1"}\n')
    with pytest.raises(ValueError, match=r"dup.jsonl:2: id: duplicate id '1'"):
        bigrasp.batch.validate(short_template, str(path))


def test_module_command_line_equals_the_cli(cluster, short_template, grasp_set, cli_batch_csv,
                                            tmp_path):
    out = tmp_path / "dask.csv"
    address = cluster.scheduler.address
    subprocess.run([sys.executable, "-m", "bigrasp.batch", "--scheduler", address,
                    short_template, grasp_set, "--csv", str(out)], check=True,
                   capture_output=True)
    assert without_timing(out.read_text()) == without_timing(cli_batch_csv)


def test_generator_is_seeded(short_template, tmp_path):
    a, b, c = (tmp_path / n for n in ("a.jsonl", "b.jsonl", "c.jsonl"))
    for path, seed in ((a, "5"), (b, "5"), (c, "6")):
        run_cli("batch-generate", short_template, "--count", "20", "--seed", seed, "--out", str(path))
    assert a.read_text() == b.read_text() != c.read_text()
    assert bigrasp.batch.generate(short_template, 20, seed=5) == a.read_text()
