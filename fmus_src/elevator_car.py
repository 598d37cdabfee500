"""Car, vertical: sling with the pulley beam, damper pads, car body with its load, and a
flexible floor whose local mode is tuned to the floor frequency (thesis 3.2, 3.2.1).

Three masses in displacements u from the static equilibrium at the start (up positive):
sling (pulleys, frame, guide shoes, buffer striker, safety gear), car body with the in-car
load on the pads, and the floor's centre panel on a spring tuned so that the floor mode with
the car body is floor_frequency: k_f = mu (2 pi f)^2, mu = m_f m_b / (m_f + m_b).
The sling takes the rope force and the cable and chain weight (inputs), the buffer force and
the safety gear's friction; the car body takes load changes and white noise (its PSDs hold
at noise_speed and go as (|v| / noise_speed)^noise_speed_exponent when noise_speed > 0: a
rolling excitation, still at rest; stationary otherwise); laterally the rails' surface
roughness under the four shoes adds to it through their contact stiffness. Being linear,
the system is stepped exactly for inputs held over each internal step (matrix exponential,
computed once, again only when the load changes); the gear's friction sticks when the force
that would stop the sling is within its capacity.

Laterally the car is one rigid body (sling, body, floor, load) that moves in x (back to
front) and y (between the rails) and rocks about both horizontal axes (tilt_x: the top
towards +x; tilt_y: the top towards +y), guided by four shoes (top and bottom, left and
right rail) as spring-dampers in x and y against the rail profile at each shoe's height.
The load may sit off centre (a static moment). Each shoe's friction along the rail,
mu times its normal force (|F_x| + |F_y|), smooth through zero speed (tanh over 1 cm/s),
acts on the sling vertically, so it loads the hoisting. Being linear too, the lateral motion
is stepped exactly for rail offsets and rates held over each internal step.

Beyond the thesis' shoes (elevator_fmu_kit.guides): preloaded roller pairs that lose
contact, sliding shoes with clearance (impacts), and a flat spot on one roller, whose contact
moves radially once per roller revolution (the roller rolls on the rail: angle 2 z / d).
These are forces beyond the linear springs, held over each internal step.

The sensor sits at the floor centre, in the car's frame: acc_z is the floor panel's
acceleration with 1 g removed; acc_x and acc_y are the floor centre's lateral accelerations
with the gravity a tilted car feels (acc_x = a_x - g sin(tilt_x)).
"""

from __future__ import annotations

import math

import numpy as np
from elevator_fmu_kit import CosimSlave
from elevator_fmu_kit.guides import Guides, flat_spot
from elevator_fmu_kit.linear import expm
from elevator_fmu_kit.noise import WhiteNoise, rolling_gain
from elevator_fmu_kit.rails import Rails

