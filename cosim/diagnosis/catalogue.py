"""The catalogue of unmodelled effects (`system_specs/effects.yaml`), read and checked."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim.diagnosis.thresholds import THRESHOLDS
from cosim.errors import UserError
from cosim.resources import CATALOGUE
from cosim.spec.yamlsrc import YamlError, load_yaml, plain

_KEYS = {"what", "status", "parameters", "signature", "observability", "confusable"}
STATUS = ("in the FMUs", "to build")
RIDES = ("normal ride", "buffer run", "emergency stop", "brake test")  # `rides:`, optional
# `channels:` (an effect in the FMUs): where it can show, of a recording's channels
CHANNELS = ("acc_x", "acc_y", "acc_z", "motor_torque", "position", "velocity")


def load_catalogue(path: Path = CATALOGUE) -> dict[str, dict]:
    """Effects by name; every problem (file, line, key) at once."""
    try:
        data = load_yaml(path)
    except YamlError as exc:
        raise UserError(str(exc)) from None
    if not isinstance(data, dict) or not isinstance(data.get("effects"), dict):
        raise UserError(f"{path}: expected a mapping with `effects:`")
    problems = []
    effects = data["effects"]
    for name, e in effects.items():
        where = effects.where(name)
        if not isinstance(e, dict):
            problems.append(f"{where}: effects.{name}: expected a mapping")
            continue
        missing = _KEYS - set(e)
        if missing:
            problems.append(f"{where}: effects.{name}: missing {', '.join(sorted(missing))}")
        if e.get("status") not in STATUS:
            problems.append(f"{where}: effects.{name}.status: {e.get('status')!r} (valid: "
                            f"{', '.join(STATUS)})")
        chans = e.get("channels")
        if e.get("status") == "in the FMUs" and (not isinstance(chans, list) or not chans or
                                                 not set(chans) <= set(CHANNELS)):
            problems.append(f"{where}: effects.{name}.channels: {chans!r} (valid: a list of "
                            f"the channels it can show in, of {', '.join(CHANNELS)})")
        bad = [r for r in e.get("rides") or RIDES if r not in RIDES]
        if bad:
            problems.append(f"{where}: effects.{name}.rides: {bad} (valid: "
                            f"{', '.join(RIDES)}; left out: all of them)")
        for other in e.get("confusable") or {}:
            if other not in effects:
                problems.append(f"{where}: effects.{name}.confusable: no effect {other!r}")
    if problems:
        raise UserError("\n".join(problems))
    return plain(effects)


def load_tolerances(path: Path = CATALOGUE) -> dict[str, float]:
    """The nominal model's parameter tolerances (relative, 1 sd) by spec parameter."""
    data = plain(load_yaml(path)).get("tolerances") or {}
    bad = [f"{path}: tolerances.{k}: {v!r} (valid: a number in (0, 0.5), a relative sd)"
           for k, v in data.items() if not isinstance(v, (int, float)) or not 0 < v < 0.5]
    if bad:
        raise UserError("\n".join(bad))
    return {k: float(v) for k, v in data.items()}


def confusable_class(catalogue: dict, name: str) -> frozenset:
    """The effect with every effect the catalogue calls confusable with it (either way)."""
    mates = {name, *(catalogue.get(name, {}).get("confusable") or {})}
    mates |= {o for o, f in catalogue.items() if name in (f.get("confusable") or {})}
    return frozenset(m for m in mates if m in catalogue)


def confusable_classes(catalogue: dict) -> dict[str, frozenset]:
    """Each effect's confusable class (`confusable_class`), by name."""
    return {name: confusable_class(catalogue, name) for name in catalogue}


def confusable(catalogue: dict, a: str, b: str) -> bool:
    """Whether the catalogue calls a and b confusable (either way)."""
    return b in confusable_class(catalogue, a)


