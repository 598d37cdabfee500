"""The effects catalogue in the FMUs: at neutral every effect gives the nominal run bit for
bit; at a mid value each appears first where it arises and then at the car with the
signature its physics predicts (lines within 0.2 Hz, modes against an independent linear
model, static offsets and torques against closed forms, amplitudes against the linear model
within 30 %). EFFECT_TESTS names the test of each effect (some live in test_lateral)."""

from __future__ import annotations

import inspect
import math
import sys

import numpy as np
import pytest
from elevator_helpers import SPECS, run, sampled
from scipy.signal import welch
from vertical_linear import VerticalChain

from cosim import load_spec
from cosim.diagnosis.catalogue import load_catalogue

G = 9.81
E1 = SPECS / "elevator1.yaml"
SHEAVE_J = load_spec(E1).constants["sheave_inertia"]
GEAR = 0.17 / 2.0  # m of car travel per rad of sheave (r / roping)
K_SHOE, H_SHOE, COM = 2.5e5, 1.25, 1.3
STRAIGHT = {"rail_file": ""}
STANDSTILL = {"t_call": 1e3}
WINDOW = (5.0, 12.5)  # constant speed of the nominal ride, 18 m -> 0 m
EFFECT_TESTS = {
    "rail_misalignment": ["test_rail_misalignment_scales_the_shoe_forces_and_the_car"],
    "rail_joint_step": ["test_rail_joint_step_is_locked_to_the_shaft_up_and_down"],
    "sheave_eccentricity": ["test_sheave_eccentricity_runout_then_car_at_rotation"],
    "supply_torque_ripple": ["test_torque_ripple_line_and_amplitude_through_the_chain"],
    "slot_torque_ripple": ["test_torque_ripple_line_and_amplitude_through_the_chain"],
    "rope_stiffness": ["test_rope_stiffness_moves_the_car_mode_as_the_linear_model"],
    "floor_mode": ["test_mount_and_floor_modes_move_as_the_linear_model"],
    "motor_mount_stiffness": ["test_mount_and_floor_modes_move_as_the_linear_model"],
    "guide_shoe_friction": ["test_friction_preload_and_counterweight_torque_offsets"],
    "roller_preload": ["test_static_tilt_with_preload_and_clearance",
                       "test_friction_preload_and_counterweight_torque_offsets"],
    "shoe_clearance": ["test_static_tilt_with_preload_and_clearance",
                       "test_clearance_decouples_the_car_and_adds_impacts"],
    "flat_roller": ["test_flat_roller_line_at_its_revolution"],
    "brake_torque": ["test_static_brake_test_at_125_percent_load"],
    "load_imbalance": ["test_static_tilt_with_preload_and_clearance"],
    "counterweight_mass": ["test_friction_preload_and_counterweight_torque_offsets"],
    "profile_mismatch": ["test_profile_mismatch_changes_the_kinematics"],
    "sensor_tilt": ["test_tilted_sensor_reads_g_sin_tilt"],
}


def test_every_effect_has_its_signature_test():
    names = {n for n, _ in inspect.getmembers(sys.modules[__name__], inspect.isfunction)}
    assert set(EFFECT_TESTS) == set(load_catalogue())
    for effect, tests in EFFECT_TESTS.items():
        assert set(tests) <= names, effect


def test_neutral_values_of_every_effect_give_the_nominal_run_bit_for_bit(tmp_path):
    comps: dict = {}
    consts: dict = {}
    for e in load_catalogue().values():
        for param, d in e["parameters"].items():
            comp, key = param.split(".", 1)
            (consts if comp == "constants" else comps.setdefault(comp, {}))[key] = d["neutral"]
    assert len(comps["car"]) >= 15 and "sheave_eccentricity_h" in comps["hoisting"]
    _, nominal = run(tmp_path, "nominal", quiet=False, experiment={"stop": 6.0})
    _, same = run(tmp_path, "neutral", quiet=False, components=comps, constants=consts,
                  experiment={"stop": 6.0})
    assert nominal.csv.read_bytes() == same.csv.read_bytes()


