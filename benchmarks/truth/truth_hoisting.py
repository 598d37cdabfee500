"""Truth hoisting for the gap benchmark: the same machine room as ours, built another way.

Not our model (`fmus_src/elevator_hoisting.py`) and never imported by `cosim`: the
benchmark's withheld truth. What is richer here:
- each rope fall (two on the car side, two on the counterweight side, 2:1 roping) is a chain
  of `masses_per_fall` point masses (the rope's own mass and its longitudinal waves, 20-60 Hz
  on these lengths), in rate form: each segment's elastic tension E obeys dE/dt = k (v_lower
  - v_upper), k = n EA (M+1) / L following the fall's length, with Kelvin-Voigt damping
  beta k; its tension is E plus the damping, so a length change never jumps a tension;
- the car and counterweight pulleys turn (inertia and bearing drag) instead of letting the
  rope slide freely between the falls;
- the brake is a compliant pad (a torsional spring and damper on an anchor that slides once
  the capacity is reached), not an ideal stick;
- the motor's disturbance is white noise from numpy's PCG64 at another level convention.
Effects, written here from their physics: groove run-out (eccentricity: the groove centre
circles the axis), rope ageing (a factor on EA), the mount's stiffness, and, outside our
catalogue, a rolling-bearing outer-race defect (a force train at 7.3 x rotation).
Left out (the benchmark's rides do not reach them): rope slip over the sheave (the output
traction_margin says how far from it the ride stays), slack ropes.

Integration: everything linear is one state-space system with the inputs as extra states
(the car pulleys' position moves at their velocity through the step), stepped exactly by
its matrix exponential, recomputed when a fall's length has changed by `relength` of itself.
"""

from __future__ import annotations

import math

import numpy as np
from elevator_fmu_kit import CosimSlave

PADE13 = (64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
          129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
          40840800.0, 960960.0, 16380.0, 182.0, 1.0)

FALLS = ("c1", "c2", "w1", "w2")  # car side: sheave to pulley, hitch to pulley; likewise cwt
# body states, then per fall: interior node velocities and segment elastic tensions
TH, W, Z, VZ, YW, VW, AC, VAC, AW, VAW = range(10)
# input states (held through a step, except yb which moves at vb)
INPUTS = ("yb", "vb", "one", "tq", "fb", "fm", "tx", "lr", "tha", "hw")


