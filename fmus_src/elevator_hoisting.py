"""Hoisting: sheave and rotor, motor on its bed-plate mount, ropes, counterweight, travelling
cable and compensation chain, rope-sheave traction (thesis 3.2).

Coordinates: heights above the lowest landing, up positive; q = r theta + s is the rope
conveyed over the sheave towards the counterweight side (s: slip). With roping ratio R
(2:1 here), the car-side rope set (R falls of n ropes between sheave, car pulleys and hitch)
stretches by e_c = q + z_m - R y_b + C_c, the counterweight side by e_w = -q + z_m - R y_w'
+ C_w (y_b: car pulleys, y_w': counterweight pulley, z_m: motor lift on its mount). Each side
is a rope of length L (n EA / L, stiffness following the car's position) in series with its
hitch spring; tension T = k e + beta k de/dt (no compression); the falls carry R T.
Rope weight adds n rho g L_fall to each side's tension at the sheave. With rope_waves_to >= 0
the ropes have mass too (elevator_fmu_kit.ropes): each side's longitudinal modes up to that
frequency, the rest of its mass at its ends; their forces add to the tension at the sheave
and to the force on the car's and the counterweight's pulleys. Traction: the rope
sticks while |T_c - T_w| <= min(T_c, T_w)(e^(mu alpha) - 1) (Euler-Eytelwein) and slips,
quasi-statically, by what restores that limit otherwise.

The car is cut across its ropes: inputs are the car pulleys' position and velocity, outputs
the rope force on them and the cable and chain weight on the car. Integration: symplectic
Euler at a fixed internal step; the brake holds the sheave by stick-slip friction up to its
torque capacity. White noise (one-sided PSD over 0 .. 1/(2 noise_dt)) acts on the motor;
with noise_speed > 0 its PSD goes as (|v| / noise_speed)^noise_speed_exponent, v the car's
speed the sheave's turning gives (r w / roping): its bearings' rolling, still at rest.

Sheave eccentricity: the groove circle's centre sits off the rotation axis, at (e_h, e_v)
with the sheave at theta = 0 (e_h horizontal, towards the car-side rope's take-off; e_v
up), and turns with it: at theta, (e_h cos theta - e_v sin theta, e_h sin theta +
e_v cos theta). Its lift shortens both rope sides like a mount lift (the run-out, once per
revolution); its horizontal offset lengthens the car side's lever arm and shortens the
other: an extra torque -(e_h cos theta - e_v sin theta) (T_c + T_w). As a vector (a size
e and a phase phi are e_h = e cos phi, e_v = e sin phi) both parameters enter the ride
linearly, so a fit finds the phase from any start. The ropes were fitted at rest with the
sheave where it stands: the lift at the start is part of the rest state.
"""

from __future__ import annotations

import math

from elevator_fmu_kit import CosimSlave
from elevator_fmu_kit.noise import WhiteNoise, rolling_gain
from elevator_fmu_kit.ropes import LENGTH_TOL, RopeModes


