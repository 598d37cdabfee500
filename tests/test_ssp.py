"""SSP export (`cosim export-ssp`) and the whole elevator in libcosim from it, against our
master's Jacobi run of the same spec with the same steps."""

from __future__ import annotations

import io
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
from cosim.exchange.ssp import NS, export_ssp
from cosim.master.run import prepare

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
    """Valid against the SSP 1.0 schemas (fmpy's copies); OMSimulator's step in the System's
    annotations, libcosim's in the DefaultExperiment; no annotation in a component (all
    step at the base step); String parameters as start values in the component's own FMU
    copy, the rail file packed inside it with a relative path; the .ssv without them."""
    from fmpy.ssp.ssd import validate_tree
    from lxml import etree

    _, _, plan, ssp = exported
    with zipfile.ZipFile(ssp) as z:
        names = set(z.namelist())
        ssd = z.read("SystemStructure.ssd")
        root = ET.fromstring(ssd)
        ssv = {c: ET.fromstring(z.read(f"resources/{c}.ssv")) for c in plan.infos}
        validate_tree(etree.fromstring(ssd), "SystemStructureDescription.xsd")
        for c in plan.infos:
            validate_tree(etree.fromstring(z.read(f"resources/{c}.ssv")),
                          "SystemStructureParameterValues.xsd")
        car_fmu = zipfile.ZipFile(io.BytesIO(z.read("resources/car_elevator_car.fmu")))
    assert {"resources/elevator_drive.fmu", "resources/car_elevator_car.fmu",
            "resources/controller_elevator_controller.fmu"} <= names
    assert [_tag(e) for e in root] == ["ssd:System", "ssd:Units", "ssd:DefaultExperiment"]
    assert root.get("version") == "1.0" and root.get("name") == "e1_jacobi"
    system = root.find("ssd:System", NS)
    assert [_tag(e) for e in system] == ["ssd:Elements", "ssd:Connections", "ssd:Annotations"]
    oms = system.find("ssd:Annotations/ssc:Annotation/oms:Annotations/"
                      "oms:SimulationInformation/oms:FixedStepMaster", NS)
    assert float(oms.get("stepSize")) == 0.001
    connectors = {}
    for comp in system.find("ssd:Elements", NS):
        assert [_tag(e) for e in comp] == ["ssd:Connectors", "ssd:ParameterBindings"]
        connectors[comp.get("name")] = {c.get("name") for c in comp.find("ssd:Connectors", NS)}
    for c in system.find("ssd:Connections", NS):
        assert c.get("startConnector") in connectors[c.get("startElement")]
        assert c.get("endConnector") in connectors[c.get("endElement")]
    assert len(system.find("ssd:Connections", NS)) == len(plan.links)
    algo = root.find("ssd:DefaultExperiment/ssd:Annotations/ssc:Annotation/osp:Algorithm/"
                     "osp:FixedStepAlgorithm", NS)
    assert float(algo.get("baseStepSize")) == 0.001
    car = {p.get("name"): p for p in ssv["car"].find("ssv:Parameters", NS)}
    assert float(car["floor_frequency"].find("ssv:Real", NS).get("value")) == 87.0
    assert int(car["seed"].find("ssv:Integer", NS).get("value")) == plan.seeds["car"]
    assert "rail_file" not in car and "landings" not in {
        p.get("name") for p in ssv["controller"].find("ssv:Parameters", NS)}
    md = ET.fromstring(car_fmu.read("modelDescription.xml"))
    rail = next(v for v in md.iter("ScalarVariable") if v.get("name") == "rail_file")
    assert rail.find("String").get("start") == "data/rail_file.csv"
    packed = car_fmu.read("resources/data/rail_file.csv")
    assert packed == Path(plan.parameters["car"]["rail_file"]).read_bytes()


def test_the_package_travels_without_the_files_it_names(tmp_path):
    """A spec whose rail file is then gone: its package still imports and runs as the
    original did (the file travels inside the car's FMU copy)."""
    from cosim.exchange.ssp_import import import_ssp

    rails = tmp_path / "my_rails.csv"
    rails.write_bytes((SPECS / "rails" / "lab_rails.csv").read_bytes())
    spec = tmp_path / "mine.yaml"
    spec.write_text(yaml.safe_dump({
        "extends": str(SPECS / "elevator1.yaml"), "name": "mine",
        "components": {"car": {"parameters": {"rail_file": str(rails)}}},
        "experiment": {"stop": 0.5, "algorithm": "jacobi", "record": [
            {"variables": ["car.acc_x", "car.acc_y"], "interval": 0.001}]}}))
    plan = prepare(spec)
    want = read_results(simulate(plan, tmp_path / "want.csv").csv)
    ssp = export_ssp(plan, tmp_path / "mine.ssp")
    rails.unlink()
    back = import_ssp(ssp, tmp_path / "back.yaml")
    got = read_results(simulate(back, tmp_path / "got.csv").csv)
    assert np.abs(want["car.acc_y"]).max() > 0  # the rails excite the car
    for col in ("car.acc_x", "car.acc_y"):
        np.testing.assert_array_equal(got[col], want[col])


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


# -- import ---------------------------------------------------------------------------------
def _rec_spec(tmp, base: Path, name: str) -> Path:
    path = tmp / f"{name}_rec.yaml"
    path.write_text(yaml.safe_dump({"extends": str(base), "name": name, "experiment": {
        "record": [{"variables": ["car.acc_*", "car.position"], "interval": 0.001}]}}))
    return path