# -- the catalogue as fit spaces -------------------------------------------------------------
@dataclass
class Effect:
    """One effect as a fit space: its continuous parameters, each moved from neutral towards
    its probe by a severity a (a = 1: the probe), within the bounds."""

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

    def mirrored(self) -> Effect:
        """The same effect probed on the other side of neutral, as far (its a = -a here)."""
        return Effect(self.name, {p: (n, 2.0 * n - q) for p, (n, q) in self.params.items()},
                      -self.hi, -self.lo, self.fixed, self.confusable,
                      {p: (-b, -a) for p, (a, b) in self.bounds.items()})

    def sets_each(self, a: dict[str, float]) -> dict[str, float]:
        """Each parameter at its own a (those not given at neutral)."""
        return {**self.fixed, **{p: float(n + a.get(p, 0.0) * (q - n))  # not numpy's repr
                                 for p, (n, q) in self.params.items()}}


def _room(neutral: float, bound: float) -> float:
    """How far a bound lies from neutral: as a ratio (its ln) for a positive parameter, a
    stiffness or a mass, whose departures are factors; otherwise as a difference."""
    if neutral > 0 and bound > 0:
        return abs(math.log(bound / neutral))
    return abs(bound - neutral)


def _discrete(p: dict) -> bool:
    return isinstance(p["neutral"], int) and all(isinstance(b, int) for b in p["bounds"])


def located(e: dict, where: dict | None) -> dict[str, float]:
    """The `located:` parameters of an effect from what `cosim.diagnosis.position` fitted for
    it (`where`: its row, None or {}: the middle of the bounds and the first channel, a
    height no ride passes: no position was fitted, so the effect screens as nothing)."""
    out = {}
    fitted = (where or {}).get("parameters") or {}
    for pname, p in (e.get("parameters") or {}).items():
        kind = p.get("located")
        lo, hi = (float(b) for b in p["bounds"])
        if kind == "height":
            out[pname] = float(fitted.get(pname, 0.5 * (lo + hi)))
        elif kind == "channel":
            out[pname] = fitted.get(pname, 1)
    return out


def effects_from(catalogue: dict, spec, exclude: set[str], where: dict,
                 rides: set[str] | None = None, probe: float = THRESHOLDS.probe
                 ) -> list[Effect]:
    """One fit space per effect: its continuous parameters moved together from neutral
    towards the probe (`probe` of the way to the upper bound; an effect of one parameter
    inside its bounds, which gets no sign-flipped second probe, towards the bound with more
    room, `_room`: the catalogue's bounds reach further where it expects larger
    departures, a rope's or a mount's stiffness lost with wear); discrete ones stay neutral, and
    `located:` ones are set from the positions fitted (`where`: effect -> its
    `position.fit_passes` row; `located`), whose signed size sets the probe's side (the
    gap's features, levels and RMS, do not know a step's sign; the residual's time course
    does). `rides`: the kinds of
    ride recorded (an effect whose `rides:` has none of them is left out)."""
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
            if p.get("located"):
                fixed[pname] = located(e, (where or {}).get(name))[pname]
            elif _discrete(p):
                continue
            elif lo <= float(neutral) <= hi:
                params[pname] = (float(neutral), float(neutral) + probe * (hi - float(neutral))
                                 if hi > float(neutral) else float(neutral) - probe *
                                 (float(neutral) - lo), lo, hi)
        else:
            if not params:
                continue
            towards = ((where or {}).get(name) or {}).get("towards") or {}
            if len(params) == 1:  # one chance: towards the side with more room, or the
                (pname, (n, q, lo, hi)), = params.items()  # side a position's fit found
                below = towards[pname] < n if pname in towards else \
                    _room(n, lo) > _room(n, hi)
                if lo < n < hi and below:
                    params[pname] = (n, n - probe * (n - lo), lo, hi)
            each = {k: tuple(sorted(((lo - n) / (q - n), (hi - n) / (q - n))))
                    for k, (n, q, lo, hi) in params.items()}
            a_lo, a_hi = max(b[0] for b in each.values()), min(b[1] for b in each.values())
            out.append(Effect(name, {k: (v[0], v[1]) for k, v in params.items()}, a_lo, a_hi,
                              fixed, tuple(e.get("confusable") or ()), each))
    return out
