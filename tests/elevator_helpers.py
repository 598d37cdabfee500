"""Helpers for the elevator tests: specs that extend the project's, and reading results."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import yaml

from cosim import read_results, simulate
from cosim.elevator import QUIET as ELEVATOR_QUIET

SPECS = Path(__file__).resolve().parent.parent / "system_specs"
QUIET: dict = {}  # cosim.elevator.QUIET per component
for _name, _value in ELEVATOR_QUIET.items():
    QUIET.setdefault(_name.split(".")[0], {})[_name.split(".")[1]] = _value
STRAIGHT = {"rail_file": ""}  # car parameter: rails without misalignment


def run(tmp_path: Path, name: str, base: str = "elevator1.yaml", components=None,
        constants=None, experiment=None, quiet: bool = True, record=None, intervals=None):
    """Run a spec that extends `base` with parameter overrides per component (and
    communication intervals); return the results and the run's result."""
    comps: dict = {}
    for over in ([QUIET] if quiet else []) + [components or {}]:
        for c, params in over.items():
            comps.setdefault(c, {"parameters": {}})["parameters"].update(params)
    for c, interval in (intervals or {}).items():
        comps.setdefault(c, {"parameters": {}})["interval"] = interval
    spec = {"extends": str(SPECS / base), "name": name, "components": comps}
    if constants:
        spec["constants"] = constants
    exp = dict(experiment or {})
    if record is not None:
        exp["record"] = record
    if exp:
        spec["experiment"] = exp
    path = tmp_path / f"{name}_spec.yaml"
    path.write_text(yaml.safe_dump(spec, sort_keys=False))
    result = simulate(path, tmp_path / f"{name}.csv")
    return read_results(result.csv), result


def sampled(res, name: str) -> tuple[np.ndarray, np.ndarray]:
    """Time and values of a column where it was sampled."""
    v = res[name]
    keep = ~np.isnan(v)
    return res.time[keep], v[keep]


def s_curve_time(distance: float, v: float, a: float, j: float) -> float:
    """Analytic duration of a symmetric jerk-limited move that reaches v and a."""
    assert v >= a * a / j and distance >= v * (v / a + a / j)
    return 2 * (v / a + a / j) + (distance - v * (v / a + a / j)) / v
