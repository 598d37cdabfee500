"""Vendor FMUs: a C motion controller with its own names and units swapped in by a spec,
what `cosim check` says of a bad mapping, a component isolated in its own process (and one
that segfaults or aborts there), and the whole system exported as one FMU for fmpy and a C
host."""

from __future__ import annotations

import math
import os
import shutil
import subprocess
from pathlib import Path

import fmpy
import numpy as np
import pytest
import yaml
from elevator_helpers import SPECS

from cosim import read_results, simulate
from cosim.cli.main import main
from cosim.errors import CheckError, ExportError, SimulationError
from cosim.exchange.export_fmu import export_fmu
from cosim.master.run import prepare

HERE = Path(__file__).resolve().parent
ACME = SPECS / "examples" / "elevator1_acme_controller.yaml"
CRASH_FMU = HERE / "c" / "crash_fmu"
SHORT = ["controller.start_floor=3", "controller.target_floor=1", "car.initial_position=6.0",
         "hoisting.initial_position=6.0"]  # 6 m down: 9.6 s from the call

pytestmark = pytest.mark.skipif(shutil.which("gcc") is None, reason="needs gcc")


def _extends(tmp_path, name: str, doc: dict, base: Path = ACME) -> Path:
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump({"extends": str(base), "name": name, **doc},
                                   sort_keys=False))
    return path


@pytest.fixture(scope="module")
def rides(tmp_path_factory):
    """The same 6 m ride with our controller and with the vendor's."""
    tmp = tmp_path_factory.mktemp("rides")
    ours = simulate(SPECS / "elevator1.yaml", tmp / "ours.csv", overrides=SHORT, stop_time=14)
    acme = simulate(ACME, tmp / "acme.csv", overrides=SHORT, stop_time=14)
    return read_results(ours.csv), read_results(acme.csv), acme.plan


def test_the_vendor_controller_levels_and_follows_ours(rides):
    ours, acme, _ = rides
    # levelling: within 3 mm of the first landing (0 m), as the issue asks
    assert abs(acme["car.position"][-1]) < 0.003
    # velocity profile: within 1 % of the rated 1 m/s all along the ride
    dv = np.nanmax(np.abs(acme["car.velocity"] - ours["car.velocity"]))
    assert dv < 0.01, dv
    # its torque demand (percent of 900 N.m) read in N.m, its references in m and m/s
    assert np.nanmax(np.abs(acme["controller.torque_ref"] - ours["controller.torque_ref"])) \
        < 0.01 * 900
    assert np.nanmin(acme["controller.v_ref"]) == pytest.approx(-1.0, abs=1e-9)
    assert acme["controller.x_ref"][-1] == pytest.approx(0.0, abs=1e-9)


def test_the_mapping_converts_units_and_scales(rides):
    plan = rides[2]
    raw = plan.parameters["controller"]
    assert raw["VNom"] == pytest.approx(1000.0)  # 1 m/s given, mm/s set
    assert raw["SheaveDiameter"] == pytest.approx(340.0)
    static_0 = plan.spec.components["controller"].parameters["static_torque_0"]
    assert raw["TrqStat0"] == pytest.approx(static_0 / 9.0)  # N.m given, % of 900 set
    gains = {(lk.src, lk.src_var.name, lk.dst, lk.dst_var.name): lk.gain for lk in plan.links}
    assert gains[("car", "position", "controller", "PosFbk")] == pytest.approx(1000.0)
    assert gains[("hoisting", "sheave_speed", "controller", "MotSpd")] == pytest.approx(
        60 / (2 * math.pi))
    assert gains[("controller", "TrqDem", "drive", "torque_ref")] == pytest.approx(9.0)


def test_check_names_unmatched_variables_and_wrong_units(tmp_path, capsys):
    spec = yaml.safe_load(ACME.read_text())
    ctrl = spec["components"]["controller"]
    del ctrl["variables"]["sheave_speed"]
    del ctrl["variables"]["state"]
    ctrl["variables"]["torque_ref"] = "TrqDem"  # percent, no factor
    ctrl["fmu"] = str((ACME.parent / ctrl["fmu"]).resolve())
    spec["extends"] = str(ACME.parent / spec["extends"])
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(spec, sort_keys=False))
    with pytest.raises(CheckError) as err:
        prepare(bad)
    text = "\n".join(err.value.problems)
    assert "no variable 'sheave_speed'" in text and "unmatched inputs: MotSpd [rpm]" in text
    assert "'%' does not convert to 'N.m'" in text and "factor" in text
    assert main(["check", str(ACME)]) == 0
    out = capsys.readouterr().out
    assert "TrqDem [%] = torque_ref [N.m], the spec's = 9 x the FMU's" in out
    assert "PosFbk [mm] = position [mm]; <- car.position [m] (destination = 1000 x source)" \
        in out
    del spec["components"]["controller"]["variables"]["v_ref"]
    spec["components"]["controller"]["variables"].update(sheave_speed="MotSpd", torque_ref={
        "name": "TrqDem", "unit": "N.m", "factor": "= torque_max / 100"})
    bad.write_text(yaml.safe_dump(spec, sort_keys=False))
    assert main(["check", str(bad)]) == 0
    out = capsys.readouterr().out
    assert "unmatched: output SpdRef [mm/s] is not used" in out


