"""The elevator as five FMUs, vertical (issue: elevator part 1): each check against an
analytic value, an independent estimate or a figure of the thesis."""

from __future__ import annotations

import math

import numpy as np
import pytest
from elevator_helpers import SPECS, run, s_curve_time, sampled
from scipy.signal import welch

from cosim import load_spec
from cosim.rides.signal import ride_summary

G = 9.81
E1 = dict(car=760.0, load=80.0, cwt=970.0, r=0.17, R=2.0, n=4, EA=2.15e6, hitch=2.0e6,
          pads=4.0e6, sheave=21.6, beam=0.4, rho=0.23)
SHEAVE_J = load_spec(SPECS / "elevator1.yaml").constants["sheave_inertia"]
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
    # acceleration as ISO 18738 rates it (A95 over the plateau); the peak also carries the
    # rope mode's ringing at the jerk corners (about j / w_rope = 0.017 m/s²)
    assert s.a95_acceleration == pytest.approx(0.5, rel=0.03)
    assert s.a95_deceleration == pytest.approx(0.5, rel=0.03)
    assert s.max_acceleration == pytest.approx(0.5, rel=0.05)
    assert s.max_deceleration == pytest.approx(0.5, rel=0.05)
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


def _drive_alone(tmp_path, write_spec, name, torque, speed, stop=0.05):
    from cosim import read_results, simulate

    spec = {"name": name,
            "components": {"drive": {"fmu": str(SPECS.parent / "fmus_src" / "elevator_drive.py"),
                                     "interval": 1e-4,
                                     "parameters": {"torque_ref": torque, "speed": speed}}},
            "experiment": {"stop": stop, "step": 1e-4}}
    simulate(write_spec(spec, f"{name}_spec.yaml"), tmp_path / f"{name}.csv")
    return read_results(tmp_path / f"{name}.csv")


def test_drive_ripple_lines_follow_the_torque_where_they_are_current_dependent(tmp_path,
                                                                              write_spec):
    """The drive alone at 11.76 rad/s (1 m/s), in steady state at 100 and at 300 N.m: the
    torque's lines at p, 2p and slots x the rotor angle, fitted by least squares, are each
    line's fixed part plus its per-torque part times the torque (to 1e-6 N.m: the ripple
    rides on the dq torque, outside the current loop)."""
    from cosim import read_results, simulate

    ripple = {"ripple_supply": 3.0, "ripple_supply2_per_torque": 0.01, "ripple_slot": 2.0,
              "ripple_slot_per_torque": 0.005, "ripple_supply_per_torque": 0.0}
    for torque in (100.0, 300.0):
        spec = {"name": f"ripple{torque:.0f}",
                "components": {"drive": {
                    "fmu": str(SPECS.parent / "fmus_src" / "elevator_drive.py"),
                    "interval": 1e-4, "parameters": {"torque_ref": torque, "speed": 11.76,
                                                     **ripple}}},
                "experiment": {"stop": 0.6, "step": 1e-4,
                               "record": [{"variables": ["*"], "interval": 1e-4}]}}
        out = tmp_path / f"r{torque:.0f}.csv"
        simulate(write_spec(spec, f"r{torque:.0f}_spec.yaml"), out)
        r = read_results(out)
        keep = r.time > 0.1  # the current loop settled (its time constant: 0.5 ms)
        th, tq = r["drive.rotor_angle"][keep], r["drive.torque"][keep]
        orders = (20.0, 40.0, 36.0)
        basis = np.column_stack([np.ones_like(th)] + [f(k * th) for k in orders
                                                      for f in (np.sin, np.cos)])
        coef = np.linalg.lstsq(basis, tq, rcond=None)[0]
        amp = [math.hypot(coef[1 + 2 * i], coef[2 + 2 * i]) for i in range(3)]
        assert coef[0] == pytest.approx(torque, rel=1e-4)
        assert amp == pytest.approx([3.0, 0.01 * torque, 2.0 + 0.005 * torque], abs=1e-3)


