"""`cosim diagnose`: which unmodelled effect opens the gap between model and measured rides,
how far adding it closes the gap, checked on recordings the fit did not see.

1. Nominal: each recording is simulated as recorded (`gap_report.reproduction`) with three
   noise seeds, and twice more with the nominal parameters jittered within their tolerances
   (the catalogue's `tolerances:`): the gap G, its floor, and each feature's scatter (the
   seeds' pooled per recording, channel and measure; the tolerances' per feature:
   `whitening`). J is the mean square of the features in units of that scatter. The
   recording's own white noise beyond the model's at standstill (its sensor: `sensor_noise`)
   is added to every simulated ride. With no held-out recording, the fit uses
   the first part of each ride and the check the second (`gap.PARTS`), and it says so.
2. Screening: each catalogue effect (status "in the FMUs", not excluded) is simulated once
   at a probe severity (a quarter of the way from its neutral value to its upper bound; a
   rail step at the height where the lateral gap is largest), with the nominal run's noise
   (common random numbers). Its change of the features d is a finite-difference
   sensitivity; the best scaling of d against the residual r0 predicts the shrink of J.
   Signed multi-parameter effects get a second probe with alternate signs where signs
   could gain (FLIP_GAIN); effects whose catalogue `rides:` excludes normal rides are not
   tried on normal rides.
3. Fit: for the shortlist, the severity a of each parameter, theta = neutral + a (probe -
   neutral), within the bounds: one parameter by parabolic steps on J (the nominal and
   probe runs are the first points), several by bounded least squares on the features'
   Jacobian (a probe per parameter), updated by each run (a level, one-sided from neutral,
   in ln a once off it), or (where that finds nothing) along the probe direction first; a
   step predicted to gain less than STOP_CHI2 is not run; sd from the features' slopes and
   their scatter, inflated by the excess J the fit leaves; the named cause's also from the
   tolerances and the held-out rides' own estimate (`_held_spread`).
4. Two effects: where the best leaves a significant gap, the effect that best explains
   what it leaves (greedy forward; predicted to close PAIR_CLOSES floors of J), fitted
   jointly with it from where each was fitted alone (`_fit_joint`).
5. Held out: every fitted candidate whose fit shrink reaches MIN_SHRINK is run on the
   held-out recordings; a cause is named only
   where J shrinks by MIN_SHRINK there and on the fit, leaving no feature it moves LEFT_Z
   scatters off (`_left_z`) unless it closes STRONG_SHRINK of the held-out gap (then the
   verdict says what it leaves). Confusable effects (catalogue) within CONFUSED of each other
   are named together, unless the held-out chi-square tells them apart (SEPARATED).
   No such effect: "unexplained", with where the gap lies; G within SIGNIFICANT x its floor
   and no feature MAX_Z scatters off: "no significant gap".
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
from scipy.optimize import lsq_linear
from scipy.signal import welch

from cosim.diagnosis.catalogue import load_catalogue, load_tolerances
from cosim.errors import DiagnoseError
from cosim.gap.metric import Gap, gap, shrink
from cosim.gap.report import _align, _shift, along_shaft, reproduction
from cosim.rides.analysis import AXES, kinematics
from cosim.rides.recording import Ride, read_ride
from cosim.spec.model import load_spec

PROBE = 0.25  # the probe severity: this share of the way from neutral to the upper bound
MIN_SHRINK = 0.4  # held-out shrink a named cause must reach
SIGNIFICANT = 1.3  # G below this multiple of its floor (and no feature beyond MAX_Z): no gap
MAX_Z = 6.0  # a feature this many replicate scatters off is a significant gap by itself
CONFUSED = 0.15  # confusable effects whose held-out shrinks differ less are named together
SEPARATED = 25.0  # ... unless their held-out chi-square differs by more (5 sd of one feature)
SHORTLIST = 3
PAIR_CLOSES = 1.0  # a second effect must be predicted to close this many floors of J
PAIR_BEATS = 0.1  # ... and a pair is named only if its held-out shrink beats its first's by this
FIT_STEPS = 4  # runs per fitted severity at most
FLIP_GAIN = 0.2  # a second, sign-flipped probe where it could predict this much more shrink
FIT_STEPS_EACH = 2  # runs refining each parameter after a fit along the probe direction
STOP_CHI2 = 0.25  # a fit's step predicted to gain less chi-square (excess J's units) is not run
STOP_JOINT = 1.0  # ... a joint fit's (from fits made alone: one sd of one parameter at least)
LEFT_Z = 6.5  # a named cause leaves no held-out feature this many scatters off, unless
STRONG_SHRINK = 0.9  # it closes this much of the held-out gap (what it leaves is reported)
REPLICAS = 2  # replicas per recording of each kind: other noise seeds; tolerances jittered
BUDGET = 40  # simulations a diagnosis takes: fits stop where the runs that must follow
# (held out, the sd) would not fit; the named cause's fit goes on with what is left
# the least scatter a feature kind is given: 0.5 % of a kinematic channel's RMS, but 8 % of
# the motor torque's (friction and losses the model lacks, the drive's torque estimate: a
# few % of the peak torque, and a ride's RMS torque is a fraction of it), 1 mg of a
# standstill mean (in its 10 mg units), 1 % of a band RMS or p2p
MIN_SCATTER = {"rms": 0.005, "mean": 0.1, "motor_torque": 0.08}


@dataclass
class Recording:
    label: str
    path: Path
    ride: Ride
    overrides: list[str]
    stop: float
    part: str | None = None
    warnings: list[str] = field(default_factory=list)
    sensor_sd: dict[str, float] = field(default_factory=dict)  # white noise added to sims


@dataclass
class Effect:
    name: str
    params: dict[str, tuple[float, float]]  # spec parameter -> (neutral, probe)
    lo: float  # the range of the severity a
    hi: float
    fixed: dict[str, float] = field(default_factory=dict)  # set with the effect, not fitted
    confusable: tuple[str, ...] = ()
    bounds: dict[str, tuple[float, float]] = field(default_factory=dict)  # each one's a range

    def sets(self, a: float) -> dict[str, float]:
        return {**self.fixed, **{p: float(n + a * (q - n)) for p, (n, q) in self.params.items()}}

    def severities(self, sets: dict[str, float]) -> np.ndarray:
        """Each parameter's a in `sets` (what `sets_each` takes)."""
        return np.array([(sets[p] - n) / (q - n) for p, (n, q) in self.params.items()])

    def sets_each(self, a: dict[str, float]) -> dict[str, float]:
        """Each parameter at its own a (those not given at neutral)."""
        return {**self.fixed, **{p: float(n + a.get(p, 0.0) * (q - n))  # not numpy's repr
                                 for p, (n, q) in self.params.items()}}


def _run_one(job: tuple) -> str:
    """In a pool process: simulate one ride; the results file, or the error."""
    from cosim.master.run import simulate

    spec, overrides, stop, seed, out = job
    try:
        simulate(spec, out, overrides=overrides, stop_time=stop, seed=seed)
        return out
    except Exception as exc:  # a probe outside what the model can run: not a candidate
        return f"error: {type(exc).__name__}: {exc}"


