"""SSP export (`cosim export-ssp`) and the whole elevator in libcosim from it, against our
master's Jacobi run of the same spec with the same steps."""

from __future__ import annotations

import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

import numpy as np
import pytest
import yaml
from elevator_helpers import SPECS

from cosim import read_results, simulate
from cosim.run import prepare
from cosim.ssp import NS, export_ssp

HERE = Path(__file__).resolve().parent
STOP, STEPS = 3.0, 3000


def _tag(el) -> str:
    uri, name = el.tag[1:].split("}")
    return f"{next(p for p, u in NS.items() if u == uri)}:{name}"


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("ssp")
    spec = tmp / "e1_jacobi.yaml"
    spec.write_text(yaml.safe_dump({"extends": str(SPECS / "elevator1.yaml"),
                                    "name": "e1_jacobi",
                                    "experiment": {"algorithm": "jacobi", "stop": STOP}}))
    plan = prepare(spec)
    return tmp, spec, plan, export_ssp(plan, tmp / "e1.ssp")


def test_the_package_follows_ssp_and_carries_both_annotations(exported):
    _, _, plan, ssp = exported
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        root = ET.fromstring(z.read("SystemStructure.ssd"))
        ssv = {c: ET.fromstring(z.read(f"resources/{c}.ssv")) for c in plan.infos}
    assert {f"resources/{i.path.name}" for i in plan.infos.values()} <= names
    assert [_tag(e) for e in root] == ["ssd:System", "ssd:Units", "ssd:DefaultExperiment"]
    assert root.get("version") == "1.0" and root.get("name") == "e1_jacobi"
    system = root.find("ssd:System", NS)
    assert [_tag(e) for e in system] == ["ssd:Elements", "ssd:Connections"]
    connectors = {}
    for comp in system.find("ssd:Elements", NS):
        assert [_tag(e) for e in comp] == ["ssd:Connectors", "ssd:ParameterBindings",
                                           "ssd:Annotations"]
        name = comp.get("name")
        connectors[name] = {c.get("name") for c in comp.find("ssd:Connectors", NS)}
        hint = comp.find("ssd:Annotations/ssc:Annotation/osp:StepSizeHint", NS)
        assert float(hint.get("value")) == plan.decimation[name] * 0.001
    for c in system.find("ssd:Connections", NS):
        assert c.get("startConnector") in connectors[c.get("startElement")]
        assert c.get("endConnector") in connectors[c.get("endElement")]
    assert len(system.find("ssd:Connections", NS)) == len(plan.links)
    algo = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/"
                     "osp:FixedStepAlgorithm", NS)
    assert float(algo.get("baseStepSize")) == 0.001
    oms = root.find(".//oms:FixedStepMaster", NS)
    assert float(oms.get("stepSize")) == 0.001
    car = {p.get("name"): p for p in ssv["car"].find("ssv:Parameters", NS)}
    assert float(car["floor_frequency"].find("ssv:Real", NS).get("value")) == 87.0
    assert int(car["seed"].find("ssv:Integer", NS).get("value")) == plan.seeds["car"]


def test_the_elevator_runs_in_libcosim_as_in_our_jacobi_master(exported):
    """Identical (1e-9) until the first timed state change (the brake lift, 1.1 s): libcosim
    counts time in integer nanoseconds, our master in steps x 0.001 s, so a state change due
    after a duration can fall one step apart; after it the car's position stays within 1 mm
    (one step of travel at 1 m/s) and acc_z within 0.5 mg."""
    pytest.importorskip("libcosimpy")
    tmp, spec, plan, ssp = exported
    folder = tmp / "extracted"
    with zipfile.ZipFile(ssp) as z:
        z.extractall(folder)
    out = tmp / "libcosim.npy"
    proc = subprocess.run([sys.executable, str(HERE / "libcosim_run.py"), str(folder),
                           str(STEPS), str(out)], capture_output=True, text=True, timeout=240)
    assert proc.returncode == 0, proc.stderr[-2000:]
    theirs = np.load(out)
    res = read_results(simulate(plan, tmp / "ours.csv").csv)
    keep = ~np.isnan(res["car.acc_z"])
    t = res.time[keep][1:STEPS + 1]
    pos, acc = res["car.position"][keep][1:STEPS + 1], res["car.acc_z"][keep][1:STEPS + 1]
    assert theirs.shape == (STEPS, 2)
    before = t < 1.1
    assert np.abs(theirs[before, 0] - pos[before]).max() < 1e-9
    assert np.abs(theirs[before, 1] - acc[before]).max() < 1e-6
    assert np.abs(theirs[:, 0] - pos).max() < 1e-3
    assert np.abs(theirs[:, 1] - acc).max() < 0.5 * 9.80665e-3
    assert abs(pos[-1] - pos[0]) > 0.3  # the car moved
