"""The diagnosis fit's one-dimensional step: the parabola through the best three points of
J(a), its minimum and its J there, checked on exact parabolas (no simulation)."""

from __future__ import annotations

import pytest

from cosim.diagnose import _parabola_min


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