class Simulations:
    """Runs rides (in a pool of forked processes), keyed by what they simulate."""

    def __init__(self, spec: Path, out: Path, workers: int):
        self.spec, self.out, self.workers = spec, out, max(1, workers)
        self.count, self._cache = 0, {}
        self.errors: list[str] = []  # what the runs that failed said
        (out / "runs").mkdir(parents=True, exist_ok=True)

    def rides(self, jobs: list[tuple[Recording, dict, int]]) -> list[Ride | None]:
        todo, keys = [], []
        for rec, sets, seed in jobs:
            key = (str(rec.path), tuple(sorted(sets.items())), seed)
            keys.append(key)
            if key not in self._cache and key not in [k for k, _ in todo]:
                over = rec.overrides + [f"{k}={_text(v)}" for k, v in sets.items()]
                name = f"run_{len(self._cache) + len(todo):03d}.csv"
                todo.append((key, (str(self.spec), over, rec.stop, seed,
                                   str(self.out / "runs" / name))))
        if todo:
            self.count += len(todo)
            if self.workers > 1 and len(todo) > 1 and hasattr(os, "fork"):
                ctx = multiprocessing.get_context("fork")
                with ProcessPoolExecutor(min(self.workers, len(todo)), mp_context=ctx) as ex:
                    done = list(ex.map(_run_one, [j for _, j in todo]))
            else:
                done = [_run_one(j) for _, j in todo]
            for (key, _), res in zip(todo, done):
                self._cache[key] = None if res.startswith("error:") else read_ride(res)
                if res.startswith("error:"):
                    self.errors.append(res[7:])
        out = []
        for (rec, _, seed), key in zip(jobs, keys):
            ride = self._cache[key]
            out.append(None if ride is None else _with_sensor(_aligned(rec.ride, ride), rec,
                                                              seed))
        return out


def _text(v) -> str:
    """An override's value as the spec reads it (numpy's repr, np.float64(0.1), it does not)."""
    return repr(float(v)) if isinstance(v, (float, np.floating)) else repr(v)


def _with_sensor(sim: Ride, rec: Recording, seed: int) -> Ride:
    """The simulated sensor with the recording's own white noise beyond the model's (its
    measuring chain), drawn from the simulation's seed: runs with one seed share it."""
    if not rec.sensor_sd:
        return sim
    rng = np.random.default_rng([seed, zlib.crc32(rec.label.encode())])
    for axis, sd in rec.sensor_sd.items():
        sim.channels[axis] = sim.channels[axis] + rng.normal(0.0, sd, len(sim.t))
    return sim


def sensor_noise(measured: Ride, sim: Ride) -> dict[str, float]:
    """Per axis, the white noise (sd, m/s^2) the recording has beyond the model at
    standstill before the ride: sensor and measuring chain, not the elevator. The median
    over frequency of the two spectra's difference: white noise lifts every bin alike, the
    car's own modes at standstill (a floor mode excited by the motor's noise) only a few,
    and their random level would swamp a difference of variances."""
    start = kinematics(measured)["figures"]["start_s"] - 0.2
    out = {}
    for axis in AXES:
        m, s = (measured.t > 0.1) & (measured.t < start), (sim.t > 0.1) & (sim.t < start)
        if m.sum() < 100 or s.sum() < 100:
            continue
        n = int(min(256, m.sum(), s.sum()))
        _, pm = welch(measured[axis][m], measured.fs, nperseg=n)
        _, ps = welch(sim[axis][s], sim.fs, nperseg=n)
        k = min(len(pm), len(ps))
        extra = float(np.median(pm[:k] - ps[:k])) * 0.5 * measured.fs  # one-sided PSD
        if extra > 0:
            out[axis] = math.sqrt(extra)
    return out


def _aligned(measured: Ride, sim: Ride) -> Ride:
    """A copy of a simulated ride on the recording's clock."""
    return _shift(replace(sim, t=sim.t.copy(), channels=dict(sim.channels)),
                  _align(measured, sim))


# -- the catalogue as fit spaces -------------------------------------------------------------
def _discrete(p: dict) -> bool:
    return isinstance(p["neutral"], int) and all(isinstance(b, int) for b in p["bounds"])


def effects_from(catalogue: dict, spec, exclude: set[str], located: dict,
                 rides: set[str] | None = None) -> list[Effect]:
    """One fit space per effect: its continuous parameters moved together from neutral
    towards the probe; discrete ones stay neutral. `located`: a rail step's height and
    channel from where the lateral gap is largest. `rides`: the kinds of ride recorded (an
    effect whose `rides:` has none of them is left out)."""
    out = []
    for name, e in catalogue.items():
        if e.get("status") != "in the FMUs" or name in exclude:
            continue
        if rides is not None and e.get("rides") and not rides & set(e["rides"]):
            continue
        params, fixed = {}, {}
        for pname, p in (e.get("parameters") or {}).items():
            comp = pname.split(".")[0]
            if comp != "constants" and comp not in spec.components:
                break  # the spec lacks the component: not this elevator's effect
            lo, hi = (float(b) for b in p["bounds"])
            neutral = p["neutral"]
            if pname == "car.rail_step_height":
                fixed[pname] = located.get("height", 0.5 * (lo + hi))
            elif pname == "car.rail_step_channel":
                fixed[pname] = located.get("channel", 1)
            elif _discrete(p):
                continue
            elif lo <= float(neutral) <= hi:
                params[pname] = (float(neutral), float(neutral) + PROBE * (hi - float(neutral))
                                 if hi > float(neutral) else float(neutral) - PROBE *
                                 (float(neutral) - lo), lo, hi)
        else:
            if not params:
                continue
            each = {k: tuple(sorted(((lo - n) / (q - n), (hi - n) / (q - n))))
                    for k, (n, q, lo, hi) in params.items()}
            a_lo, a_hi = max(b[0] for b in each.values()), min(b[1] for b in each.values())
            out.append(Effect(name, {k: (v[0], v[1]) for k, v in params.items()}, a_lo, a_hi,
                              fixed, tuple(e.get("confusable") or ()), each))
    return out


# -- residuals -------------------------------------------------------------------------------
@dataclass
class Residual:
    """The gap features of every fitting (or held-out) recording, in one vector."""

    keys: list[tuple]
    values: np.ndarray
    weights: np.ndarray

    def total(self) -> float:
        """The gap metric G (weighted RMS of the features)."""
        return float(math.sqrt(np.sum(self.weights * self.values ** 2) / np.sum(self.weights)))

    def chi(self, white: np.ndarray) -> float:
        """J: the mean square of the features in units of their replicate-seed scatter
        (about 1 for two rides that differ only in noise)."""
        return float(np.mean(white * self.values ** 2))


