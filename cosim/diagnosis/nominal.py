"""The nominal stage: each recording simulated as recorded, its replicas (other noise seeds;
the tolerances jittered), and what every later stage measures against: the nominal
residual, the whitening, the floors (`Baseline`). `Stage` is what a later stage holds.

Preconditions: `nominal` runs first and once per diagnosis; a `Stage` is made only with
the `Baseline` it returns.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cosim.diagnosis.residual import Residual, floor_of, residual, whitening
from cosim.diagnosis.runs import Recording, Runs, plain_value
from cosim.diagnosis.significance import every_group, joined, strongest
from cosim.errors import DiagnoseError
from cosim.gap.metric import gap, shrink
from cosim.gap.reproduce import sensor_noise
from cosim.spec.load import load_spec


@dataclass(frozen=True)
class Baseline:
    """The nominal runs' residuals on the fitting (r0) and held-out (h0) recordings, the
    features' whitening (1 / scatter^2), J's and G's floors, the tolerance replicas."""

    r0: Residual
    h0: Residual
    white: np.ndarray
    h_white: np.ndarray
    j_floor: float
    h_j_floor: float
    floor: float
    h_floor: float
    tol_fit: list[Residual]
    tol_held: list[Residual] = field(default_factory=list)

    @property
    def j0(self) -> float:
        return self.r0.chi(self.white)

    @property
    def h_j0(self) -> float:
        return self.h0.chi(self.h_white)

    def shrink_j(self, j0: float, j1: float, held: bool = False) -> float:
        return shrink(j0, j1, self.h_j_floor if held else self.j_floor)


class Stage:
    """A stage after the nominal: the runs it makes and the baseline it is measured by."""

    def __init__(self, runs: Runs, base: Baseline):
        self.runs, self.base, self.t = runs, base, runs.t


def nominal(runs: Runs, tolerances: dict[str, float]) -> Baseline:
    """The recordings' own sensor noise (from standstill), the nominal runs and their
    replicas: the baseline."""
    fits, holds, seed = runs.fits, runs.holds, runs.seed
    # every run of this stage at once (the workers share them; each later call finds its
    # rides made): one recording each side would otherwise run its replicas one by one
    runs.sims.rides([(rec, sets, sd) for sets, sd in _replica_jobs(runs, tolerances)
                     for rec in fits + holds])
    if any(r is None for r in runs.sims.rides([(rec, {}, seed) for rec in fits + holds])):
        last = runs.sims.errors[-1] if runs.sims.errors else "?"
        raise DiagnoseError(f"the nominal model does not run these rides: {last[:600]}")
    for rec in fits + holds:  # the recordings' own sensor noise, from standstill
        rec.sensor_sd = {}
        rec.sensor_sd = sensor_noise(rec.ride, runs.sims.rides([(rec, {}, seed)])[0])
    nom, h_nom = runs.gaps(fits, [{}], seed)[0], runs.gaps(holds, [{}], seed)[0]
    r0, h0 = runs.on(fits, nom), runs.on(holds, h_nom)
    (floors, tol) = replicas(runs, tolerances, fits, r0.keys)
    (h_floors, h_tol) = replicas(runs, tolerances, holds, h0.keys)
    white, h_white = whitening(floors, tol, runs.t.min_scatter, runs.t.default_scatter), \
        whitening(h_floors, h_tol, runs.t.min_scatter, runs.t.default_scatter)
    # a null recording differs by noise and by tolerances: their parts add
    j_floor, floor = floor_of(floors, tol, white)
    h_j_floor, h_floor = floor_of(h_floors, h_tol, h_white)
    return Baseline(r0, h0, white, h_white, j_floor, h_j_floor, floor, h_floor, tol, h_tol)


def replicas(runs: Runs, tolerances: dict[str, float], recs: list[Recording],
             keys: list[tuple]) -> tuple[list[Residual], list[Residual]]:
    """The features between the nominal run and replicas: `replicas` with other noise
    seeds (the floor, each feature kind's noise scatter), `tolerance_draws` with the
    tolerances jittered and the nominal noise (each feature's tolerance scatter). A draw is
    the same for every recording: one elevator."""
    b = runs.sims.rides([(r, {}, runs.seed) for r in recs])
    noise, tol = [], []
    for i, (sets, seed) in enumerate(_replica_jobs(runs, tolerances)[1:]):
        into = noise if i < runs.t.replicas else tol
        a = runs.sims.rides([(r, sets, seed) for r in recs])
        if any(x is None for x in a + b):
            last = runs.sims.errors[-1] if runs.sims.errors else "?"
            raise DiagnoseError(f"a replica of the nominal run failed: {last}")
        into.append(residual([gap(x, y, r.part, runs.per_rev) for r, x, y in zip(recs, a, b)],
                             [r.label for r in recs], keys))
    return noise, tol


