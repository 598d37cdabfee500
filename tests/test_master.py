"""The master algorithm against analytic and independent solutions (issue: orchestrator core)."""

from __future__ import annotations

import numpy as np
import pytest
from conftest import two_mass_spec
from scipy.integrate import solve_ivp

from cosim import read_results, simulate

M1, K1, D1, X0 = 1.0, 100.0, 0.5, 0.1
M2, K2, D2, KC, DC = 2.0, 200.0, 0.5, 50.0, 1.0


def monolithic(t_eval: np.ndarray) -> np.ndarray:
    """The same two-mass oscillator in one piece, by scipy (DOP853, rtol 1e-12)."""

    def rhs(t, y):
        x1, v1, x2, v2 = y
        fc = KC * (x2 - x1) + DC * (v2 - v1)
        return [v1, (-K1 * x1 - D1 * v1 + fc) / M1, v2, (-K2 * x2 - D2 * v2 - fc) / M2]

    sol = solve_ivp(rhs, (0, t_eval[-1]), [X0, 0, 0, 0], method="DOP853", t_eval=t_eval,
                    rtol=1e-12, atol=1e-14)
    return sol.y


def run_error(fixture_fmus, write_spec, tmp_path, step, algorithm) -> float:
    spec = write_spec(two_mass_spec(fixture_fmus, step=step, algorithm=algorithm, stop=3.0),
                      f"s_{algorithm}_{step}.yaml")
    out = tmp_path / f"r_{algorithm}_{step}.csv"
    simulate(spec, out)
    res = read_results(out)
    ref = monolithic(res.time)
    return float(np.max(np.abs(res["a.x"] - ref[0])) + np.max(np.abs(res["b.x"] - ref[2])))


@pytest.mark.parametrize("algorithm", ["jacobi", "gauss-seidel"])
def test_error_shrinks_linearly_with_the_step(fixture_fmus, write_spec, tmp_path, algorithm):
    e_h = run_error(fixture_fmus, write_spec, tmp_path, 0.01, algorithm)
    e_h4 = run_error(fixture_fmus, write_spec, tmp_path, 0.0025, algorithm)
    order = np.log(e_h / e_h4) / np.log(4.0)
    # zero-order hold of the coupling is first order; the FMUs' own RK4 error is O(h^4)
    assert 0.8 < order < 1.25, (e_h, e_h4, order)
    assert e_h4 < 0.1 * X0


def test_gauss_seidel_no_worse_than_jacobi(fixture_fmus, write_spec, tmp_path):
    for step in (0.01, 0.0025):
        gs = run_error(fixture_fmus, write_spec, tmp_path, step, "gauss-seidel")
        jac = run_error(fixture_fmus, write_spec, tmp_path, step, "jacobi")
        assert gs <= jac * 1.0001, (step, gs, jac)


def test_multirate_holds_the_slow_output(fixture_fmus, write_spec, tmp_path):
    rec = [{"variables": ["a.*", "b.*", "a.F_c"]}]
    slow = write_spec(two_mass_spec(fixture_fmus, step=0.001, interval_b=0.004, stop=2.0,
                                    record=rec), "slow_spec.yaml")
    fast = write_spec(two_mass_spec(fixture_fmus, step=0.001, stop=2.0, record=rec),
                      "fast_spec.yaml")
    simulate(slow, tmp_path / "slow.csv")
    simulate(fast, tmp_path / "fast.csv")
    r, f = read_results(tmp_path / "slow.csv"), read_results(tmp_path / "fast.csv")
    fc_in, fc_out = r["a.F_c"], r["b.F_c"]
    # b's output is visible only at its own communication points, and held in between
    j = np.arange(1, len(fc_in))
    np.testing.assert_array_equal(fc_in[1:], fc_out[4 * ((j - 1) // 4)])
    assert np.all(fc_out[1:][(j % 4) != 0] == fc_out[:-1][(j % 4) != 0])
    assert r.meta["intervals"] == {"a": 0.001, "b": 0.004}
    # stated error against the single-rate run: within 5 % of the initial amplitude (3.5 % seen)
    assert np.max(np.abs(r["a.x"] - f["a.x"])) < 0.05 * X0
    ref = monolithic(r.time)
    e_slow = np.max(np.abs(r["a.x"] - ref[0]))
    e_fast = np.max(np.abs(f["a.x"] - ref[0]))
    # first order in the slow interval, both directions held: 8.5x the 1 ms error seen
    assert e_fast < e_slow < 12 * e_fast


def test_linear_extrapolation_beats_hold_for_a_slow_source(fixture_fmus, write_spec, tmp_path):
    errors = {}
    for extrap in (False, True):
        spec = write_spec(two_mass_spec(fixture_fmus, step=0.001, interval_b=0.008, stop=2.0,
                                        extrapolate=extrap), f"spec_x{extrap}.yaml")
        simulate(spec, tmp_path / f"x{extrap}.csv")
        r = read_results(tmp_path / f"x{extrap}.csv")
        errors[extrap] = np.max(np.abs(r["a.x"] - monolithic(r.time)[0]))
    assert errors[True] < errors[False], errors


def test_same_seed_same_bits(fixture_fmus, write_spec, tmp_path):
    spec = write_spec(two_mass_spec(fixture_fmus, stop=0.5))
    simulate(spec, tmp_path / "a.csv", seed=7)
    simulate(spec, tmp_path / "b.csv", seed=7)
    assert (tmp_path / "a.csv").read_bytes() == (tmp_path / "b.csv").read_bytes()


def test_recording_intervals_per_group(fixture_fmus, write_spec, tmp_path):
    rec = [{"variables": ["a.x"], "interval": 0.001}, {"variables": ["b.*"], "interval": 0.01}]
    spec = write_spec(two_mass_spec(fixture_fmus, stop=0.1, record=rec))
    simulate(spec, tmp_path / "r.csv")
    r = read_results(tmp_path / "r.csv")
    assert list(r.columns) == ["a.x", "b.x", "b.v", "b.F_c"]
    assert len(r.time) == 101
    sampled = ~np.isnan(r["b.x"])
    np.testing.assert_allclose(r.time[sampled], np.arange(0, 0.1001, 0.01), atol=1e-12)
    assert not np.isnan(r["a.x"]).any()
    assert r.unit("b.F_c") == "N" and r.meta["columns"]["b.x"]["interval"] == 0.01
