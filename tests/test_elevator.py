"""The elevator as five FMUs, vertical (issue: elevator part 1): each check against an
analytic value, an independent estimate or a figure of the thesis."""

from __future__ import annotations

import math

import numpy as np
import pytest
from elevator_helpers import run, s_curve_time, sampled
from scipy.signal import welch

from cosim.ride import ride_summary

G = 9.81
E1 = dict(car=760.0, load=80.0, cwt=970.0, r=0.17, R=2.0, n=4, EA=2.6e6, hitch=2.0e6,
          pads=4.0e6, sheave=21.6, beam=0.4, rho=0.23)
LANDINGS = {1: [0, 3, 6, 9, 12, 15, 18], 3: [0, 3.315, 6.63, 9.945, 13.26]}


@pytest.fixture(scope="module")
def quiet_rides(tmp_path_factory):
    """Nominal down runs of the four elevators, without noise (the profile's physics)."""
    tmp = tmp_path_factory.mktemp("rides")
    return {e: run(tmp, f"e{e}", f"elevator{e}.yaml")[0] for e in (1, 2, 3, 4)}


def test_standstill_balance_and_no_drift(tmp_path):
    res, _ = run(tmp_path, "still", components={"controller": {"t_call": 1e3}},
                 experiment={"stop": 10.0})
    g = lambda n: sampled(res, n)[1]  # noqa: E731
    car_side = g("hoisting.rope_force") - g("hoisting.hang_force")
    cwt_side = g("hoisting.cwt_rope_force") - g("hoisting.cwt_hang_force")
    np.testing.assert_allclose(car_side, (E1["car"] + E1["load"]) * G, rtol=0.005)
    np.testing.assert_allclose(cwt_side, E1["cwt"] * G, rtol=0.005)
    assert np.ptp(g("car.position")) < 1e-5          # 0.01 mm over 10 s
    assert np.max(np.abs(g("hoisting.sheave_angle"))) < 1e-6
    assert g("safety.brake_torque")[-1] == 700.0


@pytest.mark.parametrize("elevator", [1, 2, 3, 4])
def test_nominal_ride_levels_and_follows_the_profile(quiet_rides, elevator):
    res = quiet_rides[elevator]
    t, acc = sampled(res, "car.acc_z")
    s = ride_summary(t, sampled(res, "car.position")[1], sampled(res, "car.velocity")[1], acc)
    landings = LANDINGS[1 if elevator < 3 else 3]
    assert abs(s.levelling_error if s.levelling_error is not None else
               sampled(res, "car.position")[1][-1] - landings[0]) < 0.003
    assert abs(sampled(res, "car.position")[1][-1] - landings[0]) < 0.003
    assert s.max_speed == pytest.approx(1.0, rel=0.03)
    assert s.max_acceleration == pytest.approx(0.5, rel=0.03)
    assert s.max_deceleration == pytest.approx(0.5, rel=0.03)
    assert s.max_jerk == pytest.approx(0.64, rel=0.03)
    analytic = s_curve_time(landings[-1] - landings[0], 1.0, 0.5, 0.64)
    assert s.ride_time == pytest.approx(analytic, rel=0.02)
    assert np.max(np.abs(sampled(res, "hoisting.slip")[1])) == 0.0  # traction holds


def _decay(tmp_path, where: str):
    start = {"top": (7, 18.0), "bottom": (1, 0.0)}[where]
    res, _ = run(tmp_path, f"decay_{where}", components={
        "controller": {"t_call": 1e3, "start_floor": start[0]},
        "car": {"initial_displacement": 0.002, "initial_position": start[1]},
        "hoisting": {"initial_position": start[1]}},
        experiment={"stop": 4.0},
        record=[{"variables": ["car.position", "car.energy", "hoisting.energy"]}])
    return res, start[1]


def _lumped_frequency(position: float) -> float:
    """Car on ropes, hitches and pads in series, with the car's whole mass."""
    rope = E1["R"] * (E1["sheave"] - (position - E1["beam"]))
    k_side = 1.0 / (rope / (E1["n"] * E1["EA"]) + 1.0 / E1["hitch"])
    k = 1.0 / (1.0 / (E1["R"] ** 2 * k_side) + 1.0 / E1["pads"])
    return math.sqrt(k / (E1["car"] + E1["load"])) / (2 * math.pi)


