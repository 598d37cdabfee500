"""The diagnosis' rides: the recordings it reproduces, the simulations it runs for them
(in a pool of forked processes, kept in memory, counted against the budget), and the
recording's own sensor noise added to each simulated ride.

Preconditions: every `Recording` was made by `load_recordings` (its overrides reproduce the
recorded ride); `Runs.gaps` and `Runs.on` take recordings of the same diagnosis.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import zlib
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from cosim.diagnosis.residual import Residual, residual
from cosim.diagnosis.thresholds import Thresholds
from cosim.errors import CosimError, DiagnoseError, GapError, Interrupted
from cosim.gap.metric import Gap, gap
from cosim.gap.reproduce import align, reproduction, shift, with_sensor_noise
from cosim.rides.recording import Ride, read_ride, ride_of


@dataclass
class Recording:
    label: str
    path: Path
    ride: Ride
    overrides: dict[str, object]  # what makes the spec run the recorded ride
    stop: float
    part: str | None = None
    warnings: list[str] = field(default_factory=list)
    sensor_sd: dict[str, float] = field(default_factory=dict)  # white noise added to sims


def load_recordings(spec: Path, paths: list[Path], sets: dict[str, object], prefix: str
                    ) -> list[Recording]:
    """Each recording read, with the overrides that reproduce it (`sets` win)."""
    recs = []
    for i, path in enumerate(paths):
        ride = read_ride(path)
        try:
            overrides, warnings, stop = reproduction(spec, ride, sets)
        except GapError as exc:
            raise GapError(f"{path}: {exc}") from None
        recs.append(Recording(f"{prefix}{i + 1}:{Path(path).stem}", Path(path), ride,
                              overrides, round(stop, 3), None, ride.warnings + warnings))
    return recs


def plain_value(v):
    """An override's value as a plain Python number (numpy's scalars are not)."""
    return v.item() if isinstance(v, np.generic) else v


def _run_one(job: tuple) -> Ride | str:
    """In a pool process: simulate one ride, in memory (and to `out` where given); the
    ride, or what stopped it. Only cosim's own errors (a probe outside what the model can
    run: not a candidate) are a failed run; anything else is a bug and propagates with its
    traceback."""
    from cosim.master.run import simulate, simulate_in_memory

    spec, overrides, stop, seed, out = job
    try:
        if out:
            simulate(spec, out, overrides=overrides, stop_time=stop, seed=seed)
            return read_ride(out)
        res, _ = simulate_in_memory(spec, overrides=overrides, stop_time=stop, seed=seed)
        return ride_of(res)
    except Interrupted:
        raise  # not a failed run: the diagnosis stops
    except CosimError as exc:
        return f"{type(exc).__name__}: {exc}"


class Simulations:
    """Runs rides (in a pool of forked processes), keyed by what they simulate; a ride is
    kept in memory, its CSV written only where `keep_files` (DIR/runs/)."""

    def __init__(self, spec: Path, out: Path, workers: int, keep_files: bool = False):
        self.spec, self.out, self.workers = spec, out, max(1, workers)
        self.keep_files = keep_files
        self.count, self._cache = 0, {}
        self.errors: list[str] = []  # what the runs that failed said
        if keep_files:
            (out / "runs").mkdir(parents=True, exist_ok=True)

    @staticmethod
    def _key(rec: Recording, sets: dict, seed: int) -> tuple:
        return str(rec.path), tuple(sorted(sets.items())), seed

    def cost(self, jobs: list[tuple[Recording, dict, int]]) -> int:
        """The simulations `rides(jobs)` would run: the jobs not run before, each once."""
        return len({self._key(*j) for j in jobs} - self._cache.keys())

    def rides(self, jobs: list[tuple[Recording, dict, int]]) -> list[Ride | None]:
        todo, keys = [], []
        for rec, sets, seed in jobs:
            key = self._key(rec, sets, seed)
            keys.append(key)
            if key not in self._cache and key not in [k for k, _ in todo]:
                over = {**rec.overrides, **{k: plain_value(v) for k, v in sets.items()}}
                name = f"run_{len(self._cache) + len(todo):03d}.csv"
                out = str(self.out / "runs" / name) if self.keep_files else None
                todo.append((key, (str(self.spec), over, rec.stop, seed, out)))
        if todo:
            self.count += len(todo)
            if self.workers > 1 and len(todo) > 1 and hasattr(os, "fork"):
                ctx = multiprocessing.get_context("fork")
                with ProcessPoolExecutor(min(self.workers, len(todo)), mp_context=ctx) as ex:
                    done = list(ex.map(_run_one, [j for _, j in todo]))
            else:
                done = [_run_one(j) for _, j in todo]
            for (key, _), res in zip(todo, done):
                failed = isinstance(res, str)
                self._cache[key] = None if failed else res
                if failed:
                    self.errors.append(res)
        out = []
        for (rec, _, seed), key in zip(jobs, keys):
            ride = self._cache[key]
            out.append(None if ride is None else _with_sensor(_aligned(rec.ride, ride), rec,
                                                              seed))
        return out


def sheave_travel(spec) -> float | None:
    """The car's travel per sheave revolution (m), 2 pi r / roping, from the spec's
    constants `sheave_radius` and `roping`; None where the spec has no such numbers."""
    c = getattr(spec, "constants", None) or {}
    r, roping = c.get("sheave_radius"), c.get("roping")
    if not all(isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0
               for v in (r, roping)):
        return None
    return 2.0 * math.pi * float(r) / float(roping)


class Runs:
    """What every stage of a diagnosis runs its rides with: the spec, the fitting and
    held-out recordings, the simulations and the budget they count against, the log."""

    def __init__(self, spec_path: Path, spec, fits: list[Recording], holds: list[Recording],
                 sims: Simulations, seed: int, thresholds: Thresholds):
        self.spec_path, self.spec, self.fits, self.holds = spec_path, spec, fits, holds
        self.sims, self.seed, self.t = sims, seed, thresholds
        self.per_rev = sheave_travel(spec)  # for the gap's order features
        self.log: list[str] = []
        self.stages: dict[str, int] = {}  # simulations per stage

    def gaps(self, recs: list[Recording], sets_list: list[dict], seed: int
             ) -> list[list[Gap] | None]:
        """Per setting, the gap of each recording to its simulation (None: a run failed)."""
        jobs = [(rec, sets, seed) for sets in sets_list for rec in recs]
        rides = self.sims.rides(jobs)
        self.check_failures()
        out = []
        for i in range(len(sets_list)):
            chunk = rides[i * len(recs):(i + 1) * len(recs)]
            out.append(None if any(r is None for r in chunk) else
                       [gap(rec.ride, ride, rec.part, self.per_rev)
                        for rec, ride in zip(recs, chunk)])
        return out

    def on(self, recs: list[Recording], gaps: list[Gap], ref: Residual | None = None
           ) -> Residual:
        """The residual of a run; on `ref`'s keys (the nominal's of these recordings), a
        feature it lacks at the nominal's value (a run that loses a feature does not explain
        it)."""
        return residual(gaps, [r.label for r in recs], None if ref is None else ref.keys,
                        None if ref is None else ref.values)

    def left(self, keep: int) -> int:
        """The runs the budget leaves once `keep` are kept back for what must follow (the
        named cause's held-out run and its sd's replicas)."""
        return self.t.budget - self.sims.count - keep

    def affords(self, sets_list: list[dict], seed: int, keep: int) -> bool:
        """Whether the fitting recordings' runs of `sets_list` (those not run before) fit in
        the budget with `keep` kept back. Every batch of a fit asks first: a Jacobian of
        two probes once took the run kept for the best fit's held-out ride."""
        need = self.sims.cost([(rec, sets, seed) for sets in sets_list for rec in self.fits])
        return need <= self.left(keep)

    def stage(self, name: str) -> None:
        """The simulations a stage of the diagnosis ran (for the budget)."""
        self.stages[name] = self.sims.count - sum(self.stages.values())

    def check_failures(self) -> None:
        """Stop where more than `max_failed` of the runs failed (after the first ten)."""
        n, bad = self.sims.count, len(self.sims.errors)
        if n >= 10 and bad > self.t.max_failed * n:
            raise DiagnoseError(f"{bad} of {n} simulations failed (more than "
                                f"{self.t.max_failed:.0%}); the last: {self.sims.errors[-1]}")


def _with_sensor(sim: Ride, rec: Recording, seed: int) -> Ride:
    """The simulated sensor with the recording's own white noise beyond the model's (its
    measuring chain), drawn from the simulation's seed: runs with one seed share it."""
    if not rec.sensor_sd:
        return sim
    return with_sensor_noise(sim, rec.sensor_sd, [seed, zlib.crc32(rec.label.encode())])


def _aligned(measured: Ride, sim: Ride) -> Ride:
    """A copy of a simulated ride on the recording's clock."""
    return shift(replace(sim, t=sim.t.copy(), channels=dict(sim.channels)),
                 align(measured, sim))