# -- helpers ---------------------------------------------------------------------------------
def _window(res, window=WINDOW):
    return (res.time > window[0]) & (res.time < window[1])


def _peak(t, x, lo, hi):
    """Frequency of the largest spectral peak in (lo, hi), zero-padded to 2^18 points."""
    x = (x - x.mean()) * np.hanning(len(x))
    n = 1 << 18
    f = np.fft.rfftfreq(n, t[1] - t[0])
    amp = np.abs(np.fft.rfft(x, n))
    band = (f > lo) & (f < hi)
    return float(f[band][np.argmax(amp[band])])


def _lock_in(x, phase):
    """Amplitude of x at the instantaneous phase (least squares on sin, cos and a mean)."""
    a = np.column_stack([np.sin(phase), np.cos(phase), np.ones_like(phase)])
    c = np.linalg.lstsq(a, x, rcond=None)[0]
    return math.hypot(c[0], c[1])


def _rotation(res, w):
    return float(np.mean(np.abs(res["hoisting.sheave_speed"][w]))) / (2 * math.pi)


# -- lines -----------------------------------------------------------------------------------
@pytest.mark.parametrize("param, harmonic", [("ripple_supply", 20.0), ("ripple_supply2", 40.0),
                                             ("ripple_slot", 36.0)])
def test_torque_ripple_line_and_amplitude_through_the_chain(tmp_path, param, harmonic):
    """A 10 N.m ripple at harmonic x the rotor angle: in drive.torque at that amplitude, then
    in car.acc_z at harmonic x f_rot within 0.2 Hz, with the amplitude the linear model of
    the chain gives (sheave, mount, ropes, pads, floor; RMS over the car's positions)
    within 30 % (here: 1-5 %)."""
    rec = [{"variables": ["car.acc_z", "car.position", "drive.torque", "drive.rotor_angle",
                          "hoisting.sheave_speed"], "interval": 0.001}]
    res, _ = run(tmp_path, param, components={"drive": {param: 10.0}, "car": STRAIGHT},
                 experiment={"stop": 13.0}, record=rec)
    w = _window(res)
    t, predicted = res.time[w], harmonic * _rotation(res, w)
    phase = harmonic * res["drive.rotor_angle"][w]
    assert _lock_in(res["drive.torque"][w], phase) == pytest.approx(10.0, rel=0.05)
    assert _peak(t, res["drive.torque"][w], predicted - 3, predicted + 3) == \
        pytest.approx(predicted, abs=0.2)
    assert _peak(t, res["car.acc_z"][w], predicted - 3, predicted + 3) == \
        pytest.approx(predicted, abs=0.2)
    gains = [VerticalChain(E1, z).floor_acceleration_per_torque(predicted)
             for z in res["car.position"][w][::250]]
    estimate = 10.0 * math.sqrt(np.mean(np.square(gains)))
    assert _lock_in(res["car.acc_z"][w], phase) == pytest.approx(estimate, rel=0.30)


