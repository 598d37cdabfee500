"""The sim-to-real gap metric: one number, 0 for agreement, built from statistics of rides.

Two rides of one elevator never match sample by sample, so the metric compares statistics,
per channel and per ride phase (each ride's own phases, matched by name):
- `band`: ln of the ratio of band RMS in third-octave bands, 0.5 Hz to 100 Hz (or to 0.4 of
  the lower sample rate), from Welch PSDs; weight 1 per band; only in phases of 2 s or more
  and bands with four cycles in the phase (shorter ones are too noisy to compare);
- `p2p` and `a95`: ln of the ratio of max and A95 peak-to-peak (thesis filter; acc_z above
  the kinematic 2 Hz, see `_vibration`); weight 2 each;
- `lsd`: log-spectral distance of the PSDs, sqrt(mean((ln(Pa/Pb) / 2)²)) over 0.5..100 Hz (an
  amplitude log-ratio, like the others); weight 4;
- `travel`: ln of the ratio of band RMS of acc_z over the distance travelled (resampled on
  the car's travel while it moves at 20 % of its top speed or more), in twelfth-octave
  bands of 8 to 128 cycles per metre, up to the time bands' top at the top speed: what is
  locked to the sheave's turning (its orders, 1.87 cycles per metre each at 2:1 and
  r = 0.17 m) keeps its line while the speed changes, and two machine orders 10 % apart
  fall in different bands; weight 0.5;
- `mean`: the lateral (x, y) mean at standstill before the ride, the difference in units of
  10 mg (a tilted sensor or car leans gravity into it); weight 2;
- `level`: the motor torque's mean in the constant acceleration, the constant speed and the
  deceleration (its whole window), the difference in units of the first ride's torque RMS: an
  imbalance (counterweight, load) moves every phase alike, friction the constant speed's
  against the direction, inertia the accelerating phases'; the ride's RMS difference below
  mixes the three, and an inertia within its tolerance hid a counterweight 13 % off; weight 2;
- `order` (given the car's travel per sheave revolution): the complex amplitude of the motor
  torque and of acc_z at the sheave's first order over the constant speed, referred to the
  sheave's angle (the car's displacement since the recording's first sample, 2 pi per
  revolution, up positive), over the whole revolutions the window holds, each detrended:
  the real and the imaginary part of the difference, the torque's in units of the first
  ride's torque RMS, acc_z's in 10 mg. A run-out's phase shows there (the band features are
  magnitudes); weight 1 each;
- kinematic channels (position, velocity, motor_torque, where both rides have them): the RMS
  difference over the ride, low-passed at 2 Hz (the motion and the mean torque; the
  vibration is the spectral features'), after aligning the two in time (the lag maximising
  the velocity correlation), divided by the first ride's RMS; weight 4.
The total is the weighted RMS of all features. Report it beside the noise floor G_floor (the
gap between two simulations that differ only in their noise seed), and a change's effect as
`shrink` = (G_before - G_after) / (G_before - G_floor). Floors keep logs finite: RMS below
1e-5 m/s² counts as 1e-5, p2p and A95 below 1 mg as 1 mg (`P2P_FLOOR`), PSDs below 1e-12
(m/s²)²/Hz as 1e-12.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.signal import correlate, welch

from cosim.rides.analysis import AXES, filtered, kinematics
from cosim.rides.recording import Ride
from cosim.rides.signal import peak_to_peak

WEIGHTS = {"band": 1.0, "p2p": 2.0, "a95": 2.0, "lsd": 4.0, "kinematic": 4.0, "mean": 2.0,
           "travel": 0.5, "level": 2.0, "order": 1.0}
DC_SCALE = 0.0981  # m/s^2 (10 mg): the standstill mean's difference in these units
KINEMATIC = ("position", "velocity", "motor_torque")
KINEMATIC_HZ = 2.0  # the kinematic channels are compared below this frequency
PHASES = ("jerk_in", "constant_acceleration", "jerk_out", "constant_speed", "deceleration")
LEVELS = ("constant_acceleration", "constant_speed", "deceleration")  # the torque's levels
_RMS_FLOOR, _PSD_FLOOR = 1e-5, 1e-12
# m/s^2 (1 mg): p2p and A95 below it count as it. About the p2p the benchmark's quietest
# sensor (0.5e-6 (m/s^2)^2/Hz) gives over a 0.8 s jerk phase at the 12 Hz lateral filter
# (0.25 mg sd, some 20 half-cycles); a rolling car in its jerk-in moves 0.1-0.4 mg
# laterally, and two seeds' log ratio of that is 1.2 (Elevator 1): the sensor's floor,
# not the elevator.
P2P_FLOOR = 9.80665e-3
MIN_SPECTRAL_S = 2.0  # phases shorter than this give p2p features only
TRAVEL_SPEED = 0.2  # travel spectra: while the car moves at this share of its top speed
TRAVEL_STEP = 5e-4  # m, their resampling step (at 0.2 m/s: 400 samples a second)
TRAVEL_CENTRES = 2.0 ** (np.arange(36, 12 * 7 + 1) / 12.0)  # 8 .. 128 cycles per metre
ORDER_CHANNELS = ("motor_torque", "acc_z")  # what a sheave's run-out moves at its order
# whole revolutions a window needs for an order's amplitude: the detrend takes 61 % of a
# line's sine part over one, 15 % over two, 7 % over three (the same for both rides, so the
# fits stay unbiased, but the feature loses its sensitivity there)
ORDER_MIN_REVS = 2


def third_octave_centres(lo: float = 0.5, hi: float = 100.0) -> np.ndarray:
    n = np.arange(math.floor(10 * math.log10(lo)), math.ceil(10 * math.log10(hi)) + 1)
    f = 10.0 ** (n / 10.0)
    return f[(f >= lo * 0.99) & (f <= hi * 1.01)]


@dataclass
class Gap:
    total: float
    features: dict[tuple[str, str, str], float] = field(default_factory=dict)
    weights: dict[tuple[str, str, str], float] = field(default_factory=dict)
    dropped: list[str] = field(default_factory=list)  # phases left out: gaps in a recording

    def share(self, key: tuple[str, str, str]) -> float:
        """This feature's share of the total (its weighted square over the sum)."""
        den = sum(self.weights[k] * v * v for k, v in self.features.items())
        return self.weights[key] * self.features[key] ** 2 / den if den else 0.0

    def top(self, n: int = 10) -> list[tuple[tuple[str, str, str], float, float]]:
        keys = sorted(self.features, key=self.share, reverse=True)[:n]
        return [(k, self.features[k], self.share(k)) for k in keys]


