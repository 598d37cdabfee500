"""Our FMUs in a host that is not Python: a C program (compiled here with gcc against
fmpy's FMI 2.0 headers) loads each FMU's binary with dlopen(RTLD_NOW | RTLD_LOCAL), with no
Python in the process and a bare environment, and instantiates, initialises, steps and
frees it; the FMU's front puts the CPython it was built with into the process."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
from pathlib import Path

import fmpy
import pytest

from cosim.fmi.build import FMUS_SRC, build_all

HERE = Path(__file__).resolve().parent
OUTPUTS = {"elevator_controller": "torque_ref", "elevator_drive": "torque",
           "elevator_hoisting": "rope_force", "elevator_car": "position",
           "elevator_safety": "brake_torque", "elevator_load": "load_change"}

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


@pytest.fixture(scope="module")
def host(tmp_path_factory):
    out = tmp_path_factory.mktemp("c_host") / "fmi2_host"
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["gcc", "-O2", "-Wall", "-I", str(headers), str(HERE / "c" / "fmi2_host.c"),
                    "-o", str(out), "-ldl"], check=True)
    return out


@pytest.fixture(scope="module")
def fmus():
    return {r.source.stem: r.fmu for r in build_all(FMUS_SRC)}


@pytest.mark.parametrize("model", sorted(OUTPUTS))
def test_every_fmu_runs_in_a_c_host(host, fmus, tmp_path, model):
    fmu = fmus[model]
    folder = tmp_path / model
    fmpy.extract(str(fmu), str(folder))
    md = fmpy.read_model_description(str(fmu))
    runtime = json.loads((folder / "resources" / "python_runtime.json").read_text())
    assert runtime["c_hosts"] and runtime["python"] and Path(runtime["libpython"]).is_file()
    vr = next(v.valueReference for v in md.modelVariables if v.name == OUTPUTS[model])
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin")}  # no PYTHONHOME, no PYTHONPATH
    proc = subprocess.run([str(host), str(folder), md.coSimulation.modelIdentifier, md.guid,
                           str(vr), "20", "0.001"], capture_output=True, text=True, env=env,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = proc.stdout.splitlines()
    assert lines[0] == "python before loading: no" and lines[-1] == "ok"
    values = [float(line.split()[1]) for line in lines[1:-2]]
    assert len(values) == 20 and all(math.isfinite(v) for v in values)


def test_a_missing_python_is_named(host, fmus, tmp_path):
    """The FMU's front cannot find its CPython: instantiate fails with a message that names
    the Python it needs."""
    folder = tmp_path / "safety"
    fmpy.extract(str(fmus["elevator_safety"]), str(folder))
    md = fmpy.read_model_description(str(fmus["elevator_safety"]))
    so = folder / "binaries" / "linux64" / "elevator_safety.so"
    runtime = json.loads((folder / "resources" / "python_runtime.json").read_text())
    data = so.read_bytes().replace(runtime["libpython"].encode(),
                                   b"/nowhere/" + b"x" * (len(runtime["libpython"]) - 9))
    so.write_bytes(data)
    proc = subprocess.run([str(host), str(folder), "elevator_safety", md.guid, "0", "1",
                           "0.001"], capture_output=True, text=True,
                          env={"PATH": "/usr/bin:/bin"}, timeout=60)
    assert proc.returncode == 5
    assert f"CPython {runtime['python']}" in proc.stderr and "/nowhere/" in proc.stderr


def test_a_guid_mismatch_is_refused(host, fmus, tmp_path):
    """Another FMU's modelDescription with this binary (here: a wrong GUID passed by the
    host): the front refuses to instantiate and says why, as native FMUs do."""
    folder = tmp_path / "safety"
    fmpy.extract(str(fmus["elevator_safety"]), str(folder))
    proc = subprocess.run([str(host), str(folder), "elevator_safety",
                           "{00000000-0000-0000-0000-000000000000}", "0", "1", "0.001"],
                          capture_output=True, text=True, env={"PATH": "/usr/bin:/bin"},
                          timeout=60)
    assert proc.returncode == 5 and "GUID mismatch" in proc.stderr
