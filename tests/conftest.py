"""Shared fixtures: the fixture FMUs are built once per session into a temporary build dir."""

from __future__ import annotations

import atexit
import os
import shutil
import tempfile
from pathlib import Path

import pytest
import yaml

HERE = Path(__file__).resolve().parent
FIXTURE_FMUS = HERE / "fixtures" / "fmus"
_BUILD = Path(tempfile.mkdtemp(prefix="cosim_test_build_"))
os.environ.setdefault("COSIM_BUILD_DIR", str(_BUILD))
# the session's FMUs go with it (91 of these, 7.7 MB each, had gathered in a day's /tmp)
atexit.register(shutil.rmtree, _BUILD, ignore_errors=True)


@pytest.fixture(scope="session")
def fixture_fmus() -> dict[str, Path]:
    """The fixture sources, built once; name -> .fmu path."""
    from cosim.fmi.build import build

    results = build(sorted(FIXTURE_FMUS.glob("*.py")))
    return {r.source.stem: r.fmu for r in results}


@pytest.fixture
def write_spec(tmp_path):
    """Write a spec (a dict, or YAML text) to tmp_path and return its path."""

    def write(content, name: str = "spec.yaml") -> Path:
        path = tmp_path / name
        text = content if isinstance(content, str) else yaml.safe_dump(content, sort_keys=False)
        path.write_text(text, encoding="utf-8")
        return path

    return write


def two_mass_spec(fixture_fmus, *, step=0.001, algorithm="gauss-seidel", stop=5.0,
                  interval_b=None, record=None, extrapolate=False) -> dict:
    b = {"fmu": str(fixture_fmus["osc_mass_b"])}
    if interval_b:
        b["interval"] = interval_b
    spec = {
        "name": "two_mass",
        "components": {"a": {"fmu": str(fixture_fmus["osc_mass_a"])}, "b": b},
        "connections": ["a.x -> b.x1", "a.v -> b.v1",
                        {"from": "b.F_c", "to": "a.F_c", "extrapolate": extrapolate}],
        "experiment": {"stop": stop, "step": step, "algorithm": algorithm},
    }
    if record is not None:
        spec["experiment"]["record"] = record
    return spec