def whitening(floors: list[Residual], tolerance: list[Residual] | None = None) -> np.ndarray:
    """1 / scatter^2 per feature. The noise part: the scatter of a feature's kind (recording,
    channel, measure; pooled over phases and bands) between runs that differ only in their
    noise seed, at least MIN_SCATTER (two replicas may agree by chance on one feature). The
    tolerance part, per feature: its RMS change between the nominal run and runs with the
    tolerances jittered (the same noise), added in quadrature."""
    keys = floors[0].keys
    kinds: dict[tuple, list[int]] = {}
    for i, k in enumerate(keys):
        kinds.setdefault(_kind(k), []).append(i)
    both = np.concatenate([f.values[None, :] for f in floors])
    scale = np.empty(len(keys))
    for kind, idx in kinds.items():
        least = MIN_SCATTER.get(kind[1]) or MIN_SCATTER.get(kind[2].rstrip("0123456789"),
                                                            0.01)
        scale[idx] = max(float(np.sqrt(np.mean(both[:, idx] ** 2))), least)
    if tolerance:
        tol = np.concatenate([f.values[None, :] for f in tolerance])
        scale = np.sqrt(scale ** 2 + np.mean(tol ** 2, axis=0))
    return 1.0 / scale ** 2


def _kind(key: tuple) -> tuple:
    """The kind a feature's noise scatter is pooled over: recording, channel, measure; the
    travel bands per octave (their width in bins, so their scatter, grows with frequency)."""
    measure = key[3].split("_")[0]
    if measure == "travel":
        measure += str(int(math.log2(float(key[3][7:].split("/")[0]))))
    return key[0], key[1], measure


def _floor_of(noise: list[Residual], tol: list[Residual], white: np.ndarray
              ) -> tuple[float, float]:
    """J and G of a null recording: the noise replicas' and the tolerance replicas' parts,
    added (J) and added in quadrature (G)."""
    j = float(np.mean([f.chi(white) for f in noise]))
    g2 = float(np.mean([f.total() ** 2 for f in noise]))
    if tol:
        j += float(np.mean([f.chi(white) for f in tol]))
        g2 += float(np.mean([f.total() ** 2 for f in tol]))
    return j, math.sqrt(g2)


def residual(gaps: list[Gap], labels: list[str], keys: list[tuple] | None = None,
             fill: np.ndarray | None = None) -> Residual:
    vals, ws, ks = [], [], []
    for g, lab in zip(gaps, labels):
        for k, v in g.features.items():
            ks.append((lab, *k))
            vals.append(v)
            ws.append(g.weights[k])
    r = Residual(ks, np.array(vals), np.array(ws))
    return r if keys is None else _on(r, keys, fill)


def _on(r: Residual, keys: list[tuple], fill: np.ndarray | None = None) -> Residual:
    """The residual on another's keys; a feature this run lacks takes its value in `fill`
    (the reference's: a run that loses a feature does not explain it), else 0."""
    index = {k: i for i, k in enumerate(r.keys)}
    vals = np.array([r.values[index[k]] if k in index else (0.0 if fill is None else
                                                             fill[j])
                     for j, k in enumerate(keys)])
    ws = np.array([r.weights[index[k]] if k in index else 0.0 for k in keys])
    return Residual(list(keys), vals, ws)


def best_scale(r0: np.ndarray, d: np.ndarray, w: np.ndarray, lo: float, hi: float) -> float:
    """The a in [lo, hi] minimising the weighted |r0 + a d|^2."""
    den = float(np.sum(w * d * d))
    if den <= 0:
        return 0.0
    return float(np.clip(-np.sum(w * r0 * d) / den, lo, hi))


# -- the diagnosis ---------------------------------------------------------------------------
@dataclass
class Candidate:
    effects: tuple[str, ...]
    sets: dict[str, float]
    severity: dict[str, float]  # effect -> a
    sigma: dict[str, float] = field(default_factory=dict)  # parameter -> 1 sd
    fit_gap: float = math.nan
    fit_j: float = math.nan
    held_gaps: list[float] = field(default_factory=list)
    held_j: float = math.nan
    held_z: float = math.nan  # the largest held-out feature it moved and left, in scatters
    held_where: list[dict] = field(default_factory=list)  # where the held-out gap is left
    jac: np.ndarray | None = None  # the features' Jacobian in the last effect's severities
    jac_params: dict[str, float] = field(default_factory=dict)  # their parameters' scales
    cov: np.ndarray | None = None  # the severities' covariance
    res: Residual | None = None  # the fitted features
    held_res: Residual | None = None  # the held-out features with it


def load_recordings(spec: Path, paths: list[Path], sets: list[str], prefix: str
                    ) -> list[Recording]:
    recs = []
    for i, path in enumerate(paths):
        ride = read_ride(path)
        overrides, warnings, stop = reproduction(spec, ride, sets)
        recs.append(Recording(f"{prefix}{i + 1}:{Path(path).stem}", Path(path), ride,
                              overrides, round(stop, 3), None, ride.warnings + warnings))
    return recs


