"""bigrasp: grasp force optimisation for two multi-fingered hands, validated in Bullet.

    import bigrasp
    answer = bigrasp.solve("examples/bimanual_8.json", cost="l2")      # answer JSON, as a dict
    problem = bigrasp.export_problem("configs/rugby_symmetric.yaml")    # problem JSON
    report = bigrasp.validate("configs/rugby_symmetric.yaml", hold_s=0.5)  # report JSON

Every function returns what the command line writes (docs/formats.md), as dicts. A problem is
a dict in the problem-JSON format (numpy arrays are fine for jacobian, point and normal) or a
path; a scenario is a path or a dict with the scenario YAML's structure (load_scenario gives
one). Bad input raises ValueError with the command line's one-line message; a grasp that
cannot be held is a status in the result. solve and validate release the GIL, so threads run
in parallel. bigrasp.batch validates grasp sets, locally or on a Dask cluster.
"""

import json
import os

from . import _bigrasp

__all__ = ["solve", "export_problem", "validate", "load_scenario", "Scenario"]

# The scenario's solve: keys; every other keyword of validate() goes to its validate: block.
_SOLVE_KEYS = ("method", "cost", "soft_gamma_m", "friction_margin", "min_normal_force_n")


class Scenario(dict):
    """A scenario as a dict with the YAML's structure; `file` names it in messages (and gives
    the default name). Paths in it are absolute, so it can be used from any directory."""

    def __init__(self, data, file="<scenario>"):
        super().__init__(data)
        self.file = file


def _to_json(value):
    def default(o):
        if hasattr(o, "tolist"):  # numpy arrays and scalars
            return o.tolist()
        raise TypeError(f"{type(o).__name__} is not JSON serialisable")

    return json.dumps(value, default=default)


def _absolute(path, base_dir):
    return path if not isinstance(path, str) or os.path.isabs(path) else os.path.join(base_dir, path)


def load_scenario(path):
    """Reads and checks a scenario file; returns it as a Scenario (a dict) with its relative
    paths (hand URDFs, package paths, the object's mesh files and URDF) made absolute."""
    path = os.fspath(path)
    data = json.loads(_bigrasp.load_scenario_json(path))
    base_dir = os.path.dirname(os.path.abspath(path))
    for hand in data.get("hands") or []:
        if isinstance(hand, dict):
            if "urdf" in hand:
                hand["urdf"] = _absolute(hand["urdf"], base_dir)
            if isinstance(hand.get("package_paths"), dict):
                hand["package_paths"] = {
                    k: _absolute(v, base_dir) for k, v in hand["package_paths"].items()
                }
    obj = data.get("object")
    if isinstance(obj, dict):
        for key in ("mesh_file", "collision_mesh_file", "urdf"):
            if key in obj:
                obj[key] = _absolute(obj[key], base_dir)
        if isinstance(obj.get("package_paths"), dict):
            obj["package_paths"] = {k: _absolute(v, base_dir) for k, v in obj["package_paths"].items()}
    return Scenario(data, path)


def _scenario_source(scenario, overrides=None):
    """(file, text, base_dir) for the extension: a path without overrides is read by C++ (so
    that messages carry its lines); a dict, or a path with overrides, is passed as JSON."""
    if isinstance(scenario, (str, os.PathLike)) and not overrides:
        return (os.fspath(scenario), "", "")
    if isinstance(scenario, (str, os.PathLike)):
        scenario = load_scenario(scenario)
    if not isinstance(scenario, dict):
        raise ValueError(f"scenario: expected a path or a dict, got {type(scenario).__name__}")
    file = getattr(scenario, "file", "<scenario>")
    data = dict(scenario)
    for key, value in (overrides or {}).items():
        block = "solve" if key in _SOLVE_KEYS else "validate"
        data[block] = dict(data.get(block) or {})
        data[block][key] = value
    return (file, _to_json(data), os.getcwd())


def solve(problem, cost="linf", method="exact", quality=True, quality_edges=8):
    """Solves a grasp force problem: the answer JSON of `bigrasp solve` as a dict.

    problem: a problem-JSON dict (numpy arrays accepted) or a path. cost: "linf" or "l2";
    method: "exact" or "paper"; quality: add the quality block (quality_edges cone edges)."""
    if isinstance(problem, (str, os.PathLike)):
        text = _bigrasp.solve(os.fspath(problem), True, "", cost, method, quality, quality_edges)
    elif isinstance(problem, dict):
        text = _bigrasp.solve(_to_json(problem), False, "<problem>", cost, method, quality,
                              quality_edges)
    else:
        raise ValueError(f"problem: expected a dict or a path, got {type(problem).__name__}")
    return json.loads(text)


def export_problem(scenario):
    """The GFO problem of a scenario's grasp (`bigrasp export-problem`), as a dict."""
    return json.loads(_bigrasp.export_problem(_scenario_source(scenario)))


def validate(scenario, **overrides):
    """Solves a scenario's grasp and holds it in Bullet: the report JSON of `bigrasp validate
    --json` as a dict (with `scenario` and `file`). Keywords override the scenario's
    validate: keys (hold_s=0.5, robustness=True, ...) and its solve: keys (method, cost,
    soft_gamma_m, friction_margin, min_normal_force_n)."""
    source = _scenario_source(scenario, overrides)
    text, name = _bigrasp.validate(source)
    report = json.loads(text)
    report["scenario"] = name
    report["file"] = source[0]
    return report