class elevator_hoisting(CosimSlave):
    description = "Elevator hoisting: sheave, mount, ropes, counterweight, traction"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        r = self.real
        r("gravity", "parameter", "m/s2", 9.81)
        r("sheave_radius", "parameter", "m", 0.17)
        r("roping", "parameter", "1", 2.0)
        r("sheave_inertia", "parameter", "kg.m2", 12.0, "rotor and sheave")
        r("motor_mass", "parameter", "kg", 250.0, "stationary motor mass on the mount")
        r("mount_stiffness", "parameter", "N/m", 5.7e6)
        r("mount_damping", "parameter", "N.s/m", 3.8e3)
        r("n_ropes", "parameter", "1", 4.0)
        r("rope_EA", "parameter", "N", 2.6e6, "axial stiffness of one rope")
        r("rope_density", "parameter", "kg/m", 0.23, "per rope")
        r("rope_beta", "parameter", "s", 1.0e-3, "stiffness-proportional rope damping")
        r("rope_factor", "parameter", "1", 1.0, "factor on rope_EA")
        r("rope_waves_to", "parameter", "Hz", -1.0, "ropes with mass: their longitudinal "
          "modes up to this frequency, the rest of their mass at their ends (< 0: massless "
          "ropes, their weight only)")
        r("hitch_stiffness", "parameter", "N/m", 2.0e6, "rope fixation spring, per side")
        r("sheave_height", "parameter", "m", 21.6)
        r("car_mass_total", "parameter", "kg", 840.0, "car with its load, for the pretension")
        r("rope_fit_mass", "parameter", "kg", -1.0, "car mass the ropes were cut for (the "
          "car levelled at its start); < 0: car_mass_total")
        r("cwt_mass", "parameter", "kg", 970.0)
        r("cwt_top_offset", "parameter", "m", 2.5, "counterweight pulley above its bottom")
        r("cwt_position_at_bottom", "parameter", "m", 18.3, "cwt bottom with the car at 0")
        r("initial_position", "parameter", "m", 18.0, "car floor at the start")
        r("beam_offset", "parameter", "m", 0.4, "car pulleys below the car floor")
        r("tc_density", "parameter", "kg/m", 0.435, "travelling cable")
        r("tc_fix_height", "parameter", "m", 9.0)
        r("tc_length", "parameter", "m", 10.5)
        r("chain_density", "parameter", "kg/m", 0.0, "compensation chain")
        r("chain_length", "parameter", "m", 20.0)
        r("traction_mu", "parameter", "1", 0.2, "equivalent groove friction coefficient")
        r("wrap_angle", "parameter", "rad", math.pi)
        r("internal_step", "parameter", "s", 2.5e-4)
        r("sheave_eccentricity_h", "parameter", "m", 0.0, "groove centre off the axis at "
          "theta = 0: horizontal, towards the car-side rope")
        r("sheave_eccentricity_v", "parameter", "m", 0.0, "groove centre off the axis at "
          "theta = 0: vertical, up")
        r("noise_psd", "parameter", "N2/Hz", 0.0, "white vertical force on the motor")
        r("noise_dt", "parameter", "s", 1e-3)
        r("noise_speed", "parameter", "m/s", 0.0, "car speed (sheave speed r / roping) at "
          "which noise_psd holds; it follows (|v| / noise_speed) ** noise_speed_exponent "
          "(<= 0: stationary)")
        r("noise_speed_exponent", "parameter", "1", 3.0, "n - 1 for a roughness of PSD k^-n")
        self.integer("seed", "parameter", 0)
        self.integer("energy_audit", "parameter", 0, "1: integrate the work and loss outputs")
        r("torque", "input", "N.m", 0.0, "air-gap torque")
        r("brake_torque", "input", "N.m", 1.0e4, "brake holding capacity")
        r("beam_position", "input", "m", 17.6)
        r("beam_velocity", "input", "m/s", 0.0)
        r("car_position", "input", "m", 18.0)
        r("cwt_buffer_force", "input", "N", 0.0, "upward, from the buffer")
        r("rope_force", "output", "N", 0.0, "upward on the car pulleys")
        r("cwt_rope_force", "output", "N", 0.0, "upward on the counterweight pulley")
        r("cwt_hang_force", "output", "N", 0.0, "downward on the counterweight: chain")
        r("hang_force", "output", "N", 0.0, "downward on the car: cable and chain")
        r("sheave_speed", "output", "rad/s", 0.0)
        r("sheave_angle", "output", "rad", 0.0)
        r("cwt_position", "output", "m", 0.0, "counterweight bottom")
        r("cwt_velocity", "output", "m/s", 0.0)
        r("rope_torque", "output", "N.m", 0.0, "load torque of the ropes on the sheave")
        r("tension_car", "output", "N", 0.0, "car-side rope tension at the sheave")
        r("tension_cwt", "output", "N", 0.0, "counterweight-side rope tension at the sheave")
        r("slip", "output", "m", 0.0, "rope slip over the sheave")
        r("sheave_runout", "output", "m", 0.0, "groove centre lift by eccentricity")
        r("mount_deflection", "output", "m", 0.0, "motor lift from its static position")
        r("energy", "output", "J", 0.0, "kinetic, spring and gravity energy of this part")
        # energy audit (energy_audit = 1), cumulative from the start
        r("stored_energy", "output", "J", 0.0, "kinetic, mount, gravity, rope extension")
        r("work_motor", "output", "J", 0.0, "by the air-gap torque")
        r("work_weights", "output", "J", 0.0, "by the ropes' and the chain's weight, and noise")
        r("work_buffer", "output", "J", 0.0, "by the counterweight buffer on the cwt")
        r("work_pulleys", "output", "J", 0.0, "by the ropes on the car pulleys (leaves here)")
        r("loss_brake", "output", "J", 0.0)
        r("loss_ropes", "output", "J", 0.0, "in the ropes: damping, sliding over the sheave, "
          "and what their mass takes up")
        r("loss_slip", "output", "J", 0.0, "of loss_ropes: spring energy released by slip")
        r("loss_mount", "output", "J", 0.0, "mount damping")

    # -- geometry and forces ---------------------------------------------------------------
    def _k(self, length: float) -> float:
        ea = self.n_ropes * self.rope_EA * self.rope_factor
        return 1.0 / (max(length, 0.05) / ea + 1.0 / self.hitch_stiffness)

    def _hang(self, y_car: float, y_w: float) -> tuple[float, float]:
        g = self.gravity
        w_tc = self.tc_density * g * (y_car - self.tc_fix_height + self.tc_length) / 2
        lb = (y_car + y_w - self.chain_length) / 2
        return (w_tc + self.chain_density * g * (y_car - lb), self.chain_density * g * (y_w - lb))

    def _lengths(self, y_b: float, y_w: float) -> tuple[float, float]:
        r = self.roping
        lc = self.sheave_height - y_b
        lw = self.sheave_height - (y_w + self.cwt_top_offset)
        return r * lc, r * lw  # rope length per side (all falls)

    def exit_initialization_mode(self):
        g, R = self.gravity, self.roping
        self._y_b = self.initial_position - self.beam_offset
        self.cwt_position = self.cwt_position_at_bottom - self.initial_position
        hang_c, hang_w = self._hang(self.initial_position, self.cwt_position)
        t_c = (self.car_mass_total * g + hang_c) / R
        t_w = (self.cwt_mass * g + hang_w) / R
        lc, lw = self._lengths(self._y_b, self.cwt_position)
        self._rho_g = self.n_ropes * self.rope_density * g
        ts_c, ts_w = t_c + self._rho_g * lc / R, t_w + self._rho_g * lw / R
        self._z0 = -(self.motor_mass * g + ts_c + ts_w) / self.mount_stiffness
        self._z, self._vz = self._z0, 0.0
        self._yw_top = self.cwt_position + self.cwt_top_offset
        self._theta = self._w = self._s = self._vw = 0.0
        t_fit = t_c
        if self.rope_fit_mass >= 0:  # ropes cut for another load: levelling the car took
            t_fit = (self.rope_fit_mass * g + hang_c) / R  # up the difference in stretch,
            self._theta = (t_c - t_fit) / self._k(lc) / self.sheave_radius  # turning the
            self._yw_top -= self.sheave_radius * self._theta / R  # sheave, so the cwt is lower
        # the ropes were fitted with the sheave where it stands: its groove's lift by the
        # eccentricity there is part of the rest state, not a step on the ropes
        z_rest = self._z0 + self._runout(self._theta, 0.0)[0]
        self._cc = t_fit / self._k(lc) - z_rest + R * self._y_b
        self._cw = t_w / self._k(lw) - z_rest + R * (self._yw_top
                                                     + self.sheave_radius * self._theta / R)
        self._ratio = math.exp(self.traction_mu * self.wrap_angle) - 1.0
        self._waves = None
        if self.rope_waves_to >= 0:  # one rope mass per side: car, counterweight
            ea = self.n_ropes * self.rope_EA * self.rope_factor
            self._waves = [RopeModes(ea, self.n_ropes * self.rope_density, self.rope_beta, R,
                                     self.rope_waves_to, self.hitch_stiffness)
                           for _ in range(2)]
            for side, length in zip(self._waves, (lc, lw)):
                side.set_length(length, self.internal_step)
        self._vb_last = 0.0  # the car pulleys' velocity of the last step (their acceleration)
        self._mass_f = (0.0, 0.0, 0.0, 0.0)  # rope mass: sheave ends (car, cwt), bodies
        self._noise = WhiteNoise(self.seed, [self.noise_psd], self.noise_dt)
        self._audit = [0.0] * 8  # motor, weights, buffer, pulleys, brake, ropes, slip, mount
        self._outputs(t_c, t_w, ts_c, ts_w, hang_c)

    def _extensions(self, y_b, v_b, yw_top, vw):
        """Rope extensions and their rates on both sides, the stiffnesses and the lengths,
        from the state (the hot loop in do_step inlines the same for speed)."""
        R, r = self.roping, self.sheave_radius
        lc, lw = self._lengths(y_b, yw_top - self.cwt_top_offset)
        # slip is quasi-static: it moves the rope but adds no damping (that would feed back)
        q, dq = r * self._theta + self._s, r * self._w
        lift, dlift = self._runout(self._theta, self._w)
        z, vz = self._z + lift, self._vz + dlift
        ec = q + z - R * y_b + self._cc
        ew = -q + z - R * yw_top + self._cw
        dec = dq + vz - R * v_b
        dew = -dq + vz - R * vw
        return ec, ew, dec, dew, self._k(lc), self._k(lw), lc, lw

    def _tensions(self, y_b, v_b, yw_top, vw):
        ec, ew, dec, dew, kc, kw, lc, lw = self._extensions(y_b, v_b, yw_top, vw)
        t_c = max(0.0, kc * ec + self.rope_beta * kc * dec)
        t_w = max(0.0, kw * ew + self.rope_beta * kw * dew)
        return t_c, t_w, kc, kw, lc, lw

    def _stored_energy(self, y_b: float) -> float:
        """Kinetic, mount spring, gravity (motor, counterweight) and the ropes' spring energy
        of their extension (the audit's stored energy)."""
        g = self.gravity
        ec, ew, _, _, kc, kw, _, _ = self._extensions(y_b, 0.0, self._yw_top, 0.0)
        return (0.5 * self.sheave_inertia * self._w ** 2 + 0.5 * self.motor_mass * self._vz ** 2
                + 0.5 * self.cwt_mass * self._vw ** 2 + 0.5 * self.mount_stiffness * self._z ** 2
                + self.motor_mass * g * self._z + self.cwt_mass * g * self._yw_top
                + 0.5 * kc * max(ec, 0.0) ** 2 + 0.5 * kw * max(ew, 0.0) ** 2)

    def _runout(self, theta: float, w: float) -> tuple[float, float]:
        """Lift of the groove circle's centre by the eccentricity, and its rate."""
        eh, ev = self.sheave_eccentricity_h, self.sheave_eccentricity_v
        if not (eh or ev):
            return 0.0, 0.0
        c, s = math.cos(theta), math.sin(theta)
        return eh * s + ev * c, (eh * c - ev * s) * w

    def _traction(self, t_c, t_w, kc, kw, lc, lw, commit=True, off_c=0.0, off_w=0.0):
        """Slip the rope quasi-statically back to the Euler-Eytelwein limit if beyond it
        (commit=False: only the tensions that slip would leave, for the outputs); off_c,
        off_w: what the ropes' mass adds to the tensions at the sheave.

        Slip ds moves rope over the sheave like a sheave turn (q = r theta + s): the car side
        tightens, t_c + kc ds, the counterweight side slackens, t_w - kw ds, neither below
        zero (a slack side stays slack until taken up). ds is found by bisection.
        """
        g_c = self._rho_g * lc / self.roping + off_c
        g_w = self._rho_g * lw / self.roping + off_w
        e = 1.0 + self._ratio
        ts_c, ts_w = t_c + g_c, t_w + g_w
        if max(ts_c, ts_w) <= e * min(ts_c, ts_w):
            return t_c, t_w
        car_high = ts_c > ts_w
        sign = -1.0 if car_high else 1.0  # the rope slides towards the heavier side

        def beyond(ds):  # high side over e times the low side, after a slip ds
            tc, tw = max(0.0, t_c + kc * ds) + g_c, max(0.0, t_w - kw * ds) + g_w
            return tc - e * tw if car_high else tw - e * tc

        lo, hi = 0.0, sign * abs(ts_c - ts_w) / (kc + kw)
        while beyond(hi) > 0:
            hi *= 2.0
        for _ in range(50):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if beyond(mid) > 0 else (lo, mid)
        ds = 0.5 * (lo + hi)
        if commit:
            self._s += ds
        return max(0.0, t_c + kc * ds), max(0.0, t_w - kw * ds)

    def do_step(self, t, dt):
        g, R, r, J = self.gravity, self.roping, self.sheave_radius, self.sheave_inertia
        n = max(1, round(dt / self.internal_step))
        h = dt / n
        v_b, y_b0, y_car0 = self.beam_velocity, self.beam_position, self.car_position
        # constants of this step, as locals (the loop runs n times per step)
        ea = self.n_ropes * self.rope_EA * self.rope_factor
        inv_hitch, beta, rho_g = 1.0 / self.hitch_stiffness, self.rope_beta, self._rho_g
        hs, off, ratio = self.sheave_height, self.cwt_top_offset, self._ratio
        km, cm, mm, mw = self.mount_stiffness, self.mount_damping, self.motor_mass, self.cwt_mass
        chain_g = self.chain_density * g
        tq, cap, f_buf = self.torque, max(self.brake_torque, 0.0), self.cwt_buffer_force
        cc, cw = self._cc, self._cw
        theta, w, z, vz, yw, vw = (self._theta, self._w, self._z, self._vz, self._yw_top,
                                   self._vw)
        noise = self._noise if self._noise.active else None
        roll = (self.noise_speed, self.noise_speed_exponent) if self.noise_speed > 0.0 else None
        eh, ev = self.sheave_eccentricity_h, self.sheave_eccentricity_v
        ecc = bool(eh or ev)
        audit = self._audit if self.energy_audit else None
        waves = self._waves
        if waves is not None:  # the ropes' mass: modes for this step's lengths
            wc, ww = waves
            for side, length in ((wc, R * (hs - y_b0)), (ww, R * (hs - yw))):
                if abs(length - side.length) > LENGTH_TOL * length or side.h != h:
                    side.set_length(length, h)  # (it keeps the modes within its tolerance)
            acc_b = (v_b - self._vb_last) / dt  # the car pulleys' acceleration, last step's
        fa_c = fa_w = fb_c = fb_w = 0.0
        for i in range(n):
            # the car pulleys move on at their velocity through the step (first-order hold):
            # a held position would bias the rope force by about k v dt / 2
            y_b = y_b0 + v_b * i * h
            lc, lw = R * (hs - y_b), R * (hs - yw)
            kc = 1.0 / (max(lc, 0.05) / ea + inv_hitch)
            kw = 1.0 / (max(lw, 0.05) / ea + inv_hitch)
            q, dq = r * theta + self._s, r * w
            if ecc:  # the groove circle's centre lifts both sides (see the docstring)
                cth, sth = math.cos(theta), math.sin(theta)
                hor = eh * cth - ev * sth  # its horizontal offset now
                zr, vr = z + eh * sth + ev * cth, vz + hor * w
            else:
                zr, vr = z, vz
            lift0 = zr - z
            t_c = kc * (q + zr - R * y_b + cc + beta * (dq + vr - R * v_b))
            t_w = kw * (-q + zr - R * yw + cw + beta * (-dq + vr - R * vw))
            t_c, t_w = max(t_c, 0.0), max(t_w, 0.0)
            if waves is not None:  # the ropes' mass pulls on the sheave and on the bodies
                if t_c == 0.0:
                    wc.slack()
                if t_w == 0.0:
                    ww.slack()
                fa_c, fb_c, fa_w, fb_w = wc.fa, wc.fb, ww.fa, ww.fb
            ts_c, ts_w = t_c + rho_g * lc / R - fa_c, t_w + rho_g * lw / R - fa_w
            s0 = self._s
            if max(ts_c, ts_w) > (1.0 + ratio) * min(ts_c, ts_w):
                t_c, t_w = self._traction(t_c, t_w, kc, kw, lc, lw, True, -fa_c, -fa_w)
                ts_c, ts_w = t_c + rho_g * lc / R - fa_c, t_w + rho_g * lw / R - fa_w
            # sheave with the brake: stick-slip friction up to its capacity
            tau = tq + r * (ts_w - ts_c)
            if ecc:
                tau -= hor * (ts_c + ts_w)
            stick = -(J * w / h + tau)
            tau_b = stick if abs(stick) <= cap else -math.copysign(cap, w + h * tau / J)
            w0, vz0, vw0 = w, vz, vw
            w += h * (tau + tau_b) / J
            theta += h * w
            # motor on its mount (ropes pull the sheave down), counterweight on its ropes
            f_noise = noise.at(t + i * h)[0] if noise is not None else 0.0
            if f_noise and roll is not None:
                f_noise *= rolling_gain(w * r / R, *roll)
            vz += h * (-km * z - cm * vz - mm * g - ts_c - ts_w + f_noise) / mm
            z += h * vz
            lb = (y_car0 + v_b * i * h + yw - off - self.chain_length) / 2
            hang_w = chain_g * (yw - off - lb)
            vw += h * (R * t_w + fb_w - mw * g - hang_w + f_buf) / mw
            yw += h * vw
            if waves is not None:  # the modes, forced by the ends' accelerations now
                acc_z, acc_r = (vz - vz0) / h, r * (w - w0) / h
                wc.advance(acc_r + acc_z, acc_b)
                ww.advance(acc_z - acc_r, (vw - vw0) / h)
            if audit is not None:  # work over this substep: force x displacement (new v)
                dth, dz, dyw = h * w, h * vz, h * vw
                audit[0] += tq * dth
                audit[1] += (r * rho_g * (lw - lc) / R * dth - rho_g * (lc + lw) / R * dz
                             - hang_w * dyw + f_noise * dz)
                audit[2] += f_buf * dyw
                audit[3] += (R * t_c + fb_c) * v_b * h
                audit[4] -= tau_b * dth
                # the ropes: the work the bodies do on them less their spring energy gained
                ds = self._s - s0
                d_lift = (eh * math.sin(theta) + ev * math.cos(theta) if ecc else 0.0) - lift0
                ec = q + z - dz + lift0 - R * y_b + cc  # extensions at the substep's start
                ew = -q + z - dz + lift0 - R * (yw - dyw) + cw
                dc, dw = r * dth + dz + d_lift - R * v_b * h, -r * dth + dz + d_lift - R * dyw
                e_c1, e_w1 = ec + ds + dc, ew - ds + dw
                spring = 0.5 * (kc * (max(e_c1, 0.0) ** 2 - max(ec, 0.0) ** 2)
                                + kw * (max(e_w1, 0.0) ** 2 - max(ew, 0.0) ** 2))
                audit[5] += t_c * dc + t_w * dw - spring
                if waves is not None:  # what the ropes' mass took from the bodies
                    audit[5] -= (fa_c * (r * dth + dz) + fa_w * (dz - r * dth) + fb_w * dyw
                                 + fb_c * v_b * h)
                audit[6] += 0.5 * (kc * (max(ec, 0.0) ** 2 - max(ec + ds, 0.0) ** 2)
                                   + kw * (max(ew, 0.0) ** 2 - max(ew - ds, 0.0) ** 2))
                audit[7] += h * cm * vz * vz
        self._theta, self._w, self._z, self._vz, self._yw_top, self._vw = theta, w, z, vz, yw, vw
        self._vb_last = v_b
        y_b = self._y_b = y_b0 + v_b * dt
        t_c, t_w, kc, kw, lc, lw = self._tensions(y_b, v_b, self._yw_top, self._vw)
        if waves is not None:
            fa_c, fb_c = (wc.fa, wc.fb) if t_c > 0.0 else (0.0, 0.0)
            fa_w, fb_w = (ww.fa, ww.fb) if t_w > 0.0 else (0.0, 0.0)
            self._mass_f = (fa_c, fa_w, fb_c, fb_w)
        t_c, t_w = self._traction(t_c, t_w, kc, kw, lc, lw, False, -fa_c, -fa_w)
        hang_c, _ = self._hang(y_car0 + v_b * dt, self._yw_top - self.cwt_top_offset)
        self._outputs(t_c, t_w, t_c + self._rho_g * lc / R - fa_c,
                      t_w + self._rho_g * lw / R - fa_w, hang_c)
        return True

    def _outputs(self, t_c, t_w, ts_c, ts_w, hang_c):
        R, g = self.roping, self.gravity
        _, _, fb_c, fb_w = self._mass_f
        self.rope_force, self.cwt_rope_force = R * t_c + fb_c, R * t_w + fb_w
        self.cwt_hang_force = self._hang(self.car_position, self._yw_top - self.cwt_top_offset)[1]
        self.hang_force = hang_c
        self.sheave_speed, self.sheave_angle = self._w, self._theta
        self.cwt_position = self._yw_top - self.cwt_top_offset
        self.cwt_velocity = self._vw
        self.tension_car, self.tension_cwt = ts_c, ts_w
        self.rope_torque = self.sheave_radius * (ts_c - ts_w)
        self.slip = self._s
        self.sheave_runout = self._runout(self._theta, 0.0)[0]
        self.mount_deflection = self._z - self._z0
        lc, lw = self._lengths(self.beam_position, self.cwt_position)
        kc, kw = self._k(lc), self._k(lw)
        if self.energy_audit:
            (self.work_motor, self.work_weights, self.work_buffer, self.work_pulleys,
             self.loss_brake, self.loss_ropes, self.loss_slip, self.loss_mount) = self._audit
            self.stored_energy = self._stored_energy(self._y_b)
        self.energy = (0.5 * self.sheave_inertia * self._w ** 2
                       + 0.5 * self.motor_mass * self._vz ** 2
                       + 0.5 * self.cwt_mass * self._vw ** 2
                       + 0.5 * self.mount_stiffness * self._z ** 2
                       + self.motor_mass * g * self._z + self.cwt_mass * g * self._yw_top
                       + 0.5 * t_c ** 2 / kc + 0.5 * t_w ** 2 / kw
                       + (sum(w.energy() for w in self._waves) if self._waves else 0.0))