def _psd(x: np.ndarray, fs: float) -> tuple[np.ndarray, np.ndarray]:
    nper = int(min(len(x), 2 ** int(math.log2(max(16.0, fs * 2)))))
    return welch(x - np.mean(x), fs=fs, nperseg=nper)


def _band_rms(f: np.ndarray, p: np.ndarray, centre: float, half: int = 6) -> float:
    """RMS in the band centre * 2^(+-1/half) (6: a third octave)."""
    lo, hi = centre * 2 ** (-1 / half), centre * 2 ** (1 / half)
    m = (f >= lo) & (f < hi)
    if m.sum() == 0:  # a band narrower than the resolution: the bin at its centre
        return math.sqrt(max(np.interp(centre, f, p) * (hi - lo), 0.0))
    return math.sqrt(float(np.sum(p[m])) * (f[1] - f[0]))


PARTS = {"first": ("jerk_in", "constant_acceleration", "jerk_out", "constant_speed"),
         "second": ("constant_speed", "deceleration")}


def _part_of(kin: dict, part: str | None) -> dict:
    """The feature windows (`kinematics`' `windows`, not its reported phases) of one part
    of a ride: `first` is the start and the first half of the constant speed, `second` the
    second half and the deceleration (two halves of the shaft to fit on one and check on
    the other)."""
    if part is None:
        return kin["windows"]
    phases = {k: v for k, v in kin["windows"].items() if k in PARTS[part]}
    if "constant_speed" in phases:
        t0, t1 = phases["constant_speed"]
        mid = 0.5 * (t0 + t1)
        phases["constant_speed"] = (t0, mid) if part == "first" else (mid, t1)
    return phases


def part_span(ride: Ride, part: str | None) -> tuple[float, float]:
    """The time span of a ride's part (`PARTS`; None: the whole ride)."""
    if part is None:
        return float(ride.t[0]), float(ride.t[-1])
    spans = _part_of(kinematics(ride), part).values()
    return min(a for a, _ in spans), max(b for _, b in spans)


