"""Guide-rail misalignment along the shaft, looked up at the guide shoes' heights.

The profile file (CSV: height_m, left_x_mm, left_y_mm, right_x_mm, right_y_mm, on a uniform
height grid) covers 0..L; beyond, it is mirrored and repeated (period 2L), as the thesis
extended its 32 m measurement; below 0 it is mirrored too. Steps and bumps can be added at
given heights (a step: an offset from that height up; a bump: a raised cosine).
"""

from __future__ import annotations

import math

import numpy as np


class Rails:
    """r(z) and dr/dz for the four (rail, axis) channels: left x, left y, right x, right y."""

    def __init__(self, path: str, scale_x: float, scale_y: float, average: bool):
        if path:
            with open(path, encoding="utf-8") as f:
                rows = [line for line in f if line.strip() and not line.startswith("#")]
            data = np.loadtxt(rows[1:], delimiter=",")  # below the header line
            z, vals = data[:, 0], data[:, 1:5] * 1e-3
            if average:
                vals = np.column_stack([0.5 * (vals[:, 0] + vals[:, 2]),
                                        0.5 * (vals[:, 1] + vals[:, 3])] * 2)
            vals = vals * np.array([scale_x, scale_y, scale_x, scale_y])
            self.z0, self.dz, self.length = float(z[0]), float(z[1] - z[0]), float(z[-1])
            self.values = vals
            self.slopes = np.gradient(vals, self.dz, axis=0)
            self._rows, self._srows = vals.tolist(), self.slopes.tolist()
        else:
            self.values = self._rows = self._srows = None
            self.z0, self.dz, self.length = 0.0, 1.0, 1.0
        self.features: list[tuple] = []

    def shoes(self, heights: list[float], v: float, ch_x: list[int], ch_y: list[int],
              out: np.ndarray) -> None:
        """Fill out[0:16] with x offsets, y offsets, x rates, y rates at the shoes (rates:
        slope times the car's speed). Plain floats: faster than numpy for four shoes."""
        vals, slopes, dz, z0, length = self._rows, self._srows, self.dz, self.z0, self.length
        for k, z in enumerate(heights):
            rx = ry = sx = sy = 0.0
            if vals is not None:
                zz = abs(z - z0) % (2 * length)
                sign = 1.0 if z >= z0 else -1.0
                if zz > length:
                    zz, sign = 2 * length - zz, -sign
                i = min(int(zz / dz), len(vals) - 2)
                w = zz / dz - i
                a, b, sa, sb = vals[i], vals[i + 1], slopes[i], slopes[i + 1]
                cx, cy = ch_x[k], ch_y[k]
                rx, ry = a[cx] + w * (b[cx] - a[cx]), a[cy] + w * (b[cy] - a[cy])
                sx = sign * (sa[cx] + w * (sb[cx] - sa[cx]))
                sy = sign * (sa[cy] + w * (sb[cy] - sa[cy]))
            out[k], out[4 + k], out[8 + k], out[12 + k] = rx, ry, sx * v, sy * v
        if self.features:
            z = np.asarray(heights)
            for axis, chans in ((0, np.asarray(ch_x)), (1, np.asarray(ch_y))):
                r, s = self._features(z, chans)
                out[4 * axis:4 * axis + 4] += r
                out[8 + 4 * axis:12 + 4 * axis] += s * v

    def add_step(self, height: float, size: float, channel: int) -> None:
        self.features.append(("step", height, size, channel, 0.0))

    def add_bump(self, height: float, size: float, length: float, channel: int) -> None:
        self.features.append(("bump", height, size, channel, length))

    def _features(self, z: np.ndarray, channels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        r = np.zeros(len(z))
        s = np.zeros(len(z))
        for kind, h, size, ch, length in self.features:
            hit = channels == ch
            if kind == "step":
                r = r + np.where(hit & (z >= h), size, 0.0)
            else:
                u = (z - h) / length
                inside = hit & (np.abs(u) < 0.5)
                r = r + np.where(inside, 0.5 * size * (1 + np.cos(2 * math.pi * u)), 0.0)
                s = s + np.where(inside, -size * math.pi / length * np.sin(2 * math.pi * u),
                                 0.0)
        return r, s
