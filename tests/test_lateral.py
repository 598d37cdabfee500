"""Guide shoes, guide rails and the car's lateral motion (issue: elevator part 2)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from elevator_helpers import STRAIGHT, run, sampled

G = 9.81
K = 2.5e5          # roller shoe stiffness, N/m (thesis 3.2.1)
H_SHOE = 1.25      # shoes above / below the centre of mass
COM = 1.3          # centre of mass above the car floor
LEVEL = {"start_floor": 1, "target_floor": 7}
AT_BOTTOM = {"initial_position": 0.0}


def test_straight_rails_centred_car_no_lateral_vibration(tmp_path):
    res, _ = run(tmp_path, "straight", components={"car": STRAIGHT})
    for axis in ("car.acc_x", "car.acc_y"):
        assert np.max(np.abs(sampled(res, axis)[1])) < 0.1e-3 * 9.80665


def test_rail_step_force_jump_and_equilibrium(tmp_path):
    """A 1 mm step in the left rail (y) at 9 m, met on the way up: the top-left shoe's
    force jumps by k x 1 mm; with only that shoe offset the car sits at y = 1/4 mm and
    tilts by 1 mm / (4 h); once both left shoes are past, y = 1/2 mm, no tilt."""
    step_h = 9.0
    res, _ = run(tmp_path, "step", components={
        "controller": LEVEL, "hoisting": AT_BOTTOM,
        "car": {**STRAIGHT, **AT_BOTTOM, "rail_step_height": step_h, "rail_step": 1e-3,
                "rail_step_channel": 1}},
        experiment={"stop": 16.0},
        record=[{"variables": ["car.position", "car.lateral_y", "car.tilt_y",
                               "car.shoe_top_left_fy", "car.shoe_bottom_left_fy"],
                 "interval": 0.001}])
    x = res["car.position"]
    top = res["car.shoe_top_left_fy"]
    meet = int(np.argmax(x + COM + H_SHOE >= step_h))
    # the shoe sees the rail at its height at the start of a step: the jump is within a step
    jumps = np.diff(top[meet - 2:meet + 3])
    jump = jumps[np.argmax(np.abs(jumps))]
    assert abs(jump) == pytest.approx(K * 1e-3, rel=0.10)
    # settled (5 % damped modes near 5-8 Hz), averaged over the last metre before the bottom
    # shoe reaches the step, and over a metre after it has passed
    top_at, bottom_at = step_h - COM - H_SHOE, step_h - COM + H_SHOE
    between = (x > bottom_at - 1.1) & (x < bottom_at - 0.1)
    assert np.mean(res["car.lateral_y"][between]) == pytest.approx(0.25e-3, rel=0.03)
    assert np.mean(res["car.tilt_y"][between]) == pytest.approx(1e-3 / (4 * H_SHOE), rel=0.03)
    after = (x > bottom_at + 1.5) & (x < bottom_at + 2.5)
    assert np.mean(res["car.lateral_y"][after]) == pytest.approx(0.5e-3, rel=0.03)
    assert abs(np.mean(res["car.tilt_y"][after])) < 0.03 * 1e-3 / (4 * H_SHOE)
    assert top_at < bottom_at


def test_rail_bump_is_locked_to_the_shaft(tmp_path):
    """A 0.5 mm bump in the left rail at 9 m shows at the same car heights up and down,
    twice, 2.5 m apart (top shoe, then bottom shoe, or the reverse)."""
    bump = {**STRAIGHT, "rail_bump_height": 9.0, "rail_bump": 0.5e-3, "rail_bump_length": 0.1,
            "rail_bump_channel": 1}
    heights = {}
    for name, ctl, pos in (("up", {"start_floor": 2, "target_floor": 5}, 3.0),
                           ("down", {"start_floor": 5, "target_floor": 2}, 12.0)):
        res, _ = run(tmp_path, f"bump_{name}", components={
            "controller": ctl, "hoisting": {"initial_position": pos},
            "car": {**bump, "initial_position": pos}},
            experiment={"stop": 14.0},
            record=[{"variables": ["car.position", "car.acc_y", "car.shoe_top_left_fy",
                                   "car.shoe_bottom_left_fy"], "interval": 0.001}])
        x = res["car.position"]
        heights[name] = [float(x[np.argmax(np.abs(res[f"car.shoe_{s}_left_fy"]))])
                         for s in ("top", "bottom")]
        acc = np.abs(res["car.acc_y"])
        events = [x[np.argmax(np.where(np.abs(x - h) < 0.6, acc, 0))] for h in heights[name]]
        assert abs(abs(events[1] - events[0]) - 2 * H_SHOE) < 0.2, (name, events)
    for s in range(2):
        assert heights["up"][s] == pytest.approx(heights["down"][s], abs=0.02)
    assert heights["up"][0] == pytest.approx(9.0 - COM - H_SHOE, abs=0.02)
    assert heights["up"][1] == pytest.approx(9.0 - COM + H_SHOE, abs=0.02)


def test_tilted_car_reads_g_sin_tilt(tmp_path):
    """Load 0.3 m off centre in x and 0.2 m in y, at standstill: tilt = m g e / k_rot with
    k_rot = 4 k h², and the sensor reads -g sin(tilt) on each lateral axis."""
    e_x, e_y, load = 0.3, 0.2, 630.0
    res, _ = run(tmp_path, "tilt", constants={"load": load},
                 components={"controller": {"t_call": 1e3},
                             "car": {**STRAIGHT, "load_offset_x": e_x, "load_offset_y": e_y}},
                 experiment={"stop": 1.0})
    k_rot = 4 * K * H_SHOE ** 2
    for axis, e in (("x", e_x), ("y", e_y)):
        tilt = sampled(res, f"car.tilt_{axis}")[1][-1]
        assert tilt == pytest.approx(load * G * e / k_rot, rel=0.01)
        acc = sampled(res, f"car.acc_{axis}")[1][-1]
        assert acc == pytest.approx(-G * math.sin(tilt), rel=1e-3)


def test_sliding_shoes_need_more_torque_by_their_friction(tmp_path):
    """Load off centre: the shoes press on the rails; at constant speed the drive's torque
    differs between sliding (mu 0.2) and roller (mu 0.05) shoes by the friction
    mu x normal force, carried to the sheave (torque = force x r / roping)."""
    base = {**STRAIGHT, "load_offset_x": 0.3, "load_offset_y": 0.2}
    sliding = {"shoe_kx": 3.25e5, "shoe_ky": 1.75e5, "shoe_mu": 0.2}
    rec = [{"variables": ["drive.torque", "car.shoe_friction", "car.shoe_normal",
                          "car.velocity"], "interval": 0.01}]
    out = {}
    for name, shoes in (("roller", {}), ("sliding", sliding)):
        res, _ = run(tmp_path, f"shoes_{name}", constants={"load": 630.0},
                     components={"car": {**base, **shoes}}, experiment={"stop": 12.0},
                     record=rec)
        win = (res.time > 5) & (res.time < 12)
        mu = shoes.get("shoe_mu", 0.05)
        fr, nf = res["car.shoe_friction"][win], res["car.shoe_normal"][win]
        np.testing.assert_allclose(np.abs(fr), mu * nf, rtol=0.01)
        out[name] = (np.mean(res["drive.torque"][win]), np.mean(fr))
    dtorque = out["sliding"][0] - out["roller"][0]
    predicted = -(out["sliding"][1] - out["roller"][1]) * 0.17 / 2.0
    assert abs(predicted) > 5.0  # the effect is there to be measured
    assert dtorque == pytest.approx(predicted, rel=0.10)


def test_the_fra_profile_has_the_alignment_spectrum_s_slopes():
    """generate_rails.py --spectrum fra: averaged over 40 draws, the periodogram falls as
    W^-4 for waves well shorter than the spectrum's 7.6 m corner (5-50 rad/m: 1300 bins, a
    slope within 0.1); with --align-length 10 the waves longer than 20 m (below half the
    high-pass corner 0.63 rad/m) keep under 1/17 of their power, as a fourth-order
    high-pass gives there (the long waves' own slope is not checked: each draw is scaled to
    unit sd, which its longest waves set, and that biases their power)."""
    import importlib.util

    path = Path(__file__).resolve().parent.parent / "system_specs" / "rails" / \
        "generate_rails.py"
    spec = importlib.util.spec_from_file_location("generate_rails", path)
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    z = np.arange(0.0, 32.0, 0.005)
    w = 2 * np.pi * np.fft.rfftfreq(len(z), 0.005)
    rng = np.random.default_rng(7)

    def power(align=None):
        return np.mean([np.abs(np.fft.rfft(gen.profile_fra(rng, z, align))) ** 2
                        for _ in range(40)], axis=0)

    p = power()
    short = (w > 5) & (w < 50)
    assert np.polyfit(np.log(w[short]), np.log(p[short]), 1)[0] == pytest.approx(-4.0, abs=0.1)
    pa = power(10.0)
    low = (w > 0) & (w < np.pi / 10)  # below half the corner
    ratio_low = np.mean(pa[low] / np.mean(pa[short])) / np.mean(p[low] / np.mean(p[short]))
    assert ratio_low < 1 / 17


def test_the_rolling_excitation_goes_as_the_speed_to_the_1_5(tmp_path):
    """The car's body forces as a rolling excitation (noise_speed): a contact over a k^-4
    roughness excites a fixed frequency with a PSD in v^3, so its force in v^1.5. Two rides
    whose speed profiles are in proportion, v_B(t) = 0.63 v_A(t) at every t (speed,
    acceleration, jerk and travel all x 0.63: the same timing), on straight rails with only
    the lateral body forces on, the same seed: the lateral motion is linear and driven by
    those forces alone, so the lateral acceleration of B is 0.63^1.5 = 0.500 of A's, sample
    by sample, but for the speed loop's small departures from the profile. Before the call
    the parked car feels none of it."""
    c = 0.63
    noise = {"noise_psd_x": 2.0, "noise_psd_y": 2.0, "noise_speed": 1.0,
             "noise_speed_exponent": 3.0, **STRAIGHT}
    rec = [{"variables": ["car.acc_x", "car.acc_y", "car.velocity"], "interval": 0.001}]
    rides = {}
    for name, k in (("full", 1.0), ("scaled", c)):
        top = round(18.0 * k, 6)
        res, _ = run(tmp_path, name, components={
            "car": {**noise, "initial_position": top},
            "hoisting": {"initial_position": top},
            "controller": {"landings": f"0 {top}", "start_floor": 2, "target_floor": 1}},
            constants={"speed": k, "acceleration": 0.5 * k, "jerk": 0.64 * k},
            experiment={"stop": 26.0}, record=rec)
        rides[name] = res
    t, v_full = sampled(rides["full"], "car.velocity")
    _, v_scaled = sampled(rides["scaled"], "car.velocity")
    assert np.max(np.abs(v_scaled - c * v_full)) < 0.01 * c  # the profiles are in proportion
    moving = np.abs(v_full) > 0.05
    for axis in ("car.acc_x", "car.acc_y"):
        a, b = sampled(rides["full"], axis)[1], sampled(rides["scaled"], axis)[1]
        ratio = np.sqrt(np.mean(b[moving] ** 2) / np.mean(a[moving] ** 2))
        assert ratio == pytest.approx(c ** 1.5, rel=0.005), axis  # 1e-4 off on main
        assert np.max(np.abs(a[t < 0.5])) < 1e-9  # parked: still
