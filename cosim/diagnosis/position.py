"""Positions fitted: where along the shaft an effect that acts at one rail height lies (a
rail joint's step), from the recordings' lateral residual at every shoe pass.

A step at rail height H meets each level of guide shoes when the car's floor is at H minus
that level's height over the floor (the catalogue's `locate: shoes`): the top shoes first
going up, the bottom ones first going down, in any phase of the ride. The car's lateral
response to a step in its rail is linear in the step's size and, for a jump in offset, the
same at any speed (the shoe's spring takes the jump, the rail has no slope to feel), so
each pass adds one template: the model's own response, from one run of each fitting
recording with a step at a height both of its shoe levels pass (`template_height`). The
residual r(t) (recording minus the nominal run, band-passed) is fitted as a sum of the
templates placed at the pass times of a trial height, one size for all: the height whose
fit explains the most of r, over a 1 cm grid of every height a shoe passes in the rides
(a profile least squares: the size in closed form at each height). Its sd: the same fit
on the nominal's noise replicas with the fitted step added (each a recording of the model
with other noise), the RMS of their heights about the fit's.

`fit_passes` runs the templates (one run per fitting recording, with the budget); the rest is
plain numpy.
Preconditions: the nominal stage ran (its runs and replicas are in the cache); the
recordings' rides are of one direction each (a floor-to-floor ride).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import butter, sosfiltfilt

from cosim.diagnosis.residual import Residual
from cosim.diagnosis.significance import channel_of, every_group
from cosim.gap.metric import part_span
from cosim.spec.expr import evaluate

LATERAL = ("acc_x", "acc_y")

BAND = (0.3, 30.0)  # Hz: the car's lateral modes on its shoes (3-15 Hz) with an octave's
# margin; below, the ride's own kinematics, above, the rolling noise and the floor
FS = 200.0  # Hz: the fit's grid, 6.7x the band's top
WINDOW = (-0.1, 1.5)  # s about a pass: 6 % damping at 5 Hz leaves 10 % of the response at
# 1.2 s; before the pass, the band-pass filter's zero-phase spread
GRID = 0.01  # m: the trial heights' spacing, 10 ms of travel at 1 m/s (about a fifth of the
# 5.5 Hz lateral mode's quarter period, so the fit's peak is resolved); refined by a parabola


@dataclass(frozen=True)
class PassFit:
    """A fitted rail height: the height (m), its sd, the step's size there (m, least
    squares), the axis, the shoe passes the fit saw and the share of the band-passed
    residual's energy over the fitting rides the step explains."""

    height: float
    sd: float
    size: float
    axis: str
    passes: int
    explained: float

    def row(self) -> dict:
        return {"height": self.height, "sd": self.sd, "size": self.size, "axis": self.axis,
                "passes": self.passes, "explained": self.explained}


def shoe_levels(locate: dict, spec) -> list[float]:
    """The shoe levels' heights over the car's floor (m), from the catalogue's `locate:
    shoes` (expressions over the component's parameters)."""
    comp = spec.components.get(locate.get("component", ""))
    names = {k: float(v) for k, v in (comp.parameters if comp else {}).items()
             if isinstance(v, (int, float)) and not isinstance(v, bool)}
    return [float(evaluate(str(x), names)) for x in locate.get("shoes") or []]


def band(ride, axis: str, grid: np.ndarray) -> np.ndarray:
    """`axis` of a ride band-passed (`BAND`, zero phase, at the ride's own rate; a slow
    recording's to 0.4 of its rate) on `grid`."""
    sos = butter(4, (BAND[0], min(BAND[1], 0.4 * ride.fs)), btype="band", fs=ride.fs,
                 output="sos")
    return np.interp(grid, ride.t, sosfiltfilt(sos, ride[axis]))


def pass_times(t: np.ndarray, position: np.ndarray, floors: np.ndarray) -> np.ndarray:
    """When the car's floor passes each of `floors` (NaN where it does not in this ride):
    the position made monotone along the ride's direction (a creep back of a few mm as the
    brake opens is not a second pass)."""
    down = position[-1] < position[0]
    s = np.maximum.accumulate(-position if down else position)
    target = -floors if down else floors
    out = np.interp(target, s, t)
    return np.where((target > s[0]) & (target < s[-1]), out, np.nan)


def template_height(position: np.ndarray, levels: list[float]) -> float:
    """A rail height every shoe level passes in this ride (the middle of where they all
    do), or, for a ride shorter than the levels' spread, the middle of the ride for the
    lowest level."""
    lo, hi = float(np.min(position)), float(np.max(position))
    a, b = lo + max(levels), hi + min(levels)
    return 0.5 * (a + b) if b > a else 0.5 * (lo + hi) + min(levels)


