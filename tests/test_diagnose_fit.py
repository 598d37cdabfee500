"""The diagnosis fit's one-dimensional step: the parabola through the best three points of
J(a), its minimum and its J there, checked on exact parabolas; the first step of levels at
neutral on exact linear features (no simulation)."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.diagnosis.linear import level_first as _level_first
from cosim.diagnosis.linear import parabola_min as _parabola_min


def _j(a: float) -> float:
    return 3.0 * (a - 0.7) ** 2 + 1.2


def test_the_step_is_the_parabola_s_minimum_and_its_value():
    a, j = _parabola_min({x: _j(x) for x in (0.0, 1.0, 2.0, 5.0)}, 0.0, 4.0)
    assert a == pytest.approx(0.7, abs=1e-9)
    assert j == pytest.approx(1.2, abs=1e-9)


def test_a_minimum_beyond_the_bound_is_clipped_with_the_parabola_s_value_there():
    a, j = _parabola_min({x: _j(x) for x in (0.0, 1.0, 2.0)}, 0.9, 4.0)
    assert a == 0.9
    assert j == pytest.approx(_j(0.9), abs=1e-9)


def test_without_a_minimum_it_steps_on_past_the_best_point_and_predicts_nothing():
    a, j = _parabola_min({0.0: 4.0, 1.0: 3.0, 2.0: 1.0}, 0.0, 10.0)  # concave: no minimum
    assert (a, j) == (6.0, None)  # twice the span of the points past the best
    a, j = _parabola_min({0.0: 4.0, 1.0: 3.0}, 0.0, 10.0)  # two points
    assert (a, j) == (2.0, None)


def test_levels_at_neutral_step_first_the_one_that_alone_gains_most():
    """Features r + jac a: column 0 alone at a = 2 leaves 0.1 of r (the least); column 1
    alone less; the joint least squares would move both."""
    rng = np.random.default_rng(0)
    c0, c1 = rng.normal(size=50), rng.normal(size=50)
    r = -2.0 * c0 + 0.3 * c1
    jac = np.column_stack([c0, c0 + 0.5 * c1])
    du = _level_first(jac, r, np.ones(50), np.zeros(2), np.full(2, 10.0))
    assert du[1] == 0.0
    assert du[0] == pytest.approx(-float(r @ c0) / float(c0 @ c0), rel=1e-12)
    # within bounds: each best scale is clipped to the bound before they are compared
    du = _level_first(jac, r, np.ones(50), np.zeros(2), np.full(2, 1.0))
    assert du[0] == 1.0 and du[1] == 0.0
