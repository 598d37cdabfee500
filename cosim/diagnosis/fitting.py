"""Fitting one effect: the severities of its parameters minimising J on the fitting
recordings. One parameter: parabolic steps on J through the nominal and the probe. Several:
bounded least squares on the features' Jacobian, updated by each run (Broyden; a level's in
ln a once off neutral), or along the probe direction first. Each fit's sd from the features'
slopes and scatter, inflated by the excess J it leaves.

Preconditions: a `Stage` (the baseline made); `screen` is the effect's screening row.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import lsq_linear

from cosim.diagnosis.catalogue import Effect
from cosim.diagnosis.linear import level_first, parabola_min
from cosim.diagnosis.nominal import Stage
from cosim.diagnosis.residual import Residual
from cosim.diagnosis.result import Candidate


class Fitter(Stage):
    def keep(self, joint: bool = False) -> int:
        """Runs a fit keeps back for what must follow: the held-out ride of the fit (a
        pair's: its own and its first effect's) and the sd's replicas."""
        return (2 if joint else 1) + self.t.replicas

    def fit(self, e: Effect, screen: dict, r0: Residual, seed: int) -> Candidate | None:
        """The severities of e minimising J on the fitting recordings. One parameter:
        parabolic steps on J (`_fit_line`). Several: each its own a (`_fit_each`); where no
        run of that beats the nominal (the features far from linear in them: a mode moved
        by a quarter of its frequency), along the probe direction first and each one from
        there."""
        if len(e.params) == 1:
            return self.fit_line(e, screen, r0, seed)
        each = self.fit_each(e, screen, r0, seed)
        if each is not None:
            return each
        line = self.fit_line(e, screen, r0, seed)
        if line is None:
            return None
        self.runs.log.append(f"{e.name}: fitted along the probe direction, then each parameter")
        refined = self.fit_each(e, screen, r0, seed, line)
        return line if refined is None or refined.fit_j >= line.fit_j else refined

    def fit_line(self, e: Effect, screen: dict, r0: Residual, seed: int
                  ) -> Candidate | None:
        """All of e's parameters at one severity a: parabolic steps on J through the
        points known (a = 0: the nominal, a = 1: the probe)."""
        white = self.base.white
        pts = {0.0: r0, 1.0: Residual(r0.keys, r0.values + screen["d"], r0.weights)}
        a, j_next = float(np.clip(screen["a_linear"], e.lo, e.hi)), None
        for _ in range(self.t.fit_steps):
            if self.runs.left(self.keep()) < 1:
                self.runs.log.append(f"{e.name}: the budget's runs are used; fit stopped")
                break
            j_best = min(v.chi(white) for v in pts.values())
            if any(abs(a - k) < 1e-3 * max(1.0, abs(a)) for k in pts) or (
                    j_next is not None and not self.worth(j_best, j_next, len(r0.values))):
                break
            g = self.runs.gaps(self.runs.fits, [e.sets(a)], seed)[0]
            if g is None:
                break
            pts[a] = self.runs.on(self.runs.fits, g, r0)
            a, j_next = parabola_min({k: v.chi(white) for k, v in pts.items()}, e.lo, e.hi)
        best = min(pts, key=lambda k: pts[k].chi(white))
        if best == 0.0:
            return None
        near = sorted(pts, key=lambda k: abs(k - best))[1]
        slope = (pts[best].values - pts[near].values) / (best - near)
        cov = self.covariance(slope[:, None], pts[best])
        sd_a = math.sqrt(cov[0, 0]) if np.isfinite(cov[0, 0]) else math.inf
        sd = {p: abs(q - n) * sd_a for p, (n, q) in e.params.items()}
        return Candidate((e.name,), e.sets(best), {e.name: best}, sd, pts[best].total(),
                         fit_j=pts[best].chi(white), jac=slope[:, None],
                         jac_params={p: abs(q - n) for p, (n, q) in e.params.items()},
                         cov=cov, res=pts[best])

    def fit_each(self, e: Effect, screen: dict, r0: Residual, seed: int,
                  start: Candidate | None = None) -> Candidate | None:
        """Every parameter of e its own severity, from `start` (a fit along the probe
        direction) or the nominal: the features' Jacobian (on the nominal: the screening's
        two probes, or one probe per parameter with the last from the all-at-once probe less
        the others; from `start`: a unit step per parameter), then `_descend`."""
        names = list(e.params)
        a_start = np.full(len(names), start.severity[e.name] if start else 0.0)
        r_start = start.res if start is not None and start.res is not None else r0
        known = []  # runs made already (severities, features): secants once in ln a
        if start is None and screen.get("jac") is not None:
            jac = screen["jac"]
        else:
            if start is not None:  # a unit step each way the bounds allow
                steps = [1.0 if a_start[i] + 1.0 <= e.bounds[p][1] else -1.0
                         for i, p in enumerate(names)]
                unit = [{**dict(zip(names, a_start)), p: a_start[i] + steps[i]}
                        for i, p in enumerate(names)]
            else:
                steps = [1.0] * len(names)
                unit = [{p: 1.0} for p in names[:-1]]
            batch = [e.sets_each(u) for u in unit]
            if not self.runs.affords(batch, seed, self.keep()):
                self.runs.log.append(f"{e.name}: the budget leaves no runs for its "
                                     f"Jacobian; not fitted per parameter")
                return None
            runs = self.runs.gaps(self.runs.fits, batch, seed)
            if any(g is None for g in runs):
                return None
            vals = [self.runs.on(self.runs.fits, g, r0).values for g in runs]
            known = [(np.array([u.get(p, 0.0) for p in names]), v) for u, v in zip(unit, vals)]
            cols = [(v - r_start.values) / h for v, h in zip(vals, steps)]
            if start is None:
                cols.append(screen["d"] - np.sum(cols, axis=0))
                known.append((np.ones(len(names)), r0.values + screen["d"]))
            jac = np.column_stack(cols)
        return self.descend(e, a_start, r_start, jac, known, {}, seed,
                             self.t.fit_steps if start is None else self.t.fit_steps_each, r0)

    def descend(self, e: Effect, a_start: np.ndarray, r_start: Residual, jac: np.ndarray,
                 known: list, base: dict, seed: int, steps: int, r0: Residual,
                 new_start: bool = False, joint: bool = False) -> Candidate | None:
        """Bounded least squares on the whitened features from `a_start` (one a per
        parameter of e, features r_start, Jacobian jac), then steps with the Jacobian
        updated by each run (Broyden; a level's in ln a once it is off neutral: a line's log
        level moves as ln a, and the first such step takes its secants to the `known` runs
        with the level on); a step predicted to gain less than stop_chi2 is not run (`joint`:
        the start is where fits made alone ended; stop_joint, and it stops at the first step
        that does not gain). sd from the Jacobian and the scatter, inflated by the excess J.
        A parameter that moves no feature stays where it started. None: no run better than
        the start (`new_start`: the start is a run of this fit, a candidate itself)."""
        white, names = self.base.white, list(e.params)
        live = np.flatnonzero(np.sum(white[:, None] * jac ** 2, axis=0) > self.t.live * max(
            1.0, float(np.sum(white * r0.values ** 2))))
        if not len(live):
            return None
        fixed = {p: a_start[i] for i, p in enumerate(names) if i not in set(live)}
        names, jac, a_start = [names[i] for i in live], jac[:, live], a_start[live]
        known = [(a[live], v) for a, v in known]
        lo = np.array([e.bounds[p][0] for p in names])
        hi = np.array([e.bounds[p][1] for p in names])
        # a level (from neutral one way only: a run-out, a ripple) moves the features, logs
        # of levels, as its own log: once off neutral, steps and the Jacobian are in ln a
        level = lo >= 0
        sw = np.sqrt(white)
        pts = [(a_start, r_start)]
        best, logged = 0, np.zeros(len(names), dtype=bool)

        def step_to(x, a0, now):  # x - a0 in the step's coordinates: ln a where `now`
            return np.where(now, np.log(np.maximum(x, 1e-300) / np.where(now, a0, 1.0)), x - a0)
        for _ in range(steps):
            if self.runs.left(self.keep(joint)) < 1:
                self.runs.log.append(f"{e.name}: the budget's runs are used; fit stopped")
                break
            a0, rb = pts[best]
            now = level & (a0 > self.t.level_off)  # (a millionth of the probe: off)
            if np.any(now & ~logged):  # d/da -> d/d ln a there, and the secants to the
                jac = jac * np.where(now & ~logged, a0, 1.0)  # runs with the level on
                for ak, vk in sorted(known, key=lambda k: -float(np.sum((k[0] - a0) ** 2))):
                    if np.all(ak[now] > 0) and not np.allclose(ak, a0):
                        du = step_to(ak, a0, now)
                        jac = jac + np.outer(vk - rb.values - jac @ du, du) / float(du @ du)
            logged = now
            ulo = np.where(now, self.t.ln_step_floor, lo - a0)
            uhi = step_to(hi, a0, now)
            if len(pts) == 1 and len(names) > 1 and np.all(level & (a0 <= self.t.level_off)):
                du = level_first(jac, rb.values, white, ulo, uhi)
            else:
                du = lsq_linear(sw[:, None] * jac, -sw * rb.values, bounds=(ulo, uhi)).x
            j_next = float(np.mean(white * (rb.values + jac @ du) ** 2))  # (linear)
            a = np.clip(np.where(now, a0 * np.exp(du), a0 + du), lo, hi)
            least = self.t.stop_joint if joint else self.t.stop_chi2
            if any(np.allclose(a, p, atol=1e-3) for p, _ in pts) or not self.worth(
                    rb.chi(white), j_next, len(rb.values), least):
                break
            sets = {**base, **e.sets_each({**fixed, **dict(zip(names, a))})}
            g = self.runs.gaps(self.runs.fits, [sets], seed)[0]
            if g is None:
                self.runs.log.append(f"{e.name}: a run failed ({self.runs.sims.errors[-1]}); "
                                     "fit stopped")
                break
            r = self.runs.on(self.runs.fits, g, r0)
            du = step_to(a, a0, now)
            jac = jac + np.outer(r.values - rb.values - jac @ du, du) / float(du @ du)
            pts.append((a, r))
            if r.chi(white) < pts[best][1].chi(white):
                best = len(pts) - 1
            elif joint:
                break
        if best == 0 and not new_start:
            return None
        a, r = pts[best]
        jac = jac / np.where(logged, a, 1.0)  # back to d/da, at the fit
        cov = self.covariance(jac, r)
        sd = {p: abs(e.params[p][1] - e.params[p][0]) * math.sqrt(max(cov[i, i], 0.0))
              for i, p in enumerate(names)}
        sets = {**base, **e.sets_each({**fixed, **dict(zip(names, a))})}
        return Candidate((e.name,), sets, {e.name: float(np.mean(a))}, sd, r.total(),
                         fit_j=r.chi(white), jac=jac, cov=cov, res=r,
                         jac_params={p: abs(e.params[p][1] - e.params[p][0]) for p in names})

    def worth(self, j_now: float, j_next: float, n: int, least: float | None = None) -> bool:
        """Whether a step predicted to take J from j_now to j_next is worth its run: it gains
        `least` of chi-square (the features' count times J), in units of the excess J the
        fit leaves (a move of half an sd of one parameter gains a quarter)."""
        least = self.t.stop_chi2 if least is None else least
        return n * (j_now - j_next) / max(1.0, j_now / self.base.j_floor) >= least

    def covariance(self, jac: np.ndarray, r: Residual) -> np.ndarray:
        """The fitted severities' covariance: the features' scatter through the Jacobian,
        inflated by the excess J the fit leaves, plus how far the tolerance replicas' changes
        of the features would move the fit (the nominal parameters are not known better)."""
        w = self.base.white
        info = jac.T @ (w[:, None] * jac)
        if not np.all(np.isfinite(info)) or np.allclose(info, 0):
            return np.full((jac.shape[1], jac.shape[1]), math.inf)
        inv = np.linalg.pinv(info)
        cov = inv * max(1.0, r.chi(w) / self.base.j_floor)
        for t in self.base.tol_fit:  # a replica's feature changes, as if they were the gap's
            da = inv @ (jac.T @ (w * t.values))
            cov = cov + np.outer(da, da) / len(self.base.tol_fit)
        return cov