def test_drive_current_step_and_power_balance(tmp_path, write_spec):
    """The drive alone. A torque step at standstill, small enough to stay inside the voltage
    limit: the PI gains (Kp = L w_c, Ki = R w_c) make the current loop first order, 63.2 %
    of the step after 1 / w_c. At 1 m/s and 300 N·m in steady state: electrical power =
    mechanical power + copper losses."""
    k_t = 1.5 * 20 * 1.1
    r = _drive_alone(tmp_path, write_spec, "step", 60.0, 0.0)
    iq_ref = 60.0 / k_t
    tau = 1.0 / (2 * math.pi * 300.0)
    # the controller samples at 10 kHz: the response leads the continuous one by about
    # half a sample, so it reaches 63.2 % within one sample (0.1 ms) of 1 / w_c
    t63 = np.interp(1 - math.exp(-1), r["drive.i_q"] / iq_ref, r.time)
    assert abs(t63 - tau) <= 1e-4
    assert np.interp(3 * tau, r.time, r["drive.i_q"]) / iq_ref == pytest.approx(
        1 - math.exp(-3), abs=0.02)
    # at speed the step first meets the voltage limit (anti-windup holds the integrators);
    # what is left then decays with the winding's L / R = 20 ms
    r = _drive_alone(tmp_path, write_spec, "power", 300.0, 11.76, stop=0.2)
    assert r["drive.i_q"][-1] == pytest.approx(300.0 / k_t, rel=1e-3)
    assert r["drive.torque"][-1] == pytest.approx(300.0, rel=1e-3)
    p_in, p_out = r["drive.p_elec"][-1], r["drive.p_mech"][-1] + r["drive.p_cu"][-1]
    assert p_in == pytest.approx(p_out, rel=0.01)
    assert r["drive.p_mech"][-1] == pytest.approx(300.0 * 11.76, rel=1e-3)
    umax = 560.0 / math.sqrt(3)
    assert np.all(np.hypot(r["drive.u_d"], r["drive.u_q"]) <= umax * (1 + 1e-9))


def test_governor_trips_and_safety_gear_stops_the_car(tmp_path):
    """Full car (the heavy side) running down; the drive loses its torque at 6 s and the
    brakes have failed: the governor trips at 1.25 m/s and the gear stops the car within
    the distance its force allows, between the car and counterweight alone and these plus
    the sheave's inertia (the sheave may slip in the ropes)."""
    res, _ = run(tmp_path, "governor", constants={"load": 630.0},
                 components={"drive": {"torque_off_at": 6.0},
                             "safety": {"brake1_torque": 0.0, "brake2_torque": 0.0}},
                 experiment={"stop": 8.0},
                 record=[{"variables": ["car.sling_velocity", "car.position", "safety.*"],
                          "interval": 0.001}])
    t, v = res.time, res["car.sling_velocity"]
    t_trip = res["safety.t_trip"][-1]
    assert t_trip > 6.0
    first_over = t[np.argmax(np.abs(v) > 1.25)]
    assert t_trip == pytest.approx(first_over, abs=1.5e-3)
    engage = np.argmax(res["safety.gear_force_out"] > 0)
    assert t[engage] == pytest.approx(t_trip + 0.1, abs=1.5e-3)
    stopped = engage + np.argmax(np.abs(v[engage:]) < 1e-3)
    distance = res["car.position"][engage] - res["car.position"][stopped]
    v_e = abs(v[engage])
    net = 2.0e4 - (E1["car"] + 630.0 - E1["cwt"]) * G
    m_lo = E1["car"] + 630.0 + E1["cwt"]
    m_hi = m_lo + SHEAVE_J / (E1["r"] / E1["R"]) ** 2
    assert 0.5 * m_lo * v_e ** 2 / net * 0.95 <= distance <= 0.5 * m_hi * v_e ** 2 / net
    assert abs(v[-1]) < 1e-3 and res["safety.sto"][-1] == 1.0


def test_rope_slips_when_the_counterweight_is_on_its_buffer(tmp_path):
    """Drive the car past the top: once the counterweight sits on its buffer the tension
    ratio reaches e^(mu alpha) and the rope slips instead of lifting the car."""
    res, _ = run(tmp_path, "traction",
                 components={"controller": {"landings": "0 3 6 9 12 15 18 18.6",
                                            "start_floor": 7, "target_floor": 8},
                             "safety": {"buffer_switch": 0}},
                 experiment={"stop": 5.0},
                 record=[{"variables": ["car.position", "hoisting.*",
                                        "safety.cwt_buffer_force"], "interval": 0.001}])
    slip, ratio = res["hoisting.slip"], res["hoisting.tension_car"] / res["hoisting.tension_cwt"]
    contact = np.argmax(res["safety.cwt_buffer_force"] > 0)
    limit = math.exp(0.2 * math.pi)
    assert np.all(slip[:contact] == 0.0) and np.all(ratio[:contact] < limit)
    slipping = np.abs(np.diff(slip, prepend=0.0)) > 1e-7
    assert slipping.sum() > 500 and abs(slip[-1]) > 1.0
    np.testing.assert_allclose(ratio[slipping], limit, rtol=1e-6)
    assert res["car.position"].max() < 18.4  # not lifted to the 18.6 m it was sent to


