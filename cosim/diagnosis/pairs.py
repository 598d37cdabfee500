"""A second effect: where the best single effect leaves a significant gap, the effect that
best explains what it leaves (predicted from its screening probes), fitted jointly with the
first from where each was fitted alone.

Preconditions: as `Fitter`'s; `best` is a fitted candidate, `ranking` the screening's rows.
"""

from __future__ import annotations

import numpy as np

from cosim.diagnosis.catalogue import Effect
from cosim.diagnosis.fitting import Fitter
from cosim.diagnosis.linear import bounded_fit, per_parameter
from cosim.diagnosis.residual import Residual, best_scale
from cosim.diagnosis.result import Candidate


class Pairs(Fitter):
    def second(self, best: Candidate, ranking: list, r0: Residual, seed: int,
                cands: list[Candidate]) -> Candidate | None:
        """The effect that best explains what `best` leaves (predicted linearly from its
        screening probes), fitted jointly with it (`_fit_joint`)."""
        g = self.runs.gaps(self.runs.fits, [best.sets], seed)[0]
        r_a = self.runs.on(self.runs.fits, g, r0)
        j_a, options = r_a.chi(self.base.white), []
        for s in ranking:
            if s["name"] in best.effects:
                continue
            e = s["effect"]
            if s.get("jac") is not None:  # two probes (signs flipped): their bounded fit
                change = s["jac"] @ bounded_fit(s["jac"], r_a.values, self.base.white, e,
                                                 list(e.params))
            else:
                change = best_scale(r_a.values, s["d"], self.base.white, e.lo, e.hi) * s["d"]
            pred = Residual(r0.keys, r_a.values + change, r0.weights).chi(self.base.white)
            options.append((self.base.shrink_j(j_a, pred), s))
        if not options:
            return None
        gain, s = max(options, key=lambda o: o[0])
        top3 = sorted(options, key=lambda o: -o[0])[:3]
        self.runs.log.append(f"second effect on {best.effects[-1]} (its J "
                             f"{j_a / self.base.j_floor:.1f} x floor): "
                             + ", ".join(f"{o[1]['name']} {o[0]:.2f}" for o in top3))
        excess = j_a - self.base.j_floor
        if gain < self.t.pair_share or gain * excess < self.t.pair_closes * self.base.j_floor:
            return None  # it would close too little of what is left, or less than a floor
        first = next(row["effect"] for row in ranking if row["name"] == best.effects[-1])
        alone = next((c for c in cands if c.effects == (s["name"],)), None)
        c = self.fit_joint(best, first, r_a, s, alone, r0, seed)
        if c is None or c.fit_j > j_a - self.t.pair_share * (j_a - self.base.j_floor):
            return None
        return c

    def fit_joint(self, best: Candidate, first: Effect, r_a: Residual, s: dict,
                   alone: Candidate | None, r0: Residual, seed: int) -> Candidate | None:
        """The second effect of s fitted together with the first one's parameters, from
        where each was fitted (`best`; the second's own fit `alone`, else neutral) with
        their Jacobians (the second's from its fit alone, its screening or a unit probe per
        parameter on top of `best`): the effects act on features of their own mostly, and
        the steps refine what they share. Where best's fit has no Jacobian per parameter
        (along its probe direction), its parameters stay as fitted, a base."""
        second = s["effect"]
        mine, theirs = per_parameter(best, first), per_parameter(alone, second)
        known, new_start = [], theirs is not None
        if theirs is not None:
            a2, jac2 = theirs
        elif len(second.params) == 1 or s.get("jac") is not None:
            a2 = np.zeros(len(second.params))
            jac2 = s["jac"] if s.get("jac") is not None else s["d"][:, None]
        else:  # a unit probe per parameter on top of best; the last: the screening's less
            unit = [{p: 1.0} for p in list(second.params)[:-1]]  # the others'
            batch = [{**best.sets, **second.sets_each(u)} for u in unit]
            if not self.runs.affords(batch, seed, self.keep(joint=True)):
                return None
            runs = self.runs.gaps(self.runs.fits, batch, seed)
            if any(g is None for g in runs):
                return None
            vals = [self.runs.on(self.runs.fits, g, r0).values for g in runs]
            cols = [v - r_a.values for v in vals]
            a2 = np.zeros(len(second.params))
            jac2 = np.column_stack([*cols, s["d"] - np.sum(cols, axis=0)])
            known = [(np.array([u.get(p, 0.0) for p in second.params]), v)
                     for u, v in zip(unit, vals)]
        if mine is None:
            e, base, a_start, jac = second, best.sets, a2, jac2
        else:
            e = Effect(f"{first.name} + {second.name}", {**first.params, **second.params},
                       max(first.lo, second.lo), min(first.hi, second.hi),
                       {**first.fixed, **second.fixed}, (), {**first.bounds, **second.bounds})
            base, a_start, jac = {}, np.concatenate([mine[0], a2]), np.hstack([mine[1], jac2])
            known = [(np.concatenate([mine[0], a]), v) for a, v in known]
        r_start = r_a
        if new_start:
            sets = {**base, **e.sets_each(dict(zip(e.params, a_start)))}
            if not self.runs.affords([sets], seed, self.keep(joint=True)):
                return None
            g = self.runs.gaps(self.runs.fits, [sets], seed)[0]
            if g is None:
                return None
            r_start = self.runs.on(self.runs.fits, g, r0)
        c = self.descend(e, a_start, r_start, jac, known, base, seed, self.t.fit_steps, r0,
                          new_start, joint=True)
        if c is None:
            return None
        refitted = (first, second) if mine is not None else (second,)
        c.effects = (*best.effects, second.name)
        c.severity = {**best.severity, **{x.name: float(np.mean(x.severities(c.sets)))
                                          for x in refitted}}
        c.sigma = {**best.sigma, **c.sigma}
        return c