def gap(a: Ride, b: Ride, part: str | None = None, per_rev: float | None = None) -> Gap:
    """The gap between ride a (say, measured) and ride b (simulated); `part` (first,
    second): only that part of the rides (`PARTS`), without the kinematic channels and the
    travel spectra (a part's few metres give them too few averages); `per_rev`: the car's
    travel per sheave revolution (m), for the order features (None: none)."""
    ka, kb = kinematics(a), kinematics(b)
    ka, kb = {**ka, "phases": _part_of(ka, part)}, {**kb, "phases": _part_of(kb, part)}
    hi = min(100.0, 0.4 * min(a.fs, b.fs))
    centres = third_octave_centres(0.5, hi)
    feats: dict[tuple[str, str, str], float] = {}
    weights: dict[tuple[str, str, str], float] = {}
    dropped: list[str] = []

    def in_gap(ride: Ride, lo: float, hi: float) -> bool:
        return any(g0 < hi and g1 > lo for g0, g1 in ride.gaps)

    def put(key, value, w):
        feats[key], weights[key] = float(value), w

    for axis in AXES:
        ya, yb = _vibration(a, axis), _vibration(b, axis)
        for phase in PHASES:
            if phase not in ka["phases"] or phase not in kb["phases"]:
                continue
            (a0, a1), (b0, b1) = ka["phases"][phase], kb["phases"][phase]
            if in_gap(a, a0, a1) or in_gap(b, b0, b1):
                note = f"{phase}: left out (a gap of over 0.5 s in the samples)"
                if note not in dropped:
                    dropped.append(note)
                continue
            ma, mb = (a.t >= a0) & (a.t <= a1), (b.t >= b0) & (b.t <= b1)
            if ma.sum() < 16 or mb.sum() < 16:
                continue
            pa, pb = peak_to_peak(a.t[ma], ya[ma]), peak_to_peak(b.t[mb], yb[mb])
            put((axis, phase, "p2p"), math.log(max(pa.max, P2P_FLOOR) /
                                               max(pb.max, P2P_FLOOR)), WEIGHTS["p2p"])
            put((axis, phase, "a95"), math.log(max(pa.a95, P2P_FLOOR) /
                                               max(pb.a95, P2P_FLOOR)), WEIGHTS["a95"])
            if min(a1 - a0, b1 - b0) < MIN_SPECTRAL_S:
                continue  # too short for a spectrum worth comparing
            fa, psa = _psd(a[axis][ma], a.fs)
            fb, psb = _psd(b[axis][mb], b.fs)
            for c in centres:
                if c < 4.0 / min(a1 - a0, b1 - b0):  # four cycles in the phase at least
                    continue
                ra = max(_band_rms(fa, psa, c), _RMS_FLOOR)
                rb = max(_band_rms(fb, psb, c), _RMS_FLOOR)
                put((axis, phase, f"band_{c:.3g}Hz"), math.log(ra / rb), WEIGHTS["band"])
            grid = np.linspace(max(0.5, 4.0 / min(a1 - a0, b1 - b0)), hi, 200)
            la = np.log(np.maximum(np.interp(grid, fa, psa), _PSD_FLOOR))
            lb = np.log(np.maximum(np.interp(grid, fb, psb), _PSD_FLOOR))
            put((axis, phase, "lsd"), math.sqrt(float(np.mean((0.5 * (la - lb)) ** 2))),
                WEIGHTS["lsd"])
    # vertical content locked to the travel (the sheave's orders): lateral content at 8
    # cycles per metre and up is the car's modes under noise, smeared by the speed
    for c, value in (_travel_bands(a, b, ka, kb, "acc_z", hi) if part is None else {}).items():
        put(("acc_z", "moving", f"travel_{c:.3g}/m"), value, WEIGHTS["travel"])
    for axis in ("acc_x", "acc_y") if part in (None, "first") else ():
        # the lateral mean at standstill before the ride: a tilt (sensor or car) as gravity
        (a0, a1), (b0, b1) = ka["phases"].get("standstill_before", (0, 0)), \
            kb["phases"].get("standstill_before", (0, 0))
        ma, mb = (a.t >= a0) & (a.t < a1 - 0.1), (b.t >= b0) & (b.t < b1 - 0.1)
        if ma.sum() >= 100 and mb.sum() >= 100:
            put((axis, "standstill_before", "mean"), (float(np.mean(a[axis][ma])) - float(
                np.mean(b[axis][mb]))) / DC_SCALE, WEIGHTS["mean"])
    torque_rms = max(float(np.sqrt(np.mean(a["motor_torque"] ** 2))), 1e-9) \
        if a.has("motor_torque") and b.has("motor_torque") else None
    if torque_rms is not None:
        for phase in LEVELS:
            if phase in ka["phases"] and phase in kb["phases"]:
                (a0, a1), (b0, b1) = ka["phases"][phase], kb["phases"][phase]
                ma, mb = (a.t >= a0) & (a.t <= a1), (b.t >= b0) & (b.t <= b1)
                if ma.sum() >= 16 and mb.sum() >= 16 and not (in_gap(a, a0, a1) or
                                                              in_gap(b, b0, b1)):
                    put(("motor_torque", phase, "level"), (float(np.mean(
                        a["motor_torque"][ma])) - float(np.mean(b["motor_torque"][mb]))) /
                        torque_rms, WEIGHTS["level"])
    if per_rev and "constant_speed" in ka["phases"] and "constant_speed" in kb["phases"]:
        for name in ORDER_CHANNELS:
            if not (a.has(name) and b.has(name)):
                continue
            ca = _order(a, ka, name, per_rev, ka["phases"]["constant_speed"])
            cb = _order(b, kb, name, per_rev, kb["phases"]["constant_speed"])
            if ca is None or cb is None:
                continue
            unit = DC_SCALE if name == "acc_z" else torque_rms
            for part_name, value in (("re", (ca - cb).real), ("im", (ca - cb).imag)):
                put((name, "constant_speed", f"order_{part_name}"), value / unit,
                    WEIGHTS["order"])
    lag = _lag(a, b, ka, kb) if part is None else None
    for name in KINEMATIC if part is None else ():
        va = ka["velocity"] if name == "velocity" else (a[name] if a.has(name) else None)
        vb = kb["velocity"] if name == "velocity" else (b[name] if b.has(name) else None)
        if va is None or vb is None:
            continue
        put((name, "ride", "rms_difference"), _aligned_difference(a, b, lag, va, vb),
            WEIGHTS["kinematic"])
    num = sum(weights[k] * v * v for k, v in feats.items())
    den = sum(weights.values())
    return Gap(math.sqrt(num / den) if den else 0.0, feats, weights, dropped)


