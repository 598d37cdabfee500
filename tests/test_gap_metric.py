"""The gap metric (sim-to-real gap issue, first part): 0 for identical rides, a small floor
for two seeds of one model, and growing monotonically with an injected difference."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from elevator_helpers import run

from cosim.gap.metric import gap
from cosim.rides.recording import Ride, read_ride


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
    assert axis == "acc_z" and feature in ("band_39.8Hz", "band_31.6Hz", "lsd", "p2p", "a95")
    assert share > 0.05


def test_a_gap_in_the_samples_drops_its_phase(two_seeds, tmp_path):
    """A recording with 2 s missing at constant speed: that phase is left out and said so;
    the rest is compared."""
    import numpy as np

    from cosim.rides.recording import read_ride

    a, b = two_seeds
    t = a.t
    keep = ~((t > 10.0) & (t < 12.0))
    path = tmp_path / "holey.csv"
    cols = ["acc_x", "acc_y", "acc_z", "velocity"]
    rows = np.column_stack([t[keep]] + [a[c][keep] for c in cols])
    path.write_text("time," + ",".join(cols) + "\n" + "\n".join(
        ",".join(repr(x) for x in r) for r in rows.tolist()) + "\n")
    path.with_suffix(".yaml").write_text("run: {direction: down}\n"
                                         "sensor: {gravity_included: false}\n")
    holey = read_ride(path)
    assert holey.gaps and any("gaps" in w for w in holey.warnings)
    g = gap(holey, b)
    assert g.dropped == ["constant_speed: left out (a gap of over 0.5 s in the samples)"]
    assert not any(k[1] == "constant_speed" for k in g.features)
    assert any(k[1] == "deceleration" for k in g.features)


def test_shrink_is_relative_to_the_floor():
    from cosim.gap.metric import shrink

    assert shrink(1.0, 0.2, 0.2) == 1.0 and shrink(1.0, 1.0, 0.2) == 0.0
    assert shrink(1.0, 0.6, 0.2) == pytest.approx(0.5) and shrink(0.1, 0.05, 0.2) == 0.0


def test_the_torques_level_per_phase_tells_an_imbalance_from_an_inertia():
    """An analytic S-curve with a motor torque T0 + I a(t): a heavier counterweight shifts
    the level of every phase by its torque; a larger inertia only the accelerating ones',
    by dI times their mean acceleration (the deceleration's window is the whole braking),
    with the constant speed's unchanged (in units of the first ride's
    torque RMS); the ride's RMS difference cannot tell the two apart."""
    from test_analysis import _s_curve_ride

    ride, _, (v, a_max, j, d) = _s_curve_ride(noise=0.0)
    acc = ride["acc_z"]
    brake = v / (2 * a_max / j + v / a_max - a_max / j)  # the whole braking's mean deceleration

    def with_torque(t0, inertia):
        return Ride(ride.t, {**ride.channels, "motor_torque": t0 + inertia * acc}, "up", "s")

    nominal = with_torque(-100.0, 300.0)
    heavier, inertial = with_torque(-20.0, 300.0), with_torque(-100.0, 330.0)
    for other, expect in ((heavier, {"constant_acceleration": -80.0, "constant_speed": -80.0,
                                     "deceleration": -80.0}),
                          (inertial, {"constant_acceleration": -30.0 * a_max,
                                      "constant_speed": 0.0, "deceleration": 30.0 * brake})):
        g = gap(nominal, other)
        rms = float(np.sqrt(np.mean(nominal["motor_torque"] ** 2)))
        for phase, diff in expect.items():
            # the windows' edges are taken on a 2 Hz low pass: a few % of the ramp inside
            assert g.features[("motor_torque", phase, "level")] == pytest.approx(
                diff / rms, abs=0.03 * abs(30.0 * a_max) / rms), (phase, g.features)


def test_the_order_features_give_a_line_locked_to_the_sheave_its_phase(two_seeds):
    """A torque line A cos(theta + phi) and an acc_z line locked to the sheave's angle
    (theta = 2 pi x / 0.534 m from the ride's start), added to a copy of a ride: the order
    features are the difference's real and imaginary parts, -A cos(phi) and -A sin(phi) in
    their units, within 3 % of A (the window holds whole revolutions; the detrend and the
    speed's ripple leak a little); without `per_rev` there are none."""
    from cosim.gap.metric import DC_SCALE

    a = two_seeds[0]
    per_rev = 2 * np.pi * 0.17 / 2.0
    theta = 2 * np.pi * (a["position"] - a["position"][0]) / per_rev
    assert np.ptp(a["position"]) > 10 and a.has("motor_torque")
    b = copy.deepcopy(a)
    amp_t, phi_t, amp_z, phi_z = 4.0, 2.2, 0.02, -0.9  # N.m, rad, m/s^2, rad
    b.channels["motor_torque"] = b["motor_torque"] + amp_t * np.cos(theta + phi_t)
    b.channels["acc_z"] = b["acc_z"] + amp_z * np.cos(theta + phi_z)
    g = gap(a, b, per_rev=per_rev)
    unit = float(np.sqrt(np.mean(a["motor_torque"] ** 2)))
    f = g.features
    for name, amp, phi, scale in (("motor_torque", amp_t, phi_t, unit),
                                  ("acc_z", amp_z, phi_z, DC_SCALE)):
        re, im = f[(name, "constant_speed", "order_re")], f[(name, "constant_speed", "order_im")]
        assert re * scale == pytest.approx(-amp * np.cos(phi), abs=0.03 * amp)
        assert im * scale == pytest.approx(-amp * np.sin(phi), abs=0.03 * amp)
    assert not any("order" in k[2] for k in gap(a, b).features)
    # the same ride: no order gap
    same = gap(a, copy.deepcopy(a), per_rev=per_rev).features
    assert same[("motor_torque", "constant_speed", "order_re")] == 0.0