def test_sheave_eccentricity_runout_then_car_at_rotation(tmp_path):
    """0.5 mm eccentricity: the groove lifts by e sin(theta) (hoisting.sheave_runout, exactly
    e in amplitude), then the car and the motor torque carry a line at f_rot (1.87 Hz)."""
    rec = [{"variables": ["car.acc_z", "drive.torque", "hoisting.sheave_speed",
                          "hoisting.sheave_angle", "hoisting.sheave_runout"],
            "interval": 0.001}]
    res, _ = run(tmp_path, "ecc", components={"hoisting": {"sheave_eccentricity_h": 5e-4},
                                              "car": STRAIGHT},
                 experiment={"stop": 13.0}, record=rec)
    w = _window(res)
    t, f_rot = res.time[w], _rotation(res, w)
    assert f_rot == pytest.approx(1.87, abs=0.01)
    angle = res["hoisting.sheave_angle"][w]
    assert _lock_in(res["hoisting.sheave_runout"][w], angle) == pytest.approx(5e-4, rel=1e-3)
    for channel in ("hoisting.sheave_runout", "car.acc_z", "drive.torque"):
        assert _peak(t, res[channel][w], 0.5, 4.0) == pytest.approx(f_rot, abs=0.2), channel
    # at the car: about the quasi-static lift e / roping at (2 pi f)^2, raised by the rope
    # mode and the speed loop's answer to the eccentric torque; at least that, at most 3x
    quasi_static = (2 * math.pi * f_rot) ** 2 * 5e-4 / 2.0
    assert quasi_static < _lock_in(res["car.acc_z"][w], angle) < 3 * quasi_static


def test_an_eccentric_sheave_at_rest_leaves_the_car_at_rest(tmp_path):
    """The ropes were fitted with the sheave where it stands: a groove lifted by e at the
    start (e_v = 0.7 mm, up) is the rest state, so at standstill the car stays as still as without
    the eccentricity (as a step of 0.7 mm on the ropes it rang the car at 1.27 m/s^2)."""
    rec = [{"variables": ["car.acc_z", "car.position"], "interval": 0.001}]
    res, _ = run(tmp_path, "ecc_rest", components={
        "hoisting": {"sheave_eccentricity_v": 7e-4},
        "controller": STANDSTILL, "car": STRAIGHT}, experiment={"stop": 2.0}, record=rec)
    assert np.max(np.abs(res["car.acc_z"])) < 1e-6
    assert np.ptp(res["car.position"]) < 1e-9


def test_flat_roller_line_at_its_revolution(tmp_path):
    """A 0.2 mm flat on the top-left x roller (72 mm): its contact dips once per revolution,
    so the shoe's force and the car's acc_x carry a line at v / (pi d), 4.42 Hz at 1 m/s;
    the y axis stays still. At the flat's deepest point the shoe pushes less by what the
    roller's own spring loses, half the shoe's stiffness (one of the x pair) times the
    depth: 25 N (the car's motion in the 10 ms contact moves it a little)."""
    rec = [{"variables": ["car.acc_x", "car.acc_y", "car.velocity", "car.flat_roller_contact",
                          "car.shoe_top_left_fx"], "interval": 0.001}]
    res, _ = run(tmp_path, "flat", components={"car": {**STRAIGHT, "flat_roller_depth": 2e-4}},
                 experiment={"stop": 13.0}, record=rec)
    w = _window(res)
    t = res.time[w]
    predicted = abs(float(np.mean(res["car.velocity"][w]))) / (math.pi * 0.072)
    assert predicted == pytest.approx(4.42, abs=0.05)
    assert res["car.flat_roller_contact"][w].max() == pytest.approx(2e-4, rel=0.05)
    for channel in ("car.flat_roller_contact", "car.shoe_top_left_fx", "car.acc_x"):
        assert _peak(t, res[channel][w], 2.0, 7.0) == pytest.approx(predicted, abs=0.2)
    assert np.abs(res["car.acc_x"][w]).max() > 0.02  # 2 mg: visible
    assert np.abs(res["car.acc_y"][w]).max() == 0.0
    fx, contact = res["car.shoe_top_left_fx"][w], res["car.flat_roller_contact"][w]
    deepest = contact > 0.98 * contact.max()
    dip = float(np.median(fx[deepest]) - np.median(fx))
    assert dip == pytest.approx(-0.5 * 2.5e5 * 2e-4, rel=0.2), dip