def _order(ride: Ride, kin: dict, name: str, per_rev: float, window: tuple[float, float]
           ) -> complex | None:
    """The complex amplitude of a channel at the sheave's first order in `window`: the
    channel, detrended (the ropes' weight moves the torque along the shaft), projected on
    exp(-i theta), theta = 2 pi (x - x[0]) / per_rev, x the car's position (`kinematics`':
    recorded, or the velocity integrated), over the whole revolutions from the window's
    start."""
    x = kin["position"]
    idx = np.flatnonzero((ride.t >= window[0]) & (ride.t <= window[1]))
    if len(idx) < 64:
        return None
    travelled = np.abs(x[idx] - x[idx[0]])
    whole = math.floor(travelled[-1] / per_rev)
    if whole < ORDER_MIN_REVS:
        return None
    idx = idx[travelled <= whole * per_rev]
    t, y = ride.t[idx], ride[name][idx]
    y = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    theta = 2.0 * math.pi * (x[idx] - x[0]) / per_rev
    return complex(2.0 * np.mean(y * np.exp(-1j * theta)))


def _travel_psd(ride: Ride, kin: dict, axis: str) -> tuple[np.ndarray, np.ndarray] | None:
    """The PSD of a channel over the distance travelled (cycles per metre), while the car
    moves at TRAVEL_SPEED of its top speed or more, within the phases in kin."""
    v = np.abs(kin["velocity"])
    if not kin["phases"] or v.max() <= 0:
        return None
    t0 = min(p[0] for p in kin["phases"].values())
    t1 = max(p[1] for p in kin["phases"].values())
    moving = (v >= TRAVEL_SPEED * v.max()) & (ride.t >= t0) & (ride.t <= t1)
    idx = np.flatnonzero(moving)
    if len(idx) < 64:
        return None
    lo, hi = idx[0], idx[-1] + 1
    s = np.concatenate(([0.0], np.cumsum(0.5 * (v[lo + 1:hi] + v[lo:hi - 1]) *
                                          np.diff(ride.t[lo:hi]))))
    grid = np.arange(0.0, s[-1], TRAVEL_STEP)
    if len(grid) < 256:
        return None
    y = np.interp(grid, s, filtered(ride, axis, "thesis")[lo:hi])
    return welch(y - y.mean(), fs=1.0 / TRAVEL_STEP, nperseg=min(len(y), 4096))


