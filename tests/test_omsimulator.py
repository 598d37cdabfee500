"""Exchange with OMSimulator (tests/tools/omsimulator: built from source, an independent
co-simulation tool): our SSP packages open there unpatched (OMSimulator validates each
SystemStructure.ssd against the SSP schemas beside it) and run to the end with no error;
OMSimulator's own packages import with their step and reproduce its results.

OMSimulator's fixed-step master, as measured on the two-mass oscillator: every component
steps from the same time with its inputs as set after the last step (Jacobi), then the
outputs are passed on and outputs with direct feedthrough read again. Our Jacobi master reads
outputs once per step, so where an output feeds through (the two-mass coupling force) the
two differ by a first-order coupling error: it halves with the step. Where nothing feeds
through (the elevator), they are the same scheme and agree to round-off.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pytest
import yaml
from elevator_helpers import SPECS

from cosim import read_results, simulate
from cosim.exchange.ssp import export_ssp
from cosim.exchange.ssp_import import import_ssp
from cosim.master.run import prepare

HERE = Path(__file__).resolve().parent
OMS = HERE / "tools" / "omsimulator" / "OMSimulator"
FIXTURES = HERE / "fixtures" / "omsimulator"


def _runs() -> bool:
    try:
        return subprocess.run([str(OMS), "--version"], capture_output=True,
                              timeout=30).returncode == 0
    except OSError:
        return False


pytestmark = pytest.mark.skipif(not _runs(), reason="OMSimulator needs libicu72 (Debian 12)")


def omsimulator(ssp: Path, stop: float, out: Path) -> tuple[dict[str, np.ndarray], str]:
    """Run a package in OMSimulator: its result (the last row at each time: it writes one
    before and one after its output exchange) by variable, without the model prefix."""
    proc = subprocess.run([str(OMS), str(ssp), "--mode=cs", f"--stopTime={stop}",
                           f"--resultFile={out}"], capture_output=True, text=True,
                          cwd=out.parent, timeout=600)
    log = proc.stdout + proc.stderr
    assert proc.returncode == 0, log[-3000:]
    said = [line for line in log.splitlines() if line.startswith(("error", "warning"))]
    assert not said and "errors" not in log.replace("0 errors", ""), log[-3000:]
    return read_oms(out), log


def read_oms(path: Path) -> dict[str, np.ndarray]:
    data = np.genfromtxt(path, delimiter=",", names=True, deletechars="")
    t = data["time"]
    last = np.r_[t[1:] != t[:-1], True]
    return {".".join(n.split(".")[2:]) if n != "time" else n: data[n][last]
            for n in data.dtype.names}


def _spec(tmp: Path, base: Path, name: str, **experiment) -> Path:
    path = tmp / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"extends": str(base), "name": name, **experiment}))
    return path


def test_our_two_mass_package_runs_there_and_converges_with_ours(tmp_path):
    """Both masters are first order in the step: their difference is below 1.5 % of the
    amplitude at 1 ms and halves (ratio 2 +- 0.2) from 1 ms to 0.5 ms (measured: 0.87 %,
    ratio 2.02), so both converge to the same solution."""
    diffs = []
    for h in (0.001, 0.0005):
        spec = _spec(tmp_path, SPECS / "examples" / "two_mass.yaml", f"tm{len(diffs)}",
                     components={"b": {"interval": h}},
                     experiment={"step": h, "algorithm": "jacobi", "record": [
                         {"variables": ["a.*", "b.*"], "interval": h}]})
        plan = prepare(spec)
        theirs, _ = omsimulator(export_ssp(plan, tmp_path / f"tm{len(diffs)}.ssp"), 5.0,
                                tmp_path / f"tm{len(diffs)}_oms.csv")
        ours = read_results(simulate(plan, tmp_path / f"tm{len(diffs)}_ours.csv").csv)
        np.testing.assert_allclose(theirs["time"], ours.time, rtol=0, atol=1e-9)
        diffs.append(max(np.abs(theirs[n] - ours[n]).max() for n in ("a.x", "b.x")))
    assert diffs[0] < 0.015 * 0.1
    assert 1.8 < diffs[0] / diffs[1] < 2.2


def test_elevator1_package_runs_there_as_in_our_jacobi_master(tmp_path):
    """3 s of Elevator 1 (the brake lifts at 1.1 s, the car starts): the same numbers to
    1e-8 of each signal's range (measured 2e-10): with nothing feeding through, both
    masters are one scheme. The rails come from the file packed in the car's FMU copy
    (acc_y follows them), the landings from the controller's copy; OMSimulator's last step
    to the stop time is a float remainder (1.1e-13 s), which the car takes."""
    spec = _spec(tmp_path, SPECS / "elevator1.yaml", "e1", experiment={
        "stop": 3.0, "algorithm": "jacobi", "record": [
            {"variables": ["car.acc_z", "car.acc_y", "car.position", "drive.torque"],
             "interval": 0.001}]})
    plan = prepare(spec)
    theirs, log = omsimulator(export_ssp(plan, tmp_path / "e1.ssp"), 3.0,
                              tmp_path / "e1_oms.csv")
    assert "Unknown ParameterBinding" not in log
    ours = read_results(simulate(plan, tmp_path / "e1_ours.csv").csv)
    assert theirs["time"][-1] == pytest.approx(3.0) and len(theirs["time"]) == len(ours.time)
    for name in ("car.acc_z", "car.acc_y", "car.position", "drive.torque"):
        scale = np.ptp(ours[name])
        assert scale > 0
        assert np.abs(theirs[name] - ours[name]).max() < 1e-8 * scale, name
    assert abs(ours["car.position"][-1] - ours["car.position"][0]) > 0.3  # it moved


def test_omsimulators_package_imports_with_its_step_and_reproduces_its_result(tmp_path):
    """oms_written.ssp (VanDerPol into Feedthrough, 0.01 s, written by OMSimulator): its
    step from the System's annotations, Gauss-Seidel, its parameters from inline values;
    our run gives OMSimulator's own result to its print precision (12 digits)."""
    spec = import_ssp(FIXTURES / "oms_written.ssp", tmp_path / "ow.yaml")
    doc = yaml.safe_load(spec.read_text())
    assert doc["experiment"]["step"] == 0.01 and doc["experiment"]["algorithm"] == \
        "gauss-seidel"
    assert doc["components"]["vdp"]["parameters"] == {"mu": 1.5}
    ours = read_results(simulate(spec, tmp_path / "ow_run.csv").csv)
    theirs = read_oms(FIXTURES / "oms_written_res.csv")
    np.testing.assert_allclose(ours.time, theirs["time"], rtol=0, atol=1e-12)
    for name in ("vdp.x0", "vdp.x1", "ft.Float64_continuous_output"):
        np.testing.assert_allclose(ours[name], theirs[name], rtol=1e-11, atol=1e-11,
                                   err_msg=name)
    assert np.ptp(ours["ft.Float64_continuous_output"]) > 3  # the oscillator ran


def test_nested_systems_and_system_connectors_import_as_omsimulator_runs_them(tmp_path):
    """OMSimulator's testsuite package import_export_parameters1: system-level connectors
    whose values (in the system's .ssv) feed component parameters and an input, overriding
    the components' own; a nested system. Ours and OMSimulator's runs agree."""
    ssp = FIXTURES / "import_export_parameters1.ssp"
    spec = import_ssp(ssp, tmp_path / "iep.yaml")
    doc = yaml.safe_load(spec.read_text())
    assert doc["components"]["addP"]["parameters"] == {"k1": 30.0, "k2": -1.0, "u1": -20.0}
    assert doc["components"]["addI"]["parameters"] == {"k2": 20.0}
    ours = read_results(simulate(spec, tmp_path / "iep_run.csv").csv)
    theirs, _ = omsimulator(ssp, 4.0, tmp_path / "iep_oms.csv")
    assert ours["addP.y"][-1] == -600.0  # k1 * u1 = 30 * -20
    for name in ("addP.y", "addI.y", "P.y"):
        np.testing.assert_allclose(ours[name], theirs[name][:len(ours.time)], rtol=0,
                                   atol=1e-12, err_msg=name)
