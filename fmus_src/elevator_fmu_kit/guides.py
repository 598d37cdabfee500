"""Guide shoes beyond the thesis' bilateral springs: preloaded roller pairs that lose contact,
sliding shoes with clearance, and a flat spot on one roller.

Per shoe and axis, two opposed contacts A (pushing the car +) and B (pushing it -), each
never pulling: f_A = max(0, kappa (s - d) - gamma d'), f_B = max(0, kappa (s + d) + gamma d'),
F = f_A - f_B, with d the shoe's displacement against the rail. Rollers preloaded by p: each
roller has half the shoe's stiffness and damping (kappa = k/2, s = p), so while both touch
F = -k d - c d', the thesis' spring; beyond |d| = p one lifts off and the stiffness halves.
Sliding shoes with a clearance g (the free play, g/2 each side): kappa = k, s = -g/2, no
force inside the play and an impact at each side. The normal force (for friction) is
f_A + f_B: a preload presses even when F = 0.
"""

from __future__ import annotations

import math

import numpy as np


class Guides:
    """Contact law of the eight (shoe, axis) pairs: x of the four shoes, then y."""

    def __init__(self, kx: float, ky: float, cx: float, cy: float, preload: float,
                 clearance_x: float, clearance_y: float):
        for name, value in (("roller_preload", preload), ("shoe_clearance_x", clearance_x),
                            ("shoe_clearance_y", clearance_y)):
            if value < 0:
                raise ValueError(f"{name} = {value}: must be >= 0 (0: the thesis' springs)")
        if preload > 0 and (clearance_x > 0 or clearance_y > 0):
            raise ValueError("roller_preload (roller guides) and shoe_clearance_x/_y (sliding "
                             "shoes) describe different shoes: set one of them, not both")
        self.active = preload > 0 or clearance_x > 0 or clearance_y > 0
        kappa, gamma, s = np.zeros(8), np.zeros(8), np.zeros(8)
        for axis, k, c, play in ((0, kx, cx, clearance_x), (1, ky, cy, clearance_y)):
            sl = slice(4 * axis, 4 * axis + 4)
            if play > 0:
                kappa[sl], gamma[sl], s[sl] = k, c, -0.5 * play
            elif preload > 0:
                kappa[sl], gamma[sl], s[sl] = 0.5 * k, 0.5 * c, preload
            else:  # the thesis' spring as two contacts that never lift off
                kappa[sl], gamma[sl], s[sl] = 0.5 * k, 0.5 * c, math.inf
        self._bilateral = np.isinf(s)
        self._kappa, self._gamma = kappa, gamma
        self._s = np.where(self._bilateral, 0.0, s)
        self._k = np.where(self._bilateral, 2 * kappa, 0.0)
        self._c = np.where(self._bilateral, 2 * gamma, 0.0)

    def forces(self, d: np.ndarray, dd: np.ndarray) -> tuple[np.ndarray, float]:
        """Rail forces on the shoes (8) and the sum of the contacts' normal forces."""
        s = self._s
        fa = np.maximum(0.0, self._kappa * (s - d) - self._gamma * dd)
        fb = np.maximum(0.0, self._kappa * (s + d) + self._gamma * dd)
        f = np.where(self._bilateral, -self._k * d - self._c * dd, fa - fb)
        normal = np.where(self._bilateral, np.abs(f), fa + fb)
        return f, float(normal.sum())


def flat_spot(angle: float, rate: float, radius: float, depth: float) -> tuple[float, float]:
    """Radial displacement of a roller's contact (towards its axle) and its rate, with a flat
    spot of `depth` centred at roller angle 0; `angle` is the roller's angle now.

    A chord of depth e on a circle of radius rho spans the half-angle a = acos(1 - e/rho);
    at contact angle psi within it the surface lies rho (1 - cos a / cos psi) inside the
    circle.
    """
    half = math.acos(1.0 - depth / radius)
    psi = (angle + math.pi) % (2 * math.pi) - math.pi
    if abs(psi) >= half:
        return 0.0, 0.0
    c = math.cos(psi)
    return (radius * (1.0 - math.cos(half) / c),
            -radius * math.cos(half) * math.sin(psi) / (c * c) * rate)
