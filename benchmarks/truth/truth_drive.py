"""Truth drive for the gap benchmark: a three-phase PMSM and its current control, built
another way than ours (`fmus_src/elevator_drive.py`, never imported by `cosim`).

The machine is modelled in the stator (alpha-beta) frame: L di/dt = u - R i - e, with the
magnets' back-EMF e = w_e psi (-sin, cos)(theta_e) and T = 1.5 p psi x i (the cross product
of the magnet flux and the current). The controller measures two phase currents through
sensors (an offset and a gain error each), transforms with the encoder's angle, runs PI
loops on d and q at the control rate with back-EMF feed-forward, and applies the voltage
through the inverter (limited to U_dc / sqrt(3)), held between samples; the current
follows exactly for a held voltage and a back-EMF frozen at the sample's midpoint.
Torque ripple is not added to the torque: it comes from where it comes from in a drive:
- a current-sensor offset on phase a: a DC error the loop drives into the real current,
  which the rotating frame sees at the supply frequency (p x rotation);
- a gain error of the phase-b sensor: a negative-sequence current, a ripple at twice the
  supply frequency, in proportion to the torque;
- cogging: the magnets' attraction to the slots, a torque periodic in slots x the rotor
  angle, with its second harmonic.
Safe torque off (sto >= 0.5) opens the inverter.
"""

from __future__ import annotations

import math

from elevator_fmu_kit import CosimSlave

SQRT3 = math.sqrt(3.0)


class truth_drive(CosimSlave):
    description = "Truth drive: three-phase PMSM, sensor errors, cogging"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        r = self.real
        for name, unit, start in (
                ("pole_pairs", "1", 20.0), ("R", "Ohm", 1.5), ("L", "H", 0.03),
                ("psi", "Wb", 1.1), ("slots", "1", 36.0), ("U_dc", "V", 560.0),
                ("current_bandwidth", "Hz", 300.0), ("control_rate", "Hz", 10000.0),
                ("sensor_offset_a", "A", 0.0), ("sensor_gain_b", "1", 1.0),
                ("cogging", "N.m", 0.0), ("cogging_second", "1", 0.15)):
            r(name, "parameter", unit, start)
        r("torque_ref", "input", "N.m", 0.0)
        r("speed", "input", "rad/s", 0.0, "rotor mechanical speed")
        r("sto", "input", "1", 0.0)
        r("torque", "output", "N.m", 0.0, "air-gap torque")
        r("i_q", "output", "A", 0.0, "measured q current")
        r("rotor_angle", "output", "rad", 0.0)

    def exit_initialization_mode(self):
        wc = 2 * math.pi * self.current_bandwidth
        self._kp, self._ki = self.L * wc, self.R * wc
        self._h = 1.0 / self.control_rate
        self._ia = self._ib = 0.0  # alpha, beta currents of the machine
        self._sd = self._sq = 0.0  # the PI integrators
        self._umax = self.U_dc / SQRT3

    def _measured_dq(self, th_e: float) -> tuple[float, float]:
        """The controller's d and q currents from its two phase sensors."""
        ia, ib = self._ia, self._ib
        phase_a = ia
        phase_b = -0.5 * ia + 0.5 * SQRT3 * ib
        ma = phase_a + self.sensor_offset_a
        mb = self.sensor_gain_b * phase_b
        alpha, beta = ma, (ma + 2.0 * mb) / SQRT3
        c, s = math.cos(th_e), math.sin(th_e)
        return c * alpha + s * beta, -s * alpha + c * beta

    def do_step(self, t, dt):
        p, R, L, psi = self.pole_pairs, self.R, self.L, self.psi
        if self.sto >= 0.5:
            self._ia = self._ib = self._sd = self._sq = 0.0
            self.torque = self.i_q = 0.0
            self.rotor_angle += self.speed * dt
            return True
        n = max(1, round(dt / self._h))
        h = dt / n
        decay = math.exp(-R * h / L)
        we = p * self.speed
        iq_ref = self.torque_ref / (1.5 * p * psi)
        th_m = self.rotor_angle
        torque = 0.0
        for _ in range(n):
            th_e = p * th_m
            i_d, i_q = self._measured_dq(th_e)
            ed, eq = -i_d, iq_ref - i_q
            ud = self._kp * ed + self._ki * (self._sd + ed * h) - we * L * i_q
            uq = self._kp * eq + self._ki * (self._sq + eq * h) + we * (L * i_d + psi)
            mag = math.hypot(ud, uq)
            if mag > self._umax:
                ud, uq = ud * self._umax / mag, uq * self._umax / mag
            else:
                self._sd += ed * h
                self._sq += eq * h
            c, s = math.cos(th_e), math.sin(th_e)
            ua, ub = c * ud - s * uq, s * ud + c * uq
            mid = th_e + 0.5 * we * h  # back-EMF at the sample's midpoint
            ea, eb = -we * psi * math.sin(mid), we * psi * math.cos(mid)
            fa, fb = (ua - ea) / R, (ub - eb) / R
            self._ia = fa + (self._ia - fa) * decay
            self._ib = fb + (self._ib - fb) * decay
            th_m += self.speed * h
            th_e = p * th_m
            torque += 1.5 * p * psi * (math.cos(th_e) * self._ib - math.sin(th_e) * self._ia)
        self.rotor_angle = th_m
        torque /= n
        if self.cogging:
            a = self.slots * th_m
            torque += self.cogging * (math.sin(a) + self.cogging_second * math.sin(2 * a))
        self.torque = torque
        self.i_q = self._measured_dq(p * th_m)[1]
        return True
