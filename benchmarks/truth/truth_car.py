"""Truth car for the gap benchmark: the car and its guides built another way than ours
(`fmus_src/elevator_car.py`, never imported by `cosim`).

Vertical: sling, damper pads, car body with its load and the floor panel (its mode with the
body at floor_frequency), stepped exactly over each internal step.
Laterally richer than ours: the car is a rigid body in x, y, both tilts and yaw; the guide
rails are the left and the right rail of the profile file, each on its own (ours follow
their average); each roller shoe has two x rollers either side of the rail blade and one y
roller on the blade's tip, every roller a unilateral contact pressed on by its preload (it
lifts off beyond it); the y rollers of the left and the right shoe of a level hold the car
between them, so the rails' gauge changes their pressure. Sliding shoes (shoe_type 1) are
gib liners with free play and the progressive stiffness of their lab tests (thesis 3.2: a
linear estimate was used there): F = k (d + d^3 / d_ref^2) beyond the play. Friction along
the rails is mu times every contact's pressure, on the sling.
Effects, written here from their physics: a flat spot on one roller, the sensor's tilt, an
off-centre load, a step at one rail's joint (one rail, one axis); outside our catalogue: a
door panel's own mode (a mass on a spring in x at the door's height, excited by its own
white force).
Lateral motion: semi-implicit Euler at the internal step (1 ms: the stiffest lateral mode
is near 10 Hz; the flat spot's contact lasts about 10 ms at 1 m/s).
"""

from __future__ import annotations

import math

import numpy as np
from elevator_fmu_kit import CosimSlave
from scipy.linalg import expm

LEVEL = np.array([1.0, 1.0, -1.0, -1.0])  # top left, top right, bottom left, bottom right
SIDE = np.array([-1.0, 1.0, -1.0, 1.0])  # left rail at -y, right rail at +y


