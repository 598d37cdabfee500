"""A rope set with mass: its longitudinal waves as modes, the rest of its mass at its ends.

One side of the roping (sheave to car, or sheave to counterweight) is a path of length L
over all R falls: from the sheave (s = 0) down to the first pulley, up and so on, to the
hitch spring k_h at s = L. The body's pulleys sit at s_p = l, 3 l, ... (l = L / R, a fall)
and, for odd R, the hitch is on the body. Pulleys are frictionless, so rope slides round
them and the path is one rod (n EA, n rho, Kelvin-Voigt damping beta, the hitch's too).

Its material displacement along the path (towards the sheave) is a quasi-static field, the
massless model's: uniform tension N = k e (k = EA / L_e, L_e = L + EA / k_h, e the side's
extension), u_qs(s) = a - N s / EA - 2 b j(s), a the sheave end's displacement, b the
body's height, j(s) the body's pulleys before s; plus modes q_i sin(k_i s) of the rod held
at the sheave and on its hitch at L (sin x + (EA / (k_h L)) x cos x = 0, x = k_i L; w_i =
c k_i, c = sqrt(EA / rho)). The modes' strain energy is orthogonal to the quasi-static
field's, so they load the ends only through inertia (Lagrange): m_i q_i'' + beta m_i w_i^2
q_i' + m_i w_i^2 q_i = -(A_i a'' + B_i b''), A_i, B_i the modes' overlap with the field's
acceleration (rho times the integrals of sin(k_i s) (1 - s / L_e) and of sin(k_i s) (R s /
L_e - 2 j(s)), in closed form); the rope's pull on the sheave end is w_i^2 A_i (q_i + beta
q_i') per mode, on the body w_i^2 B_i (q_i + beta q_i'). The modes up to `cutoff` Hz are
kept; the mass of the rest stays at the ends as residual masses (rho L / 3 at each end of
a 1:1 rope on a rigid hitch without modes), so the rope's mass counts at any length.

Each mode is stepped exactly for its forcing held over a substep; the ends' accelerations
are those of the substep before (the rope's mass is a few per cent of the bodies', so the
lag is stable). A slack side carries no waves: its modes are reset.
"""

from __future__ import annotations

import math

MAX_MODES = 60  # a 200 Hz cutoff keeps 14 modes on a 117 m path; more is a mistake
# the modes follow the path's length when it has changed by 0.1 %: their frequencies move
# by as much (0.1 Hz at 100 Hz, within a 10 s spectrum's resolution); every step would
# cost a fifth of a ride's time in trigonometry
LENGTH_TOL = 1e-3


def _root(i: int, lam: float, guess: float | None = None) -> float:
    """x in ((i - 1/2) pi, i pi) with sin x + lam x cos x = 0: Newton from a guess (the
    root of the length before), bisection if it strays."""
    lo, hi = (i - 0.5) * math.pi, i * math.pi
    if guess is not None and lo < guess < hi:
        x = guess
        for _ in range(8):
            s, c = math.sin(x), math.cos(x)
            dx = (s + lam * x * c) / ((1 + lam) * c - lam * x * s)
            x -= dx
            if not lo < x < hi:
                break
            if abs(dx) < 1e-13 * x:
                return x
    f_lo = math.sin(lo) + lam * lo * math.cos(lo)
    for _ in range(60):
        mid = 0.5 * (lo + hi)
        f = math.sin(mid) + lam * mid * math.cos(mid)
        if (f > 0) == (f_lo > 0):
            lo, f_lo = mid, f
        else:
            hi = mid
    return 0.5 * (lo + hi)


