"""Our FMUs in a host that is not Python: a C program (compiled here with gcc against
fmpy's FMI 2.0 headers) loads each FMU's binary with dlopen(RTLD_NOW | RTLD_LOCAL), with no
Python in the process and a bare environment, and instantiates, initialises, steps and
frees it, and returns from main (exit status 0: the front keeps pythonfmu's exit-time teardown
from aborting, see cosim/fmi/c/fmi2_python_shim.c); the FMU's front puts the CPython it was
built with into the process."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import textwrap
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


PROBE = """\
from elevator_fmu_kit import CosimSlave
import venv_only_probe


class venv_probe(CosimSlave):
    description = "Reads a module that only the venv it was built in has (test fixture)"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.real("value", "output", "1", 0.0)

    def do_step(self, t, dt):
        self.value = venv_only_probe.VALUE
        return True
"""


def test_an_fmu_built_in_a_venv_finds_the_venvs_packages(host, tmp_path):
    """Built by a venv's Python, the FMU starts that venv in a C host: a module installed
    only in the venv imports (with the base prefix as PYTHONHOME it did not: an FMU or a
    system FMU whose packages live in a venv failed with ModuleNotFoundError)."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", "--system-site-packages",
                    str(venv)], check=True)
    py = venv / "bin" / "python"
    site = subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()"
                           "['purelib'])"], capture_output=True, text=True, check=True)
    Path(site.stdout.strip(), "venv_only_probe.py").write_text("VALUE = 42.5\n")
    src = tmp_path / "venv_probe.py"
    src.write_text(textwrap.dedent(PROBE))
    out = tmp_path / "build"
    subprocess.run([str(py), "-m", "cosim.cli", "build", str(src), "--build-dir", str(out)],
                   check=True, capture_output=True)
    fmu = out / "venv_probe.fmu"
    folder = tmp_path / "probe"
    fmpy.extract(str(fmu), str(folder))
    runtime = json.loads((folder / "resources" / "python_runtime.json").read_text())
    assert runtime["executable"] == str(py)
    md = fmpy.read_model_description(str(fmu))
    vr = next(v.valueReference for v in md.modelVariables if v.name == "value")
    proc = subprocess.run([str(host), str(folder), "venv_probe", md.guid, str(vr), "3", "0.001"],
                          capture_output=True, text=True, env={"PATH": "/usr/bin:/bin"},
                          timeout=120)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert [float(line.split()[1]) for line in proc.stdout.splitlines()[1:-2]] == [42.5] * 3
