"""Effects in the FMUs (groundwork for the effects issue): neutral means the nominal run, bit
for bit; a torque ripple shows first in the air-gap torque and then at the car at its
predicted line; a tilted sensor reads g sin(tilt)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from elevator_helpers import run, sampled
from scipy.signal import welch

G = 9.81


def test_neutral_values_give_the_nominal_run_bit_for_bit(tmp_path):
    _, nominal = run(tmp_path, "nominal", quiet=False, experiment={"stop": 3.0})
    neutral = {"drive": {"ripple_supply": 0.0, "ripple_supply2": 0.0, "ripple_slot": 0.0},
               "car": {"sensor_tilt_x": 0.0, "sensor_tilt_y": 0.0}}
    _, same = run(tmp_path, "neutral", quiet=False, components=neutral,
                  experiment={"stop": 3.0})
    assert nominal.csv.read_bytes() == same.csv.read_bytes()


def _line(t, x, f0, window=(4.0, 12.0)):
    m = (t > window[0]) & (t < window[1])
    f, p = welch(x[m] - x[m].mean(), fs=1.0 / np.median(np.diff(t)), nperseg=4096)
    band = (f > f0 - 3) & (f < f0 + 3)
    return f[band][np.argmax(p[band])], p[band].max() / np.median(p[(f > 5) & (f < 150)])


@pytest.mark.parametrize("param, harmonic", [("ripple_supply", 20.0), ("ripple_slot", 36.0)])
def test_torque_ripple_line_in_the_torque_then_at_the_car(tmp_path, param, harmonic):
    rec = [{"variables": ["car.acc_z", "drive.torque", "hoisting.sheave_speed"],
            "interval": 0.001}]
    res, _ = run(tmp_path, param, components={"drive": {param: 8.0}},
                 experiment={"stop": 12.0}, record=rec)
    t = res.time
    window = (t > 4) & (t < 12)
    f_rot = abs(np.mean(res["hoisting.sheave_speed"][window])) / (2 * math.pi)
    predicted = harmonic * f_rot
    f_torque, snr_torque = _line(t, res["drive.torque"], predicted)
    f_car, snr_car = _line(t, res["car.acc_z"], predicted)
    assert f_torque == pytest.approx(predicted, abs=0.2) and snr_torque > 100
    assert f_car == pytest.approx(predicted, abs=0.2) and snr_car > 10


def test_tilted_sensor_reads_g_sin_tilt(tmp_path):
    res, _ = run(tmp_path, "tilted", components={
        "controller": {"t_call": 1e3}, "car": {"rail_file": "", "sensor_tilt_x": 0.01,
                                               "sensor_tilt_y": -0.02}},
        experiment={"stop": 0.5})
    assert sampled(res, "car.acc_x")[1][-1] == pytest.approx(-G * math.sin(0.01), rel=1e-6)
    assert sampled(res, "car.acc_y")[1][-1] == pytest.approx(-G * math.sin(-0.02), rel=1e-6)