class truth_car(CosimSlave):
    description = "Truth car: yawing rigid car on unilateral rollers, left and right rails"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        r = self.real
        for name, unit, start in (
                ("gravity", "m/s2", 9.81), ("sling_mass", "kg", 300.0),
                ("body_mass", "kg", 420.0), ("floor_mass", "kg", 40.0), ("load", "kg", 80.0),
                ("pad_stiffness", "N/m", 4.0e6), ("pad_damping", "N.s/m", 6.0e3),
                ("floor_frequency", "Hz", 87.0), ("floor_damping_ratio", "1", 0.03),
                ("initial_position", "m", 18.0), ("beam_offset", "m", 0.4),
                ("noise_psd", "N2/Hz", 1.5), ("noise_psd_x", "N2/Hz", 0.5),
                ("noise_psd_y", "N2/Hz", 0.5), ("noise_speed", "m/s", 0.0),
                ("noise_speed_exponent", "1", 3.0), ("inertia_x", "kg.m2", 770.0),
                ("inertia_y", "kg.m2", 715.0), ("inertia_z", "kg.m2", 600.0),
                ("com_height", "m", 1.3), ("shoe_top", "m", 1.25), ("shoe_bottom", "m", 1.25),
                ("rail_half_gauge", "m", 0.8), ("shoe_kx", "N/m", 2.5e5),
                ("shoe_ky", "N/m", 2.5e5), ("shoe_cx", "N.s/m", 700.0),
                ("shoe_cy", "N.s/m", 700.0), ("shoe_mu", "1", 0.05),
                ("roller_preload", "m", 5.0e-4), ("shoe_play", "m", 0.0),
                ("shoe_d_ref", "m", 2.0e-3), ("rail_scale_x", "1", 0.7),
                ("rail_scale_y", "1", 0.4), ("flat_depth", "m", 0.0),
                ("flat_diameter", "m", 0.072), ("sensor_tilt_x", "rad", 0.0),
                ("sensor_tilt_y", "rad", 0.0), ("load_offset_x", "m", 0.0),
                ("load_offset_y", "m", 0.0), ("door_mass", "kg", 0.0),
                ("door_frequency", "Hz", 35.0), ("door_damping_ratio", "1", 0.02),
                ("door_height", "m", 1.1), ("door_noise_psd", "N2/Hz", 0.0),
                ("rail_step_height", "m", -1.0e9), ("rail_step", "m", 0.0),
                ("internal_step", "s", 1.0e-3)):
            r(name, "parameter", unit, start)
        self.integer("shoe_type", "parameter", 0, "0 roller shoes, 1 sliding shoes")
        self.integer("flat_shoe", "parameter", 0, "0-3: top left, top right, bottom left, "
                     "bottom right; its front x roller has the flat")
        self.integer("rail_step_rail", "parameter", 0, "the stepped rail: 0 left, 1 right")
        self.integer("rail_step_axis", "parameter", 1, "its step across the car: 0 x, 1 y")
        self.string("rail_file", "parameter", "")
        self.integer("seed", "parameter", 0)
        for name in ("rope_force", "hang_force", "buffer_force", "gear_force"):
            r(name, "input", "N", 0.0)
        for name, unit in (("acc_x", "m/s2"), ("acc_y", "m/s2"), ("acc_z", "m/s2"),
                           ("position", "m"), ("velocity", "m/s"), ("beam_position", "m"),
                           ("beam_velocity", "m/s"), ("sling_velocity", "m/s"),
                           ("shoe_friction", "N"), ("shoe_normal", "N"), ("tilt_x", "rad"),
                           ("tilt_y", "rad"), ("yaw", "rad"), ("rollers_lifted", "1")):
            r(name, "output", unit, 0.0)

    # -- rails -------------------------------------------------------------------------------
    def _load_rails(self) -> None:
        self._rz = None
        if not self.rail_file:
            return
        with open(self.rail_file, encoding="utf-8") as f:
            lines = [ln.strip() for ln in f if ln.strip() and not ln.startswith("#")]
        head = lines[0].split(",")
        data = np.array([[float(x) for x in ln.split(",")] for ln in lines[1:]])
        col = {name: data[:, i] for i, name in enumerate(head)}
        z = col["height_m"]
        self._dz, self._span = float(z[1] - z[0]), float(z[-1] - z[0])
        self._z0 = float(z[0])
        sides = [("left", self.rail_scale_x, self.rail_scale_y),
                 ("right", self.rail_scale_x, self.rail_scale_y)]
        tab = {}
        for side, sx, sy in sides:
            x, y = col[f"{side}_x_mm"] * 1e-3 * sx, col[f"{side}_y_mm"] * 1e-3 * sy
            tab[side] = np.array([x, y, np.gradient(x, z), np.gradient(y, z)])
        # per shoe: its own rail's x, y and their slopes on the profile's uniform grid
        self._tab = np.array([tab["right" if s > 0 else "left"] for s in SIDE])
        self._rz = z

    def _rails(self, heights: np.ndarray, v: float) -> tuple[np.ndarray, ...]:
        """x and y of each shoe's own rail at its height, and their rates."""
        r = np.zeros((4, 4))
        if self._rz is not None:
            span = self._span
            zz = np.abs(heights - self._z0) % (2 * span)
            zz = np.where(zz > span, 2 * span - zz, zz)  # mirrored beyond the profile
            u = zz / self._dz
            i = np.minimum(u.astype(int), self._tab.shape[2] - 2)
            w = (u - i)[:, None]
            rows = np.arange(4)
            a, b = self._tab[rows, :, i], self._tab[rows, :, i + 1]
            r = a + w * (b - a)
        if self.rail_step:  # a joint whose upper section stands off: a jump in offset at
            on = (SIDE > 0) == bool(self.rail_step_rail)  # its height, no slope to feel
            r[:, int(self.rail_step_axis) % 2] += np.where(
                on & (heights >= self.rail_step_height), self.rail_step, 0.0)
        return r[:, 0], r[:, 1], r[:, 2] * v, r[:, 3] * v

    # -- guides ------------------------------------------------------------------------------
    def _pressures(self, ex, ey, vx, vy, flat):
        """Forces on the car (x and y, per shoe) and the contacts' total pressure."""
        p, kx, ky, cx, cy = (self.roller_preload, self.shoe_kx, self.shoe_ky, self.shoe_cx,
                             self.shoe_cy)
        if self.shoe_type == 1:
            fx, nx = self._liner(ex, vx, kx, cx)
            fy, ny = self._liner(ey, vy, ky, cy)
            return fx, fy, nx + ny, 0
        front = np.maximum(0.0, 0.5 * kx * (p - flat - ex) - 0.5 * cx * vx)  # pushes +x
        back = np.maximum(0.0, 0.5 * kx * (p + ex) + 0.5 * cx * vx)  # pushes -x
        left = SIDE < 0  # a left y roller pushes the car +y, a right one -y
        tip = np.where(left, np.maximum(0.0, ky * (p - ey) - cy * vy),
                       np.maximum(0.0, ky * (p + ey) + cy * vy))
        fy = np.where(left, tip, -tip)
        lifted = int(np.sum(front == 0) + np.sum(back == 0) + np.sum(tip == 0))
        return front - back, fy, float(front.sum() + back.sum() + tip.sum()), lifted

    def _liner(self, e, v, k, c):
        gap = 0.5 * self.shoe_play
        d = np.sign(e) * np.maximum(np.abs(e) - gap, 0.0)
        f = -k * (d + d ** 3 / self.shoe_d_ref ** 2) - np.where(d != 0, c * v, 0.0)
        return f, float(np.abs(f).sum())

    def _flat(self, travelled: float) -> float:
        """How far the flat spot lets the roller's contact sink, rolled `travelled` metres."""
        if self.flat_depth <= 0:
            return 0.0
        rho = 0.5 * self.flat_diameter
        half = math.acos(1.0 - self.flat_depth / rho)
        psi = (travelled / rho + math.pi) % (2 * math.pi) - math.pi  # the flat at psi = 0
        return 0.0 if abs(psi) >= half else rho * (1.0 - math.cos(half) / math.cos(psi))

    # -- FMI ---------------------------------------------------------------------------------
    def exit_initialization_mode(self):
        ms, mb, mf = self.sling_mass, self.body_mass + self.load, self.floor_mass
        self._m = ms + mb + mf
        mu = mf * mb / (mf + mb)
        kf = mu * (2 * math.pi * self.floor_frequency) ** 2
        cf = 2 * self.floor_damping_ratio * math.sqrt(kf * mu)
        kp, cp = self.pad_stiffness, self.pad_damping
        a = np.zeros((8, 8))  # [u_s, v_s, u_b, v_b, u_f, v_f, F_sling, F_body]
        a[0, 1] = a[2, 3] = a[4, 5] = 1.0
        a[1, :6] = [-kp / ms, -cp / ms, kp / ms, cp / ms, 0, 0]
        a[3, :6] = [kp / mb, cp / mb, -(kp + kf) / mb, -(cp + cf) / mb, kf / mb, cf / mb]
        a[5, :6] = [0, 0, kf / mf, cf / mf, -kf / mf, -cf / mf]
        a[1, 6], a[3, 7] = 1.0 / ms, 1.0 / mb
        self._av = a
        self._h = self.internal_step
        e = expm(a * self._h)
        self._phi, self._gam = e[:6, :6], e[:6, 6:]
        self._xv = np.zeros(6)
        self._w0 = self._m * self.gravity
        self._load_rails()
        self._q = np.zeros(5)  # x, y, tilt_x, tilt_y, yaw
        self._dq = np.zeros(5)
        self._door = np.zeros(2)  # the door panel's x against the car, its rate
        self._acc = np.zeros(5)
        ss = np.random.SeedSequence([int(self.seed), 0xCA7])
        self._rng = np.random.Generator(np.random.PCG64(ss))
        self._sig = [math.sqrt(s / (2 * self._h)) for s in
                     (self.noise_psd, self.noise_psd_x, self.noise_psd_y, self.door_noise_psd)]
        self._settle()
        self._friction = self._normal = 0.0
        self._lifted = 0
        self._outputs()

    def _settle(self, seconds: float = 10.0) -> None:
        """The lateral static equilibrium on the rails of the start with the load's moment."""
        quiet, self._sig = self._sig, [0.0] * 4
        for _ in range(int(seconds / self._h)):
            self._lateral(0.0, 0.0, 0.0)
            if np.abs(self._dq).max() < 1e-10:
                break
        self._sig = quiet

    def _lateral(self, floor_u: float, v: float, t: float) -> None:
        """One semi-implicit Euler step of the lateral motion (car floor at floor_u from its
        start, moving at v)."""
        q, dq, h = self._q, self._dq, self._h
        lever = np.where(LEVEL > 0, self.shoe_top, -self.shoe_bottom)
        ys = SIDE * self.rail_half_gauge
        z = self.initial_position + floor_u + self.com_height + lever
        rx, ry, drx, dry = self._rails(z, v)
        ex = q[0] + lever * q[2] - ys * q[4] - rx
        ey = q[1] + lever * q[3] - ry
        vx = dq[0] + lever * dq[2] - ys * dq[4] - drx
        vy = dq[1] + lever * dq[3] - dry
        flat = np.zeros(4)
        if self.flat_depth > 0:
            flat[self.flat_shoe] = self._flat(floor_u)
        fx, fy, self._normal, self._lifted = self._pressures(ex, ey, vx, vy, flat)
        g = self.gravity
        noise = self._rng.standard_normal(3) * self._sig[1:] * self._rolling(v)
        # the door panel: a mass on a spring in x at the door's height
        door_f = 0.0
        if self.door_mass > 0:
            md = self.door_mass
            kd = md * (2 * math.pi * self.door_frequency) ** 2
            cd = 2 * self.door_damping_ratio * math.sqrt(kd * md)
            door_f = kd * self._door[0] + cd * self._door[1]  # on the car, +x
            hd = self.door_height - self.com_height
            a_car = self._acc[0] + hd * self._acc[2]
            self._door[1] += h * (-door_f / md - a_car + noise[2] / md)
            self._door[0] += h * self._door[1]
        hd = self.door_height - self.com_height
        load_g = (self.load * g * self.load_offset_x, self.load * g * self.load_offset_y)
        acc = np.array([
            (fx.sum() + noise[0] + door_f) / self._m,
            (fy.sum() + noise[1]) / self._m,
            ((lever * fx).sum() + hd * door_f + load_g[0]) / self.inertia_y,
            ((lever * fy).sum() + load_g[1]) / self.inertia_x,
            (-(ys * fx).sum()) / self.inertia_z])
        self._acc = acc
        dq += h * acc
        q += h * dq

    def _rolling(self, v: float) -> float:
        """The body forces' amplitude factor: their PSD holds at noise_speed and goes as the
        speed to noise_speed_exponent (noise_speed <= 0: stationary)."""
        if self.noise_speed <= 0:
            return 1.0
        return math.pow(abs(v) / self.noise_speed, 0.5 * self.noise_speed_exponent)

    def do_step(self, t, dt):
        n = max(1, round(dt / self._h))
        f_ropes = self.rope_force - self.hang_force - self._w0 + self.buffer_force
        for i in range(n):
            x = self._xv
            self._lateral(x[2], x[3], t + i * self._h)
            v = x[1]
            self._friction = -self.shoe_mu * self._normal * v / math.sqrt(v * v + 1e-4)
            f_s = f_ropes + self._friction
            f_b = self._rng.standard_normal() * self._sig[0] * self._rolling(v)
            nxt = self._phi @ x + self._gam[:, 0] * f_s + self._gam[:, 1] * f_b
            cap = self.gear_force
            if cap > 0:  # the safety gear: sticks if the force that stops the sling is within
                stop = -nxt[1] / self._gam[1, 0]
                nxt = nxt + self._gam[:, 0] * (stop if abs(stop) <= cap
                                               else -math.copysign(cap, nxt[1]))
            self._xv = nxt
        self._outputs()
        return True

    def _outputs(self):
        x, g = self._xv, self.gravity
        a = self._av[:6, :6] @ x  # the floor panel's acceleration (forces held aside)
        self.acc_z = float(a[5])
        self.position = self.initial_position + x[2]
        self.velocity = x[3]
        self.beam_position = self.initial_position - self.beam_offset + x[0]
        self.beam_velocity = self.sling_velocity = x[1]
        floor = -self.com_height
        q, acc = self._q, self._acc
        self.acc_x = acc[0] + floor * acc[2] - g * math.sin(q[2] + self.sensor_tilt_x)
        self.acc_y = acc[1] + floor * acc[3] - g * math.sin(q[3] + self.sensor_tilt_y)
        self.tilt_x, self.tilt_y, self.yaw = float(q[2]), float(q[3]), float(q[4])
        self.shoe_friction, self.shoe_normal = self._friction, self._normal
        self.rollers_lifted = float(self._lifted)