# -- modes against the linear model ------------------------------------------------------
def test_rope_stiffness_moves_the_car_mode_as_the_linear_model(tmp_path):
    """Car let go 3 mm from equilibrium with the brake holding: it rings at the car-on-ropes
    mode; rope factor 0.6 lowers it by what the linear model predicts (not sqrt(0.6): the
    hitch springs are in series), each within 1 %."""
    freqs, predicted = {}, {}
    for factor in (1.0, 0.6):
        res, _ = run(tmp_path, f"rope_{factor}", experiment={"stop": 4.0},
                     components={"controller": STANDSTILL,
                                 "car": {**STRAIGHT, "initial_displacement": 3e-3},
                                 "hoisting": {"rope_factor": factor}},
                     record=[{"variables": ["car.position"], "interval": 0.001}])
        t, x = sampled(res, "car.position")
        modes = VerticalChain(E1, 18.0, {"hoisting.rope_factor": factor}, braked=True).modes()
        freqs[factor] = _peak(t[t > 0.1], x[t > 0.1], 2.0, 9.0)
        predicted[factor] = modes[np.argmin(np.abs(modes - freqs[factor]))]
        assert 4.0 < predicted[factor] < 9.0
        assert freqs[factor] == pytest.approx(predicted[factor], rel=0.01)
    ratio = predicted[0.6] / predicted[1.0]  # 0.88 on Elevator 1's ropes and hitches
    assert freqs[0.6] / freqs[1.0] == pytest.approx(ratio, abs=0.01)
    assert ratio > math.sqrt(0.6) + 0.05  # the hitches in series


def test_mount_and_floor_modes_move_as_the_linear_model(tmp_path):
    """Standing car, motor and car body driven by their white noise (made stationary): the
    mount's resonance in hoisting.mount_deflection and the floor's in car.acc_z sit where
    the linear model's response peaks; stiffening the mount x2 and lowering the floor to
    70 Hz move them by the predicted amounts (within 1 Hz for the mount, 2 Hz for the
    3 %-damped floor)."""
    rec = [{"variables": ["hoisting.mount_deflection", "car.acc_z"], "interval": 0.001}]
    cases = {"nominal": {}, "mount": {"hoisting.mount_stiffness": 9.6e6},
             "floor": {"car.floor_frequency": 70.0}}
    for name, sets in cases.items():
        # the nominal excitation rolls (still at rest): stationary here, to show the modes
        comps = {"controller": STANDSTILL, "car": {**STRAIGHT, "noise_speed": 0.0},
                 "hoisting": {"noise_speed": 0.0}}
        for key, value in sets.items():
            comp, param = key.split(".")
            comps.setdefault(comp, {})[param] = value
        res, _ = run(tmp_path, name, quiet=False, components=comps, experiment={"stop": 20.0},
                     record=rec)
        model = VerticalChain(E1, 18.0, sets, braked=True)
        for channel, load, out, band, tol in (
                ("hoisting.mount_deflection", "mount", "mount", (15, 50), 1.0),
                ("car.acc_z", "body", "floor", (50, 120), 2.0)):
            _, x = sampled(res, channel)
            f, p = welch(x, fs=1000.0, nperseg=8192)
            sel = (f > band[0]) & (f < band[1])
            measured = f[sel][np.argmax(p[sel])]
            predicted = model.response_peak(load, out, *band, accel=channel == "car.acc_z")
            assert measured == pytest.approx(predicted, abs=tol), (name, channel)


# -- along the shaft ---------------------------------------------------------------------
def test_rail_misalignment_scales_the_shoe_forces_and_the_car(tmp_path):
    """Twice the rail scale in x: the shoes' x forces and the car's acc_x double (the lateral
    motion is linear in the rails), y stays as it was."""
    rec = [{"variables": ["car.acc_x", "car.acc_y", "car.shoe_top_left_fx"],
            "interval": 0.001}]
    rms = {}
    for scale in (0.7, 1.4):
        res, _ = run(tmp_path, f"rails_{scale}", components={"car": {"rail_scale_x": scale}},
                     experiment={"stop": 10.0}, record=rec)
        w = _window(res, (4.0, 9.5))
        rms[scale] = {c: float(np.std(res[c][w])) for c in rec[0]["variables"]}
    for channel in ("car.shoe_top_left_fx", "car.acc_x"):
        assert rms[1.4][channel] / rms[0.7][channel] == pytest.approx(2.0, rel=0.01)
    assert rms[1.4]["car.acc_y"] == pytest.approx(rms[0.7]["car.acc_y"], rel=0.01)