def test_vertical_mode_top_and_bottom_and_no_energy_gain(tmp_path):
    freqs = {}
    for where in ("top", "bottom"):
        res, pos = _decay(tmp_path, where)
        x = res["car.position"] - np.mean(res["car.position"])
        f = np.fft.rfftfreq(len(x), 1e-3)
        spec = np.abs(np.fft.rfft(x * np.hanning(len(x))))
        band = (f > 2) & (f < 15)
        freqs[where] = f[band][np.argmax(spec[band])]
        assert freqs[where] == pytest.approx(_lumped_frequency(pos), rel=0.10), where
        # the coupling across the rope cut never adds energy: each 0.2 s window's peak
        # energy stays below the previous window's, but for 1 % of the initial oscillation
        # energy (the energy sums use damped tensions; the first exchange settles inputs)
        e = (res["car.energy"] + res["hoisting.energy"])[10:]
        peaks = e[: len(e) // 200 * 200].reshape(-1, 200).max(axis=1)
        assert np.all(np.diff(peaks) <= 0.01 * (peaks[0] - e[-1])), (where, peaks)
        assert peaks[-1] - e[-1] < 0.2 * (peaks[0] - e[-1])
    assert freqs["top"] > freqs["bottom"] * 1.3  # short ropes at the top: stiffer


def test_static_torque_follows_cable_and_chain(tmp_path):
    slopes = {}
    for name, tc, chain in (("none", 0.0, 0.0), ("both", 1.842, 3.0)):
        torque = []
        for floor, pos in ((1, 0.0), (4, 9.0), (7, 18.0)):
            res, _ = run(tmp_path, f"st_{name}_{floor}",
                         constants={"tc_density": tc, "chain_density": chain},
                         components={"controller": {"t_call": 1e3, "start_floor": floor},
                                     "car": {"initial_position": pos},
                                     "hoisting": {"initial_position": pos}},
                         experiment={"stop": 0.05},
                         record=[{"variables": ["hoisting.rope_torque"]}])
            torque.append(res["hoisting.rope_torque"][-1])
        fit = np.polyfit([0.0, 9.0, 18.0], torque, 1, full=True)
        assert fit[1][0] < 1e-6 * (1 + np.ptp(torque)) ** 2  # linear in position
        slopes[name] = fit[0][0]
    predicted = E1["r"] / E1["R"] * G * (1.842 / 2 + 2 * 3.0)  # cable half, chain both sides
    assert slopes["both"] - slopes["none"] == pytest.approx(predicted, rel=0.005)


def test_floor_and_mount_modes_in_the_spectrum(tmp_path):
    for elevator, floor in ((1, 87.0), (2, 96.0), (3, 94.0), (4, 81.0)):
        res, _ = run(tmp_path, f"modes{elevator}", f"elevator{elevator}.yaml", quiet=False,
                     experiment={"stop": 12.0},
                     record=[{"variables": ["car.acc_z"], "interval": 0.001}])
        t, a = sampled(res, "car.acc_z")
        f, p = welch(a[(t > 4) & (t < 12)], fs=1000.0, nperseg=2048)
        band = (f > floor - 15) & (f < floor + 15)
        assert abs(f[band][np.argmax(p[band])] - floor) <= 3.0, elevator
        mount = (f > 15) & (f < 35)
        f_mount = f[mount][np.argmax(p[mount])]
        assert 21.0 <= f_mount <= 27.0, (elevator, f_mount)
        # a peak, not a plateau: well above the spectrum between the two modes
        assert p[mount].max() > 5 * np.median(p[(f > 30) & (f < 60)])


def test_same_seed_same_bits_other_seed_same_psd(tmp_path):
    still = {"controller": {"t_call": 1e3}}
    runs = {}
    for name, seed in (("a", 5), ("b", 5), ("c", 6)):
        res, result = run(tmp_path, f"seed_{name}", quiet=False, components=still,
                          experiment={"stop": 6.0, "seed": seed},
                          record=[{"variables": ["car.acc_z"]}])
        runs[name] = (res, result.csv.read_bytes())
    assert runs["a"][1] == runs["b"][1]
    a, c = runs["a"][0]["car.acc_z"][500:], runs["c"][0]["car.acc_z"][500:]
    assert not np.array_equal(a, c)
    f, pa = welch(a, fs=1000.0, nperseg=1024)
    _, pc = welch(c, fs=1000.0, nperseg=1024)
    for lo, hi in ((30, 60), (130, 300)):  # off the lightly damped modes
        band = (f >= lo) & (f < hi)
        assert pa[band].mean() / pc[band].mean() == pytest.approx(1.0, abs=0.25), (lo, hi)
