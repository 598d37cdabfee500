"""Screening: each effect of the catalogue simulated once at a probe severity, with the
nominal run's noise (common random numbers); its change of the features is a finite-
difference sensitivity, and the best scaling of it against the nominal residual predicts
how far the effect would close the gap.

Preconditions: a `Stage` of the diagnosis (the baseline made); `effects` from
`catalogue.effects_from`.
"""

from __future__ import annotations

import numpy as np

from cosim.diagnosis.catalogue import Effect
from cosim.diagnosis.linear import bounded_fit, jacobian
from cosim.diagnosis.nominal import Stage
from cosim.diagnosis.residual import Residual, best_scale
from cosim.diagnosis.significance import channel_of, every_group


def gapped_channels(base, t) -> set[str] | None:
    """The channels of the fitting recordings with a group beyond its null at the
    significance's false-alarm rate over every group looked at (`significance`); None where
    no channel's group passes (the gap is significant as a whole only: every effect is
    screened)."""
    found = every_group(base.r0, base.white, base.tol_fit)
    gapped = {c for x in found if (c := channel_of(x)) is not None and
              x.p * len(found) < t.false_alarm}
    return gapped or None


def by_channel(effects: list[Effect], catalogue: dict, base, t, log: list[str]
               ) -> list[Effect]:
    """The effects whose catalogue `channels:` (where each can show, checked at its bounds by
    benchmarks/bench_footprints.py) hold a channel that carries a gap: one that moves none of
    them cannot explain it, and its probe takes a run a fit or a pair needs (seed 777,
    development: the vertical pairs' cases 15 and 16 probed 10-11 effects, not 16, and
    their fits had 9 runs, not 6; a supply ripple + sensor tilt pair, case 35, had lost its
    joint fit to the budget)."""
    gapped = gapped_channels(base, t)
    if gapped is None:
        return effects
    kept = [e for e in effects if gapped & set(catalogue[e.name].get("channels") or gapped)]
    left = [e.name for e in effects if e not in kept]
    if left:
        log.append(f"screening: the gap lies in {', '.join(sorted(gapped))}; not probed (none "
                   f"of their channels carries it): {', '.join(left)}")
    return kept


class Screening(Stage):
    def screen(self, effects: list[Effect], r0: Residual, seed: int) -> list:
        """Each effect's probe and the shrink its best multiple predicts (linear). An effect
        with two or more parameters that go either way from neutral (a tilt in x and y) is
        probed a second time with every other one's sign flipped where that could gain
        (the first probe's prediction with every feature's sign free beats it by flip_gain),
        so opposite signs are within reach: both probes give the Jacobian, the prediction a
        bounded fit of it. An effect of one parameter with its neutral inside its bounds
        whose best multiple is negative (the gap asks for the other side of neutral) and
        predicts shortlist_shrink from there is probed again there, as far, and continues
        from that probe where it predicts more: a mode's frequency moves the bands around
        it one way or the other, far from linearly, and a rope 50 % softer was predicted at
        7 % from a probe 12.5 % stiffer (seed 3789008, case 03: "unexplained")."""
        firsts = self.runs.gaps(self.runs.fits, [e.sets(1.0) for e in effects], seed)
        w, j0, rows = self.base.white, r0.chi(self.base.white), []
        for e, g in zip(effects, firsts):
            if g is None:
                self.runs.log.append(f"{e.name}: the probe did not run; left out")
                continue
            rows.append(self._row(e, g, r0))
        rows = self._mirror(rows, r0, seed)
        flips = {}
        for row in rows:
            e, d = row["effect"], row["d"]
            signed = [p for p in e.params if e.bounds[p][0] < 0]
            if len(signed) < 2:
                continue
            # with every feature's sign free, the probe's best: what a flip could reach
            free = j0 - float(np.sum(w * np.abs(r0.values * d))) ** 2 / max(
                float(np.sum(w * d * d)), 1e-300) / len(d)
            if self.base.shrink_j(j0, free) >= row["predicted_shrink"] + self.t.flip_gain:
                flips[e.name] = {p: (-1.0 if p in signed[1::2] else 1.0) for p in e.params}
        flipped = [row for row in rows if row["name"] in flips]
        seconds = self.runs.gaps(self.runs.fits, [r["effect"].sets_each(flips[r["name"]])
                                         for r in flipped], seed)
        for row, g in zip(flipped, seconds):
            if g is None:
                continue
            e = row["effect"]
            d2 = self.runs.on(self.runs.fits, g, r0).values - r0.values
            jac = jacobian([np.ones(len(e.params)), list(flips[e.name].values())],
                            [row["d"], d2], len(e.params))
            ab = bounded_fit(jac, r0.values, w, e, list(e.params))
            pred2 = Residual(r0.keys, r0.values + jac @ ab, r0.weights).chi(w)
            row["jac"] = jac if len(e.params) == 2 else None  # all of it: for the fit
            row["predicted_shrink"] = max(row["predicted_shrink"], self.base.shrink_j(j0, pred2))
        return rows

    def _mirror(self, rows: list, r0: Residual, seed: int) -> list:
        """Rows of one-parameter effects whose gap lies across neutral, probed there."""
        across = [row for row in rows if len(row["effect"].params) == 1 and
                  row["effect"].lo < 0 < row["effect"].hi and row["a_linear"] < 0 and
                  row["predicted_shrink"] >= self.t.shortlist_shrink]
        mirrors = [row["effect"].mirrored() for row in across]
        runs = self.runs.gaps(self.runs.fits, [m.sets(1.0) for m in mirrors], seed)
        for row, m, g in zip(across, mirrors, runs):
            if g is None:
                continue
            other = self._row(m, g, r0)
            self.runs.log.append(f"{m.name}: the gap lies across neutral (a = "
                                 f"{row['a_linear']:.2f}); probed at {other['probe']}: "
                                 f"predicts {other['predicted_shrink']:.2f} against "
                                 f"{row['predicted_shrink']:.2f}")
            if other["predicted_shrink"] > row["predicted_shrink"]:
                row.update(other)
        return rows

    def _row(self, e: Effect, g: list, r0: Residual) -> dict:
        """An effect's screening row from its probe's gaps: the change of the features, its
        best multiple and the shrink that predicts."""
        w = self.base.white
        r1 = self.runs.on(self.runs.fits, g, r0)
        d = r1.values - r0.values
        a = best_scale(r0.values, d, w, e.lo, e.hi)
        pred = Residual(r0.keys, r0.values + a * d, r0.weights).chi(w)
        return {"effect": e, "name": e.name, "probe": e.sets(1.0), "d": d,
                "probe_J": r1.chi(w), "a_linear": a,
                "predicted_shrink": self.base.shrink_j(r0.chi(w), pred)}