def _trip(direction: str) -> dict:
    """Components of a 9 m trip between 3 m and 12 m, up or down."""
    ctl, pos = (({"start_floor": 2, "target_floor": 5}, 3.0) if direction == "up"
                else ({"start_floor": 5, "target_floor": 2}, 12.0))
    return {"controller": ctl, "hoisting": {"initial_position": pos},
            "car": {**STRAIGHT, "initial_position": pos}}


def _with(base: dict, extra: dict) -> dict:
    out = {c: dict(p) for c, p in base.items()}
    for c, p in extra.items():
        out.setdefault(c, {}).update(p)
    return out


def test_rail_joint_step_is_locked_to_the_shaft_up_and_down(tmp_path):
    """A 0.5 mm step of the left rail in y from 9 m up: the top shoe's force jumps with the car
    floor at 9 - 1.3 - 1.25 = 6.45 m, the bottom shoe's at 8.95 m, in up and in down runs
    (within 2 cm); the car's acc_y, still before, starts with the first shoe (within 2 cm)."""
    step = {"car": {"rail_step_height": 9.0, "rail_step": 5e-4, "rail_step_channel": 1}}
    rec = [{"variables": ["car.position", "car.acc_y", "car.shoe_top_left_fy",
                          "car.shoe_bottom_left_fy"], "interval": 0.001}]
    heights = {"top": 9.0 - COM - H_SHOE, "bottom": 9.0 - COM + H_SHOE}
    for direction, first in (("up", "top"), ("down", "bottom")):
        res, _ = run(tmp_path, f"step_{direction}", components=_with(_trip(direction), step),
                     experiment={"stop": 12.0}, record=rec)
        x, acc = res["car.position"], np.abs(res["car.acc_y"])
        for shoe, expected in heights.items():
            jump = np.abs(np.diff(res[f"car.shoe_{shoe}_left_fy"]))
            at = float(x[1:][np.argmax(jump)])
            assert at == pytest.approx(expected, abs=0.02), (direction, shoe)
        onset = float(x[np.argmax(acc > 1e-3)])
        assert onset == pytest.approx(heights[first], abs=0.02), direction


# -- torque offsets ----------------------------------------------------------------------
def test_friction_preload_and_counterweight_torque_offsets(tmp_path):
    """On straight rails the shoes press only by their preload: 1 mm gives a normal force of
    k p per shoe and axis (8 k p = 2000 N), whose friction mu N shows in the motor torque at
    constant speed as r / roping x mu N, upwards +, downwards -; raising mu to 0.3 raises it
    by r / roping x 0.25 N (guide_shoe_friction); a counterweight 105 kg heavier
    (balance 0.5) lowers the torque by r / roping x g x 105 kg in both directions."""
    rec = [{"variables": ["drive.torque", "car.shoe_normal", "car.velocity"],
            "interval": 0.01}]
    cases = {"base": ({}, None), "preload": ({"car": {"roller_preload": 1e-3}}, None),
             "friction": ({"car": {"roller_preload": 1e-3, "shoe_mu": 0.3}}, None),
             "cwt": ({}, {"balance": 0.5})}
    torque, normal = {}, {}
    for direction in ("up", "down"):
        for name, (extra, consts) in cases.items():
            res, _ = run(tmp_path, f"{name}_{direction}", components=_with(_trip(direction),
                                                                          extra),
                         constants=consts, experiment={"stop": 9.5}, record=rec)
            w = _window(res, (5.0, 9.0))
            assert abs(np.mean(res["car.velocity"][w])) == pytest.approx(1.0, rel=1e-3)
            torque[name, direction] = float(np.mean(res["drive.torque"][w]))
            normal[name, direction] = float(np.mean(res["car.shoe_normal"][w]))
        sign = 1.0 if direction == "up" else -1.0
        assert normal["base", direction] == 0.0
        assert normal["preload", direction] == pytest.approx(8 * K_SHOE * 1e-3, rel=1e-6)
        offsets = {"preload": sign * GEAR * 0.05 * 2000.0,
                   "friction": sign * GEAR * 0.3 * 2000.0,
                   "cwt": -GEAR * G * (0.5 - 1 / 3) * 630.0}
        for name, predicted in offsets.items():
            measured = torque[name, direction] - torque["base", direction]
            assert measured == pytest.approx(predicted, rel=0.03), (name, direction)


