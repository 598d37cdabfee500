"""The thesis' sensitivity trends (4.2, Table 5) on Elevator 1, two seeds, as the study runs
them (`cosim.studies`: a ride top to bottom, max p2p at constant speed, thesis filters):
the speed trends by size (the issue's rule: within a factor 1.5 of the thesis' figure) and
the load trend by sign, each as the mean of the two seeds' paired changes (common random
numbers: seed s of either variant has the same noise); roller against sliding shoes (4.1.3,
Elevator 2: the same car on sliding shoes) by sign, and its lateral mechanism by size."""

from __future__ import annotations

import numpy as np
import pytest
from elevator_helpers import SPECS

SEEDS = (1, 2)
E1, E2 = "elevator1.yaml", "elevator2.yaml"  # Elevator 2: Elevator 1 on sliding shoes
VARIANTS = {"default": (E1, {}), "speed_0.63": (E1, {"constants.speed": 0.63}),
            "speed_1.75": (E1, {"constants.speed": 1.75, "constants.motor_version": 2}),
            "load_630": (E1, {"constants.load": 630}), "sliding": (E2, {})}
BAND = (40.0, 100.0)  # Hz: above the car's guided modes (5-12 Hz), below its floor mode


@pytest.fixture(scope="module")
def p2p():
    return measure()


def measure() -> dict[str, dict[int, dict[str, float]]]:
    """variant -> seed -> {axis: max p2p at constant speed, mg; "rms_x", "rms_y": the lateral
    accelerations' RMS in BAND at constant speed}."""
    from scipy.signal import welch

    from cosim.master.run import simulate_in_memory
    from cosim.rides.analysis import kinematics
    from cosim.rides.recording import ride_of
    from cosim.spec.load import load_spec
    from cosim.studies.runner import measures_of
    from cosim.studies.spec import ride_sets

    out: dict[str, dict[int, dict[str, float]]] = {}
    for name, (spec, sets) in VARIANTS.items():
        base = SPECS / spec
        ride, stop = ride_sets(load_spec(base, sets), "down", sets)
        for seed in SEEDS:
            res, _ = simulate_in_memory(base, overrides={**sets, **ride}, stop_time=stop,
                                        seed=seed)
            r = ride_of(res)
            m = measures_of(r, ["p2p"])
            got = out.setdefault(name, {})[seed] = {a: m[f"p2p_acc_{a}_constant_speed_mg"]
                                                    for a in "xyz"}
            t0, t1 = kinematics(r)["phases"]["constant_speed"]
            for a in "xy":
                f, p = welch(r.channels[f"acc_{a}"][(r.t > t0) & (r.t < t1)], fs=r.fs,
                             nperseg=1024)
                got[f"rms_{a}"] = float(np.sqrt(np.sum(p[(f >= BAND[0]) & (f < BAND[1])])))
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


def test_sliding_shoes_pass_the_rails_roughness_by_their_stiffness(p2p):
    """Roller (Elevator 1) -> sliding shoes (Elevator 2), 4.1.3: y and z lower on each seed
    (the thesis: by the softer y contact, 175 against 250 N/mm, and the stiffer floor, 96
    against 87 Hz). x higher is the thesis' too, by the stiffer x contact (325 N/mm); the max
    p2p's seed-to-seed spread (3 mg on the study's six rides) is as large as that change, so
    its mechanism is checked instead: above the guided modes the car follows the shoes'
    forces as a mass (a = F / m), and the roughness' force through a contact goes as its
    stiffness, so the lateral RMS in 40-100 Hz is in the ratio of the stiffnesses (1.30 in x,
    0.70 in y; 2 % allowed for the modes' (f_n / f)^2 tail and the rails' share)."""
    for s in SEEDS:
        for axis in "yz":
            assert p2p["sliding"][s][axis] < p2p["default"][s][axis], (s, axis)
        for axis, k in (("x", 325.0 / 250.0), ("y", 175.0 / 250.0)):
            ratio = p2p["sliding"][s][f"rms_{axis}"] / p2p["default"][s][f"rms_{axis}"]
            assert ratio == pytest.approx(k, rel=0.02), (s, axis, ratio)
