"""`cosim build`: valid FMUs with units and declared dependencies, rebuilt only on change."""

from __future__ import annotations

import shutil
import zipfile
from xml.etree import ElementTree as ET

import fmpy
import pytest
from conftest import FIXTURE_FMUS
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from cosim.errors import BuildError
from cosim.fmi.build import build


def test_fixture_fmus_validate_with_units(fixture_fmus):
    for name, path in fixture_fmus.items():
        assert validate_fmu(str(path)) == [], name
        root = ET.fromstring(zipfile.ZipFile(path).read("modelDescription.xml"))
        defined = {u.get("name"): u.find("BaseUnit") for u in root.iter("Unit")}
        for sv in root.iter("ScalarVariable"):
            real = sv.find("Real")
            if real is not None:
                assert real.get("unit") in defined, (name, sv.get("name"))
                assert defined[real.get("unit")] is not None
        for unknown in root.find("ModelStructure/Outputs"):
            assert unknown.get("dependencies") is not None, name


def _open(path):
    md = read_model_description(str(path))
    unzip = fmpy.extract(str(path))
    slave = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="t")
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    return md, slave, unzip


def test_declared_dependencies_hold_numerically(fixture_fmus):
    """Change each input: outputs that do not declare it must not move (no doStep between);
    outputs that declare it must."""
    checked = 0
    for name, path in fixture_fmus.items():
        md, slave, unzip = _open(path)
        try:
            slave.doStep(0.0, 0.01)  # leave the start values
            by_index = {i + 1: v for i, v in enumerate(md.modelVariables)}
            inputs = [v for v in md.modelVariables if v.causality == "input"]
            for unknown in md.outputs:
                out = unknown.variable
                deps = {d.name for d in unknown.dependencies}
                for inp in inputs:
                    before = slave.getReal([out.valueReference])[0]
                    old = slave.getReal([inp.valueReference])[0]
                    slave.setReal([inp.valueReference], [old + 1.2345])
                    after = slave.getReal([out.valueReference])[0]
                    slave.setReal([inp.valueReference], [old])
                    if inp.name in deps:
                        assert after != before, (name, out.name, inp.name)
                    else:
                        assert after == before, (name, out.name, inp.name)
                    checked += 1
            assert by_index
        finally:
            slave.terminate()
            slave.freeInstance()
            shutil.rmtree(unzip, ignore_errors=True)
    assert checked >= 8


def test_rebuilds_only_on_change(tmp_path):
    src = tmp_path / "src"
    src.mkdir()
    shutil.copy(FIXTURE_FMUS / "loop_gain.py", src / "loop_gain.py")
    out = tmp_path / "build"
    assert [r.built for r in build([src / "loop_gain.py"], out)] == [True]
    first = (out / "loop_gain.fmu").read_bytes()
    assert [r.built for r in build([src / "loop_gain.py"], out)] == [False]
    assert (out / "loop_gain.fmu").read_bytes() == first
    text = (src / "loop_gain.py").read_text().replace("0.5", "0.25")
    (src / "loop_gain.py").write_text(text)
    assert [r.built for r in build([src / "loop_gain.py"], out)] == [True]
    md = read_model_description(str(out / "loop_gain.fmu"))
    assert next(v for v in md.modelVariables if v.name == "a").start == "0.25"


def test_build_errors(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    for d in ("a", "b"):
        shutil.copy(FIXTURE_FMUS / "loop_gain.py", tmp_path / d / "loop_gain.py")
    with pytest.raises(BuildError, match="unique file names"):
        build([tmp_path / "a" / "loop_gain.py", tmp_path / "b" / "loop_gain.py"], tmp_path)
    bad = tmp_path / "nounit.py"
    bad.write_text((FIXTURE_FMUS / "loop_gain.py").read_text()
                   .replace("class loop_gain", "class nounit")
                   .replace('"u", "input", "1"', '"u", "input", "furlong/fortnight"'))
    with pytest.raises(BuildError, match="unknown unit 'furlong'"):
        build([bad], tmp_path / "out")
    assert not (tmp_path / "out" / "nounit.fmu").exists()
    with pytest.raises(BuildError, match="no such FMU source"):
        build([tmp_path / "missing.py"], tmp_path / "out")
