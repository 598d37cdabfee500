"""The gap metric (sim-to-real gap issue, first part): 0 for identical rides, a small floor
for two seeds of one model, and growing monotonically with an injected difference."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from elevator_helpers import run

from cosim.gap import gap
from cosim.recording import read_ride


@pytest.fixture(scope="module")
def two_seeds(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("gap")
    rides = []
    for seed in (1, 2):
        _, result = run(tmp, f"seed{seed}", quiet=False, experiment={"seed": seed})
        rides.append(read_ride(result.csv))
    return rides


def test_identical_rides_have_no_gap(two_seeds):
    a = two_seeds[0]
    g = gap(a, copy.deepcopy(a))
    assert g.total == 0.0 and len(g.features) > 100


def test_floor_and_monotonic_growth(two_seeds):
    a, b = two_seeds
    floor = gap(a, b).total
    assert 0.0 < floor < 0.3
    # inject a 37.45 Hz line (the supply frequency) into b's vertical acceleration
    totals = []
    for amp_mg in (0.0, 5.0, 20.0, 80.0):
        c = copy.deepcopy(b)
        c.channels["acc_z"] = c["acc_z"] + amp_mg * 9.80665e-3 * np.sin(
            2 * np.pi * 37.45 * c.t)
        totals.append(gap(a, c).total)
    assert totals[0] == pytest.approx(floor)
    assert all(y > x for x, y in zip(totals, totals[1:])), totals
    assert totals[-1] > 2 * floor
    # and the largest share of the gap is where the line was put
    c = copy.deepcopy(b)
    c.channels["acc_z"] = c["acc_z"] + 0.5 * np.sin(2 * np.pi * 37.45 * c.t)
    (axis, phase, feature), _, share = gap(a, c).top(1)[0]
    assert axis == "acc_z" and feature in ("band_39.8Hz", "band_31.6Hz", "lsd", "p2p")
    assert share > 0.05
