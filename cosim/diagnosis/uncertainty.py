"""The named cause's sd beyond its fit's: what it owes to the nominal model's tolerances
(through the effect: its signature scales with the elevator's own parameters), and what the
held-out rides' own estimate of its severity says.

Preconditions: a `Stage`; `c` a fitted candidate, run held out for `held_spread`.
"""

from __future__ import annotations

import math

import numpy as np

from cosim.diagnosis.nominal import Stage, jitter
from cosim.diagnosis.residual import Residual
from cosim.diagnosis.result import Candidate


class Uncertainty(Stage):
    def __init__(self, runs, base, catalogue: dict, tolerances: dict[str, float]):
        super().__init__(runs, base)
        self.catalogue, self.tolerances = catalogue, tolerances

    def tolerance_sigma(self, c: Candidate, r0: Residual, seed: int) -> dict[str, float]:
        """The named cause's sd with what its fit owes to the tolerances through the effect
        (the effect's signature scales with the elevator's own parameters): the tolerance
        draws run with the fitted effect in; their change less the same draws' change of
        the nominal, through the Jacobian, is how far the fit would move."""
        if c.jac is None or c.res is None or c.cov is None:
            return {}
        w = self.base.white
        inv = np.linalg.pinv(c.jac.T @ (w[:, None] * c.jac))
        cov = c.cov.copy()
        ks = range(1, self.t.replicas + 1)
        draws = [{**c.sets, **jitter(self.runs, self.tolerances, k, c.sets)} for k in ks]
        nominal = [jitter(self.runs, self.tolerances, k) for k in ks]  # run by the baseline
        if not self.runs.affords(draws + nominal, seed, 0):
            self.runs.log.append(f"{' + '.join(c.effects)}: the budget leaves no runs for "
                                 f"the tolerance draws; its sd without their share")
            return {}
        with_effect = self.runs.gaps(self.runs.fits, draws, seed)
        alone = self.runs.gaps(self.runs.fits, nominal, seed)
        for g1, g0 in zip(with_effect, alone):
            if g1 is None or g0 is None:
                continue
            d = (self.runs.on(self.runs.fits, g1, r0).values - c.res.values) - \
                (self.runs.on(self.runs.fits, g0, r0).values - r0.values)
            da = inv @ (c.jac.T @ (w * d))
            cov = cov + np.outer(da, da) / self.t.replicas
        one = cov.shape[0] == 1  # along the probe direction: every parameter at one a
        return {p: scale * math.sqrt(max(cov[0 if one else i, 0 if one else i], 0.0))
                for i, (p, scale) in enumerate(c.jac_params.items())}

    def held_spread(self, c: Candidate, h0: Residual) -> tuple[float, dict[str, float]]:
        """What the held-out recordings say of the fit: the best multiple t of the fitted
        change along its own direction on them (a secant through the nominal and the fit:
        no run). Two estimates of one severity, 1 and t: their spread, |1 - t| |theta -
        neutral| / sqrt(2), is the sd the rides' own disagreement gives (the model's
        structure and the rides' conditions, which the features' scatter does not hold)."""
        if c.held_res is None:
            return math.nan, {}
        d, w = c.held_res.values - h0.values, self.base.h_white
        den = float(np.sum(w * d * d))
        if den <= 0:
            return math.nan, {}
        t = 1.0 - float(np.sum(w * c.held_res.values * d)) / den
        neutral = {p: float(q["neutral"]) for name in c.effects
                   for p, q in (self.catalogue[name].get("parameters") or {}).items()}
        return t, {p: abs(1.0 - t) * abs(c.sets[p] - neutral[p]) / math.sqrt(2.0)
                   for p in c.sigma if p in neutral and p in c.sets}
