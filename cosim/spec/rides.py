"""The rides an elevator spec can make: the landings its controller serves, the overrides
that make it ride from one landing to another, and how long such a ride takes."""

from __future__ import annotations

from collections.abc import Mapping

from cosim.errors import UserError

PROFILE = ("speed", "acceleration", "jerk")
STANDSTILL_S = 6.0  # a ride's run: 3 s of standstill before the brake lifts and after it drops


def landings_of(spec) -> list[float] | None:
    """The landing heights the spec's controller serves (space or comma separated), or
    None (no controller with landings)."""
    ctrl = spec.components.get("controller") if spec is not None else None
    if ctrl is None or "landings" not in ctrl.parameters:
        return None
    return [float(x) for x in str(ctrl.parameters["landings"]).replace(",", " ").split()]


def ride_overrides(spec, start: int, target: int) -> dict[str, object]:
    """The overrides that make the spec ride from landing `start` to `target` (1-based):
    the controller's floors, the car and the ropes at the start landing."""
    floors = landings_of(spec)
    if not floors or not (1 <= start <= len(floors) and 1 <= target <= len(floors)):
        raise UserError(f"{spec.file}: a ride {start} -> {target} needs a controller with "
                        f"landings 1..{len(floors or [])} (its `landings:`)")
    x0 = floors[start - 1]
    return {"controller.start_floor": start, "controller.target_floor": target,
            "car.initial_position": float(x0), "hoisting.initial_position": float(x0)}


def ride_time(spec, distance: float, profile: Mapping[str, float] | None = None) -> float:
    """The run a ride of `distance` m needs: the S-curve's time at the profile (the
    controller's speed, acceleration and jerk; `profile` wins) plus STANDSTILL_S."""
    ctrl = spec.components.get("controller")
    given = dict(profile or {})
    v, a, j = (float(given[k]) if k in given else _profile(spec, ctrl, k) for k in PROFILE)
    return distance / v + v / a + a / j + STANDSTILL_S


def _profile(spec, ctrl, key: str) -> float:
    value = (ctrl.parameters if ctrl is not None else {}).get(key, spec.constants.get(key))
    if not isinstance(value, (int, float)) or isinstance(value, bool) or value <= 0:
        raise UserError(f"{spec.file}: the controller's {key} (or constants.{key}) is needed "
                        "for a ride's time (valid: a positive number)")
    return float(value)
