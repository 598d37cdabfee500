"""A recorded ride reproduced by the model: the overrides that make the spec run it (floors,
load, profile from the recording's sidecar), the two rides put on one clock, and the
recording's sensor noise (beyond the model's) estimated and added to a simulated ride."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
from scipy.signal import welch
from scipy.stats import chi2

from cosim.errors import GapError
from cosim.rides.analysis import AXES, kinematics
from cosim.rides.recording import Ride
from cosim.spec.load import load_spec
from cosim.spec.rides import PROFILE, landings_of, ride_overrides, ride_time


def landings(spec) -> list[float]:
    floors = landings_of(spec)
    if not floors:
        raise GapError(f"{spec.file}: the spec has no controller with landings: it cannot "
                       "reproduce a ride")
    return floors


def reproduction(spec_path: Path, ride: Ride, sets: Mapping[str, object]
                 ) -> tuple[dict[str, object], list[str], float]:
    """The overrides that make the spec run the recorded ride (`sets`, the user's, win over
    the sidecar's), warnings, the stop time."""
    spec = load_spec(spec_path)
    floors = landings(spec)
    side = ride.meta or {}
    warnings_: list[str] = []
    named = side.get("elevator")
    if named and named != spec.name:
        warnings_.append(f"the recording's sidecar names elevator {named!r}; the spec given is "
                         f"{spec.name!r} ({spec.file.name}): the spec is used")
    run = side.get("run") or {}
    warnings: list[str] = warnings_
    wanted: dict[str, object] = {}
    f0, f1 = run.get("from_floor"), run.get("to_floor")
    if f0 is None or f1 is None:
        raise GapError("the recording's sidecar gives no run.from_floor / run.to_floor: "
                       "the model cannot know which ride to simulate")
    for f in (f0, f1):
        if not isinstance(f, int) or not 1 <= f <= len(floors):
            raise GapError(f"run floors {f0} -> {f1}: the spec {spec.file.name} has floors "
                           f"1..{len(floors)} (the run is outside its shaft)")
    want_dir = "up" if f1 > f0 else "down"
    if ride.direction in ("up", "down") and ride.direction != want_dir:
        raise GapError(f"run.direction {ride.direction} but floors {f0} -> {f1} go {want_dir}")
    wanted.update(ride_overrides(spec, f0, f1))
    if side.get("load_kg") is not None:
        wanted["constants.load"] = float(side["load_kg"])
    prof = side.get("profile") or {}
    for k in PROFILE:
        if k in prof:
            wanted[f"constants.{k}"] = float(prof[k])
    given = dict(sets)
    for key, value in wanted.items():
        if key in given and given[key] != value:
            warnings.append(f"--set {key}={given[key]!r} wins over the sidecar's {value!r}")
    merged = {**wanted, **given}
    profile = {k: merged[f"constants.{k}"] for k in PROFILE if f"constants.{k}" in merged}
    stop = ride_time(spec, abs(floors[f1 - 1] - floors[f0 - 1]), profile)
    return merged, warnings, stop


def align(measured: Ride, simulated: Ride) -> float:
    """The clock offset (s) to add to the simulation's time to match the recording: the
    moments the car passes 5 % of its top speed (a creep of a few mm/s as the brake opens
    would move the start of motion by tenths of a second)."""
    def going(ride: Ride) -> float:
        v = np.abs(kinematics(ride)["velocity"])
        return float(ride.t[int(np.argmax(v > 0.05 * v.max()))]) if v.max() > 0 else 0.0
    return going(measured) - going(simulated)


def shift(ride: Ride, offset: float) -> Ride:
    ride.t = ride.t + offset
    keep = ride.t >= 0
    ride.t = ride.t[keep]
    ride.channels = {k: v[keep] for k, v in ride.channels.items()}
    return ride


def sensor_noise(measured: Ride, sim: Ride) -> dict[str, float]:
    """Per axis, the white noise (sd, m/s^2) the recording has beyond the model at
    standstill before the ride: sensor and measuring chain, not the elevator. The median
    over frequency of the two spectra's difference: white noise lifts every bin alike, the
    car's own modes at standstill (a floor mode excited by the motor's noise) only a few,
    and their random level would swamp a difference of variances. A white noise's Welch
    bins scatter as chi-squared with nu degrees of freedom (Hann, half overlap, K segments:
    nu = 36 K^2 / (19 K - 1), 2 for one), whose median is below its mean (ln 2 of it for
    one segment): the median is divided by that ratio."""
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
        segments = 1 + (int(m.sum()) - n) // (n - n // 2)
        nu = 36.0 * segments ** 2 / (19.0 * segments - 1.0)
        extra = float(np.median(pm[:k] - ps[:k])) / (chi2.median(nu) / nu) \
            * 0.5 * measured.fs  # one-sided PSD
        if extra > 0:
            out[axis] = math.sqrt(extra)
    return out


def with_sensor_noise(sim: Ride, sd: Mapping[str, float], seed: int | Sequence[int]) -> Ride:
    """The simulated ride with white noise of these sd (m/s^2, per axis) added, drawn from
    `seed` (a recording's measuring chain on the model's sensor)."""
    rng = np.random.default_rng(seed)
    for axis, s in sd.items():
        sim.channels[axis] = sim.channels[axis] + rng.normal(0.0, s, len(sim.t))
    return sim
