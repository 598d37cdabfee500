"""Seeded white noise on a fixed time grid, independent of the communication interval.

Sample i holds over [i*dt, (i+1)*dt). Its level is a one-sided PSD S over the band 0 to
1/(2 dt): variance S / (2 dt). Each channel has its own stream, spawned from the seed.
"""

from __future__ import annotations

import math

import numpy as np

_BLOCK = 4096


class WhiteNoise:
    def __init__(self, seed: int, psd: list[float], dt: float):
        self.dt = dt
        self.sigma = np.array([math.sqrt(max(s, 0.0) / (2.0 * dt)) for s in psd])
        self.active = bool(np.any(self.sigma > 0))
        children = np.random.SeedSequence(int(seed)).spawn(len(psd))
        self._rngs = [np.random.default_rng(c) for c in children]
        self._block = np.zeros((0, len(psd)))
        self._first = 0  # grid index of the block's first row

    def at(self, t: float) -> np.ndarray:
        """The samples (one per channel) holding at time t."""
        i = int(math.floor(t / self.dt + 1e-9))
        while i >= self._first + len(self._block):
            self._first += len(self._block)
            cols = [rng.standard_normal(_BLOCK) for rng in self._rngs]
            self._block = np.column_stack(cols) * self.sigma
        return self._block[i - self._first]


def rolling_gain(speed: float, speed_ref: float, exponent: float) -> float:
    """The amplitude factor of an excitation whose PSD goes as (|speed| / speed_ref) **
    exponent: a rolling contact over a roughness whose spatial PSD falls as k^-n excites a
    fixed frequency f through S(k = f / v) / v, so its PSD there grows as v^(n - 1), v^3 for
    the k^-4 of short-wave rail and race roughness. speed_ref <= 0: a stationary excitation
    (factor 1). At rest, 0."""
    if speed_ref <= 0.0:
        return 1.0
    return (abs(speed) / speed_ref) ** (0.5 * exponent)