# -- static ------------------------------------------------------------------------------
def test_static_tilt_with_preload_and_clearance(tmp_path):
    """80 kg 0.3 m off centre in x at standstill, moment M = m g e on four shoes h = 1.25 m
    from the centre of mass: the thesis' springs tilt the car by M / (4 k h²) with shoe
    forces M / (4 h) (load_imbalance); rollers preloaded by 0.1 mm lose contact at that
    moment, so one roller of each pair carries it at half the stiffness: tilt
    (M / (2 h k) - p) / h; sliding shoes with 1 mm play first cross half of it: tilt
    M / (4 k h²) + 0.5 mm / h."""
    m_load = 80.0 * G * 0.3
    cases = {"springs": ({}, m_load / (4 * K_SHOE * H_SHOE ** 2)),
             "preload": ({"roller_preload": 1e-4},
                         (m_load / (2 * H_SHOE * K_SHOE) - 1e-4) / H_SHOE),
             "clearance": ({"shoe_clearance_x": 1e-3},
                           m_load / (4 * K_SHOE * H_SHOE ** 2) + 0.5e-3 / H_SHOE)}
    for name, (extra, predicted) in cases.items():
        res, _ = run(tmp_path, f"tilt_{name}", experiment={"stop": 1.0},
                     components={"controller": STANDSTILL,
                                 "car": {**STRAIGHT, "load_offset_x": 0.3, **extra}})
        tilt = sampled(res, "car.tilt_x")[1]
        assert tilt[0] == pytest.approx(predicted, rel=1e-6), name  # settled from the start
        assert tilt[-1] == pytest.approx(predicted, rel=1e-6), name
        if name == "springs":
            f_top = sampled(res, "car.shoe_top_left_fx")[1][-1]
            assert abs(f_top) == pytest.approx(m_load / (4 * H_SHOE), rel=1e-6)


def test_clearance_decouples_the_car_and_adds_impacts(tmp_path):
    """Sliding shoes with 0.2 mm play on the lab rails: at the nominal rail scale the
    top-left shoe is free (no force) most of the time and the car follows the rails less
    (0.5-10 Hz of acc_x down); on rails twice as crooked it strikes them at the ends of the
    play (10-40 Hz up). Each where it holds for rails within 3 % of that scale (measured
    2026-12-21: 0.5-10 Hz at 0.01-0.49x of the springs' from 0.97 to 1.03 of the nominal
    scale, whether the car touches or not; 10-40 Hz at 4.1-6.9x from 1.40 to 2.06 of it;
    one configuration for both had flipped between 0.4x and 1.4x within 1 % of scale)."""
    rec = [{"variables": ["car.acc_x", "car.shoe_top_left_fx"], "interval": 0.001}]
    for scale in (1.0, 2.0):
        bands, free = {}, {}
        lab = {"rail_file": str(SPECS / "rails" / "lab_rails.csv"),  # joints and steps
               "rail_scale_x": 0.7 * scale}
        for name, extra in (("springs", lab), ("play", {**lab, "shoe_clearance_x": 2e-4})):
            res, _ = run(tmp_path, f"play_{name}_{scale:g}", components={"car": extra},
                         experiment={"stop": 10.0}, record=rec)
            w = _window(res, (5.0, 9.5))
            f, p = welch(res["car.acc_x"][w], fs=1000.0, nperseg=1024)
            bands[name] = [np.sqrt(p[(f > lo) & (f < hi)].sum()) for lo, hi in ((0.5, 10),
                                                                                  (10, 40))]
            free[name] = np.mean(res["car.shoe_top_left_fx"][w] == 0.0)
        assert free["springs"] == 0.0
        if scale == 1.0:
            assert free["play"] > 0.5
            assert bands["play"][0] < 0.7 * bands["springs"][0]
        else:
            assert 0.0 < free["play"] < 1.0  # it leaves the rail and strikes it again
            assert bands["play"][1] > 2.0 * bands["springs"][1]


