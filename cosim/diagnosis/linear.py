"""The fit's numerics, pure and testable on exact functions: Jacobians from probes, bounded
linear steps, the first step of levels at neutral, a parabola's minimum."""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import lsq_linear

from cosim.diagnosis.catalogue import Effect
from cosim.diagnosis.residual import best_scale
from cosim.diagnosis.result import Candidate


def jacobian(probes: list, changes: list[np.ndarray], n: int) -> np.ndarray:
    """The features' Jacobian in n severities from probes (their severity vectors) and the
    feature changes they made: least squares (exact for n probes; fewer: the minimum-norm
    one, which spreads a change over the parameters the probes moved together)."""
    a = np.array(probes, dtype=float)
    return np.column_stack(changes) @ np.linalg.pinv(a).T if len(changes) else \
        np.zeros((0, n))


def per_parameter(c: Candidate | None, e: Effect) -> tuple[np.ndarray, np.ndarray] | None:
    """c's severity and Jacobian column per parameter of e (zeros for one c did not move;
    None: c has no Jacobian per parameter, as a fit along the probe direction)."""
    if c is None or c.jac is None or c.jac.shape[1] != len(c.jac_params):
        return None
    cols = list(c.jac_params)
    return e.severities(c.sets), np.column_stack(
        [c.jac[:, cols.index(p)] if p in cols else np.zeros(len(c.jac)) for p in e.params])


def level_first(jac: np.ndarray, r: np.ndarray, white: np.ndarray, lo: np.ndarray,
                 hi: np.ndarray) -> np.ndarray:
    """The first step of levels all at neutral: only the one that alone gains most, at its
    best scale. Features are logs of levels and go as ln a, far from the line through
    neutral; a joint linear step from there spreads a single line's level over the others
    (a supply ripple's first step put 27 N.m in its 2nd harmonic, which the fit never left),
    while from one level on, its own column is in ln a."""
    best, du = math.inf, np.zeros(jac.shape[1])
    for k in range(jac.shape[1]):
        a = best_scale(r, jac[:, k], white, lo[k], hi[k])
        j = float(np.mean(white * (r + a * jac[:, k]) ** 2))
        if j < best:
            best, du = j, np.where(np.arange(jac.shape[1]) == k, a, 0.0)
    return du


def bounded_fit(jac: np.ndarray, r0: np.ndarray, white: np.ndarray, e: Effect,
                 names: list[str]) -> np.ndarray:
    """The severities within each one's bounds minimising the whitened |r0 + jac a|^2."""
    sw = np.sqrt(white)
    lo = np.array([e.bounds[p][0] for p in names])
    hi = np.array([e.bounds[p][1] for p in names])
    return lsq_linear(sw[:, None] * jac, -sw * r0, bounds=(lo, hi)).x


def parabola_min(pts: dict[float, float], lo: float, hi: float) -> tuple[float, float | None]:
    """The minimum of a parabola through the three best points of J(a), within bounds, and
    its J there (without a minimum: a step on past the best point, and None)."""
    xs = sorted(pts, key=lambda k: pts[k])[:3]
    if len(xs) < 3:
        return float(np.clip(2 * xs[0] if xs[0] else 1.0, lo, hi)), None
    c2, c1, c0 = np.polyfit(xs, [pts[x] for x in xs], 2)
    if c2 <= 0:
        far = max(xs, key=lambda x: abs(x - xs[0]))
        return float(np.clip(xs[0] + 2 * (xs[0] - far), lo, hi)), None
    a = float(np.clip(-c1 / (2 * c2), lo, hi))
    return a, float(c0 + a * (c1 + a * c2))
