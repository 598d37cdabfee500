"""Where along the shaft and at which lines two rides differ: per-height RMS ratios at
constant speed, and spectral lines present in one ride only."""

from __future__ import annotations

import math

import numpy as np
from scipy.signal import find_peaks, welch

from cosim.rides.analysis import AXES, filtered
from cosim.rides.recording import Ride


def along_shaft(measured: Ride, simulated: Ride, pm: dict, ps: dict, bin_m: float = 1.0
                ) -> list[dict]:
    """Per axis and 1 m height bin at constant speed: ln of the RMS ratio (thesis filter);
    pm, ps: the rides' kinematics."""
    out = []
    if "constant_speed" not in pm["phases"] or "constant_speed" not in ps["phases"]:
        return out
    for axis in AXES:
        ya, yb = filtered(measured, axis, "thesis"), filtered(simulated, axis, "thesis")
        (a0, a1), (b0, b1) = pm["phases"]["constant_speed"], ps["phases"]["constant_speed"]
        ha, hb = pm["position"], ps["position"]
        ma, mb = (measured.t >= a0) & (measured.t <= a1), (simulated.t >= b0) & \
            (simulated.t <= b1)
        lo = max(ha[ma].min(), hb[mb].min())
        hi = min(ha[ma].max(), hb[mb].max())
        for h in np.arange(math.floor(lo), math.ceil(hi), bin_m):
            sa = ma & (ha >= h) & (ha < h + bin_m)
            sb = mb & (hb >= h) & (hb < h + bin_m)
            if sa.sum() < 10 or sb.sum() < 10:
                continue
            ra = max(float(np.std(ya[sa])), 1e-5)
            rb = max(float(np.std(yb[sb])), 1e-5)
            since = float(np.mean(measured.t[sa])) - pm["figures"]["start_s"]
            out.append({"axis": axis, "height_m": float(h + bin_m / 2),
                        "time_after_start_s": since, "log_rms_ratio": math.log(ra / rb)})
    return out


def line_differences(measured: Ride, simulated: Ride, pm: dict, ps: dict,
                     f_rot: float | None) -> list[dict]:
    """Spectral peaks (constant speed) present in one ride and absent or 3x off in the other;
    pm, ps: the rides' kinematics."""
    out = []
    if "constant_speed" not in pm["phases"] or "constant_speed" not in ps["phases"]:
        return out
    for axis in AXES:
        spectra = []
        for ride, kin in ((measured, pm), (simulated, ps)):
            a0, a1 = kin["phases"]["constant_speed"]
            m = (ride.t >= a0) & (ride.t <= a1)
            x = ride[axis][m]
            f, p = welch(x - x.mean(), fs=ride.fs, nperseg=int(min(len(x), 2 * ride.fs)))
            spectra.append((f, p))
        for k, (f, p) in enumerate(spectra):
            other_f, other_p = spectra[1 - k]
            band = f <= min(100.0, 0.4 * min(measured.fs, simulated.fs))
            idx, _ = find_peaks(p[band], prominence=np.median(p[band]) * 20)
            for i in idx:
                there = np.interp(f[i], other_f, other_p)
                ratio = p[i] / max(there, 1e-16)
                if ratio > 9.0:  # 3x in amplitude
                    item = {"axis": axis, "frequency_hz": float(f[i]),
                            "in": "measured" if k == 0 else "simulated",
                            "amplitude_m_s2": float(math.sqrt(p[i] * (f[1] - f[0]) * 2)),
                            "amplitude_ratio": float(math.sqrt(ratio))}
                    if f_rot:
                        item["order"] = float(f[i] / f_rot)
                    out.append(item)
    return sorted(out, key=lambda d: -d["amplitude_ratio"])[:20]
