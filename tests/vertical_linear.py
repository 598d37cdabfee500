"""An independent linear model of the elevator's vertical chain, in the frequency domain, to
check the co-simulation against: sheave, motor on its mount, the two rope sides (hitch
springs in series, stiffness-proportional damping), sling, car body on its pads, floor panel,
counterweight. The speed controller's proportional path, seen from the sheave, is a damper
of 2 pi f_b J_eq on the sheave's rotation (its integral and position paths are negligible
above the rope modes).

The floor-mode constants are those of the car FMU's docstring: the floor's local mode with the
car body at floor_frequency.
"""

from __future__ import annotations

import math

import numpy as np

from cosim import load_spec

DOFS = ("theta", "mount", "sling", "body", "floor", "cwt")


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

        kc = k_rope(R * (h["sheave_height"] - y_b))
        kw = k_rope(R * (h["sheave_height"] - y_w))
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
        springs = [([r, 1, -R, 0, 0, 0], kc, beta * kc), ([-r, 1, 0, 0, 0, -R], kw, beta * kw),
                   ([0, 1, 0, 0, 0, 0], h["mount_stiffness"], h["mount_damping"]),
                   ([0, 0, 1, -1, 0, 0], car["pad_stiffness"], car["pad_damping"]),
                   ([0, 0, 0, 1, -1, 0], kf, cf)]
        for row, k, c in springs:
            b = np.array(row, dtype=float)
            K += k * np.outer(b, b)
            C += c * np.outer(b, b)
        G = r / R
        m_lin = (ctl["car_mass"] + ctl["load"] + ctl["cwt_mass"]
                 + 2 * R * ctl["n_ropes"] * ctl["rope_density"] * ctl["sheave_height"])
        C[0, 0] += 2 * math.pi * ctl["speed_bandwidth"] * (ctl["sheave_inertia"]
                                                           + m_lin * G * G)
        if braked:  # the brake holds the sheave: a stiff torsion spring on its rotation
            K[0, 0] += 1e6 * K.max()
        self.K, self.C = K, C

    def response(self, f: float, force: np.ndarray) -> np.ndarray:
        """Complex displacement amplitudes of the dofs for a harmonic load at f Hz."""
        w = 2 * math.pi * f
        return np.linalg.solve(self.K + 1j * w * self.C - w * w * self.M, force)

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
