"""Specs and `cosim check`: extends, overrides, and a clear message for every bad input."""

from __future__ import annotations

import pytest
from conftest import two_mass_spec

from cosim import CheckError, SpecError, build_plan, load_spec, read_results, simulate


def problems_of(path, overrides=None) -> str:
    try:
        build_plan(load_spec(path, overrides))
    except (SpecError, CheckError) as exc:
        return "\n".join(exc.problems)
    raise AssertionError("no problem reported")


def test_good_spec_plans_gauss_seidel_order(fixture_fmus, write_spec):
    plan = build_plan(load_spec(write_spec(two_mass_spec(fixture_fmus))))
    # a has no direct feedthrough, so the loop a <-> b is broken before a: a first
    assert plan.stages == [("a",), ("b",)]
    assert plan.unconnected == []


def test_unconnected_inputs_listed_with_start(fixture_fmus, write_spec):
    spec = two_mass_spec(fixture_fmus)
    spec["connections"] = spec["connections"][:2]
    spec["components"]["a"]["parameters"] = {"F_c": 1.5}
    plan = build_plan(load_spec(write_spec(spec)))
    assert plan.unconnected == [("a", "F_c", 1.5)]


def test_extends_edits_connections_by_key(fixture_fmus, write_spec, tmp_path):
    base = write_spec(two_mass_spec(fixture_fmus, stop=0.2), "base.yaml")
    write_spec(f"""
extends: {base.name}
name: with_probe
components:
  a: {{parameters: {{k: 120.0}}}}
  probe: {{fmu: {fixture_fmus['probe_mm']}, parameters: {{offset: 2.0}}}}
connections:
  remove: [b.x1]
  add: ["a.x -> probe.u", "probe.y -> b.x1"]
experiment: {{record: ["a.x", "probe.y", "probe.u"]}}
""", "child.yaml")
    spec = load_spec(tmp_path / "child.yaml", ["a.d=2.5e-1"])  # YAML 1.2: a number
    assert spec.components["a"].parameters == {"k": 120.0, "d": 0.25}
    assert [str(c) for c in spec.connections] == [
        "a.v -> b.v1", "b.F_c -> a.F_c", "a.x -> probe.u", "probe.y -> b.x1"]
    plan = build_plan(spec)
    assert plan.stages == [("a",), ("probe",), ("b",)]
    simulate(plan, tmp_path / "r.csv")
    r = read_results(tmp_path / "r.csv")
    # m -> mm converted on the way in, mm -> m on the way out (offset 2 mm)
    assert abs(r["probe.u"][-1] - 1000 * r["a.x"][-1]) < 1e-9
    assert abs(r["probe.y"][-1] - r["probe.u"][-1] - 2.0) < 1e-9
    link = next(lk for lk in plan.links if lk.src == "probe")
    assert (link.gain, link.offset) == (pytest.approx(1e-3), 0.0)


@pytest.mark.parametrize("change, expected", [
    (lambda s: s["components"]["a"].update(fmu="missing.fmu"), "does not exist"),
    (lambda s: s["connections"].append("a.nope -> b.x1"), "has no variable 'nope'"),
    (lambda s: s["connections"].append("a.x -> b.v"), "destination is an output"),
    (lambda s: s["connections"].append("a.F_c -> b.x1"), "source is an input"),
    (lambda s: s["connections"].append("a.x -> b.v1"), "already has a source"),
    (lambda s: s["connections"].__setitem__(1, "a.x -> b.v1"), "units do not match"),
    (lambda s: s["connections"].append("c.x -> b.x1"), "no component 'c'"),
    (lambda s: s["components"]["b"].update(interval=0.0015), "not a positive whole multiple"),
    (lambda s: s["experiment"].update(stop=0.0105), "whole multiple of the step"),
    (lambda s: s["experiment"].update(algorithm="newton"), "valid: jacobi, gauss-seidel"),
    (lambda s: s["components"]["a"].update(parameters={"mass": 1}), "has no variable 'mass'"),
    (lambda s: s["components"]["a"].update(parameters={"k": "stiff"}), "not a valid Real"),
    (lambda s: s["components"]["a"].update(parameters={"x": 1.0}), "output variables cannot"),
    (lambda s: s["components"]["a"].update(colour="red"), "unknown key (valid:"),
    (lambda s: s["experiment"].update(record=["a.zz*"]), "matches no variable"),
    (lambda s: s["components"]["a"].update(variables={"pos": "position"}), "has no variable"),
    (lambda s: s.pop("experiment"), "experiment: required"),
])
def test_bad_spec_messages(fixture_fmus, write_spec, change, expected):
    spec = two_mass_spec(fixture_fmus)
    change(spec)
    msg = problems_of(write_spec(spec))
    assert expected in msg
    assert "spec.yaml" in msg


