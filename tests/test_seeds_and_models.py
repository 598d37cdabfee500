"""Seeds per component, declared and overridden dependencies, FMUs of the wrong kind."""

from __future__ import annotations

import shutil
import zipfile

import numpy as np
import pytest
from test_loops import loop_spec

from cosim import CheckError, build_plan, load_spec, read_results, simulate
from cosim.master.plan import component_seed


def noise_spec(fixture_fmus, names, seed=1):
    return {"components": {n: {"fmu": str(fixture_fmus["noise_src"])} for n in names},
            "experiment": {"stop": 0.1, "step": 0.01, "seed": seed}}


def test_seed_follows_the_component_name_not_its_position(fixture_fmus, write_spec, tmp_path):
    simulate(write_spec(noise_spec(fixture_fmus, ["n1"]), "s1.yaml"), tmp_path / "a.csv")
    simulate(write_spec(noise_spec(fixture_fmus, ["n0", "n1"]), "s2.yaml"), tmp_path / "b.csv")
    simulate(write_spec(noise_spec(fixture_fmus, ["n1"], seed=2), "s3.yaml"), tmp_path / "c.csv")
    a, b, c = (read_results(tmp_path / f"{x}.csv") for x in "abc")
    np.testing.assert_array_equal(a["n1.y"], b["n1.y"])  # adding n0 changed nothing for n1
    assert not np.array_equal(a["n1.y"], b["n0.y"])
    assert not np.array_equal(a["n1.y"], c["n1.y"])
    assert a.meta["seeds"] == {"n1": component_seed(1, "n1")}
    rng = np.random.default_rng(component_seed(1, "n1"))
    np.testing.assert_array_equal(a["n1.y"][1:], rng.standard_normal(10))


def _rewrite_md(src, dst, edit):
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            zout.writestr(item, data)


def test_undeclared_dependencies_are_assumed_and_can_be_overridden(fixture_fmus, write_spec,
                                                                   tmp_path):
    bare = tmp_path / "bare_gain.fmu"
    _rewrite_md(fixture_fmus["loop_gain"], bare,
                lambda t: t.replace(' dependencies="4"', "").replace(' dependencies=""', "")
                .replace('unit="s"', 'unit="1"'))  # z made dimensionless to feed g1.u
    spec = loop_spec(fixture_fmus, solve=False)
    spec["components"]["g2"]["fmu"] = str(bare)
    spec["connections"] = ["g1.y -> g2.u", "g2.z -> g1.u"]  # z does not feed through
    with pytest.raises(CheckError, match="algebraic loop") as err:
        build_plan(load_spec(write_spec(spec)))
    assert any("declares no dependencies for output 'z'" in n for n in err.value.notes)
    spec["components"]["g2"]["dependencies"] = {"z": [], "y": ["u"]}
    plan = build_plan(load_spec(write_spec(spec, "fixed.yaml")))
    assert plan.loops == [] and plan.stages == [("g2",), ("g1",)]


@pytest.mark.parametrize("edit, expected", [
    (lambda t: t.replace('fmiVersion="2.0"', 'fmiVersion="3.0"'), "only FMI 2.0"),
    (lambda t: t.replace("<CoSimulation", "<ModelExchange"), "model exchange only"),
])
def test_fmus_of_the_wrong_kind(fixture_fmus, write_spec, tmp_path, edit, expected):
    bad = tmp_path / "bad.fmu"
    _rewrite_md(fixture_fmus["loop_gain"], bad, edit)
    spec = loop_spec(fixture_fmus)
    spec["components"]["g2"]["fmu"] = str(bad)
    with pytest.raises(CheckError, match=expected):
        build_plan(load_spec(write_spec(spec)))


def test_built_on_demand_from_source(write_spec, tmp_path):
    from conftest import FIXTURE_FMUS

    shutil.copy(FIXTURE_FMUS / "noise_src.py", tmp_path / "noise_src.py")
    spec = {"components": {"n": {"fmu": "noise_src.py"}},
            "experiment": {"stop": 0.05, "step": 0.01}}
    result = simulate(write_spec(spec), tmp_path / "r.csv")
    assert result.plan.infos["n"].path.suffix == ".fmu"
    assert len(read_results(tmp_path / "r.csv").time) == 6
