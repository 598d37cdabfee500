"""Ropes with mass (issue #23, item 4) against the closed form of a rod: the hoisting FMU
alone, a 60 m shaft, the sheave held by its brake and the car's pulleys held still, the
motor shaken on its mount by white force. Its lift's spectrum peaks where the motor on its
mount and the two rope sets (each side's path a uniform rod over both falls, the rope
sliding round the pulleys) are in resonance: k_m - m w^2 + K_car(w) + K_cwt(w) = 0, K the
rod's dynamic stiffness at the sheave, solved here from the wave equation, not from the
model's modes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from scipy.optimize import brentq
from scipy.signal import welch
from vertical_linear import rod_stiffness

from cosim.fmi.build import build_all

SRC = Path(__file__).resolve().parents[1] / "fmus_src"
EA, RHO, N_ROPES = 2.6e6, 0.23, 4  # one rope, as the FMU's defaults
M_MOTOR, K_MOUNT, M_CWT = 250.0, 4.8e6, 970.0
H_SHEAVE, CAR, CWT_AT_BOTTOM, CWT_TOP, BEAM = 60.0, 10.0, 56.7, 2.5, 0.4
PARAMS = dict(roping=2.0, sheave_height=H_SHEAVE, initial_position=CAR,
              cwt_position_at_bottom=CWT_AT_BOTTOM, cwt_top_offset=CWT_TOP, beam_offset=BEAM,
              hitch_stiffness=1e12, rope_beta=1e-6, mount_damping=20.0,
              mount_stiffness=K_MOUNT, motor_mass=M_MOTOR, cwt_mass=M_CWT,
              noise_psd=1e4, noise_speed=0.0, seed=3, internal_step=2.5e-4)


@pytest.fixture(scope="module")
def hoisting():
    return {r.source.stem: r.fmu for r in build_all(SRC)}["elevator_hoisting"]


def _spectrum(fmu, waves_to: float) -> tuple[np.ndarray, np.ndarray]:
    beam = CAR - BEAM
    held = np.array([(0.0, 1e6, beam, CAR), (30.0, 1e6, beam, CAR)],
                    dtype=[("time", float), ("brake_torque", float), ("beam_position", float),
                           ("car_position", float)])
    res = simulate_fmu(str(fmu), stop_time=20.0, step_size=1e-3, output_interval=1e-3,
                       start_values={**PARAMS, "rope_waves_to": waves_to}, input=held,
                       output=["mount_deflection", "sheave_speed"], fmi_type="CoSimulation")
    assert np.all(res["sheave_speed"] == 0.0)  # the brake holds: only the lift moves
    return welch(res["mount_deflection"][2000:], fs=1000.0, nperseg=8000)


def _closed_form_roots(lo: float, hi: float) -> list[float]:
    """Roots (Hz) of the motor's dynamic stiffness: its mount, the car-side path (a rod
    fixed at its hitch; the held pulley lets the rope slide) and the counterweight-side
    path (a rod, the counterweight's pulley at its middle, on its mass), each from the wave
    equation (`vertical_linear.rod_stiffness`, undamped, rigid hitch)."""
    rope = (N_ROPES * EA, N_ROPES * RHO, 1e12, 0.0, 2)
    l_car = 2.0 * (H_SHEAVE - (CAR - BEAM))
    l_cwt = 2.0 * (H_SHEAVE - (CWT_AT_BOTTOM - CAR + CWT_TOP))

    def d(w):
        k_car = rod_stiffness(w, l_car, *rope)[0, 0]  # the car's pulley held: y = 0
        kw = rod_stiffness(w, l_cwt, *rope)  # the counterweight free on its pulley
        k_cwt = kw[0, 0] - kw[0, 1] * kw[1, 0] / (kw[1, 1] - M_CWT * w * w)
        return (K_MOUNT - M_MOTOR * w * w + k_car + k_cwt).real

    ws = 2 * np.pi * np.linspace(lo, hi, 20000)
    vals = np.array([d(w) for w in ws])
    roots = []
    for i in np.flatnonzero(np.sign(vals[:-1]) != np.sign(vals[1:])):
        r = brentq(d, ws[i], ws[i + 1])
        if abs(d(r)) < 1e-3 * K_MOUNT:  # a root, not a pole's sign change
            roots.append(r / (2 * np.pi))
    return roots


def test_the_ropes_longitudinal_modes_are_a_rods(hoisting):
    roots = _closed_form_roots(10.0, 55.0)
    # the path modes 16.1, 33.9 and 50.3 Hz of the 101 m car side, the mount at 23.3 Hz
    assert len(roots) == 4, roots
    f, p = _spectrum(hoisting, 200.0)
    _, p_massless = _spectrum(hoisting, -1.0)
    for r in roots:
        near = (f > 0.96 * r) & (f < 1.04 * r)
        peak = f[near][np.argmax(p[near])]
        # 1 %: eight bins of 0.125 Hz at 16 Hz; the model's modes are exact in time, its
        # motor is stepped by symplectic Euler at w h = 0.08 (a 0.03 % frequency error)
        assert peak == pytest.approx(r, rel=0.01), (r, peak)
    # massless ropes (their weight only) have none of the three rope resonances: their
    # spectrum there is a spring's, 340x, 4100x and 9.6x lower (measured; 5x asked)
    for r in (roots[0], roots[2], roots[3]):
        near = (f > 0.96 * r) & (f < 1.04 * r)
        assert p[near].max() > 5 * p_massless[near].max(), r