def test_messages_carry_line_numbers(fixture_fmus, write_spec):
    spec = two_mass_spec(fixture_fmus)
    spec["connections"].append("a.nope -> b.x1")
    path = write_spec(spec)
    line = next(i for i, t in enumerate(path.read_text().splitlines(), 1) if "a.nope" in t)
    assert f"spec.yaml:{line}:" in problems_of(path)


def test_all_problems_at_once(fixture_fmus, write_spec):
    spec = two_mass_spec(fixture_fmus)
    spec["connections"] += ["a.nope -> b.x1", "a.x -> b.v"]
    spec["components"]["b"]["interval"] = 0.0015
    msg = problems_of(write_spec(spec))
    assert len(msg.splitlines()) == 3, msg


def test_bad_fmu_file(write_spec, tmp_path, fixture_fmus):
    (tmp_path / "junk.fmu").write_text("not a zip")
    spec = two_mass_spec(fixture_fmus)
    spec["components"]["a"]["fmu"] = "junk.fmu"
    assert "not an FMU (an FMU is a zip archive)" in problems_of(write_spec(spec))


def test_extends_problems(write_spec, tmp_path):
    write_spec("extends: b.yaml\n", "a.yaml")
    write_spec("extends: a.yaml\n", "b.yaml")
    assert "forms a cycle" in problems_of(tmp_path / "a.yaml")
    write_spec("components: {x: {fmu: x.fmu}}\nconnections: ['x.y -> x.u']\n"
               "experiment: {stop: 1, step: 0.1}\n", "base.yaml")
    write_spec("extends: base.yaml\nconnections: {remove: [x.v]}\n", "child.yaml")
    assert "no connection into 'x.v'" in problems_of(tmp_path / "child.yaml")
    assert "does not exist" in problems_of(tmp_path / "missing.yaml")
    assert "no component 'q'" in problems_of(tmp_path / "base.yaml", ["q.k=1"])
    write_spec("components: [\n", "broken.yaml")
    assert "not valid YAML" in problems_of(tmp_path / "broken.yaml")


def test_constants_and_expressions(fixture_fmus, write_spec, tmp_path):
    base = two_mass_spec(fixture_fmus)
    base["constants"] = {"m_total": 3.0, "m_a": 1.0, "m_b": "= m_total - m_a"}
    base["components"]["b"]["parameters"] = {"m": "= m_b", "k": "= 100 * (m_b + 0.5) ** 2"}
    path = write_spec(base, "base.yaml")
    spec = load_spec(path)
    assert spec.components["b"].parameters == {"m": 2.0, "k": 625.0}
    write_spec("extends: base.yaml\nconstants: {m_total: 4.0}\n", "child.yaml")
    assert load_spec(tmp_path / "child.yaml").components["b"].parameters["m"] == 3.0
    assert load_spec(path, ["constants.m_a=2"]).components["b"].parameters["m"] == 1.0
    base["components"]["b"]["parameters"] = {"m": "= m_c + 1", "k": "= __import__('os')"}
    msg = problems_of(write_spec(base, "bad.yaml"))
    assert "unknown name 'm_c'" in msg and "only numbers, constants" in msg
    assert "no constant 'zz'" in problems_of(path, ["constants.zz=1"])