class Diagnosis:
    def __init__(self, spec: Path, fits: list[Recording], holds: list[Recording], out: Path,
                 workers: int = 2, catalogue: dict | None = None,
                 exclude: set[str] | None = None, seed: int | None = None,
                 tolerances: dict[str, float] | None = None):
        self.spec_path, self.out = Path(spec), Path(out)
        self.spec = load_spec(spec)
        self.split = not holds
        if self.split:  # fit on the first part of each ride, check on the second
            holds = [replace(r, label=r.label + "/second", part="second") for r in fits]
            fits = [replace(r, label=r.label + "/first", part="first") for r in fits]
        self.fits, self.holds = fits, holds
        self.sims = Simulations(self.spec_path, self.out, workers)
        self.seed = int(self.spec.experiment.seed if seed is None else seed)
        self.catalogue = load_catalogue() if catalogue is None else catalogue
        self.tolerances = load_tolerances() if tolerances is None else tolerances
        self.exclude = set(exclude or ())
        self.log: list[str] = []
        self._ref: dict[tuple, Residual] = {}  # the nominal residuals by recordings
        self.tol_fit: list[Residual] = []  # the tolerance replicas' features (fitting)
        self.stages: dict[str, int] = {}  # simulations per stage

    # -- gaps of a setting over a set of recordings --------------------------------------------
    def _gaps(self, recs: list[Recording], sets_list: list[dict], seed: int
              ) -> list[list[Gap] | None]:
        jobs = [(rec, sets, seed) for sets in sets_list for rec in recs]
        rides = self.sims.rides(jobs)
        out = []
        for i in range(len(sets_list)):
            chunk = rides[i * len(recs):(i + 1) * len(recs)]
            out.append(None if any(r is None for r in chunk) else
                       [gap(rec.ride, ride, rec.part) for rec, ride in zip(recs, chunk)])
        return out

    def _res(self, recs, gaps, keys=None) -> Residual:
        """The residual of a run; on the nominal's keys, a feature it lacks at the nominal's
        value."""
        ref = None
        if keys is not None:
            ref = self._ref.get(tuple(r.label for r in recs))
        return residual(gaps, [r.label for r in recs], keys,
                        None if ref is None else ref.values)

    def run(self) -> dict:
        fits, holds, seed = self.fits, self.holds, self.seed
        for rec in fits + holds:  # the recordings' own sensor noise, from standstill
            rec.sensor_sd = {}
            rec.sensor_sd = sensor_noise(rec.ride, self.sims.rides([(rec, {}, seed)])[0])
        nominal, h_nominal = self._gaps(fits, [{}], seed)[0], self._gaps(holds, [{}], seed)[0]
        if nominal is None or h_nominal is None:
            raise DiagnoseError("the nominal model does not run these rides")
        r0, h0 = self._res(fits, nominal), self._res(holds, h_nominal)
        self._ref = {tuple(r.label for r in fits): r0, tuple(r.label for r in holds): h0}
        (floors, tol), (h_floors, h_tol) = self._floor(fits, r0.keys), self._floor(holds,
                                                                                 h0.keys)
        self.white, self.h_white = whitening(floors, tol), whitening(h_floors, h_tol)
        self.tol_fit = tol
        # a null recording differs by noise and by tolerances: their parts add
        self.j_floor, floor = _floor_of(floors, tol, self.white)
        self.h_j_floor, h_floor = _floor_of(h_floors, h_tol, self.h_white)
        j0, h_j0 = r0.chi(self.white), h0.chi(self.h_white)
        z = np.sqrt(self.white) * np.abs(r0.values)
        stages = self.stages = {"nominal and floor": self.sims.count}
        result = {"fit": [r.label for r in fits], "held_out": [r.label for r in holds],
                  "split": self.split, "gap_before": r0.total(), "floor": floor,
                  "held_gap_before": h0.total(), "held_floor": h_floor,
                  "J_before": j0, "J_floor": self.j_floor, "held_J_before": h_j0,
                  "held_J_floor": self.h_j_floor, "max_z": float(z.max()),
                  "where": _where(r0, self.white),
                  "warnings": [w for r in fits + holds for w in r.warnings]}
        if r0.total() < SIGNIFICANT * floor and h0.total() < SIGNIFICANT * h_floor and \
                z.max() < MAX_Z:
            result.update(verdict="no significant gap", causes=[], ranking=[],
                          simulations=self.sims.count, simulations_by_stage=stages,
                          log=self.log)
            return result
        # full rides (four jerk phases each): effects that show only in others are not tried
        normal = all(len(kinematics(r.ride)["phases"]) > 2 for r in fits + holds)
        effects = effects_from(self.catalogue, self.spec, self.exclude,
                               self._locate(fits[0]), {"normal ride"} if normal else None)
        ranking = sorted(self._screen(effects, r0, seed), key=lambda s: -s["predicted_shrink"])
        self._stage("screening")
        short = [s for s in ranking if s["predicted_shrink"] > 0.15][:SHORTLIST]
        cands = [c for c in (self._fit(s["effect"], s, r0, seed) for s in short) if c]
        if cands:  # a second effect on top of the best one, where it leaves a gap
            best = min(cands, key=lambda c: c.fit_j)
            left = best.res is None or best.res.total() >= SIGNIFICANT * floor or \
                float(np.max(np.sqrt(self.white) * np.abs(best.res.values))) >= MAX_Z
            pair = self._second(best, ranking, r0, seed, cands) if left else None
            if pair is not None:
                cands.append(pair)
        self._stage("fits")
        self._held_out(cands, holds, h0, j0, seed)
        self._stage("held out")
        result.update(self._verdict(cands, r0, h0, floor, h_floor, ranking))
        self._refine(result, cands, effects, (r0, h0, floor, h_floor, ranking), seed)
        self._stage("the named cause refined")
        chosen = result.get("chosen")
        for c in cands if chosen else ():
            if list(c.effects) == chosen["effects"] and c.sets == chosen["parameters"]:
                chosen["sigma"].update(self._tolerance_sigma(c, r0, seed))
                t, spread = self._held_spread(c, h0)
                chosen["held_out_multiple"] = t
                chosen["sigma"].update({p: math.hypot(chosen["sigma"][p], v)
                                        for p, v in spread.items() if p in chosen["sigma"]})
        self._stage("the named cause's sd")
        result.update(simulations=self.sims.count, simulations_by_stage=stages)
        return result

    def _held_out(self, cands: list[Candidate], holds: list[Recording], h0: Residual,
                  j0: float, seed: int) -> None:
        """Each candidate whose fit could name it, run on the held-out recordings (no run
        for the others): a pair first, then its first effect alone; where the pair closes
        the held-out gap to the floor and beats its first by PAIR_BEATS, no single one can
        do better beyond the noise, and the others are not run."""
        h_j0 = h0.chi(self.h_white)
        pair = next((c for c in cands if len(c.effects) > 1), None)
        first = pair.effects[:1] if pair else ()
        todo = sorted(cands, key=lambda c: (c is not pair, c.effects != first))
        for i, c in enumerate(todo):
            if self._shrink_j(j0, c.fit_j) < MIN_SHRINK:
                continue
            if self._left(REPLICAS) < 1:
                self.log.append(f"held out: the budget leaves no run for {' + '.join(c.effects)}")
                continue
            self._held_one(c, holds, h0, seed)
            if c.effects == first and pair.held_res is not None and c.held_res is not None and \
                    self._names(pair, j0, h_j0) and self._shrink_j(h_j0, pair.held_j, True) >= \
                    max(1.0, self._shrink_j(h_j0, c.held_j, True) + PAIR_BEATS):
                rest = [" + ".join(x.effects) for x in todo[i + 1:]
                        if self._shrink_j(j0, x.fit_j) >= MIN_SHRINK]
                if rest:
                    self.log.append("held out: the pair closes the gap to the floor; not run "
                                    "there: " + ", ".join(rest))
                return

    def _left(self, keep: int) -> int:
        """The runs BUDGET leaves once `keep` are kept back for what must follow (the
        named cause's held-out run and its sd's REPLICAS)."""
        return BUDGET - self.sims.count - keep

    def _held_one(self, c: Candidate, holds: list[Recording], h0: Residual, seed: int) -> None:
        """c run on the held-out recordings: its gap, J and what it leaves there."""
        held = self._gaps(holds, [c.sets], seed)[0]
        if held is not None:
            rh = self._res(holds, held, h0.keys)
            c.held_gaps, c.held_j, c.held_res = [rh.total()], rh.chi(self.h_white), rh
            c.held_z = _left_z(h0, rh, self.h_white)
            c.held_where = _where(rh, self.h_white, 3)

    def _refine(self, result: dict, cands: list[Candidate], effects: list[Effect],
                before: tuple, seed: int) -> None:
        """The named cause's fit (one effect, each parameter its own a) goes on from where it
        stopped with the runs the budget leaves (its held-out run and the sd's kept back);
        taken, verdict and all, where it lowers J and the verdict names the same cause."""
        chosen, room = result.get("chosen"), self._left(1 + REPLICAS)
        c = next((x for x in cands if chosen and list(x.effects) == chosen["effects"] and
                  x.sets == chosen["parameters"]), None)
        e = next((x for x in effects if c and (x.name,) == c.effects), None)
        start = _per_parameter(c, e) if e is not None and len(e.params) > 1 else None
        if room < 1 or start is None or c.res is None:
            return
        better = self._descend(e, start[0], c.res, start[1], [], {}, seed, room, before[0],
                               new_start=True)
        if better is None or better.fit_j >= c.fit_j:
            return
        self._held_one(better, self.holds, before[1], seed)
        redone = self._verdict([better if x is c else x for x in cands], *before)
        if redone.get("causes") == result["causes"]:
            self.log.append(f"{e.name}: refined with {room} runs at most (J "
                            f"{c.fit_j / self.j_floor:.2f} -> {better.fit_j / self.j_floor:.2f}"
                            " floors)")
            cands[cands.index(c)] = better
            result.update(redone)
        else:
            self.log.append(f"{e.name}: a refined fit would name {redone['verdict']}; kept")

    def _names(self, c: Candidate, j0: float, h_j0: float) -> bool:
        """Whether c could be named: it shrinks J by MIN_SHRINK on the fit and held out,
        leaving no feature it moves LEFT_Z scatters off unless it closes STRONG_SHRINK."""
        held = self._shrink_j(h_j0, c.held_j, True) if c.held_gaps else math.nan
        return held >= MIN_SHRINK and self._shrink_j(j0, c.fit_j) >= MIN_SHRINK and (
            c.held_z < LEFT_Z or held >= STRONG_SHRINK)

    def _stage(self, name: str) -> None:
        """The simulations a stage of the diagnosis ran (for the budget)."""
        self.stages[name] = self.sims.count - sum(self.stages.values())

    def _tolerance_sigma(self, c: Candidate, r0: Residual, seed: int) -> dict[str, float]:
        """The named cause's sd with what its fit owes to the tolerances through the effect
        (the effect's signature scales with the elevator's own parameters): the tolerance
        draws run with the fitted effect in; their change less the same draws' change of
        the nominal, through the Jacobian, is how far the fit would move."""
        if c.jac is None or c.res is None or c.cov is None:
            return {}
        w = self.white
        inv = np.linalg.pinv(c.jac.T @ (w[:, None] * c.jac))
        cov = c.cov.copy()
        draws = [self._jitter(k, c.sets) for k in range(1, REPLICAS + 1)]
        with_effect = self._gaps(self.fits, [{**c.sets, **d} for d in draws], seed)
        alone = self._gaps(self.fits, [self._jitter(k) for k in range(1, REPLICAS + 1)], seed)
        for g1, g0 in zip(with_effect, alone):
            if g1 is None or g0 is None:
                continue
            d = (self._res(self.fits, g1, r0.keys).values - c.res.values) - \
                (self._res(self.fits, g0, r0.keys).values - r0.values)
            da = inv @ (c.jac.T @ (w * d))
            cov = cov + np.outer(da, da) / REPLICAS
        one = cov.shape[0] == 1  # along the probe direction: every parameter at one a
        return {p: scale * math.sqrt(max(cov[0 if one else i, 0 if one else i], 0.0))
                for i, (p, scale) in enumerate(c.jac_params.items())}

    def _held_spread(self, c: Candidate, h0: Residual) -> tuple[float, dict[str, float]]:
        """What the held-out recordings say of the fit: the best multiple t of the fitted
        change along its own direction on them (a secant through the nominal and the fit:
        no run). Two estimates of one severity, 1 and t: their spread, |1 - t| |theta -
        neutral| / sqrt(2), is the sd the rides' own disagreement gives (the model's
        structure and the rides' conditions, which the features' scatter does not hold)."""
        if c.held_res is None:
            return math.nan, {}
        d, w = c.held_res.values - h0.values, self.h_white
        den = float(np.sum(w * d * d))
        if den <= 0:
            return math.nan, {}
        t = 1.0 - float(np.sum(w * c.held_res.values * d)) / den
        neutral = {p: float(q["neutral"]) for name in c.effects
                   for p, q in (self.catalogue[name].get("parameters") or {}).items()}
        return t, {p: abs(1.0 - t) * abs(c.sets[p] - neutral[p]) / math.sqrt(2.0)
                   for p in c.sigma if p in neutral and p in c.sets}

    def _shrink_j(self, j0: float, j1: float, held: bool = False) -> float:
        return shrink(j0, j1, self.h_j_floor if held else self.j_floor)

    def _floor(self, recs: list[Recording], keys: list[tuple]
               ) -> tuple[list[Residual], list[Residual]]:
        """The features between the nominal run and replicas: REPLICAS with other noise
        seeds (the floor, each feature kind's noise scatter), REPLICAS with the tolerances
        jittered and the nominal noise (each feature's tolerance scatter). A draw is the
        same for every recording: one elevator."""
        b = self.sims.rides([(r, {}, self.seed) for r in recs])
        noise, tol = [], []
        for k in range(1, REPLICAS + 1):
            for sets, seed, into in (({}, self.seed + k, noise),
                                     (self._jitter(k), self.seed, tol)):
                if into is tol and not sets:
                    continue
                a = self.sims.rides([(r, sets, seed) for r in recs])
                if any(x is None for x in a + b):
                    raise DiagnoseError("a replica of the nominal run failed: "
                                        f"{self.sims.errors[-1] if self.sims.errors else '?'}")
                into.append(residual([gap(x, y, r.part) for r, x, y in zip(recs, a, b)],
                                     [r.label for r in recs], keys))
        return noise, tol

    def _jitter(self, k: int, on: dict | None = None) -> dict[str, float]:
        """Replica k's draw of the nominal parameters: each one sd up or down, the signs at
        random (the second moments of a normal draw, without its chance of a draw that moves
        little); `on`: of the spec with these changes, so a derived value follows them."""
        rng = np.random.default_rng([self.seed, k, 0x701])
        spec = self.spec if not on else load_spec(
            self.spec_path, [f"{p}={_text(v)}" for p, v in on.items()])
        out = {}
        for name, sd in sorted(self.tolerances.items()):
            comp, param = name.split(".", 1)
            where = spec.constants if comp == "constants" else \
                spec.components[comp].parameters if comp in spec.components else {}
            value = where.get(param)
            if not isinstance(value, (int, float)) or isinstance(value, bool):
                raise DiagnoseError(f"tolerances.{name}: the spec {self.spec_path.name} has no "
                                    f"number there to jitter (valid: a constant or a "
                                    f"component's numeric parameter)")
            out[name] = float(value) * (1.0 + sd * (2.0 * int(rng.integers(2)) - 1.0))
        return out

    def _locate(self, rec: Recording) -> dict:
        """Where a rail step would sit: the lateral 1 m bin with the largest gap, as the
        height of the rail at the car's bottom shoes; its axis as the channel."""
        sim = self.sims.rides([(rec, {}, self.seed)])[0]
        km, ks = kinematics(rec.ride), kinematics(sim)
        bins = [b for b in along_shaft(rec.ride, sim, km, ks) if b["axis"] in ("acc_x",
                                                                               "acc_y")]
        if not bins:
            return {}
        top = max(bins, key=lambda b: abs(b["log_rms_ratio"]))
        car = self.spec.components.get("car")
        p = car.parameters if car is not None else {}
        lift = float(p.get("com_height", 1.3)) - float(p.get("shoe_bottom", 1.25))
        return {"height": top["height_m"] + 0.5 + lift,
                "channel": 1 if top["axis"] == "acc_y" else 0}

    def _screen(self, effects: list[Effect], r0: Residual, seed: int) -> list:
        """Each effect's probe and the shrink its best multiple predicts (linear). An effect
        with two or more parameters that go either way from neutral (a tilt in x and y) is
        probed a second time with every other one's sign flipped where that could gain
        (the first probe's prediction with every feature's sign free beats it by FLIP_GAIN),
        so opposite signs are within reach: both probes give the Jacobian, the prediction a
        bounded fit of it."""
        firsts = self._gaps(self.fits, [e.sets(1.0) for e in effects], seed)
        w, j0, rows = self.white, r0.chi(self.white), []
        for e, g in zip(effects, firsts):
            if g is None:
                self.log.append(f"{e.name}: the probe did not run; left out")
                continue
            r1 = self._res(self.fits, g, r0.keys)
            d = r1.values - r0.values
            a = best_scale(r0.values, d, w, e.lo, e.hi)
            pred = Residual(r0.keys, r0.values + a * d, r0.weights).chi(w)
            rows.append({"effect": e, "name": e.name, "probe": e.sets(1.0), "d": d,
                         "probe_J": r1.chi(w), "a_linear": a,
                         "predicted_shrink": self._shrink_j(j0, pred)})
        flips = {}
        for row in rows:
            e, d = row["effect"], row["d"]
            signed = [p for p in e.params if e.bounds[p][0] < 0]
            if len(signed) < 2:
                continue
            # with every feature's sign free, the probe's best: what a flip could reach
            free = j0 - float(np.sum(w * np.abs(r0.values * d))) ** 2 / max(
                float(np.sum(w * d * d)), 1e-300) / len(d)
            if self._shrink_j(j0, free) >= row["predicted_shrink"] + FLIP_GAIN:
                flips[e.name] = {p: (-1.0 if p in signed[1::2] else 1.0) for p in e.params}
        flipped = [row for row in rows if row["name"] in flips]
        seconds = self._gaps(self.fits, [r["effect"].sets_each(flips[r["name"]])
                                         for r in flipped], seed)
        for row, g in zip(flipped, seconds):
            if g is None:
                continue
            e = row["effect"]
            d2 = self._res(self.fits, g, r0.keys).values - r0.values
            jac = _jacobian([np.ones(len(e.params)), list(flips[e.name].values())],
                            [row["d"], d2], len(e.params))
            ab = _bounded_fit(jac, r0.values, w, e, list(e.params))
            pred2 = Residual(r0.keys, r0.values + jac @ ab, r0.weights).chi(w)
            row["jac"] = jac if len(e.params) == 2 else None  # all of it: for the fit
            row["predicted_shrink"] = max(row["predicted_shrink"], self._shrink_j(j0, pred2))
        return rows

    def _fit(self, e: Effect, screen: dict, r0: Residual, seed: int) -> Candidate | None:
        """The severities of e minimising J on the fitting recordings. One parameter:
        parabolic steps on J (`_fit_line`). Several: each its own a (`_fit_each`); where no
        run of that beats the nominal (the features far from linear in them: a mode moved
        by a quarter of its frequency), along the probe direction first and each one from
        there."""
        if len(e.params) == 1:
            return self._fit_line(e, screen, r0, seed)
        each = self._fit_each(e, screen, r0, seed)
        if each is not None:
            return each
        line = self._fit_line(e, screen, r0, seed)
        if line is None:
            return None
        self.log.append(f"{e.name}: fitted along the probe direction, then each parameter")
        refined = self._fit_each(e, screen, r0, seed, line)
        return line if refined is None or refined.fit_j >= line.fit_j else refined

    def _fit_line(self, e: Effect, screen: dict, r0: Residual, seed: int
                  ) -> Candidate | None:
        """All of e's parameters at one severity a: parabolic steps on J through the
        points known (a = 0: the nominal, a = 1: the probe)."""
        white = self.white
        pts = {0.0: r0, 1.0: Residual(r0.keys, r0.values + screen["d"], r0.weights)}
        a, j_next = float(np.clip(screen["a_linear"], e.lo, e.hi)), None
        for _ in range(FIT_STEPS):
            if self._left(1 + REPLICAS) < 1:
                self.log.append(f"{e.name}: the budget's runs are used; fit stopped")
                break
            j_best = min(v.chi(white) for v in pts.values())
            if any(abs(a - k) < 1e-3 * max(1.0, abs(a)) for k in pts) or (
                    j_next is not None and not self._worth(j_best, j_next, len(r0.values))):
                break
            g = self._gaps(self.fits, [e.sets(a)], seed)[0]
            if g is None:
                break
            pts[a] = self._res(self.fits, g, r0.keys)
            a, j_next = _parabola_min({k: v.chi(white) for k, v in pts.items()}, e.lo, e.hi)
        best = min(pts, key=lambda k: pts[k].chi(white))
        if best == 0.0:
            return None
        near = sorted(pts, key=lambda k: abs(k - best))[1]
        slope = (pts[best].values - pts[near].values) / (best - near)
        cov = self._covariance(slope[:, None], pts[best])
        sd_a = math.sqrt(cov[0, 0]) if np.isfinite(cov[0, 0]) else math.inf
        sd = {p: abs(q - n) * sd_a for p, (n, q) in e.params.items()}
        return Candidate((e.name,), e.sets(best), {e.name: best}, sd, pts[best].total(),
                         fit_j=pts[best].chi(white), jac=slope[:, None],
                         jac_params={p: abs(q - n) for p, (n, q) in e.params.items()},
                         cov=cov, res=pts[best])

    def _fit_each(self, e: Effect, screen: dict, r0: Residual, seed: int,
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
            runs = self._gaps(self.fits, [e.sets_each(u) for u in unit], seed)
            if any(g is None for g in runs):
                return None
            vals = [self._res(self.fits, g, r0.keys).values for g in runs]
            known = [(np.array([u.get(p, 0.0) for p in names]), v) for u, v in zip(unit, vals)]
            cols = [(v - r_start.values) / h for v, h in zip(vals, steps)]
            if start is None:
                cols.append(screen["d"] - np.sum(cols, axis=0))
                known.append((np.ones(len(names)), r0.values + screen["d"]))
            jac = np.column_stack(cols)
        return self._descend(e, a_start, r_start, jac, known, {}, seed,
                             FIT_STEPS if start is None else FIT_STEPS_EACH, r0)

    def _descend(self, e: Effect, a_start: np.ndarray, r_start: Residual, jac: np.ndarray,
                 known: list, base: dict, seed: int, steps: int, r0: Residual,
                 new_start: bool = False, joint: bool = False) -> Candidate | None:
        """Bounded least squares on the whitened features from `a_start` (one a per
        parameter of e, features r_start, Jacobian jac), then steps with the Jacobian
        updated by each run (Broyden; a level's in ln a once it is off neutral: a line's log
        level moves as ln a, and the first such step takes its secants to the `known` runs
        with the level on); a step predicted to gain less than STOP_CHI2 is not run (`joint`:
        the start is where fits made alone ended; STOP_JOINT, and it stops at the first step
        that does not gain). sd from the Jacobian and the scatter, inflated by the excess J.
        A parameter that moves no feature stays where it started. None: no run better than
        the start (`new_start`: the start is a run of this fit, a candidate itself)."""
        white, names = self.white, list(e.params)
        live = np.flatnonzero(np.sum(white[:, None] * jac ** 2, axis=0) > 1e-9 * max(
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
            if self._left(2 + REPLICAS if joint else 1 + REPLICAS) < 1:
                self.log.append(f"{e.name}: the budget's runs are used; fit stopped")
                break
            a0, rb = pts[best]
            now = level & (a0 > 1e-6)  # (a millionth of the probe: off)
            if np.any(now & ~logged):  # d/da -> d/d ln a there, and the secants to the
                jac = jac * np.where(now & ~logged, a0, 1.0)  # runs with the level on
                for ak, vk in sorted(known, key=lambda k: -float(np.sum((k[0] - a0) ** 2))):
                    if np.all(ak[now] > 0) and not np.allclose(ak, a0):
                        du = step_to(ak, a0, now)
                        jac = jac + np.outer(vk - rb.values - jac @ du, du) / float(du @ du)
            logged = now
            ulo = np.where(now, -3.0, lo - a0)
            uhi = step_to(hi, a0, now)
            if len(pts) == 1 and len(names) > 1 and np.all(level & (a0 <= 1e-6)):
                du = _level_first(jac, rb.values, white, ulo, uhi)
            else:
                du = lsq_linear(sw[:, None] * jac, -sw * rb.values, bounds=(ulo, uhi)).x
            j_next = float(np.mean(white * (rb.values + jac @ du) ** 2))  # (linear)
            a = np.clip(np.where(now, a0 * np.exp(du), a0 + du), lo, hi)
            if any(np.allclose(a, p, atol=1e-3) for p, _ in pts) or not self._worth(
                    rb.chi(white), j_next, len(rb.values), STOP_JOINT if joint else STOP_CHI2):
                break
            g = self._gaps(self.fits, [{**base, **e.sets_each({**fixed, **dict(zip(names, a))})}],
                           seed)[0]
            if g is None:
                self.log.append(f"{e.name}: a run failed ({self.sims.errors[-1]}); fit stopped")
                break
            r = self._res(self.fits, g, r0.keys)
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
        cov = self._covariance(jac, r)
        sd = {p: abs(e.params[p][1] - e.params[p][0]) * math.sqrt(max(cov[i, i], 0.0))
              for i, p in enumerate(names)}
        sets = {**base, **e.sets_each({**fixed, **dict(zip(names, a))})}
        return Candidate((e.name,), sets, {e.name: float(np.mean(a))}, sd, r.total(),
                         fit_j=r.chi(white), jac=jac, cov=cov, res=r,
                         jac_params={p: abs(e.params[p][1] - e.params[p][0]) for p in names})

    def _worth(self, j_now: float, j_next: float, n: int, least: float = STOP_CHI2) -> bool:
        """Whether a step predicted to take J from j_now to j_next is worth its run: it gains
        `least` of chi-square (the features' count times J), in units of the excess J the
        fit leaves (a move of half an sd of one parameter gains a quarter)."""
        return n * (j_now - j_next) / max(1.0, j_now / self.j_floor) >= least

    def _covariance(self, jac: np.ndarray, r: Residual) -> np.ndarray:
        """The fitted severities' covariance: the features' scatter through the Jacobian,
        inflated by the excess J the fit leaves, plus how far the tolerance replicas' changes
        of the features would move the fit (the nominal parameters are not known better)."""
        w = self.white
        info = jac.T @ (w[:, None] * jac)
        if not np.all(np.isfinite(info)) or np.allclose(info, 0):
            return np.full((jac.shape[1], jac.shape[1]), math.inf)
        inv = np.linalg.pinv(info)
        cov = inv * max(1.0, r.chi(w) / self.j_floor)
        for t in self.tol_fit:  # a replica's feature changes, as if they were the gap's
            da = inv @ (jac.T @ (w * t.values))
            cov = cov + np.outer(da, da) / len(self.tol_fit)
        return cov

    def _second(self, best: Candidate, ranking: list, r0: Residual, seed: int,
                cands: list[Candidate]) -> Candidate | None:
        """The effect that best explains what `best` leaves (predicted linearly from its
        screening probes), fitted jointly with it (`_fit_joint`)."""
        g = self._gaps(self.fits, [best.sets], seed)[0]
        r_a = self._res(self.fits, g, r0.keys)
        j_a, options = r_a.chi(self.white), []
        for s in ranking:
            if s["name"] in best.effects:
                continue
            e = s["effect"]
            if s.get("jac") is not None:  # two probes (signs flipped): their bounded fit
                change = s["jac"] @ _bounded_fit(s["jac"], r_a.values, self.white, e,
                                                 list(e.params))
            else:
                change = best_scale(r_a.values, s["d"], self.white, e.lo, e.hi) * s["d"]
            pred = Residual(r0.keys, r_a.values + change, r0.weights).chi(self.white)
            options.append((self._shrink_j(j_a, pred), s))
        if not options:
            return None
        gain, s = max(options, key=lambda o: o[0])
        self.log.append(f"second effect on {best.effects[-1]} (its J {j_a / self.j_floor:.1f} x "
                        f"floor): " + ", ".join(f"{o[1]['name']} {o[0]:.2f}" for o in
                                                sorted(options, key=lambda o: -o[0])[:3]))
        if gain < 0.25 or gain * (j_a - self.j_floor) < PAIR_CLOSES * self.j_floor:
            return None  # it would close too little of what is left, or less than a floor
        first = next(row["effect"] for row in ranking if row["name"] == best.effects[-1])
        alone = next((c for c in cands if c.effects == (s["name"],)), None)
        c = self._fit_joint(best, first, r_a, s, alone, r0, seed)
        if c is None or c.fit_j > j_a - 0.25 * (j_a - self.j_floor):
            return None
        return c

    def _fit_joint(self, best: Candidate, first: Effect, r_a: Residual, s: dict,
                   alone: Candidate | None, r0: Residual, seed: int) -> Candidate | None:
        """The second effect of s fitted together with the first one's parameters, from
        where each was fitted (`best`; the second's own fit `alone`, else neutral) with
        their Jacobians (the second's from its fit alone, its screening or a unit probe per
        parameter on top of `best`): the effects act on features of their own mostly, and
        the steps refine what they share. Where best's fit has no Jacobian per parameter
        (along its probe direction), its parameters stay as fitted, a base."""
        second = s["effect"]
        mine, theirs = _per_parameter(best, first), _per_parameter(alone, second)
        known, new_start = [], theirs is not None
        if theirs is not None:
            a2, jac2 = theirs
        elif len(second.params) == 1 or s.get("jac") is not None:
            a2 = np.zeros(len(second.params))
            jac2 = s["jac"] if s.get("jac") is not None else s["d"][:, None]
        else:  # a unit probe per parameter on top of best; the last: the screening's less
            unit = [{p: 1.0} for p in list(second.params)[:-1]]  # the others'
            runs = self._gaps(self.fits, [{**best.sets, **second.sets_each(u)} for u in unit],
                              seed)
            if any(g is None for g in runs):
                return None
            vals = [self._res(self.fits, g, r0.keys).values for g in runs]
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
            g = self._gaps(self.fits, [{**base, **e.sets_each(dict(zip(e.params, a_start)))}],
                           seed)[0]
            if g is None:
                return None
            r_start = self._res(self.fits, g, r0.keys)
        c = self._descend(e, a_start, r_start, jac, known, base, seed, FIT_STEPS, r0,
                          new_start, joint=True)
        if c is None:
            return None
        refitted = (first, second) if mine is not None else (second,)
        c.effects = (*best.effects, second.name)
        c.severity = {**best.severity, **{x.name: float(np.mean(x.severities(c.sets)))
                                          for x in refitted}}
        c.sigma = {**best.sigma, **c.sigma}
        return c

    def _verdict(self, cands, r0: Residual, h0: Residual, floor, h_floor, ranking) -> dict:
        j0, h_j0 = r0.chi(self.white), h0.chi(self.h_white)
        rows = []
        for c in cands:
            ok = bool(c.held_gaps)
            rows.append({
                "effects": list(c.effects), "parameters": c.sets, "sigma": c.sigma,
                "severity": c.severity, "fit_gap": c.fit_gap, "fit_J": c.fit_j,
                "fit_shrink_gap": shrink(r0.total(), c.fit_gap, floor),
                "fit_shrink": self._shrink_j(j0, c.fit_j),
                "held_gap": c.held_gaps[0] if ok else math.nan,
                "held_J": c.held_j if ok else math.nan,
                "held_shrink_gap": shrink(h0.total(), c.held_gaps[0], h_floor) if ok
                else math.nan,
                "held_shrink": self._shrink_j(h_j0, c.held_j, True) if ok else math.nan,
                "held_max_z": c.held_z, "held_where": c.held_where})
        order = sorted(range(len(rows)), key=lambda i: -np.nan_to_num(rows[i]["held_shrink"],
                                                                      nan=-9))
        named = [rows[i] for i in order if self._names(cands[i], j0, h_j0)]
        rows = [rows[i] for i in order]
        if named and len(named[0]["effects"]) > 1:  # a pair only if it beats its first alone
            single = [r for r in named if r["effects"] == named[0]["effects"][:1]]
            if single and named[0]["held_shrink"] < single[0]["held_shrink"] + PAIR_BEATS:
                named.remove(named[0])
        screen = [{"effect": s["name"], "predicted_shrink": s["predicted_shrink"],
                   "probe": s["probe"], "probe_J": s["probe_J"]} for s in ranking]
        if not named:
            return {"verdict": "unexplained", "causes": [], "candidates": rows,
                    "ranking": screen, "log": self.log}
        top = named[0]
        causes = list(top["effects"])
        # confusable effects that do as well are named with it, unless the held-out features
        # tell them apart: their chi-square difference (the features' count times the J
        # difference, deflated by the excess J the better one leaves) beyond SEPARATED
        excess = max(1.0, top["held_J"] / self.h_j_floor)
        for other in named[1:]:
            apart = len(h0.keys) * abs(other["held_J"] - top["held_J"]) / excess
            if len(other["effects"]) == 1 and len(causes) == 1 and apart < SEPARATED and \
                    abs(other["held_shrink"] - top["held_shrink"]) < CONFUSED and \
                    self._confusable(causes[0], other["effects"][0]):
                causes.append(other["effects"][0])
        if len(top["effects"]) == 1 and len(causes) > 1:  # "A or B": the held-out rides
            # cannot tell them apart; the one with fewer parameters first, its fit
            # reported (the simpler explanation)
            group = sorted((r for r in named if r["effects"][0] in causes and
                            len(r["effects"]) == 1), key=lambda r: len(r["sigma"]))
            top, causes = group[0], [r["effects"][0] for r in group]
        joined = " + ".join(causes) if len(top["effects"]) > 1 else " or ".join(causes)
        return {"verdict": joined, "causes": causes, "chosen": top, "candidates": rows,
                "ranking": screen, "log": self.log}

    def _confusable(self, a: str, b: str) -> bool:
        ca = self.catalogue.get(a, {}).get("confusable") or {}
        cb = self.catalogue.get(b, {}).get("confusable") or {}
        return b in ca or a in cb


def _jacobian(probes: list, changes: list[np.ndarray], n: int) -> np.ndarray:
    """The features' Jacobian in n severities from probes (their severity vectors) and the
    feature changes they made: least squares (exact for n probes; fewer: the minimum-norm
    one, which spreads a change over the parameters the probes moved together)."""
    a = np.array(probes, dtype=float)
    return np.column_stack(changes) @ np.linalg.pinv(a).T if len(changes) else \
        np.zeros((0, n))


def _per_parameter(c: Candidate | None, e: Effect) -> tuple[np.ndarray, np.ndarray] | None:
    """c's severity and Jacobian column per parameter of e (zeros for one c did not move;
    None: c has no Jacobian per parameter, as a fit along the probe direction)."""
    if c is None or c.jac is None or c.jac.shape[1] != len(c.jac_params):
        return None
    cols = list(c.jac_params)
    return e.severities(c.sets), np.column_stack(
        [c.jac[:, cols.index(p)] if p in cols else np.zeros(len(c.jac)) for p in e.params])


def _level_first(jac: np.ndarray, r: np.ndarray, white: np.ndarray, lo: np.ndarray,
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


def _bounded_fit(jac: np.ndarray, r0: np.ndarray, white: np.ndarray, e: Effect,
                 names: list[str]) -> np.ndarray:
    """The severities within each one's bounds minimising the whitened |r0 + jac a|^2."""
    sw = np.sqrt(white)
    lo = np.array([e.bounds[p][0] for p in names])
    hi = np.array([e.bounds[p][1] for p in names])
    return lsq_linear(sw[:, None] * jac, -sw * r0, bounds=(lo, hi)).x


def _left_z(before: Residual, after: Residual, white: np.ndarray) -> float:
    """The largest feature a candidate leaves, in scatters, among those it moved by a
    scatter or more: where it acts but does not explain (a feature it leaves as it was is a
    gap elsewhere, reported with the verdict, not held against it)."""
    za = np.sqrt(white) * np.abs(after.values)
    moved = np.abs(np.sqrt(white) * (after.values - before.values)) >= 1.0
    return float(za[moved].max()) if moved.any() else 0.0


def _parabola_min(pts: dict[float, float], lo: float, hi: float) -> tuple[float, float | None]:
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


def _where(r: Residual, white: np.ndarray, n: int = 5) -> list[dict]:
    """The features that carry the most of J, with their value and z (in scatters)."""
    share = white * r.values ** 2
    total = float(share.sum()) or 1.0
    idx = np.argsort(-share)[:n]
    return [{"where": list(r.keys[i]), "value": float(r.values[i]),
             "z": float(np.sqrt(white[i]) * abs(r.values[i])), "share": float(share[i] / total)}
            for i in idx]
