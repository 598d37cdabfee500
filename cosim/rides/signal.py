"""Ride-quality primitives: zero-phase filters, half-cycle peak-to-peak, ride kinematics.

Peak-to-peak follows the thesis (Fig. 23) and ISO 18738 practice: after removing the mean,
the signal is cut at its zero crossings; the peak-to-peak of two adjacent half-cycles is the
sum of their absolute peaks. The maximum and the A95 value (95 % of the peak-to-peaks are at
or below it) are reported. Jerk is the slope of a 0.5 s least-squares line through the
10 Hz low-passed vertical acceleration, as ride analysers compute it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np
from scipy.signal import butter, sosfiltfilt

G_MG = 9.80665e-3  # 1 mg in m/s²


def lowpass(x: np.ndarray, fs: float, fc: float, order: int = 4) -> np.ndarray:
    """Butterworth low-pass applied forward and backward (no phase shift)."""
    sos = butter(order, fc, fs=fs, output="sos")
    return sosfiltfilt(sos, x)


@dataclass
class PeakToPeak:
    max: float          # largest peak-to-peak
    a95: float          # 95th percentile of the peak-to-peaks
    time: float         # time of the larger peak of the largest pair
    count: int          # number of half-cycle pairs


def peak_to_peak(t: np.ndarray, x: np.ndarray) -> PeakToPeak:
    """Half-cycle peak-to-peak of x (its mean removed first)."""
    y = np.asarray(x, float) - np.mean(x)
    sign = np.signbit(y)
    cuts = np.flatnonzero(sign[1:] != sign[:-1]) + 1
    bounds = np.concatenate(([0], cuts, [len(y)]))
    peaks, where = [], []
    for a, b in zip(bounds[:-1], bounds[1:]):
        if b > a:
            i = a + int(np.argmax(np.abs(y[a:b])))
            peaks.append(abs(y[i]))
            where.append(i)
    if len(peaks) < 2:
        return PeakToPeak(0.0, 0.0, float(t[0]) if len(t) else 0.0, 0)
    peaks = np.array(peaks)
    pairs = peaks[:-1] + peaks[1:]
    k = int(np.argmax(pairs))
    i = where[k] if peaks[k] >= peaks[k + 1] else where[k + 1]
    return PeakToPeak(float(pairs[k]), float(np.percentile(pairs, 95)), float(t[i]),
                      len(pairs))


def ls_slope(t: np.ndarray, x: np.ndarray, window: float) -> np.ndarray:
    """Slope of a centred least-squares line over `window` seconds, at every sample."""
    fs = 1.0 / np.median(np.diff(t))
    n = max(3, min(int(round(window * fs)), len(x) - (1 - len(x) % 2)) | 1)
    k = np.arange(n) - n // 2
    kernel = k / (np.sum(k * k) / fs)
    return np.convolve(x, kernel[::-1], mode="same")


@dataclass
class RideSummary:
    direction: str
    start: float            # s, motion starts (|v| above the threshold)
    stop: float             # s, motion ends
    ride_time: float        # s
    travel: float           # m
    max_speed: float        # m/s
    max_acceleration: float  # m/s², largest 10 Hz low-passed |a| while speeding up
    max_deceleration: float  # m/s², while slowing down
    a95_acceleration: float  # m/s², 95th percentile where |a| >= 90 % of its peak (ISO 18738)
    a95_deceleration: float
    max_jerk: float         # m/s³, 0.5 s least-squares slope
    levelling_error: float | None  # m, final position minus the nearest landing
    vertical_p2p_mg: float  # max peak-to-peak of acc_z at constant speed, 80 Hz low-pass
    vertical_a95_mg: float
    window: tuple[float, float]  # the constant-speed window

    def as_dict(self) -> dict:
        return asdict(self)


def constant_speed_window(t: np.ndarray, v: np.ndarray, fraction: float = 0.98
                          ) -> tuple[float, float]:
    """The longest stretch where |v| stays within `fraction` of its peak."""
    fast = np.abs(v) >= fraction * np.max(np.abs(v))
    best, start, run = (0, 0), None, 0
    for i, f in enumerate(np.append(fast, False)):
        if f and start is None:
            start = i
        elif not f and start is not None:
            if i - start > run:
                best, run = (start, i - 1), i - start
            start = None
    return float(t[best[0]]), float(t[best[1]])


def ride_summary(t: np.ndarray, position: np.ndarray, velocity: np.ndarray, acc_z: np.ndarray,
                 landings: list[float] | None = None, threshold: float = 0.002) -> RideSummary:
    """Kinematics and vertical vibration of one ride from uniformly sampled signals.

    The ride lasts while |v| exceeds `threshold` (m/s); an S-curve with jerk j spends
    2 sqrt(2 threshold / j) below it (0.16 s at 0.64 m/s³).
    """
    fs = 1.0 / np.median(np.diff(t))
    vmax = float(np.max(np.abs(velocity)))
    moving = np.flatnonzero(np.abs(velocity) > threshold)
    start, stop = float(t[moving[0]]), float(t[moving[-1]])
    direction = "up" if position[-1] > position[0] else "down"
    a10 = lowpass(acc_z, fs, 10.0)
    sgn = 1.0 if direction == "up" else -1.0
    ride = (t >= start) & (t <= stop)
    mid = 0.5 * (start + stop)
    accel = a10[ride & (t < mid)] * sgn
    decel = a10[ride & (t >= mid)] * sgn

    def a95(a: np.ndarray) -> float:
        plateau = a[a >= 0.9 * a.max()] if a.size and a.max() > 0 else a
        return float(np.percentile(plateau, 95)) if plateau.size else 0.0

    jerk = ls_slope(t, a10, 0.5)
    w0, w1 = constant_speed_window(t, velocity)
    win = (t >= w0) & (t <= w1)
    pp = peak_to_peak(t[win], lowpass(acc_z, fs, 80.0)[win]) if np.any(win) else \
        PeakToPeak(0.0, 0.0, 0.0, 0)
    level = None
    if landings:
        final = float(position[-1])
        level = final - min(landings, key=lambda x: abs(x - final))
    return RideSummary(direction, start, stop, stop - start,
                       float(abs(position[-1] - position[0])), vmax,
                       float(np.max(accel)) if accel.size else 0.0,
                       float(-np.min(decel)) if decel.size else 0.0,
                       a95(accel), a95(-decel), float(np.max(np.abs(jerk[ride]))), level,
                       pp.max / G_MG, pp.a95 / G_MG, (w0, w1))


def summary_lines(s: RideSummary) -> list[str]:
    """The ride summary as a person reads it."""
    level = "n/a" if s.levelling_error is None else f"{1000 * s.levelling_error:+.1f} mm"
    return [
        f"ride {s.direction}: {s.travel:.3f} m in {s.ride_time:.2f} s "
        f"(moving {s.start:.2f} s to {s.stop:.2f} s); levelling error {level}",
        f"max speed {s.max_speed:.3f} m/s, acceleration {s.max_acceleration:.3f} m/s² "
        f"(A95 {s.a95_acceleration:.3f}), deceleration {s.max_deceleration:.3f} m/s² "
        f"(A95 {s.a95_deceleration:.3f}), jerk {s.max_jerk:.3f} m/s³",
        f"vertical vibration at constant speed ({s.window[0]:.1f}-{s.window[1]:.1f} s, "
        f"80 Hz low-pass): max p2p {s.vertical_p2p_mg:.1f} mg, A95 {s.vertical_a95_mg:.1f} mg",
    ]
