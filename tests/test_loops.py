"""Algebraic loops: found, refused unless asked, solved by iteration with rollback."""

from __future__ import annotations

import numpy as np
import pytest

from cosim import CheckError, read_results, simulate
from cosim.errors import LoopError

A1, B1, A2, B2 = 0.5, 1.0, -0.8, 2.0


def loop_spec(fixture_fmus, solve=True, a2=A2, second="loop_gain", drift=0.0):
    p2 = {"a": a2, "b": B2, **({"drift": drift} if drift else {})}
    return {
        "name": "loop",
        "components": {
            "g1": {"fmu": str(fixture_fmus["loop_gain"]),
                   "parameters": {"a": A1, "b": B1, "drift": drift}},
            "g2": {"fmu": str(fixture_fmus[second]), "parameters": p2},
        },
        "connections": ["g1.y -> g2.u", "g2.y -> g1.u"],
        "experiment": {"stop": 0.5, "step": 0.01, "loops": {"solve": solve, "tolerance": 1e-12}},
    }


def test_loop_is_found_and_refused(fixture_fmus, write_spec, tmp_path):
    with pytest.raises(CheckError) as err:
        simulate(write_spec(loop_spec(fixture_fmus, solve=False)), tmp_path / "r.csv")
    msg = str(err.value)
    assert "algebraic loop" in msg and "g1.y" in msg and "g2.u" in msg and "loops.solve" in msg
    assert not (tmp_path / "r.csv").exists()


def test_loop_solved_against_closed_form(fixture_fmus, write_spec, tmp_path):
    """y1 = a1 y2 + b1 + c t, y2 = a2 y1 + b2 + c t: the fixed point moves with t, so every
    step iterates; the integrators z must see each step once (rollback)."""
    c = 0.8
    result = simulate(write_spec(loop_spec(fixture_fmus, drift=c)), tmp_path / "r.csv")
    r = read_results(tmp_path / "r.csv")
    t = r.time
    y1 = (A1 * (B2 + c * t) + B1 + c * t) / (1 - A1 * A2)
    y2 = A2 * y1 + B2 + c * t
    np.testing.assert_allclose(r["g1.y"], y1, rtol=1e-9)
    np.testing.assert_allclose(r["g2.y"], y2, rtol=1e-9)
    np.testing.assert_allclose(r["g1.z"][-1], np.sum(y1[1:]) * 0.01, rtol=1e-9)
    np.testing.assert_allclose(r["g2.z"][-1], np.sum(y2[1:]) * 0.01, rtol=1e-9)
    assert result.loop_iterations >= 2 * 50  # at least one rollback in each of the 50 steps


def test_loop_needs_rollback(fixture_fmus, write_spec, tmp_path):
    spec = loop_spec(fixture_fmus, second="loop_gain_norollback")
    with pytest.raises(CheckError, match="g2.*cannot roll back"):
        simulate(write_spec(spec), tmp_path / "r.csv")


def test_diverging_loop_fails_loudly(fixture_fmus, write_spec, tmp_path):
    spec = loop_spec(fixture_fmus, a2=-3.0)  # |a1 a2| > 1: fixed-point iteration diverges
    with pytest.raises(LoopError, match="did not converge at t = 0 s"):
        simulate(write_spec(spec), tmp_path / "r.csv")
    assert read_results(tmp_path / "r.csv").meta["status"] == "failed"