def _replica_jobs(runs: Runs, tolerances: dict[str, float]) -> list[tuple[dict, int]]:
    """The nominal stage's settings and seeds: the nominal, its noise replicas, its
    tolerance draws (none without tolerances)."""
    jobs = [({}, runs.seed)] + [({}, runs.seed + k) for k in range(1, runs.t.replicas + 1)]
    if tolerances:
        jobs += [(jitter(runs, tolerances, k), runs.seed)
                 for k in range(1, runs.t.tolerance_draws + 1)]
    return jobs


def sign_design(n: int, draws: int, seed: int) -> np.ndarray:
    """Signs (draws x n) for n parameters: each column one of the 2^(draws-1) sign vectors
    no other column equals or opposes (first sign +, then every column's sign at random),
    so over the draws two parameters' signs agree as often as they differ, or nearly: the
    cross term of two parameters that move one feature in its mean square is 0 or 2/draws
    of theirs (random signs: up to 1). Beyond 2^(draws-1) parameters, columns repeat."""
    rng = np.random.default_rng([seed, 0x701])
    rows = 2 ** max(draws - 1, 0)
    codes = rng.permutation(rows)[np.arange(n) % rows]
    bits = (codes[None, :] >> np.arange(max(draws - 1, 0))[:, None]) & 1
    signs = np.vstack([np.ones((1, n)), 1.0 - 2.0 * bits])[:draws]
    return signs * (2.0 * rng.integers(2, size=n) - 1.0)[None, :]


def jitter(runs: Runs, tolerances: dict[str, float], k: int, on: dict | None = None
           ) -> dict[str, float]:
    """Draw k (from 1) of the nominal parameters: each one sd up or down, the signs of
    `sign_design` (the second moments of a normal draw, without its chance of a draw that
    moves little); `on`: of the spec with these changes, so a derived value follows them."""
    names = sorted(tolerances)
    signs = sign_design(len(names), max(runs.t.tolerance_draws, k), runs.seed)[k - 1]
    spec = runs.spec if not on else load_spec(
        runs.spec_path, {p: plain_value(v) for p, v in on.items()})
    out = {}
    for sign, name in zip(signs, names):
        sd = tolerances[name]
        comp, param = name.split(".", 1)
        where = spec.constants if comp == "constants" else \
            spec.components[comp].parameters if comp in spec.components else {}
        value = where.get(param)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise DiagnoseError(f"tolerances.{name}: the spec {runs.spec_path.name} has no "
                                f"number there to jitter (valid: a constant or a "
                                f"component's numeric parameter)")
        out[name] = float(value) * (1.0 + sd * float(sign))
    return out


def significant(base: Baseline, t) -> tuple[bool, dict, object]:
    """Whether the nominal leaves a gap: G beyond `significant` times its floor (fitting or
    held out), a feature `max_z` scatters off, or a group of features beyond what noise
    and tolerances give but at the rate `false_alarm` (`significance`); the group test
    with the least p, as a row for the result; and that test where it passes (what a named
    cause must close, `verdict.names`), else None."""
    z = np.sqrt(base.white) * np.abs(base.r0.values)
    found = every_group(*joined([(base.r0, base.white, base.tol_fit),
                                 (base.h0, base.h_white, base.tol_held)]))
    grouped, best = strongest(found, t.false_alarm)
    row = {**best.row(), "groups": len(found), "passes": grouped} if best else {}
    return beyond_floor(base.r0.total(), base.floor, base.h0.total(), base.h_floor,
                        float(z.max()), best.p * len(found) if best else 1.0, t), row, \
        best if grouped else None


def beyond_floor(g: float, floor: float, h_g: float, h_floor: float, max_z: float,
                 p_groups: float, t) -> bool:
    """`significant`'s decision from its numbers (the threshold sweep makes it again from
    diagnosis.json): G and held-out G against their floors, the largest feature's z, and
    the least group p times the groups looked at."""
    return not (g < t.significant * floor and h_g < t.significant * h_floor and
                max_z < t.max_z and not p_groups < t.false_alarm)


def left_gap(res: Residual | None, base: Baseline, t) -> bool:
    """Whether a fit leaves a significant gap on the fitting recordings."""
    return res is None or res.total() >= t.significant * base.floor or \
        float(np.max(np.sqrt(base.white) * np.abs(res.values))) >= t.max_z


__all__ = ["Baseline", "Stage", "beyond_floor", "jitter", "left_gap", "nominal",
           "replicas", "significant"]