def test_round_trip_spec_ssp_spec_gives_the_same_run(exported):
    from cosim.exchange.ssp_import import import_ssp

    tmp, spec, _, ssp = exported
    back = import_ssp(ssp, tmp / "back.yaml")
    assert (tmp / "back_fmus").is_dir()
    a = read_results(simulate(_rec_spec(tmp, spec, "orig"), tmp / "orig_run.csv").csv)
    b = read_results(simulate(_rec_spec(tmp, back, "back"), tmp / "back_run.csv").csv)
    for col in ("car.acc_z", "car.acc_y", "car.position"):
        np.testing.assert_array_equal(a[col], b[col])


HAND_SSD = """<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription version="1.0" name="hand"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:oms="https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd">
  <ssd:System name="two_mass_by_hand">
    <ssd:Elements>
      <ssd:Component name="a" source="resources/osc_mass_a.fmu">
        <ssd:Connectors>
          <ssd:Connector name="x" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="v" kind="output"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="F_c" kind="input"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="a">
                <ssv:Parameters>
                  <ssv:Parameter name="x0"><ssv:Real value="0.1"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
      </ssd:Component>
      <ssd:Component name="b" source="resources/osc_mass_b.fmu">
        <ssd:Connectors>
          <ssd:Connector name="x1" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="v1" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="F_c" kind="output"><ssc:Real/></ssd:Connector>
        </ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="a" startConnector="x" endElement="b" endConnector="x1"/>
      <ssd:Connection startElement="a" startConnector="v" endElement="b" endConnector="v1"/>
      <ssd:Connection startElement="b" startConnector="F_c" endElement="a"
                      endConnector="CONNECTOR_C"/>
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0" stopTime="1">
    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:SimulationInformation><oms:FixedStepMaster stepSize="0.002"/>
        </oms:SimulationInformation>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def _hand_ssp(tmp, fixture_fmus, connector="F_c", extra=None) -> Path:
    path = tmp / f"hand_{connector}.ssp"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("SystemStructure.ssd", HAND_SSD.replace("CONNECTOR_C", connector))
        for name in ("osc_mass_a", "osc_mass_b"):
            z.write(fixture_fmus[name], f"resources/{name}.fmu")
        for name, data in (extra or {}).items():
            z.writestr(name, data)
    return path


def test_a_hand_written_ssd_imports_and_runs(tmp_path, fixture_fmus):
    from cosim.exchange.ssp_import import import_ssp

    spec = import_ssp(_hand_ssp(tmp_path, fixture_fmus), tmp_path / "hand.yaml")
    doc = yaml.safe_load(spec.read_text())
    assert doc["experiment"]["step"] == 0.002 and doc["experiment"]["stop"] == 1.0
    assert doc["components"]["a"]["parameters"] == {"x0": 0.1}
    res = read_results(simulate(spec, tmp_path / "hand_run.csv").csv)
    assert res["a.x"][0] == pytest.approx(0.1) and np.isfinite(res["a.x"]).all()


def test_bad_packages_get_one_clear_message_and_leave_nothing(tmp_path, fixture_fmus):
    from cosim.exchange.ssp_import import SspError, import_ssp

    def refused(ssp, match):
        out = tmp_path / "never.yaml"
        with pytest.raises(SspError, match=match):
            import_ssp(ssp, out)
        assert not out.exists() and not (tmp_path / "never_fmus").exists()
        assert not list(tmp_path.glob(".ssp_import_*"))

    not_zip = tmp_path / "text.ssp"
    not_zip.write_text("not a zip")
    refused(not_zip, "not an SSP package")
    refused(_hand_ssp(tmp_path, fixture_fmus, extra={"../evil.txt": "x"}), "outside")
    refused(_hand_ssp(tmp_path, fixture_fmus, extra={"/etc/evil": "x"}), "outside")
    assert not (tmp_path.parent / "evil.txt").exists()
    refused(_hand_ssp(tmp_path, fixture_fmus, connector="nope"), "no connector 'nope'")
    fmu = Path(fixture_fmus["osc_mass_b"])
    with zipfile.ZipFile(fmu) as z:
        entries = {n: z.read(n) for n in z.namelist()}
    md = entries["modelDescription.xml"].decode()
    variants = {
        "truncated": fmu.read_bytes()[:2000],
        "fmi1": md.replace('fmiVersion="2.0"', 'fmiVersion="1.0"'),
        "fmi3": md.replace('fmiVersion="2.0"', 'fmiVersion="3.0"'),
        "model_exchange": md.replace("<CoSimulation", "<ModelExchange").replace(
            "</CoSimulation>", "</ModelExchange>"),
        "no_binary": None}
    messages = {"truncated": "not an FMU", "fmi1": "FMI 1.0", "fmi3": "FMI 3.0",
                "model_exchange": "model exchange only", "no_binary": "no binary for this"}
    for name, content in variants.items():
        bad = tmp_path / f"{name}.fmu"
        if name == "truncated":
            bad.write_bytes(content)
        else:
            with zipfile.ZipFile(bad, "w") as z:
                for entry, data in entries.items():
                    if name == "no_binary" and entry.startswith("binaries/linux64"):
                        continue
                    z.writestr(entry, content if entry == "modelDescription.xml" and content
                               else data)
        ssp = tmp_path / f"{name}.ssp"
        with zipfile.ZipFile(ssp, "w") as z:
            z.writestr("SystemStructure.ssd", HAND_SSD.replace("CONNECTOR_C", "F_c"))
            z.write(fixture_fmus["osc_mass_a"], "resources/osc_mass_a.fmu")
            z.write(bad, "resources/osc_mass_b.fmu")
        refused(ssp, messages[name])
