"""An independent linear model of the elevator's vertical chain, in the frequency domain, to
check the co-simulation against: sheave, motor on its mount, the two rope sides (hitch
springs in series, stiffness-proportional damping), sling, car body on its pads, floor panel,
counterweight. The speed controller's proportional path, seen from the sheave, is a damper
of 2 pi f_b J_eq on the sheave's rotation (its integral and position paths are negligible
above the rope modes).

Ropes with mass (the hoisting's rope_waves_to >= 0): each side is the wave equation's own
solution along its path, a rod over all falls with a jump of 2 y at each of the body's
pulleys (the rope slides round it), the hitch spring at its end and the Kelvin-Voigt
modulus EA (1 + i w beta): a dynamic stiffness between the sheave end (r theta + z, or
-r theta + z) and the body, at each frequency (`response`); `modes` is the massless chain's.

The floor-mode constants are those of the car FMU's docstring: the floor's local mode with the
car body at floor_frequency.
"""

from __future__ import annotations

import math

import numpy as np

from cosim import load_spec

DOFS = ("theta", "mount", "sling", "body", "floor", "cwt")


def rod_stiffness(w: float, length: float, ea0: float, rho: float, k_h0: float, beta: float,
                  roping: int) -> np.ndarray:
    """Dynamic stiffness [[a, a], [a, y], [y, a], [y, y]] of a side's rope (a rod over its
    path of `length`, the body's pulleys a jump of 2 y, the hitch spring k_h0 at its end,
    EA and k_h times (1 + i w beta)) at w rad/s: the forces on the sheave end (along a) and
    on the body, negated, per unit a and y."""
    ea, k_h = ea0 * (1 + 1j * w * beta), k_h0 * (1 + 1j * w * beta)
    k = w * np.sqrt(rho / ea)
    fall = length / roping
    cuts = [(2 * p - 1) * fall for p in range(1, roping // 2 + 1)]  # the body's pulleys
    n = len(cuts) + 1  # segments, u_j = A_j cos ks + B_j sin ks, N = -EA u'
    out = np.zeros((2, 2), dtype=complex)
    for col, (a, y) in enumerate(((1.0, 0.0), (0.0, 1.0))):
        m = np.zeros((2 * n, 2 * n), dtype=complex)
        rhs = np.zeros(2 * n, dtype=complex)
        m[0, :2], rhs[0] = (1.0, 0.0), a  # u_1(0) = a
        for j, s in enumerate(cuts):  # jump 2 y, tension continuous
            c, sn = np.cos(k * s), np.sin(k * s)
            m[1 + 2 * j, 2 * j:2 * j + 4] = (c, sn, -c, -sn)
            rhs[1 + 2 * j] = 2 * y
            m[2 + 2 * j, 2 * j:2 * j + 4] = (-sn, c, sn, -c)
        c, sn = np.cos(k * length), np.sin(k * length)
        # the end on its hitch spring: -EA u'(L) = k_h (u(L) - y on the body if odd)
        m[-1, -2:] = (ea * k * sn - k_h * c, -ea * k * c - k_h * sn)
        rhs[-1] = -k_h * y if roping % 2 else 0.0
        coef = np.linalg.solve(m, rhs)
        f_a = ea * k * coef[1]  # -N(0) = EA u'(0)

        def tension(j, s, cf=coef):  # N = -EA u' of segment j at s
            return -ea * k * (-cf[2 * j] * np.sin(k * s) + cf[2 * j + 1] * np.cos(k * s))

        f_b = sum(2 * tension(j, s) for j, s in enumerate(cuts))
        if roping % 2:
            f_b += tension(n - 1, length)
        out[:, col] = (-f_a, -f_b)
    return out


class VerticalChain:
    def __init__(self, spec_path, car_position: float, sets: dict | None = None,
                 braked: bool = False):
        spec = load_spec(spec_path)
        p = {c: dict(spec.components[c].parameters) for c in spec.components}
        for key, value in (sets or {}).items():
            c, k = key.split(".")
            p[c][k] = value
        h, car, ctl = p["hoisting"], p["car"], p["controller"]
        r, R = h["sheave_radius"], h["roping"]
        ea = h["n_ropes"] * h["rope_EA"] * h.get("rope_factor", 1.0)
        y_b = car_position - h["beam_offset"]
        y_w = h["cwt_position_at_bottom"] - car_position + h["cwt_top_offset"]

        def k_rope(length):
            return 1.0 / (length / ea + 1.0 / h["hitch_stiffness"])

        lc, lw = R * (h["sheave_height"] - y_b), R * (h["sheave_height"] - y_w)
        kc, kw = k_rope(lc), k_rope(lw)
        self._rods = None
        if h.get("rope_waves_to", -1.0) >= 0:  # (top-end map, body dof, path length)
            self._rods = [(np.array([r, 1, 0, 0, 0, 0.0]), 2, lc),
                          (np.array([-r, 1, 0, 0, 0, 0.0]), 5, lw)]
            self._rope = (ea, h["n_ropes"] * h["rope_density"], h["hitch_stiffness"],
                          h["rope_beta"], int(round(R)))
        mb = car["body_mass"] + car["load"]
        mf = car["floor_mass"]
        mu = mf * mb / (mf + mb)
        kf = mu * (2 * math.pi * car["floor_frequency"]) ** 2
        cf = 2 * car["floor_damping_ratio"] * math.sqrt(kf * mu)
        n = len(DOFS)
        self.M = np.diag([h["sheave_inertia"], h["motor_mass"], car["sling_mass"], mb, mf,
                          h["cwt_mass"]])
        K, C = np.zeros((n, n)), np.zeros((n, n))
        beta = h["rope_beta"]
        # rope extensions as rows of a map from the dofs: e_c = r th + z - R y_s, e_w = -r th
        # + z - R y_w; pads y_s - y_b; floor y_b - y_f; mount z
        ropes = [([r, 1, -R, 0, 0, 0], kc, beta * kc), ([-r, 1, 0, 0, 0, -R], kw, beta * kw)]
        springs = [([0, 1, 0, 0, 0, 0], h["mount_stiffness"], h["mount_damping"]),
                   ([0, 0, 1, -1, 0, 0], car["pad_stiffness"], car["pad_damping"]),
                   ([0, 0, 0, 1, -1, 0], kf, cf)]
        for row, k, c in springs:
            b = np.array(row, dtype=float)
            K += k * np.outer(b, b)
            C += c * np.outer(b, b)
        self._K0, self._C0 = K.copy(), C.copy()  # without the ropes (rods in response)
        for row, k, c in ropes:
            b = np.array(row, dtype=float)
            K += k * np.outer(b, b)
            C += c * np.outer(b, b)
        G = r / R
        m_lin = (ctl["car_mass"] + ctl["load"] + ctl["cwt_mass"]
                 + 2 * R * ctl["n_ropes"] * ctl["rope_density"] * ctl["sheave_height"])
        ctl_damping = 2 * math.pi * ctl["speed_bandwidth"] * (ctl["sheave_inertia"]
                                                              + m_lin * G * G)
        C[0, 0] += ctl_damping
        self._C0[0, 0] += ctl_damping
        if braked:  # the brake holds the sheave: a stiff torsion spring on its rotation
            self._K0[0, 0] += 1e6 * K.max()
            K[0, 0] += 1e6 * K.max()
        self.K, self.C = K, C

    def _rod(self, w: float, length: float) -> np.ndarray:
        """One side's rope at w rad/s (`rod_stiffness` with this chain's rope)."""
        return rod_stiffness(w, length, *self._rope)

    def response(self, f: float, force: np.ndarray) -> np.ndarray:
        """Complex displacement amplitudes of the dofs for a harmonic load at f Hz."""
        w = 2 * math.pi * f
        if self._rods is None:
            return np.linalg.solve(self.K + 1j * w * self.C - w * w * self.M, force)
        dyn = self._K0 + 1j * w * self._C0 - w * w * self.M
        for top, body, length in self._rods:
            t = np.zeros((2, len(DOFS)))
            t[0], t[1, body] = top, 1.0
            dyn = dyn + t.T @ self._rod(w, length) @ t
        return np.linalg.solve(dyn, force)

    def response_peak(self, load: str, out: str, lo: float, hi: float,
                      accel: bool = False) -> float:
        """Frequency (Hz) of the largest response of dof `out` to a harmonic force on dof
        `load` between lo and hi (of its acceleration if accel)."""
        f = np.arange(lo, hi, 0.01)
        force = np.zeros(len(DOFS))
        force[DOFS.index(load)] = 1.0
        gain = [abs(self.response(x, force)[DOFS.index(out)]) * ((2 * math.pi * x) ** 2
                                                                 if accel else 1.0) for x in f]
        return float(f[int(np.argmax(gain))])

    def floor_acceleration_per_torque(self, f: float) -> float:
        """|acc of the floor panel| per N.m of torque on the sheave at f Hz."""
        x = self.response(f, np.array([1.0, 0, 0, 0, 0, 0]))
        return abs((2 * math.pi * f) ** 2 * x[DOFS.index("floor")])

    def modes(self) -> np.ndarray:
        """Undamped eigenfrequencies (Hz), ascending, without the rigid-body mode and the
        braked sheave's."""
        ev = np.linalg.eigvals(np.linalg.solve(self.M, self.K))
        f = np.sqrt(np.abs(ev.real)) / (2 * math.pi)
        return np.sort(f[(f > 0.5) & (f < 1e3)])