def test_an_isolated_component_gives_the_same_run(tmp_path):
    iso = _extends(tmp_path, "iso", {"components": {"controller": {"isolate": True}}})
    a = read_results(simulate(ACME, tmp_path / "a.csv", stop_time=3.0).csv)
    b = read_results(simulate(iso, tmp_path / "b.csv", stop_time=3.0).csv)
    for col in a.columns:
        np.testing.assert_array_equal(a[col], b[col], err_msg=col)


@pytest.mark.parametrize("mode,signal_name", [(0, "SIGSEGV"), (1, "SIGABRT")])
def test_a_crash_in_an_isolated_fmu_stops_the_run_cleanly(tmp_path, mode, signal_name):
    spec = _extends(tmp_path, f"crash{mode}", {
        "components": {"probe": {"fmu": str(CRASH_FMU), "isolate": True,
                                 "parameters": {"crash_time": 1.0, "mode": mode}}},
        "connections": {"add": ["car.position -> probe.u"]},
        "experiment": {"stop": 2.0}}, base=SPECS / "elevator1.yaml")
    out = tmp_path / "r.csv"
    with pytest.raises(SimulationError) as err:
        simulate(spec, out)
    msg = str(err.value)
    assert "component 'probe' failed at t = 0.999 s" in msg and signal_name in msg
    r = read_results(out)
    assert r.meta["status"] == "failed" and "probe" in r.meta["error"]
    assert r.time[-1] == pytest.approx(0.999) and len(r.time) == 1000
    rows = np.flatnonzero(~np.isnan(r["probe.y"]))[1:]  # recorded every 10 ms
    np.testing.assert_array_equal(r["probe.y"][rows], r["car.position"][rows])  # y = u


def test_export_errors_name_what_is_valid(tmp_path):
    with pytest.raises(ExportError, match="not an unconnected real input.*drive.id_ref"):
        export_fmu(SPECS / "elevator1.yaml", tmp_path / "x.fmu", inputs=["car.rope_force"])
    with pytest.raises(ExportError, match="--output car.nothing"):
        export_fmu(SPECS / "elevator1.yaml", tmp_path / "x.fmu", outputs=["car.nothing"])
    # a file name that becomes a module Python has: the FMU's script would hide it
    for name in ("sys", "numpy", "cosim"):
        with pytest.raises(ExportError, match=f"would hide the module '{name}'.*{name}_system"):
            export_fmu(SPECS / "elevator1.yaml", tmp_path / f"{name}.fmu")
    assert not list(tmp_path.iterdir())


def test_the_system_as_one_fmu_in_fmpy_and_a_c_host(tmp_path):
    outputs = ["car.acc_z", "car.position", "car.velocity", "drive.torque"]
    fmu = export_fmu(SPECS / "elevator1.yaml", tmp_path / "elevator1_system.fmu",
                     outputs=outputs)
    md = fmpy.read_model_description(str(fmu))
    names = {v.name: v for v in md.modelVariables}
    assert {"seed", "car.load_change", "drive.id_ref", *outputs} <= set(names)
    assert names["car.acc_z"].unit == "m/s2" and names["car.acc_z"].causality == "output"
    assert not fmpy.validation.validate_fmu(str(fmu))
    ref = read_results(simulate(SPECS / "elevator1.yaml", tmp_path / "ref.csv",
                                stop_time=2.0).csv)
    res = fmpy.simulate_fmu(str(fmu), stop_time=2.0, output_interval=0.01, output=outputs)
    idx = np.searchsorted(ref.time, res["time"] - 1e-9)
    for name in outputs:
        got, want = res[name], ref[name][idx]
        keep = ~np.isnan(want)
        np.testing.assert_array_equal(got[keep], want[keep], err_msg=name)
    # the C host of part 1, no Python in the process until the FMU's front loads it
    host = tmp_path / "fmi2_host"
    subprocess.run(["gcc", "-O2", "-I", str(Path(fmpy.__file__).parent / "c-code"),
                    str(HERE / "c" / "fmi2_host.c"), "-o", str(host), "-ldl"], check=True)
    folder = tmp_path / "unzipped"
    fmpy.extract(str(fmu), str(folder))
    proc = subprocess.run([str(host), str(folder), md.coSimulation.modelIdentifier, md.guid,
                           str(names["car.velocity"].valueReference), "50", "0.01"],
                          capture_output=True, text=True, timeout=120,
                          env={"PATH": os.environ.get("PATH", "/usr/bin:/bin"),
                               "COSIM_BUILD_DIR": os.environ["COSIM_BUILD_DIR"]})
    assert proc.returncode == 0, proc.stderr[-2000:]
    lines = proc.stdout.splitlines()
    assert lines[0] == "python before loading: no" and lines[-1] == "ok"
    values = np.array([float(line.split()[1]) for line in lines[1:-2]])
    np.testing.assert_array_equal(values, ref["car.velocity"][np.arange(1, 51) * 10])