class RopeModes:
    """One side's rope mass. Call `set_length` once a step; per substep, `fa, fb` are the
    forces on the ends (from the state and the ends' last accelerations), and `advance`
    (with the new ones) steps the modes and returns the next forces."""

    def __init__(self, ea: float, rho: float, beta: float, roping: float, cutoff: float,
                 hitch: float):
        r = int(round(roping))
        if r < 1 or abs(roping - r) > 1e-9:
            raise ValueError(f"roping = {roping}: rope waves need a whole roping ratio >= 1")
        self.ea, self.rho, self.beta, self.cutoff, self.h = ea, rho, beta, cutoff, 0.0
        self.hitch, self.roping = hitch, r
        self.c = math.sqrt(ea / rho)
        self.q: list[float] = []
        self.v: list[float] = []
        self.length = -1.0
        self.acc_a = self.acc_b = 0.0  # the ends' accelerations of the last substep
        self.fa = self.fb = 0.0
        self._x: list[float] = []  # the modes' roots x = k L at the last length

    def set_length(self, length: float, h: float) -> None:
        """Modes and residual masses for a path of this length (m), stepped by h (s)."""
        length = max(length, 0.05)
        if abs(length - self.length) <= LENGTH_TOL * length and abs(h - self.h) <= 1e-9 * h:
            return  # (a host's steps differ in their last bits: the same step)
        self.length, self.h = length, h
        ea, rho, beta, big_l, rp = self.ea, self.rho, self.beta, length, self.roping
        le = big_l + ea / self.hitch
        lam = ea / (self.hitch * big_l)
        pulleys = [(2 * p - 1) * big_l / rp for p in range(1, rp // 2 + 1)]
        # the quasi-static field's inertia: rho times the integrals of (1 - s / le)^2,
        # (1 - s / le)(R s / le - 2 j), (R s / le - 2 j)^2 over the path
        m_aa = rho * (big_l - big_l ** 2 / le + big_l ** 3 / (3 * le * le))
        m_ab = rho * (rp * (big_l ** 2 / (2 * le) - big_l ** 3 / (3 * le * le))
                      - 2 * sum((big_l - sp) - (big_l ** 2 - sp * sp) / (2 * le)
                                for sp in pulleys))
        edges = pulleys + [big_l]
        m_bb = rho * (rp * rp * big_l ** 3 / (3 * le * le)
                      - 4 * rp / le * sum((big_l ** 2 - sp * sp) / 2 for sp in pulleys)
                      + 4 * sum((m + 1) ** 2 * (edges[m + 1] - edges[m])
                                for m in range(len(pulleys))))
        roots, self.step, self.w, self.m = self._x, [], [], []
        self._x = []
        for i in range(1, MAX_MODES + 1):
            x = _root(i, lam, roots[i - 1] if i <= len(roots) else None)
            self._x.append(x)
            k = x / big_l
            wi = self.c * k
            if wi > 2 * math.pi * self.cutoff or beta * wi / 2 >= 0.9:
                break  # beyond the cutoff, or so damped it is quasi-static
            sx, cx = math.sin(x), math.cos(x)
            mi = rho * (big_l / 2 - math.sin(2 * x) / (4 * k))
            ai = rho * ((1 - cx) / k - (sx - x * cx) / (k * k * le))
            bi = rho * (rp * (sx - x * cx) / (k * k * le)
                        - 2 * sum(math.cos(k * sp) - cx for sp in pulleys) / k)
            m_aa -= ai * ai / mi
            m_ab -= ai * bi / mi
            m_bb -= bi * bi / mi
            z = beta * wi / 2  # exact step of q'' + 2 z w q' + w^2 q = f, f held
            wd = wi * math.sqrt(1 - z * z)
            e, c, s = math.exp(-z * wi * h), math.cos(wd * h), math.sin(wd * h)
            self.step.append((e * (c + z * wi / wd * s), e * s / wd, -e * wi * wi / wd * s,
                              e * (c - z * wi / wd * s), ai / (mi * wi * wi),
                              bi / (mi * wi * wi), wi * wi * ai, wi * wi * bi))
            self.w.append(wi)
            self.m.append(mi)
        n = len(self.step)
        del self.q[n:], self.v[n:]
        self.q += [0.0] * (n - len(self.q))
        self.v += [0.0] * (n - len(self.v))
        self.m_aa, self.m_ab, self.m_bb = m_aa, m_ab, m_bb
        self.fa, self.fb = self._forces(self.acc_a, self.acc_b)

    def _forces(self, acc_a: float, acc_b: float) -> tuple[float, float]:
        fa = -self.m_aa * acc_a - self.m_ab * acc_b
        fb = -self.m_ab * acc_a - self.m_bb * acc_b
        beta = self.beta
        for qi, vi, st in zip(self.q, self.v, self.step):
            fa += st[6] * (qi + beta * vi)
            fb += st[7] * (qi + beta * vi)
        return fa, fb

    def advance(self, acc_a: float, acc_b: float) -> tuple[float, float]:
        """Step the modes over one substep, forced by the ends' accelerations (m/s2); the
        force of the rope's mass on the sheave end (along a, up) and on the body (up)."""
        self.acc_a, self.acc_b = acc_a, acc_b
        fa = -self.m_aa * acc_a - self.m_ab * acc_b
        fb = -self.m_ab * acc_a - self.m_bb * acc_b
        q, v, beta = self.q, self.v, self.beta
        for i, (p11, p12, p21, p22, ka, kb, ga, gb) in enumerate(self.step):
            qp = -(ka * acc_a + kb * acc_b)
            d = q[i] - qp
            qi = qp + p11 * d + p12 * v[i]
            vi = v[i] = p21 * d + p22 * v[i]
            q[i] = qi
            u = qi + beta * vi  # the modes' elastic and Kelvin-Voigt pull
            fa += ga * u
            fb += gb * u
        self.fa, self.fb = fa, fb
        return fa, fb

    def slack(self) -> None:
        """A slack side: no waves, no inertia carried."""
        self.q[:] = [0.0] * len(self.q)
        self.v[:] = [0.0] * len(self.v)
        self.acc_a = self.acc_b = self.fa = self.fb = 0.0

    def energy(self) -> float:
        """The modes' energy (J): kinetic and strain."""
        e = 0.0
        for qi, vi, wi, mi in zip(self.q, self.v, self.w, self.m):
            e += mi * (vi * vi + wi * wi * qi * qi)
        return 0.5 * e