class Templates:
    """The model's response to a unit step at one shoe level, per fitting recording."""

    def __init__(self, grid: np.ndarray, t_pass: np.ndarray, response: np.ndarray):
        """`response`: the run's change per metre of step on `grid`; `t_pass`: when each
        shoe level passed the template's step in it (NaN: not in this ride)."""
        self.tau = np.arange(WINDOW[0], WINDOW[1], 1.0 / FS)
        self.shapes: list[np.ndarray | None] = []
        for tp in t_pass:
            if not math.isfinite(tp):
                self.shapes.append(None)
                continue
            shape = np.interp(tp + self.tau, grid, response, left=0.0, right=0.0)
            others = [x for x in t_pass if math.isfinite(x) and x != tp]
            if others:  # the other level's pass cut off: its response is not this one's
                gap = min(abs(x - tp) for x in others)
                shape = np.where(self.tau < gap + WINDOW[0], shape, 0.0)
            self.shapes.append(shape)


def _placed(grid: np.ndarray, shape: np.ndarray, tau: np.ndarray, tp: float
            ) -> tuple[np.ndarray, np.ndarray]:
    """The grid's indices a pass at tp covers and the template's values there."""
    i0 = int(np.searchsorted(grid, tp + tau[0]))
    i1 = int(np.searchsorted(grid, tp + tau[-1]))
    idx = np.arange(i0, i1)
    return idx, np.interp(grid[idx] - tp, tau, shape)


def _placements(ride: dict, tps) -> list[tuple[np.ndarray, np.ndarray]]:
    """Each shoe level's template placed at its pass time `tps` (NaN: no pass): the grid's
    indices it covers and its values there."""
    tpl, out = ride["templates"], []
    for tp, shape in zip(tps, tpl.shapes):
        if math.isfinite(tp) and shape is not None:
            idx, m = _placed(ride["t"], shape, tpl.tau, tp)
            if len(idx):
                out.append((idx, m))
    return out