def test_static_brake_test_at_125_percent_load(tmp_path):
    """The static brake test at 125 % of the rated load (787.5 kg), car standing: two pads
    (700 N.m) hold it; one pad (350 N.m) lets the sheave slip and the car sinks with
    a = r/R (T_ropes - 350) / J_eq, J_eq = J + (r/R)² (car + counterweight), within 3 %."""
    load = 1.25 * 630.0
    rec = [{"variables": ["car.velocity", "hoisting.rope_torque"], "interval": 0.001}]
    for b2 in (350.0, 0.0):
        res, _ = run(tmp_path, f"brake_{b2}", constants={"load": load}, experiment={"stop": 2.0},
                     components={"controller": STANDSTILL, "car": STRAIGHT,
                                 "safety": {"brake2_torque": b2}}, record=rec)
        t, v = sampled(res, "car.velocity")
        t_ropes = sampled(res, "hoisting.rope_torque")[1][0]
        assert t_ropes == pytest.approx(GEAR * G * (760.0 + load - 970.0), rel=0.05)
        if b2:
            assert np.abs(v).max() < 1e-6
            continue
        j_eq = SHEAVE_J + GEAR ** 2 * (760.0 + load + 970.0)
        w = t > 0.5
        accel = np.polyfit(t[w], v[w], 1)[0]
        assert accel == pytest.approx(-GEAR * (t_ropes - 350.0) / j_eq, rel=0.03)


def test_profile_mismatch_changes_the_kinematics(tmp_path):
    """The drive runs 0.8 m/s and 0.6 m/s² instead of 1.0 and 0.5: the car's plateau speed
    and peak acceleration follow within 1 % and 3 %."""
    res, _ = run(tmp_path, "profile", constants={"speed": 0.8, "acceleration": 0.6},
                 components={"car": STRAIGHT}, experiment={"stop": 12.0},
                 record=[{"variables": ["car.velocity"], "interval": 0.001}])
    t, v = res.time, res["car.velocity"]
    assert np.abs(v[(t > 6) & (t < 11)]).mean() == pytest.approx(0.8, rel=0.01)
    kernel = np.ones(101) / 101
    acc = np.convolve(np.gradient(v, t), kernel, mode="same")
    assert np.abs(acc[t < 5]).max() == pytest.approx(0.6, rel=0.03)


def test_tilted_sensor_reads_g_sin_tilt(tmp_path):
    res, _ = run(tmp_path, "tilted", components={
        "controller": STANDSTILL, "car": {**STRAIGHT, "sensor_tilt_x": 0.01,
                                          "sensor_tilt_y": -0.02}},
        experiment={"stop": 0.5})
    assert sampled(res, "car.acc_x")[1][-1] == pytest.approx(-G * math.sin(0.01), rel=1e-6)
    assert sampled(res, "car.acc_y")[1][-1] == pytest.approx(-G * math.sin(-0.02), rel=1e-6)