SHOES = ("top_left", "top_right", "bottom_left", "bottom_right")
_ZERO3 = np.zeros(3)
_LEFT = np.array([True, False, True, False])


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
        r("noise_psd_x", "parameter", "N2/Hz", 0.0, "white force on the car body in x")
        r("noise_psd_y", "parameter", "N2/Hz", 0.0, "white force on the car body in y")
        r("roughness_psd_x", "parameter", "m2/Hz", 0.0, "rail surface roughness each shoe's "
          "x contact runs over (white to the noise grid): through the contact, 4 kx^2 of it "
          "adds to noise_psd_x")
        r("roughness_psd_y", "parameter", "m2/Hz", 0.0, "as roughness_psd_x, in y (shoe_ky)")
        r("noise_speed", "parameter", "m/s", 0.0, "car speed at which the noise PSDs hold; "
          "they follow (|v| / noise_speed) ** noise_speed_exponent (<= 0: stationary)")
        r("noise_speed_exponent", "parameter", "1", 3.0, "n - 1 for a roughness of PSD k^-n")
        # lateral: rigid car on four guide shoes
        r("inertia_x", "parameter", "kg.m2", 900.0, "car about its x axis (rocking in y)")
        r("inertia_y", "parameter", "kg.m2", 800.0, "car about its y axis (rocking in x)")
        r("com_height", "parameter", "m", 1.3, "centre of mass above the car floor")
        r("shoe_top", "parameter", "m", 1.25, "top shoes above the centre of mass")
        r("shoe_bottom", "parameter", "m", 1.25, "bottom shoes below the centre of mass")
        r("shoe_kx", "parameter", "N/m", 2.5e5)
        r("shoe_ky", "parameter", "N/m", 2.5e5)
        r("shoe_cx", "parameter", "N.s/m", 700.0)
        r("shoe_cy", "parameter", "N.s/m", 700.0)
        r("shoe_mu", "parameter", "1", 0.05, "friction coefficient along the rail")
        r("load_offset_x", "parameter", "m", 0.0, "in-car load's centre from the car axis")
        r("sensor_tilt_x", "parameter", "rad", 0.0, "accelerometer mounted tilted (top to +x)")
        r("sensor_tilt_y", "parameter", "rad", 0.0, "accelerometer mounted tilted (top to +y)")
        r("load_offset_y", "parameter", "m", 0.0)
        self.string("rail_file", "parameter", "", "misalignment profile (CSV); empty: straight")
        r("rail_scale_x", "parameter", "1", 1.0)
        r("rail_scale_y", "parameter", "1", 1.0)
        self.integer("rail_average", "parameter", 1, "1: both rails follow the left/right "
                     "average (the thesis' choice)")
        r("rail_step_height", "parameter", "m", -1e9, "a step offset from this height up")
        r("rail_step", "parameter", "m", 0.0)
        self.integer("rail_step_channel", "parameter", 1, "0 left x, 1 left y, 2 right x, "
                     "3 right y")
        r("rail_bump_height", "parameter", "m", -1e9, "a raised-cosine bump at this height")
        r("rail_bump", "parameter", "m", 0.0)
        r("rail_bump_length", "parameter", "m", 0.1)
        self.integer("rail_bump_channel", "parameter", 1)
        r("roller_preload", "parameter", "m", 0.0, "initial compression of each roller of the "
          "opposed pairs (0: the thesis' springs, never losing contact)")
        r("shoe_clearance_x", "parameter", "m", 0.0, "free play of sliding shoes in x")
        r("shoe_clearance_y", "parameter", "m", 0.0, "free play of sliding shoes in y")
        r("flat_roller_depth", "parameter", "m", 0.0, "flat spot on one guide roller")
        r("flat_roller_diameter", "parameter", "m", 0.072)
        self.integer("flat_roller_shoe", "parameter", 0, "0 top left, 1 top right, "
                     "2 bottom left, 3 bottom right")
        self.integer("flat_roller_axis", "parameter", 0, "0: an x roller, 1: the y roller")
        r("flat_roller_angle", "parameter", "rad", math.pi, "roller angle at the start (0: the "
          "flat on the rail)")
        self.integer("seed", "parameter", 0)
        self.integer("energy_audit", "parameter", 0, "1: integrate the work and loss outputs")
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
        r("tilt_x", "output", "rad", 0.0, "top towards +x")
        r("tilt_y", "output", "rad", 0.0, "top towards +y")
        r("lateral_x", "output", "m", 0.0, "centre of mass in x")
        r("lateral_y", "output", "m", 0.0, "centre of mass in y")
        r("shoe_friction", "output", "N", 0.0, "vertical friction of all shoes on the car")
        r("shoe_normal", "output", "N", 0.0, "sum of the shoes' normal forces")
        r("flat_roller_contact", "output", "m", 0.0, "radial displacement of the flat "
          "roller's contact")
        # energy audit (energy_audit = 1), vertical, cumulative from the start
        r("work_ropes", "output", "J", 0.0, "by the rope force on the sling")
        r("work_hang", "output", "J", 0.0, "by the travelling cable and chain")
        r("work_buffer", "output", "J", 0.0, "by the car buffer")
        r("work_body", "output", "J", 0.0, "by load changes and noise on the car body")
        r("loss_friction", "output", "J", 0.0, "guide shoes and safety gear")
        r("loss_damping", "output", "J", 0.0, "pads and floor")
        for shoe in SHOES:
            r(f"shoe_{shoe}_fx", "output", "N", 0.0, f"rail force on shoe {shoe} in x")
            r(f"shoe_{shoe}_fy", "output", "N", 0.0, f"rail force on shoe {shoe} in y")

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

    def _discretise_lateral(self):
        """[x, vx, tilt_x, w_x, y, vy, tilt_y, w_y]; inputs: rail offsets (4 x, 4 y) and
        rates (4 x, 4 y), then [force x, force y, moment about y, moment about x]."""
        ms, mb, mf = self._masses()
        m = ms + mb + mf
        h = np.array([self.shoe_top, self.shoe_top, -self.shoe_bottom, -self.shoe_bottom])
        self._h_shoe = h
        a = np.zeros((8, 28))
        for base, k, c, inertia, col in ((0, self.shoe_kx, self.shoe_cx, self.inertia_y, 0),
                                         (4, self.shoe_ky, self.shoe_cy, self.inertia_x, 4)):
            a[base, base + 1] = a[base + 2, base + 3] = 1.0
            # F_i = -k (u + h_i t - r_i) - c (v + h_i w - r'_i)
            a[base + 1, [base, base + 1, base + 2, base + 3]] = \
                [-4 * k / m, -4 * c / m, -k * h.sum() / m, -c * h.sum() / m]
            a[base + 3, [base, base + 1, base + 2, base + 3]] = \
                [-k * h.sum() / inertia, -c * h.sum() / inertia,
                 -k * (h * h).sum() / inertia, -c * (h * h).sum() / inertia]
            a[base + 1, 8 + col:8 + col + 4] = k / m
            a[base + 3, 8 + col:8 + col + 4] = k * h / inertia
            a[base + 1, 16 + col:16 + col + 4] = c / m
            a[base + 3, 16 + col:16 + col + 4] = c * h / inertia
        a[1, 24] = a[5, 25] = 1.0 / m
        a[3, 26] = 1.0 / self.inertia_y
        a[7, 27] = 1.0 / self.inertia_x
        # shoe forces F_i = -k (u + h_i t - r_i) - c (v + h_i w - r'_i), on [state; rails]
        fm = np.zeros((8, 24))
        for base, k, c, off in ((0, self.shoe_kx, self.shoe_cx, 0), (4, self.shoe_ky,
                                                                    self.shoe_cy, 4)):
            for i in range(4):
                fm[off + i, [base, base + 1, base + 2, base + 3]] = [-k, -c, -k * h[i],
                                                                     -c * h[i]]
                fm[off + i, 8 + off + i] = k
                fm[off + i, 16 + off + i] = c
        self._force_map = fm
        # shoe displacements against the rails d_i and their rates, on [state; rails]
        dm = np.zeros((16, 24))
        loads = np.zeros((4, 8))  # shoe forces -> [force x, force y, moment y, moment x]
        for base, off in ((0, 0), (4, 4)):
            for i in range(4):
                dm[off + i, [base, base + 2, 8 + off + i]] = [1.0, h[i], -1.0]
                dm[8 + off + i, [base + 1, base + 3, 16 + off + i]] = [1.0, h[i], -1.0]
            loads[base // 4, off:off + 4] = 1.0
            loads[2 + base // 4, off:off + 4] = h
        self._disp_map, self._load_map = dm, loads
        self._h_list = h.tolist()
        big = np.zeros((28, 28))
        big[:8, :] = a
        e = expm(big * self._h)
        self._lphi, self._lgam, self._la = e[:8, :8].copy(), e[:8, 8:].copy(), a
        # one product per substep: [next state; shoe forces now] from [state; rails; loads]
        step = np.zeros((16, 28))
        step[:8, :8], step[:8, 8:] = self._lphi, self._lgam
        step[8:, :24] = fm
        self._lstep = step
        self._lin = np.zeros(28)

    def exit_initialization_mode(self):
        self._dm = 0.0
        self._h = self.internal_step
        self._x = np.zeros(6)
        self._x[[0, 2, 4]] = -self.initial_displacement
        self._discretise()
        self._discretise_lateral()
        ms, mb, mf = self._masses()
        self._w0 = (ms + mb + mf) * self.gravity  # static rope force minus cable weight
        # the rails' surface roughness reaches the car through each shoe's contact spring:
        # four contacts an axis, independent, their forces k r summed on the body, so the
        # stiffer contact passes more of it (sliding shoes' 325 N/mm in x, 175 N/mm in y)
        rough_x = (2.0 * self.shoe_kx) ** 2 * self.roughness_psd_x
        rough_y = (2.0 * self.shoe_ky) ** 2 * self.roughness_psd_y
        self._noise = WhiteNoise(self.seed, [self.noise_psd, self.noise_psd_x + rough_x,
                                             self.noise_psd_y + rough_y], self.noise_dt)
        self._rails = Rails(self.resource_file(self.rail_file), self.rail_scale_x,
                            self.rail_scale_y, bool(self.rail_average))
        if self.rail_step:
            self._rails.add_step(self.rail_step_height, self.rail_step, self.rail_step_channel)
        if self.rail_bump:
            self._rails.add_bump(self.rail_bump_height, self.rail_bump, self.rail_bump_length,
                                 self.rail_bump_channel)
        self._guides = Guides(self.shoe_kx, self.shoe_ky, self.shoe_cx, self.shoe_cy,
                              self.roller_preload, self.shoe_clearance_x,
                              self.shoe_clearance_y)
        self._extra = np.zeros(4)  # loads of the shoe forces beyond the linear springs
        self._flat = self.flat_roller_depth > 0
        if self._flat:
            if not 0 <= self.flat_roller_shoe <= 3 or self.flat_roller_axis not in (0, 1):
                raise ValueError(f"flat_roller_shoe = {self.flat_roller_shoe} (valid 0-3), "
                                 f"flat_roller_axis = {self.flat_roller_axis} (valid 0 or 1)")
            if not 0 < self.flat_roller_depth < 0.5 * self.flat_roller_diameter:
                raise ValueError(f"flat_roller_depth = {self.flat_roller_depth} m: must be "
                                 f"below the roller radius {0.5 * self.flat_roller_diameter} m")
            self._flat_at = 4 * self.flat_roller_axis + self.flat_roller_shoe
        self._audit = [0.0] * 6  # ropes, hang, buffer, body, friction, damping
        self._chx_list = np.where(_LEFT, 0, 2).tolist()
        self._chy_list = np.where(_LEFT, 1, 3).tolist()
        self._lat_in = np.zeros(24)
        self._lx = np.zeros(8)
        self._lat_u = np.zeros(16)
        self._moments = np.zeros(4)
        self._shoe_f = np.zeros(8)
        self._friction = 0.0
        self._rails_now(self.initial_position - self.initial_displacement, 0.0)
        # start at the static equilibrium on the rails, with the load's moments
        self._moments[2] = self.load * self.gravity * self.load_offset_x
        self._moments[3] = self.load * self.gravity * self.load_offset_y
        a = self._la
        u = np.concatenate((self._lat_u, self._moments))
        self._lx = np.linalg.lstsq(a[:, :8], -a[:, 8:] @ u, rcond=None)[0]
        if self._guides.active:
            self._settle_lateral()
        self._lateral_forces()
        self._outputs(0.0, 0.0)

    def _settle_lateral(self, duration: float = 20.0) -> None:
        """The static equilibrium with the shoes' contact law: let the lateral motion settle
        with the rails and loads of the start (it is damped by the contacts)."""
        lin = self._lin
        for _ in range(int(duration / self._h)):
            lin[:8], lin[8:24], lin[24:] = self._lx, self._lat_u, self._moments
            lin[24:] += self._contact_loads(lin)
            self._lx = self._lstep[:8] @ lin
            if abs(self._lx[[1, 3, 5, 7]]).max() < 1e-12:
                break

    def _rails_now(self, floor: float, v: float) -> None:
        base = floor + self.com_height
        self._rails.shoes([base + h for h in self._h_list], v, self._chx_list, self._chy_list,
                          self._lat_u)

    def _lateral_forces(self) -> None:
        self._lat_in[:8], self._lat_in[8:24] = self._lx, self._lat_u
        if self._guides.active:
            dd = self._disp_map @ self._lat_in
            self._shoe_f[:], self._normal = self._guides.forces(dd[:8], dd[8:])
        else:
            self._shoe_f[:] = self._force_map @ self._lat_in

    def _contact_loads(self, lin: np.ndarray) -> np.ndarray:
        """Body loads of the shoe forces beyond the linear springs, at the state in lin; the
        contacts' normal force goes to self._normal."""
        dd = self._disp_map @ lin[:24]
        f, self._normal = self._guides.forces(dd[:8], dd[8:])
        return self._load_map @ (f - self._force_map @ lin[:24])

    def _flat_roller(self, floor: float, v: float) -> None:
        """The flat roller's contact as an offset of its rail at that shoe (towards it). An x
        roller is one of its shoe's pair on either side of the blade, each with half the
        shoe's stiffness: its flat changes the shoe's force as half its depth of rail offset
        would; the y roller is the shoe's only one in y: its whole depth."""
        angle = self.flat_roller_angle + 2.0 * (floor - self.initial_position) \
            / self.flat_roller_diameter
        r, dr = flat_spot(angle, 2.0 * v / self.flat_roller_diameter,
                          0.5 * self.flat_roller_diameter, self.flat_roller_depth)
        share = 0.5 if self.flat_roller_axis == 0 else 1.0
        self._lat_u[self._flat_at] -= share * r
        self._lat_u[8 + self._flat_at] -= share * dr
        self.flat_roller_contact = r

    def do_step(self, t, dt):
        g = self.gravity
        if abs(self.load_change - self._dm) > 1e-9:
            self._dm = self.load_change
            self._discretise()
            self._discretise_lateral()
        # A host that adds its step up (OMSimulator) passes steps off by its float
        # round-off: 7.6e-12 s at 25 s of 1 ms steps, and a last step of 1.1e-13 s. Up to
        # 1e-6 of the internal step (1 ns) counts as a whole number of internal steps (that
        # error does not add up: the host's time is the clock); a step of 0 moves nothing.
        n = round(dt / self._h)
        if abs(n * self._h - dt) > 1e-6 * self._h:
            raise ValueError(f"the communication step {dt} s must be a multiple of the car's "
                             f"internal step {self._h} s")
        if n == 0:
            return True
        f_s0 = self.rope_force - self.hang_force - self._w0 + self.buffer_force
        f_b0 = -self._dm * g
        x = self._x
        audit = self._audit if self.energy_audit else None
        active = self._noise.active
        rolling = active and self.noise_speed > 0.0  # else rolling_gain is 1: not called
        for i in range(n):
            noise = self._noise.at(t + i * self._h) if active else _ZERO3
            if rolling:
                noise = noise * rolling_gain(x[1], self.noise_speed, self.noise_speed_exponent)
            # lateral: rails at the shoes now, then an exact step with them held
            self._rails_now(self.initial_position + x[2], x[3])
            if self._flat:
                self._flat_roller(self.initial_position + x[0], x[1])
            self._moments[:2] = noise[1:]
            lin = self._lin
            lin[:8], lin[8:24], lin[24:] = self._lx, self._lat_u, self._moments
            if self._guides.active:
                self._extra = self._contact_loads(lin)
                lin[24:] += self._extra
                out = self._lstep @ lin
                self._lx, normal = out[:8], self._normal
            else:
                out = self._lstep @ lin
                self._lx, self._shoe_f = out[:8], out[8:]
                normal = float(np.abs(self._shoe_f).sum())
            self._friction = -self.shoe_mu * normal * math.tanh(x[1] / 0.01)
            self._normal = normal
            f_s = f_s0 + self._friction
            f_b = f_b0 + noise[0]
            nxt = self._phi @ x + self._gam[:, 0] * f_s + self._gam[:, 1] * f_b
            cap = self.gear_force
            f_g = 0.0
            if cap > 0.0:  # friction on the sling: stick if the stopping force is within cap
                f_stop = -nxt[1] / self._gam[1, 0]
                f_g = f_stop if abs(f_stop) <= cap else -math.copysign(cap, nxt[1])
                nxt = nxt + self._gam[:, 0] * f_g
            if audit is not None:
                self._account(audit, x, nxt, f_b, self._friction + f_g)
            x = nxt
        self._x = x
        self._outputs(f_s, f_b0)
        return True

    def _account(self, audit: list, x: np.ndarray, nxt: np.ndarray, f_b: float,
                 f_loss: float) -> None:
        """Work of the held forces over a substep (exact: force x displacement) and the
        dampers' loss (trapezoid)."""
        du, dub = nxt[0] - x[0], nxt[2] - x[2]
        audit[0] += self.rope_force * du
        audit[1] -= self.hang_force * du
        audit[2] += self.buffer_force * du
        audit[3] += f_b * dub
        audit[4] -= f_loss * du
        cp, cf = self.pad_damping, self._cf
        p0 = cp * (x[1] - x[3]) ** 2 + cf * (x[3] - x[5]) ** 2
        p1 = cp * (nxt[1] - nxt[3]) ** 2 + cf * (nxt[3] - nxt[5]) ** 2
        audit[5] += 0.5 * self._h * (p0 + p1)

    def _outputs(self, f_s, f_b):
        x = self._x
        ms, mb, mf = self._masses()
        self.position = self.initial_position + x[2]
        self.velocity = x[3]
        self.beam_position = self.initial_position - self.beam_offset + x[0]
        self.beam_velocity = self.sling_velocity = x[1]
        self.pad_compression = x[0] - x[2]
        self.acc_z = (self._kf * (x[2] - x[4]) + self._cf * (x[3] - x[5])) / mf
        # lateral: accelerations of the state at the end of the step, at the floor centre
        lx = self._lx
        loads = self._moments
        if self._guides.active:  # the loads beyond the springs at the state now
            loads = loads + self._contact_loads(np.concatenate((lx, self._lat_u, loads)))
        acc = self._la @ np.concatenate((lx, self._lat_u, loads))
        hs = -self.com_height
        self.tilt_x, self.tilt_y = lx[2], lx[6]
        self.lateral_x, self.lateral_y = lx[0], lx[4]
        tx = lx[2] + self.sensor_tilt_x if self.sensor_tilt_x else lx[2]  # neutral: as is
        ty = lx[6] + self.sensor_tilt_y if self.sensor_tilt_y else lx[6]
        self.acc_x = acc[1] + hs * acc[3] - self.gravity * math.sin(tx)
        self.acc_y = acc[5] + hs * acc[7] - self.gravity * math.sin(ty)
        normal = getattr(self, "_normal", 0.0)
        self._lateral_forces()  # the shoes' forces on the state at the end of the step
        self.shoe_friction, self.shoe_normal = self._friction, normal
        for k, shoe in enumerate(SHOES):
            setattr(self, f"shoe_{shoe}_fx", float(self._shoe_f[k]))
            setattr(self, f"shoe_{shoe}_fy", float(self._shoe_f[4 + k]))
        if self.energy_audit:
            (self.work_ropes, self.work_hang, self.work_buffer, self.work_body,
             self.loss_friction, self.loss_damping) = self._audit
        dp, df = x[0] - x[2], x[2] - x[4]
        self.energy = (0.5 * (ms * x[1] ** 2 + mb * x[3] ** 2 + mf * x[5] ** 2)
                       + 0.5 * self.pad_stiffness * dp ** 2 + 0.5 * self._kf * df ** 2
                       + (ms + mb + mf) * self.gravity * x[0])
