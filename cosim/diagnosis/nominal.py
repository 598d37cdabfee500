"""The nominal stage: each recording simulated as recorded, its replicas (other noise seeds;
the tolerances jittered), and what every later stage measures against: the nominal
residual, the whitening, the floors (`Baseline`). `Stage` is what a later stage holds.

Preconditions: `nominal` runs first and once per diagnosis; a `Stage` is made only with
the `Baseline` it returns.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cosim.diagnosis.residual import Residual, floor_of, residual, whitening
from cosim.diagnosis.runs import Recording, Runs, plain_value, sensor_noise
from cosim.errors import DiagnoseError
from cosim.gap.metric import gap, shrink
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
    for rec in fits + holds:  # the recordings' own sensor noise, from standstill
        rec.sensor_sd = {}
        rec.sensor_sd = sensor_noise(rec.ride, runs.sims.rides([(rec, {}, seed)])[0])
    nom, h_nom = runs.gaps(fits, [{}], seed)[0], runs.gaps(holds, [{}], seed)[0]
    if nom is None or h_nom is None:
        raise DiagnoseError("the nominal model does not run these rides")
    r0, h0 = runs.on(fits, nom), runs.on(holds, h_nom)
    (floors, tol) = replicas(runs, tolerances, fits, r0.keys)
    (h_floors, h_tol) = replicas(runs, tolerances, holds, h0.keys)
    white, h_white = whitening(floors, tol, runs.t.min_scatter, runs.t.default_scatter), \
        whitening(h_floors, h_tol, runs.t.min_scatter, runs.t.default_scatter)
    # a null recording differs by noise and by tolerances: their parts add
    j_floor, floor = floor_of(floors, tol, white)
    h_j_floor, h_floor = floor_of(h_floors, h_tol, h_white)
    return Baseline(r0, h0, white, h_white, j_floor, h_j_floor, floor, h_floor, tol)


def replicas(runs: Runs, tolerances: dict[str, float], recs: list[Recording],
             keys: list[tuple]) -> tuple[list[Residual], list[Residual]]:
    """The features between the nominal run and replicas: `replicas` with other noise
    seeds (the floor, each feature kind's noise scatter), `replicas` with the tolerances
    jittered and the nominal noise (each feature's tolerance scatter). A draw is the same
    for every recording: one elevator."""
    b = runs.sims.rides([(r, {}, runs.seed) for r in recs])
    noise, tol = [], []
    for k in range(1, runs.t.replicas + 1):
        for sets, seed, into in (({}, runs.seed + k, noise),
                                 (jitter(runs, tolerances, k), runs.seed, tol)):
            if into is tol and not sets:
                continue
            a = runs.sims.rides([(r, sets, seed) for r in recs])
            if any(x is None for x in a + b):
                last = runs.sims.errors[-1] if runs.sims.errors else "?"
                raise DiagnoseError(f"a replica of the nominal run failed: {last}")
            into.append(residual([gap(x, y, r.part) for r, x, y in zip(recs, a, b)],
                                 [r.label for r in recs], keys))
    return noise, tol


def jitter(runs: Runs, tolerances: dict[str, float], k: int, on: dict | None = None
           ) -> dict[str, float]:
    """Replica k's draw of the nominal parameters: each one sd up or down, the signs at
    random (the second moments of a normal draw, without its chance of a draw that moves
    little); `on`: of the spec with these changes, so a derived value follows them."""
    rng = np.random.default_rng([runs.seed, k, 0x701])
    spec = runs.spec if not on else load_spec(
        runs.spec_path, {p: plain_value(v) for p, v in on.items()})
    out = {}
    for name, sd in sorted(tolerances.items()):
        comp, param = name.split(".", 1)
        where = spec.constants if comp == "constants" else \
            spec.components[comp].parameters if comp in spec.components else {}
        value = where.get(param)
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            raise DiagnoseError(f"tolerances.{name}: the spec {runs.spec_path.name} has no "
                                f"number there to jitter (valid: a constant or a "
                                f"component's numeric parameter)")
        out[name] = float(value) * (1.0 + sd * (2.0 * int(rng.integers(2)) - 1.0))
    return out


def significant(base: Baseline, t) -> bool:
    """Whether the nominal leaves a gap: G beyond `significant` times its floor (fitting or
    held out), or a feature `max_z` scatters off."""
    z = np.sqrt(base.white) * np.abs(base.r0.values)
    return not (base.r0.total() < t.significant * base.floor and
                base.h0.total() < t.significant * base.h_floor and z.max() < t.max_z)


def left_gap(res: Residual | None, base: Baseline, t) -> bool:
    """Whether a fit leaves a significant gap on the fitting recordings."""
    return res is None or res.total() >= t.significant * base.floor or \
        float(np.max(np.sqrt(base.white) * np.abs(res.values))) >= t.max_z


__all__ = ["Baseline", "Stage", "jitter", "left_gap", "nominal", "replicas",
           "significant"]
