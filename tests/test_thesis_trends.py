"""The thesis' sensitivity trends (4.2, Table 5) on Elevator 1, two seeds, as the study runs
them (`cosim.studies`: a ride top to bottom, max p2p at constant speed, thesis filters):
the speed trends by size (the issue's rule: within a factor 1.5 of the thesis' figure) and
the load trend by sign, each as the mean of the two seeds' paired changes (common random
numbers: seed s of either variant has the same noise)."""

from __future__ import annotations

import numpy as np
import pytest
from elevator_helpers import SPECS

SEEDS = (1, 2)
VARIANTS = {"default": {}, "speed_0.63": {"constants.speed": 0.63},
            "speed_1.75": {"constants.speed": 1.75, "constants.motor_version": 2},
            "load_630": {"constants.load": 630}}


@pytest.fixture(scope="module")
def p2p():
    return measure()


def measure() -> dict[str, dict[int, dict[str, float]]]:
    """variant -> seed -> {axis: max p2p at constant speed, mg}."""
    from cosim.master.run import simulate_in_memory
    from cosim.rides.recording import ride_of
    from cosim.spec.load import load_spec
    from cosim.studies.runner import measures_of
    from cosim.studies.spec import ride_sets

    base = SPECS / "elevator1.yaml"
    out: dict[str, dict[int, dict[str, float]]] = {}
    for name, sets in VARIANTS.items():
        ride, stop = ride_sets(load_spec(base, sets), "down", sets)
        for seed in SEEDS:
            res, _ = simulate_in_memory(base, overrides={**sets, **ride}, stop_time=stop,
                                        seed=seed)
            m = measures_of(ride_of(res), ["p2p"])
            out.setdefault(name, {})[seed] = {a: m[f"p2p_acc_{a}_constant_speed_mg"]
                                              for a in "xyz"}
    return out


def _ratio(p2p, variant: str, axis: str) -> float:
    return float(np.mean([p2p[variant][s][axis] / p2p["default"][s][axis] for s in SEEDS]))


def test_lateral_falls_by_half_at_0_63_m_s(p2p):
    """1 -> 0.63 m/s: lateral p2p -50 % or more (4.2): a ratio of 0.5 or less, within 1.5x
    of -50 %: 0.25 to 0.67. (The excitation's v^1.5 alone gives 0.50.)"""
    for axis in "xy":
        assert 0.25 <= _ratio(p2p, "speed_0.63", axis) <= 1 - 0.5 / 1.5, axis


def test_lateral_grows_2_5_times_at_1_75_m_s(p2p):
    """1 -> 1.75 m/s: lateral p2p about 2.5x (4.2): within 1.5x, 1.67x to 3.75x."""
    for axis in "xy":
        assert 2.5 / 1.5 <= _ratio(p2p, "speed_1.75", axis) <= 2.5 * 1.5, axis


def test_more_load_falls_in_every_axis(p2p):
    """80 -> 630 kg (roller shoes): p2p falls in every axis (4.2) on both seeds' mean; the
    vertical by more than the two seeds' difference (the body's force on 1.65x the mass)."""
    change = {a: [p2p["load_630"][s][a] - p2p["default"][s][a] for s in SEEDS] for a in "xyz"}
    for axis, d in change.items():
        assert np.mean(d) < 0.0, (axis, d)
    assert -np.mean(change["z"]) > abs(change["z"][0] - change["z"][1]), change["z"]
