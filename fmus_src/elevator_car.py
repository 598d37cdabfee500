"""Car, vertical: sling with the pulley beam, damper pads, car body with its load, and a
flexible floor whose local mode is tuned to the floor frequency (thesis 3.2, 3.2.1).

Three masses in displacements u from the static equilibrium at the start (up positive):
sling (pulleys, frame, guide shoes, buffer striker, safety gear), car body with the in-car
load on the pads, and the floor's centre panel on a spring tuned so that the floor mode with
the car body is floor_frequency: k_f = mu (2 pi f)^2, mu = m_f m_b / (m_f + m_b).
The sling takes the rope force and the cable and chain weight (inputs), the buffer force and
the safety gear's friction; the car body takes load changes and white noise. Being linear,
the system is stepped exactly for inputs held over each internal step (matrix exponential,
computed once, again only when the load changes); the gear's friction sticks when the force
that would stop the sling is within its capacity.

The sensor sits at the floor centre: acc_z is the floor panel's acceleration (1 g removed).
acc_x and acc_y are zero until the lateral motion exists.
"""

from __future__ import annotations

import math

import numpy as np
from elevator_fmu_kit import CosimSlave
from elevator_fmu_kit.noise import WhiteNoise
from scipy.linalg import expm


class elevator_car(CosimSlave):
    description = "Elevator car, vertical: sling, damper pads, car body, flexible floor"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        r = self.real
        r("gravity", "parameter", "m/s2", 9.81)
        r("sling_mass", "parameter", "kg", 300.0, "sling, pulley beam and pulleys")
        r("body_mass", "parameter", "kg", 420.0, "car body and door, without the floor panel")
        r("floor_mass", "parameter", "kg", 40.0, "the floor's centre panel")
        r("load", "parameter", "kg", 80.0, "in-car load at the start")
        r("pad_stiffness", "parameter", "N/m", 4.0e6, "all damper pads together")
        r("pad_damping", "parameter", "N.s/m", 6.0e3)
        r("floor_frequency", "parameter", "Hz", 87.0)
        r("floor_damping_ratio", "parameter", "1", 0.03)
        r("initial_position", "parameter", "m", 18.0, "car floor at the start")
        r("initial_displacement", "parameter", "m", 0.0, "whole car moved from equilibrium")
        r("beam_offset", "parameter", "m", 0.4, "car pulleys below the car floor")
        r("internal_step", "parameter", "s", 1e-3)
        r("noise_dt", "parameter", "s", 1e-3, "grid of the white noise (its band: 1/(2 dt))")
        r("noise_psd", "parameter", "N2/Hz", 0.0, "white vertical force on the car body")
        self.integer("seed", "parameter", 0)
        r("rope_force", "input", "N", 0.0, "upward on the car pulleys")
        r("hang_force", "input", "N", 0.0, "downward: travelling cable and chain")
        r("buffer_force", "input", "N", 0.0, "upward, from the car buffer")
        r("gear_force", "input", "N", 0.0, "safety gear clamping capacity")
        r("load_change", "input", "kg", 0.0, "load added to the car body since the start")
        r("acc_x", "output", "m/s2", 0.0)
        r("acc_y", "output", "m/s2", 0.0)
        r("acc_z", "output", "m/s2", 0.0, "floor centre, 1 g removed")
        r("position", "output", "m", 0.0, "car floor above the lowest landing")
        r("velocity", "output", "m/s", 0.0)
        r("beam_position", "output", "m", 0.0)
        r("beam_velocity", "output", "m/s", 0.0)
        r("sling_velocity", "output", "m/s", 0.0)
        r("pad_compression", "output", "m", 0.0, "change since the start")
        r("energy", "output", "J", 0.0, "kinetic, pad, floor and gravity energy (deviations)")

    def _masses(self):
        return self.sling_mass, self.body_mass + self.load + self._dm, self.floor_mass

    def _discretise(self):
        ms, mb, mf = self._masses()
        mu = mf * mb / (mf + mb)
        self._kf = mu * (2 * math.pi * self.floor_frequency) ** 2
        self._cf = 2 * self.floor_damping_ratio * math.sqrt(self._kf * mu)
        kp, cp, kf, cf = self.pad_stiffness, self.pad_damping, self._kf, self._cf
        # state [u_s, v_s, u_b, v_b, u_f, v_f]; inputs [force on sling, force on body]
        a = np.zeros((8, 8))
        a[0, 1] = a[2, 3] = a[4, 5] = 1.0
        a[1, [0, 1, 2, 3]] = [-kp / ms, -cp / ms, kp / ms, cp / ms]
        a[3, [0, 1, 2, 3, 4, 5]] = [kp / mb, cp / mb, -(kp + kf) / mb, -(cp + cf) / mb,
                                    kf / mb, cf / mb]
        a[5, [2, 3, 4, 5]] = [kf / mf, cf / mf, -kf / mf, -cf / mf]
        a[1, 6] = 1.0 / ms
        a[3, 7] = 1.0 / mb
        m = expm(a * self._h)
        self._phi, self._gam = m[:6, :6].copy(), m[:6, 6:].copy()
        self._dm_done = self._dm

    def exit_initialization_mode(self):
        self._dm = 0.0
        self._h = self.internal_step
        self._x = np.zeros(6)
        self._x[[0, 2, 4]] = -self.initial_displacement
        self._discretise()
        ms, mb, mf = self._masses()
        self._w0 = (ms + mb + mf) * self.gravity  # static rope force minus cable weight
        self._noise = WhiteNoise(self.seed, [self.noise_psd], self.noise_dt)
        self._outputs(0.0, 0.0)

    def do_step(self, t, dt):
        g = self.gravity
        if abs(self.load_change - self._dm) > 1e-9:
            self._dm = self.load_change
            self._discretise()
        n = max(1, round(dt / self._h))
        if abs(n * self._h - dt) > 1e-12:
            raise ValueError(f"the communication step {dt} s must be a multiple of the car's "
                             f"internal step {self._h} s")
        f_s = self.rope_force - self.hang_force - self._w0 + self.buffer_force
        f_b0 = -self._dm * g
        x = self._x
        for i in range(n):
            f_b = f_b0 + (self._noise.at(t + i * self._h)[0] if self._noise.active else 0.0)
            nxt = self._phi @ x + self._gam[:, 0] * f_s + self._gam[:, 1] * f_b
            cap = self.gear_force
            if cap > 0.0:  # friction on the sling: stick if the stopping force is within cap
                f_stop = -nxt[1] / self._gam[1, 0]
                f_g = f_stop if abs(f_stop) <= cap else -math.copysign(cap, nxt[1])
                nxt = nxt + self._gam[:, 0] * f_g
            x = nxt
        self._x = x
        self._outputs(f_s, f_b0)
        return True

    def _outputs(self, f_s, f_b):
        x = self._x
        ms, mb, mf = self._masses()
        self.position = self.initial_position + x[2]
        self.velocity = x[3]
        self.beam_position = self.initial_position - self.beam_offset + x[0]
        self.beam_velocity = self.sling_velocity = x[1]
        self.pad_compression = x[0] - x[2]
        self.acc_z = (self._kf * (x[2] - x[4]) + self._cf * (x[3] - x[5])) / mf
        dp, df = x[0] - x[2], x[2] - x[4]
        self.energy = (0.5 * (ms * x[1] ** 2 + mb * x[3] ** 2 + mf * x[5] ** 2)
                       + 0.5 * self.pad_stiffness * dp ** 2 + 0.5 * self._kf * df ** 2
                       + (ms + mb + mf) * self.gravity * x[0])