def _travel_bands(a: Ride, b: Ride, ka: dict, kb: dict, axis: str, hi: float
                  ) -> dict[float, float]:
    """ln of the band RMS ratio of a and b in twelfth-octave bands of cycles per metre, up
    to what is hi (Hz, the time bands' top) at a's top speed: above it, a structural mode
    the model places a few percent off (E1's near 115 Hz) moves a band at constant speed."""
    pa, pb = _travel_psd(a, ka, axis), _travel_psd(b, kb, axis)
    if pa is None or pb is None:
        return {}
    top = hi / max(float(np.abs(ka["velocity"]).max()), 1e-9)
    out = {}
    for c in TRAVEL_CENTRES:
        if c * (2 ** (1 / 24) - 2 ** (-1 / 24)) < pa[0][1] or c > top:  # a bin wide at least
            continue
        ra = max(_band_rms(pa[0], pa[1], c, 24), _RMS_FLOOR)
        rb = max(_band_rms(pb[0], pb[1], c, 24), _RMS_FLOOR)
        out[float(c)] = math.log(ra / rb)
    return out


def _lag(a: Ride, b: Ride, ka: dict, kb: dict) -> tuple[np.ndarray, float]:
    """a's common time grid and the lag of b that best matches the two velocities (their
    cross-correlation's peak, by FFT)."""
    fs = min(a.fs, b.fs)
    t = np.arange(0.0, min(a.t[-1], b.t[-1]), 1.0 / fs)
    ua = np.interp(t, a.t, ka["velocity"])
    ub = np.interp(t, b.t, kb["velocity"])
    corr = correlate(ua - ua.mean(), ub - ub.mean(), mode="full", method="fft")
    return t, (int(np.argmax(corr)) - (len(t) - 1)) / fs


def _aligned_difference(a: Ride, b: Ride, lag: tuple[np.ndarray, float], va: np.ndarray,
                        vb: np.ndarray) -> float:
    """RMS of (a - b) on a's grid after shifting b by the lag (`_lag`)."""
    t, shift = lag
    fs = min(a.fs, b.fs)
    xa = _slow(np.interp(t, a.t, va), fs)
    xb = _slow(np.interp(t - shift, b.t, vb, left=vb[0], right=vb[-1]), fs)
    scale = max(float(np.sqrt(np.mean(xa ** 2))), 1e-9)
    return float(np.sqrt(np.mean((xa - xb) ** 2)) / scale)


def _vibration(ride: Ride, axis: str) -> np.ndarray:
    """A channel for the p2p and A95 features: thesis-filtered, and for acc_z
    less its part below KINEMATIC_HZ. acc_z carries the ride's acceleration, and a
    half-cycle p2p of a ramp is bimodal: where noise crosses the window's mean mid-ramp it
    splits the swing (jerk-in, a quiet model with a recording's sensor noise: 0.27 against
    0.51 m/s^2, 10 of 12 noise draws split); the motion is the kinematic channels'."""
    y = filtered(ride, axis, "thesis")
    return y - _slow(y, ride.fs) if axis == "acc_z" else y


def _slow(x: np.ndarray, fs: float) -> np.ndarray:
    """Below KINEMATIC_HZ: the kinematic channels compare the motion and the mean torque
    (the spectral features see the vibration; a torque ripple's phase is not the model's)."""
    from scipy.signal import butter, sosfiltfilt

    if len(x) < 64 or fs <= 4 * KINEMATIC_HZ:
        return x
    return sosfiltfilt(butter(2, KINEMATIC_HZ, fs=fs, output="sos"), x)


def shrink(before: float, after: float, floor: float) -> float:
    """How far a change closed the gap: (G_before - G_after) / (G_before - G_floor); 1 means
    down to the noise floor, 0 no change, negative worse."""
    if before <= floor:
        return 0.0
    return (before - after) / (before - floor)