class truth_hoisting(CosimSlave):
    description = "Truth hoisting: chain ropes, turning pulleys, compliant brake"

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        r = self.real
        for name, unit, start in (
                ("gravity", "m/s2", 9.81), ("sheave_radius", "m", 0.17), ("roping", "1", 2.0),
                ("sheave_inertia", "kg.m2", 6.0), ("motor_mass", "kg", 250.0),
                ("mount_stiffness", "N/m", 4.8e6), ("mount_damping", "N.s/m", 3.5e3),
                ("n_ropes", "1", 4.0), ("rope_EA", "N", 2.6e6), ("rope_density", "kg/m", 0.23),
                ("rope_beta", "s", 1.0e-3), ("rope_ageing", "1", 1.0),
                ("hitch_stiffness", "N/m", 2.0e6), ("sheave_height", "m", 21.6),
                ("car_mass_total", "kg", 840.0), ("cwt_mass", "kg", 970.0),
                ("cwt_top_offset", "m", 2.5), ("cwt_position_at_bottom", "m", 18.3),
                ("initial_position", "m", 18.0), ("beam_offset", "m", 0.4),
                ("tc_density", "kg/m", 0.435), ("tc_fix_height", "m", 9.0),
                ("tc_length", "m", 10.5), ("chain_density", "kg/m", 0.0),
                ("chain_length", "m", 20.0),
                ("pulley_inertia", "kg.m2", 0.25), ("pulley_radius", "m", 0.2),
                ("pulley_drag", "N.s/m", 50.0),
                ("brake_stiffness", "N.m/rad", 5.0e6), ("brake_damping", "N.m.s/rad", 1.1e3),
                ("groove_runout", "m", 0.0), ("groove_runout_angle", "rad", 0.0),
                ("bearing_defect_force", "N", 0.0), ("bearing_defect_order", "1", 7.3),
                ("motor_noise_psd", "N2/Hz", 3.0), ("motor_noise_speed", "m/s", 0.0),
                ("motor_noise_exponent", "1", 3.0), ("relength", "1", 0.01),
                ("traction_mu", "1", 0.2)):
            r(name, "parameter", unit, start)
        self.integer("masses_per_fall", "parameter", 10)
        self.integer("seed", "parameter", 0)
        r("torque", "input", "N.m", 0.0, "air-gap torque")
        r("brake_torque", "input", "N.m", 1.0e4, "brake holding capacity")
        r("beam_position", "input", "m", 17.6)
        r("beam_velocity", "input", "m/s", 0.0)
        r("car_position", "input", "m", 18.0)
        r("cwt_buffer_force", "input", "N", 0.0)
        for name, unit in (("rope_force", "N"), ("cwt_rope_force", "N"), ("hang_force", "N"),
                           ("cwt_hang_force", "N"), ("sheave_speed", "rad/s"),
                           ("sheave_angle", "rad"), ("cwt_position", "m"),
                           ("cwt_velocity", "m/s"), ("rope_torque", "N.m"),
                           ("tension_car", "N"), ("tension_cwt", "N"), ("sheave_runout", "m"),
                           ("mount_deflection", "m"), ("traction_margin", "N")):
            r(name, "output", unit, 0.0)

    # -- layout ------------------------------------------------------------------------------
    def _layout(self) -> None:
        m = self.masses_per_fall
        base, self._v, self._e = 10, {}, {}
        for f in FALLS:
            self._v[f] = list(range(base, base + m))
            self._e[f] = list(range(base + m, base + 2 * m + 1))
            base += 2 * m + 1
        self._n = base
        self._u = {k: base + i for i, k in enumerate(INPUTS)}
        self._size = base + len(INPUTS)

    def _fall_lengths(self, yb: float, yw_top: float) -> dict[str, float]:
        lc, lw = self.sheave_height - yb, self.sheave_height - yw_top
        return {"c1": lc, "c2": lc, "w1": lw, "w2": lw}

    def _segments(self, f: str, length: float) -> tuple[np.ndarray, float]:
        """Segment stiffnesses of a fall (the hitch in series with a hitch-side top segment)
        and the mass of each of its nodes."""
        m = self.masses_per_fall
        ea = self.n_ropes * self.rope_EA * self.rope_ageing
        length = max(length, 0.05)
        k = np.full(m + 1, ea * (m + 1) / length)
        if f in ("c2", "w2"):
            k[0] = 1.0 / (1.0 / k[0] + 1.0 / self.hitch_stiffness)
        return k, self.n_ropes * self.rope_density * length / m

    def _boundary(self, f: str) -> tuple[dict[int, float], dict[int, float]]:
        """Velocities of a fall's top and bottom ends (downward positive), as coefficients
        of states: the car pulleys at vb, the pulleys' turning, sheave, mount and run-out."""
        r, u = self.sheave_radius, self._u
        if f == "c1":
            return {W: -r, VZ: -1.0, u["lr"]: -1.0}, {u["vb"]: -1.0, VAC: 1.0}
        if f == "c2":
            return {}, {u["vb"]: -1.0, VAC: -1.0}
        if f == "w1":
            return {W: r, VZ: -1.0, u["lr"]: -1.0}, {VW: -1.0, VAW: 1.0}
        return {}, {VW: -1.0, VAW: -1.0}

    def _tension_rows(self, f: str, k: np.ndarray) -> list[np.ndarray]:
        """Each segment's tension as a row over the state: E + beta k (v_lower - v_upper)."""
        top, bottom = self._boundary(f)
        v = self._v[f]
        rows = []
        for j in range(len(k)):
            row = np.zeros(self._size)
            row[self._e[f][j]] = 1.0
            upper = top if j == 0 else {v[j - 1]: 1.0}
            lower = bottom if j == len(k) - 1 else {v[j]: 1.0}
            for i, c in lower.items():
                row[i] += self.rope_beta * k[j] * c
            for i, c in upper.items():
                row[i] -= self.rope_beta * k[j] * c
            rows.append(row)
        return rows

    def _system(self, lengths: dict[str, float], braked: bool) -> tuple[np.ndarray, dict]:
        """The state matrix (inputs as states) and the rows of the tensions the outputs use."""
        n, u, g = self._size, self._u, self.gravity
        a = np.zeros((n, n))
        a[TH, W] = a[Z, VZ] = a[YW, VW] = a[AC, VAC] = a[AW, VAW] = 1.0
        a[u["yb"], u["vb"]] = 1.0
        ends = {}
        for f in FALLS:
            k, mass = self._segments(f, lengths[f])
            rows = self._tension_rows(f, k)
            top, bottom = self._boundary(f)
            v, e = self._v[f], self._e[f]
            for j in range(len(k)):  # dE/dt = k (v_lower - v_upper)
                lower = bottom if j == len(k) - 1 else {v[j]: 1.0}
                upper = top if j == 0 else {v[j - 1]: 1.0}
                for i, c in lower.items():
                    a[e[j], i] += k[j] * c
                for i, c in upper.items():
                    a[e[j], i] -= k[j] * c
            for i in range(len(v)):  # node i between segments i (above) and i+1 (below)
                a[v[i]] = (rows[i + 1] - rows[i]) / mass
                a[v[i], u["one"]] += g
            ends[f] = (rows[0], rows[-1])
        r, jm = self.sheave_radius, self.sheave_inertia
        a[W] = (r * (ends["w1"][0] - ends["c1"][0])) / jm
        a[W, u["tq"]] += 1.0 / jm
        a[W, u["tx"]] += 1.0 / jm
        if braked:
            a[W, TH] -= self.brake_stiffness / jm
            a[W, u["tha"]] += self.brake_stiffness / jm
            a[W, W] -= self.brake_damping / jm
        mm = self.motor_mass
        a[VZ] = -(ends["c1"][0] + ends["w1"][0]) / mm
        a[VZ, Z] -= self.mount_stiffness / mm
        a[VZ, VZ] -= self.mount_damping / mm
        a[VZ, u["one"]] -= g
        a[VZ, u["fm"]] += 1.0 / mm
        mw = self.cwt_mass
        a[VW] = (ends["w1"][1] + ends["w2"][1]) / mw
        a[VW, u["one"]] -= g
        a[VW, u["fb"]] += 1.0 / mw
        a[VW, u["hw"]] -= 1.0 / mw
        mp = self.pulley_inertia / self.pulley_radius ** 2
        for acc, vel, side in ((VAC, VAC, "c"), (VAW, VAW, "w")):
            a[acc] = (ends[side + "2"][1] - ends[side + "1"][1]) / mp
            a[acc, vel] -= self.pulley_drag / mp
        return a, ends

    def _step_matrix(self, dt: float) -> np.ndarray:
        key = (dt, self._braked)
        if key not in self._cache:
            a, self._ends = self._system(self._built_lengths, self._braked)
            self._cache[key] = expm(a * dt)
        return self._cache[key]

    def _maybe_relength(self) -> None:
        now = self._fall_lengths(self._x[self._u["yb"]], self._x[YW])
        if any(abs(now[f] - self._built_lengths[f]) > self.relength * self._built_lengths[f]
               for f in FALLS):
            self._built_lengths, self._cache = now, {}
            _, self._ends = self._system(now, self._braked)

    # -- FMI ---------------------------------------------------------------------------------
    def exit_initialization_mode(self):
        self._layout()
        g, mm = self.gravity, self.motor_mass
        x = np.zeros(self._size)
        u = self._u
        y0 = self.initial_position
        x[u["yb"]] = y0 - self.beam_offset
        x[u["one"]] = 1.0
        x[YW] = self.cwt_position_at_bottom - y0 + self.cwt_top_offset
        self._built_lengths = self._fall_lengths(x[u["yb"]], x[YW])
        self._braked, self._cache = self.brake_torque > 0, {}
        hang_c, hang_w = self._hang(y0, x[YW] - self.cwt_top_offset)
        x[u["hw"]] = hang_w
        bottoms = {"c": (self.car_mass_total * g + hang_c) / 2.0,
                   "w": (self.cwt_mass * g + hang_w) / 2.0}
        for f in FALLS:  # static tensions: each node carries its weight
            _, mass = self._segments(f, self._built_lengths[f])
            e = self._e[f]
            for j in range(len(e)):
                x[e[j]] = bottoms[f[0]] + (len(e) - 1 - j) * mass * g
        top_c, top_w = x[self._e["c1"][0]], x[self._e["w1"][0]]
        x[Z] = -(mm * g + top_c + top_w) / self.mount_stiffness
        self._z0 = x[Z]
        rope_torque = self.sheave_radius * (top_w - top_c)
        x[u["tha"]] = -rope_torque / self.brake_stiffness  # the brake holds the imbalance
        self._x = x
        _, self._ends = self._system(self._built_lengths, self._braked)
        ss = np.random.SeedSequence([int(self.seed), 0x7A07])
        self._rng = np.random.Generator(np.random.PCG64(ss))
        self._outputs()

    def _hang(self, y_car: float, y_w: float) -> tuple[float, float]:
        g = self.gravity
        cable = self.tc_density * g * (y_car - self.tc_fix_height + self.tc_length) / 2.0
        bottom = (y_car + y_w - self.chain_length) / 2.0  # the chain's lowest point
        return (cable + self.chain_density * g * (y_car - bottom),
                self.chain_density * g * (y_w - bottom))

    def _groove_centre(self, theta: float) -> tuple[float, float]:
        """The groove circle's centre relative to the axis (horizontal towards the
        counterweight, vertical up); it turns clockwise with the sheave."""
        e = self.groove_runout
        angle = math.pi - self.groove_runout_angle - theta
        return e * math.cos(angle), e * math.sin(angle)

    def do_step(self, t, dt):
        x, u = self._x, self._u
        x[u["yb"]], x[u["vb"]] = self.beam_position, self.beam_velocity
        cap = max(self.brake_torque, 0.0)
        braked = cap > 0
        if braked and not self._braked:
            x[u["tha"]] = x[TH]  # the pads close on the sheave where it is
        if braked != self._braked:
            self._braked, self._cache = braked, {}
        if braked:  # the pad's spring torque saturates at the capacity: the anchor slides
            spring = self.brake_stiffness * (x[u["tha"]] - x[TH])
            if abs(spring) > cap:
                x[u["tha"]] = x[TH] + math.copysign(cap, spring) / self.brake_stiffness
        self._maybe_relength()
        th, w = x[TH], x[W]
        cx, cy = self._groove_centre(th)
        t_c, t_w = self._ends["c1"][0] @ x, self._ends["w1"][0] @ x
        x[u["tx"]] = cx * (t_c + t_w)  # the lever arms' difference
        x[u["lr"]] = -cx * w  # d(cy)/dt: the centre turns with the sheave
        x[u["tq"]] = self.torque
        x[u["fb"]] = self.cwt_buffer_force
        fm = 0.0
        if self.motor_noise_psd > 0:
            level = math.sqrt(self.motor_noise_psd / (2.0 * dt))
            if self.motor_noise_speed > 0:  # its PSD goes as the car's speed to the exponent
                v = w * self.sheave_radius / self.roping
                level *= (abs(v) / self.motor_noise_speed) ** (0.5 * self.motor_noise_exponent)
            fm += level * self._rng.standard_normal()
        if self.bearing_defect_force:
            phase = (self.bearing_defect_order * th) % (2 * math.pi)
            fm += self.bearing_defect_force * (math.cos(phase / 2) ** 16 - 0.1964)
        x[u["fm"]] = fm
        x[u["hw"]] = self._hang(self.car_position, x[YW] - self.cwt_top_offset)[1]
        self._x = self._step_matrix(dt) @ x
        self._outputs()
        return True

    def _outputs(self):
        x = self._x
        ends = self._ends
        t_c1, t_w1 = ends["c1"][0] @ x, ends["w1"][0] @ x
        self.rope_force = ends["c1"][1] @ x + ends["c2"][1] @ x
        self.cwt_rope_force = ends["w1"][1] @ x + ends["w2"][1] @ x
        self.tension_car, self.tension_cwt = t_c1, t_w1
        self.rope_torque = self.sheave_radius * (t_c1 - t_w1)
        self.sheave_speed, self.sheave_angle = float(x[W]), float(x[TH])
        self.cwt_position = float(x[YW] - self.cwt_top_offset)
        self.cwt_velocity = float(x[VW])
        self.hang_force, self.cwt_hang_force = self._hang(self.car_position, self.cwt_position)
        self.sheave_runout = self._groove_centre(x[TH])[1]
        self.mount_deflection = float(x[Z] - self._z0)
        low, high = min(t_c1, t_w1), max(t_c1, t_w1)
        self.traction_margin = low * math.exp(self.traction_mu * math.pi) - high


def expm(a: np.ndarray) -> np.ndarray:
    """The matrix exponential by scaling and squaring with the [13/13] Pade approximant
    (Higham 2005); here because scipy's norm estimates cost tens of ms on this size."""
    b = PADE13
    s = max(0, int(math.ceil(math.log2(max(np.linalg.norm(a, 1), 1e-300) / 5.371920351148152))))
    a = a / 2.0 ** s
    eye = np.eye(len(a))
    a2 = a @ a
    a4 = a2 @ a2
    a6 = a4 @ a2
    u = a @ (a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2
             + b[1] * eye)
    v = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 \
        + b[0] * eye
    r = np.linalg.solve(v - u, v + u)
    for _ in range(s):
        r = r @ r
    return r