def profile(heights: np.ndarray, rides: list[dict], levels: list[float]
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per trial height: the energy the best step explains, its size, and the shoe passes;
    each ride a dict of its grid t, residual r, floor position and `Templates`."""
    floors = heights[:, None] - np.asarray(levels)[None, :]
    passes = [pass_times(rd["t"], rd["position"], floors.ravel()).reshape(floors.shape)
              for rd in rides]  # every trial height's pass times at once, per ride
    gain, size, seen = np.zeros(len(heights)), np.zeros(len(heights)), np.zeros(len(heights))
    for k in range(len(heights)):
        rm = mm = 0.0
        n = 0
        for ride, tps in zip(rides, passes):
            for idx, m in _placements(ride, tps[k]):
                rm += float(ride["r"][idx] @ m)
                mm += float(m @ m)
                n += 1
        if mm > 0:
            gain[k], size[k], seen[k] = rm * rm / mm, rm / mm, n
    return gain, size, seen


def best(heights: np.ndarray, gain: np.ndarray) -> float:
    """The height of the largest gain, refined by a parabola through its neighbours."""
    k = int(np.argmax(gain))
    if 0 < k < len(heights) - 1:
        a, b, c = gain[k - 1], gain[k], gain[k + 1]
        den = a - 2 * b + c
        if den < 0:
            return float(heights[k] + 0.5 * (a - c) / den * (heights[1] - heights[0]))
    return float(heights[k])


def with_step(rides: list[dict], levels: list[float], h: float, size: float) -> list[dict]:
    """The rides' residuals replaced by `size` x the templates placed at height h (added
    to each ride's `noise`, a replica's residual)."""
    out = []
    for ride in rides:
        r = ride["noise"].copy()
        for idx, m in _placements(ride, pass_times(ride["t"], ride["position"],
                                                   h - np.asarray(levels))):
            r[idx] += size * m
        out.append({**ride, "r": r})
    return out


def fit(rides: list[dict], levels: list[float], lo: float, hi: float, axis: str,
        replicas: list[list[dict]]) -> PassFit | None:
    """The rail height over [lo, hi] whose step explains the most of the rides' residuals;
    its sd from `replicas` (the same rides with other noise in `noise`)."""
    heights = np.arange(lo, hi + GRID, GRID)
    if len(heights) < 3:
        return None
    gain, size, seen = profile(heights, rides, levels)
    if not gain.any():
        return None
    h = best(heights, gain)
    k = int(np.argmin(np.abs(heights - h)))
    energy = sum(float(np.sum(rd["r"] ** 2)) for rd in rides) or 1.0
    spread = []
    for noise in replicas:  # over every height: where noise makes a peak that rivals the
        # step's, a replica lands on it, and the sd says the height is ambiguous
        g, _, _ = profile(heights, with_step(noise, levels, h, float(size[k])), levels)
        if g.any():
            spread.append(best(heights, g) - h)
    sd = math.sqrt(float(np.mean(np.square(spread)))) if spread else math.inf
    return PassFit(h, max(sd, 0.5 * GRID), float(size[k]), axis, int(seen[k]),
                   float(gain[k]) / energy)


def lateral_axis(base, t) -> str | None:
    """The lateral channel with the least p among the fitting recordings' groups of a
    channel, one of its phases or one of its measures (`significance`; a step's ringing
    lies in the phase its shoes pass it: a 0.29 mm step at 8.05 m, seed 426390047 case 10,
    passed acc_y's phase and measure groups, not the whole channel's, and was "unexplained"
    with no height fitted), over the features a moving car makes (a standstill's mean left
    out: a step the car passes cannot move it, a tilted sensor does, and a rail height
    fitted to a tilt's gap cost a run a pair needed: seed 777, case 35, development), where
    it passes the significance's false-alarm rate over all the groups looked at; None
    where no lateral channel carries a gap (a rail step shows only laterally, and a fit of
    noise would place it anywhere)."""
    keep = np.array([k[3] != "mean" for k in base.r0.keys])
    if not keep.any():
        return None

    def part(r):
        return Residual([k for k, m in zip(r.keys, keep) if m], r.values[keep],
                        r.weights[keep])

    found = every_group(part(base.r0), base.white[keep], [part(d) for d in base.tol_fit])
    lateral = [x for x in found if x.family != "rides" and channel_of(x) in LATERAL]
    if not lateral:
        return None
    top = min(lateral, key=lambda x: x.p)
    return top.group[1] if top.p * len(found) < t.false_alarm else None


def fit_passes(runs, base, catalogue: dict, exclude: set[str]) -> dict[str, dict]:
    """Each catalogue effect with `locate: shoes` (not excluded): its height fitted on the
    fitting recordings (one template run each), as {effect: PassFit.row() and the located
    parameters' values}; none where no lateral channel carries a gap."""
    todo = {n: e for n, e in catalogue.items() if n not in exclude and
            e.get("status") == "in the FMUs" and (e.get("locate") or {}).get("shoes")}
    if not todo:
        return {}
    axis = lateral_axis(base, runs.t)
    if axis is None:
        runs.log.append("positions: no lateral channel carries a gap; no rail height fitted")
        return {}
    out = {}
    for name, e in todo.items():
        got = _fit_one(runs, name, e, axis)
        if got is not None:
            out[name] = got
    return out


def _fit_one(runs, name: str, e: dict, axis: str) -> dict | None:
    locate, params = e["locate"], e["parameters"]
    levels = shoe_levels(locate, runs.spec)
    h_par = next(p for p, v in params.items() if v.get("located") == "height")
    c_par = next((p for p, v in params.items() if v.get("located") == "channel"), None)
    s_par, s = next((p, v) for p, v in params.items() if not v.get("located"))
    probe = float(s["neutral"]) + runs.t.probe * (float(s["bounds"][1]) - float(s["neutral"]))
    channel = (locate.get("channel") or {}).get(axis, 1)
    fits, seed = runs.fits, runs.seed
    noms = runs.sims.rides([(r, {}, seed) for r in fits])
    sets = [{h_par: template_height(n["position"], levels), s_par: probe,
             **({c_par: channel} if c_par else {})} for n in noms]
    probes = runs.sims.rides([(r, st, seed) for r, st in zip(fits, sets)])
    reps = [runs.sims.rides([(r, {}, seed + k) for r in fits])
            for k in range(1, runs.t.replicas + 1)]
    rides, replicas = [], [[] for _ in reps]
    for i, (rec, nom, pr) in enumerate(zip(fits, noms, probes)):
        if nom is None or pr is None or not nom.has("position"):
            continue
        t0, t1 = part_span(rec.ride, rec.part)
        grid = np.arange(max(t0, nom.t[0]), min(t1, nom.t[-1], rec.ride.t[-1]), 1.0 / FS)
        if len(grid) < FS:
            continue
        b_nom = band(nom, axis, grid)
        pos = np.interp(grid, nom.t, nom["position"])
        tp = pass_times(grid, pos, sets[i][h_par] - np.asarray(levels))
        tpl = Templates(grid, tp, (band(pr, axis, grid) - b_nom) / probe)
        ride = {"t": grid, "position": pos, "templates": tpl,
                "r": band(rec.ride, axis, grid) - b_nom}
        rides.append(ride)
        for k, rep in enumerate(reps):
            if rep[i] is not None:
                replicas[k].append({**ride, "noise": band(rep[i], axis, grid) - b_nom})
    if not rides:
        return None
    lo_b, hi_b = (float(x) for x in params[h_par]["bounds"])
    lo = max(lo_b, min(float(np.min(r["position"])) for r in rides) + min(levels))
    hi = min(hi_b, max(float(np.max(r["position"])) for r in rides) + max(levels))
    got = fit(rides, levels, lo, hi, axis, [x for x in replicas if len(x) == len(rides)])
    if got is None:
        return None
    runs.log.append(f"{name}: rail height fitted {got.height:.3f} +- {got.sd:.3f} m from "
                    f"{got.passes} shoe passes in {axis} (step {got.size * 1e3:+.2f} mm, "
                    f"{got.explained:.0%} of the band's residual energy)")
    return {**got.row(), "parameters": {h_par: got.height,
                                        **({c_par: channel} if c_par else {})},
            "towards": {s_par: got.size}}


__all__ = ["PassFit", "best", "fit", "fit_passes", "lateral_axis", "pass_times", "profile",
           "shoe_levels", "template_height"]
