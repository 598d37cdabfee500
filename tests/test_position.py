"""A rail step's height fitted from the residual at its shoe passes (`cosim.diagnosis.
position`), on rides of known content: the car's floor on an S-curve, the response to a step
a damped 5.5 Hz oscillation starting at each pass (what the car on its shoes does), white
noise beside it. The fit must find the height it was built with, in any phase of the ride,
with an sd that covers its error."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cosim.diagnosis.position import FS, Templates, fit, pass_times, template_height

LEVELS = [2.55, 0.05]  # top and bottom shoes over the floor (m), as Elevator 1's car


def s_curve(t, start, travel, v=1.0, a=0.5, j=0.64):
    """The floor's position of a jerk-limited ride from `start` by `travel` (signed)."""
    acc = np.zeros_like(t)
    tj, ta = a / j, v / a - a / j
    t1, t2 = tj, tj + ta
    t3 = t2 + tj
    cruise = (abs(travel) - v * t3) / v
    for k, ti in enumerate(t):
        u = ti - 1.0  # the ride starts at 1 s
        if u < 0:
            continue
        if u > 2 * t3 + cruise:
            break
        w = u if u < t3 else (2 * t3 + cruise - u if u > t3 + cruise else None)
        if w is None:
            continue
        sign = 1.0 if u < t3 else -1.0
        acc[k] = sign * (j * w if w < t1 else a if w < t2 else a - j * (w - t2))
    vel = np.cumsum(acc) / FS
    pos = np.cumsum(vel) / FS
    return start + math.copysign(1.0, travel) * pos


def response(t, t0):
    """A damped 5.5 Hz oscillation (6 %) from t0, per metre of step."""
    u = t - t0
    w = 2 * math.pi * 5.5
    return np.where(u >= 0, 300.0 * np.exp(-0.06 * w * u) * np.sin(w * u), 0.0)


def ride(start, travel, height, size, noise, seed):
    t = np.arange(0.0, 14.0, 1.0 / FS)
    pos = s_curve(t, start, travel)
    rng = np.random.default_rng(seed)
    r = noise * rng.standard_normal(len(t))
    for tp in pass_times(t, pos, height - np.asarray(LEVELS)):
        if math.isfinite(tp):
            r = r + size * response(t, tp)
    return t, pos, r


def rides_for(start, travel, height, size, noise=0.02, seed=1):
    t, pos, r = ride(start, travel, height, size, noise, seed)
    h_tpl = template_height(pos, LEVELS)
    tpl_passes = pass_times(t, pos, h_tpl - np.asarray(LEVELS))
    unit = sum(response(t, tp) for tp in tpl_passes if math.isfinite(tp))
    base = {"t": t, "position": pos, "templates": Templates(t, tpl_passes, unit)}
    reps = [[{**base, "noise": noise * np.random.default_rng(seed + k).standard_normal(len(t))}]
            for k in (11, 12, 13)]
    return [{**base, "r": r}], reps


def test_pass_times_follow_the_ride_and_ignore_a_creep_back():
    t = np.arange(0.0, 10.0, 0.01)
    pos = np.clip(8.0 - (t - 1.0), 2.0, 8.0)  # down from 8 m to 2 m at 1 m/s from 1 s
    pos[50:60] += 0.002  # the brake opens: a creep back up of 2 mm before the start
    got = pass_times(t, pos, np.array([5.0, 9.0, 1.0]))
    assert got[0] == pytest.approx(4.0, abs=0.01)
    assert math.isnan(got[1]) and math.isnan(got[2])


@pytest.mark.parametrize("start, travel, height, phase", [
    (6.0, -6.0, 5.40, "bottom shoes accelerating, top ones at constant speed"),
    (6.0, -6.0, 1.00, "bottom shoes decelerating, top ones never"),
    (6.0, -6.0, 3.70, "both at constant speed"),
    (0.0, 6.0, 3.20, "going up: top shoes accelerating"),
])
def test_the_height_is_found_in_any_phase(start, travel, height, phase):
    size = -4e-4
    rides, reps = rides_for(start, travel, height, size)
    lo = min(np.min(rides[0]["position"]) + min(LEVELS), 0.0)
    hi = np.max(rides[0]["position"]) + max(LEVELS)
    got = fit(rides, LEVELS, max(lo, 0.0), hi, "acc_y", reps)
    assert got is not None, phase
    # the step lifts the residual 120 mg against 2 mg of noise: centimetres would be a
    # fault of the search, not of the data; the sd must cover the error
    assert abs(got.height - height) <= max(2 * got.sd, 0.01), (phase, got)
    assert got.sd < 0.02, (phase, got)
    assert got.size == pytest.approx(size, rel=0.05), (phase, got)
    assert got.passes == (1 if height < 2.55 else 2), (phase, got)


def test_a_weak_step_in_noise_is_placed_with_an_sd_that_says_so():
    """A step whose response barely stands out of the noise (0.05 mm: 1.5 mg of response
    in 2 mg of noise a sample) is placed within 3 sd (three replicas: the sd's own error is
    large); one below it (0.01 mm) may land on a peak of the noise, and its sd then spans
    metres, not the centimetres of one replica's local scatter."""
    height = 4.2
    rides, reps = rides_for(6.0, -6.0, height, -5e-5, noise=0.02, seed=7)
    got = fit(rides, LEVELS, 0.0, 8.5, "acc_y", reps)
    assert got is not None and abs(got.height - height) <= 3 * got.sd < 1.0, got
    for seed in (5, 9):
        rides, reps = rides_for(6.0, -6.0, height, -1e-5, noise=0.02, seed=seed)
        got = fit(rides, LEVELS, 0.0, 8.5, "acc_y", reps)
        assert got is not None and got.sd > 0.5, got