def test_halved_mechanics_interval_and_no_controller_line(tmp_path):
    """Halving the car's and the hoisting's interval changes the nominal vertical max
    peak-to-peak by under 10 %; the 1 ms controller leaves no line at 1 kHz."""
    from cosim.rides.signal import lowpass, peak_to_peak

    p2p = {}
    for name, step in (("1ms", 1e-3), ("half", 5e-4)):
        # car and hoisting at the new base step; controller, drive and safety keep 1 ms
        res, _ = run(tmp_path, f"interval_{name}", quiet=False,
                     components={"car": {"internal_step": step}},
                     intervals={"car": step, "hoisting": step},
                     experiment={"stop": 10.0, "step": step},
                     record=[{"variables": ["car.acc_z"], "interval": step}])
        assert all(res.meta["intervals"][c] == 1e-3 for c in ("controller", "drive", "safety"))
        assert res.meta["intervals"]["car"] == res.meta["intervals"]["hoisting"] == step
        t, a = sampled(res, "car.acc_z")
        win = (t > 4) & (t < 10)
        p2p[name] = peak_to_peak(t[win], lowpass(a, 1 / step, 80.0)[win]).max
        if name == "half":
            f, p = welch(a[win], fs=1 / step, nperseg=4096)
            near = (f > 990) & (f < 1010)
            around = ((f > 900) & (f < 980)) | ((f > 1020) & (f < 1100))
            assert p[near].max() < 3 * np.median(p[around])
    print(f"vertical max p2p: {p2p['1ms'] / 9.80665e-3:.2f} mg at 1 ms, "
          f"{p2p['half'] / 9.80665e-3:.2f} mg at 0.5 ms")
    assert p2p["half"] == pytest.approx(p2p["1ms"], rel=0.10)


def _controller_module():
    import importlib.util

    path = SPECS.parent / "fmus_src" / "elevator_controller.py"
    spec = importlib.util.spec_from_file_location("controller_profile_under_test", path)
    module = importlib.util.module_from_spec(spec)
    import sys

    sys.path.insert(0, str(path.parent))
    try:
        spec.loader.exec_module(module)
    finally:
        sys.path.remove(str(path.parent))
    return module


@pytest.mark.parametrize("distance, final", [(18.0, 0.0), (18.0, 0.02), (3.0, 0.0),
                                             (0.5, 0.0), (-13.26, 0.03)])
def test_s_curve_profile_analytic(distance, final):
    """The controller's profile: it covers the distance and ends at rest; speed, acceleration
    and jerk stay within their limits; the final jerk phase covers the final-jerk distance
    with jf = sqrt(a^3 / (6 d_f))."""
    ctl = _controller_module()
    v, a, j = 1.0, 0.5, 0.64
    ph = ctl.s_curve(distance, v, a, j, final)
    total = sum(d for d, _ in ph)
    x, vel, acc = ctl.sample(ph, total)
    assert x == pytest.approx(distance, abs=1e-9) and abs(vel) < 1e-9 and abs(acc) < 1e-9
    ts = np.linspace(0, total, 2001)
    vs = np.array([ctl.sample(ph, t)[1] for t in ts])
    assert np.max(np.abs(vs)) <= v + 1e-9
    assert max(abs(jk) for _, jk in ph[:-1]) == pytest.approx(j)
    if final > 0:
        jf = math.sqrt(a ** 3 / (6 * final))
        assert abs(ph[-1][1]) == pytest.approx(jf)
        x_before = ctl.sample(ph, total - ph[-1][0])[0]
        assert abs(distance - x_before) == pytest.approx(final, rel=1e-9)
    if abs(distance) >= 18.0 and final == 0.0:
        assert total == pytest.approx(s_curve_time(abs(distance), v, a, j), rel=1e-12)


def test_motor_version_2_for_the_high_speeds(tmp_path):
    """1.75 m/s (thesis 4.2.3): motor version 2 runs it and levels; version 1 meets its
    inverter's voltage limit (back-EMF of 1.1 Wb at 20.6 rad/s) and cannot."""
    fast = {"speed": 1.75}
    v2, _ = run(tmp_path, "motor_v2", constants={**fast, "motor_version": 2},
                experiment={"stop": 17.0})
    t, acc = sampled(v2, "car.acc_z")
    s = ride_summary(t, sampled(v2, "car.position")[1], sampled(v2, "car.velocity")[1], acc)
    assert s.max_speed == pytest.approx(1.75, rel=0.03)
    assert abs(sampled(v2, "car.position")[1][-1]) < 0.003
    v1, _ = run(tmp_path, "motor_v1_fast", constants=fast, experiment={"stop": 8.0})
    assert np.max(np.abs(sampled(v1, "car.velocity")[1])) < 1.5
    u = np.hypot(sampled(v1, "drive.u_d")[1], sampled(v1, "drive.u_q")[1])
    assert u.max() == pytest.approx(560 / math.sqrt(3), rel=1e-6)


def test_kit_matrix_exponential_against_scipy():
    """The FMUs' numpy-only expm against scipy's, on random and on the car's own matrices."""
    import sys

    from scipy.linalg import expm as scipy_expm

    sys.path.insert(0, str(SPECS.parent / "fmus_src"))
    try:
        from elevator_fmu_kit.linear import expm
    finally:
        sys.path.pop(0)
    rng = np.random.default_rng(7)
    for n, scale in ((6, 0.01), (8, 1.0), (28, 40.0)):
        a = rng.normal(size=(n, n)) * scale
        ref = scipy_expm(a)
        assert np.max(np.abs(expm(a) - ref)) <= 1e-12 * np.max(np.abs(ref))
