"""The ISO 18738-1 ride-quality summary of one ride: what an engineer reports.

Our reading of ISO 18738-1:2012 (the standard's text is not in this repository; the
boundaries below are stated so that an analyser's can be compared with them):

- Signals: accelerations for the motion figures low-passed at 10 Hz (`cosim.rides.signal`);
  vibration weighted per ISO 2631-1, Wd on x and y, Wk on z (`cosim.rides.weighting`).
- Peak-to-peak: the sum of the absolute peaks of two adjacent half-cycles (between zero
  crossings); "max" is the largest, "A95" the level 95 % of them do not exceed.
- Boundaries (zones), from the ride's own signal (`cosim.rides.analysis.kinematics`):
  the motion (while the car moves: velocity below 2 Hz above 2 mm/s); constant
  acceleration, constant speed and constant deceleration (between the jerk phases, whose
  ends are where the jerk falls to half its peak).
- Horizontal vibration (x, y): max and A95 peak-to-peak over the motion.
- Vertical vibration (z): max and A95 peak-to-peak in the constant-speed zone, from 2 s into
  it (`SETTLE_S`: the weighted tail of the acceleration is not vibration).
- Acceleration and deceleration: max over the first and second half of the motion; A95
  (95th percentile of the 10 Hz acceleration) in the constant acceleration or deceleration
  zone. Jerk: max |jerk| (0.5 s least-squares slope of the 10 Hz acceleration) over the
  motion. V max: the largest |velocity|.
- Sound: max and A95 of the A-weighted level (dB(A), as the instrument gives it: an
  analyser's or a phone microphone's column `sound_dba`) in the constant-speed zone.

A figure the ride cannot give (no constant-speed zone in a short ride, no sound column, a
sensor that turned so its kinematics are not the car's) is None, with the reason in `notes`.
"""

from __future__ import annotations

import numpy as np

from cosim.rides.signal import G_MG, peak_to_peak
from cosim.rides.weighting import weight

SETTLE_S = 2.0  # s: the vertical figure starts this far into the constant-speed zone. The
# weighting's 0.4 Hz band limit turns the end of the acceleration into a tail, not vibration
# (7 mg p2p after 0.8 m/s2, decaying as exp(-1.78 t): 3 % of it left after 2 s)


def _p2p(t: np.ndarray, y: np.ndarray, zone) -> dict | None:
    if zone is None:
        return None
    m = (t >= zone[0]) & (t <= zone[1])
    if m.sum() < 10:
        return None
    pp = peak_to_peak(t[m], y[m])
    return {"max_mg": pp.max / G_MG, "a95_mg": pp.a95 / G_MG, "max_time_s": pp.time}


def _in(t, x, zone):
    if zone is None:
        return None
    m = (t >= zone[0]) & (t <= zone[1])
    return x[m] if m.any() else None


def summary(ride, kin: dict) -> dict:
    """The summary block (metrics.json `iso18738`) from a ride and its `kinematics`."""
    t, fs, zones = ride.t, ride.fs, kin["zones"]
    motion, steady = zones["motion"], zones.get("constant_speed")
    notes = []
    out: dict = {"zones_s": {k: list(v) for k, v in zones.items()}}
    for axis, name in (("acc_x", "x"), ("acc_y", "y")):
        out[f"horizontal_{name}"] = _p2p(t, weight(ride[axis], "Wd", fs), motion)
    vertical = steady
    if steady is not None and steady[1] - steady[0] > 2 * SETTLE_S:
        vertical = (steady[0] + SETTLE_S, steady[1])
        out["zones_s"]["vertical_vibration"] = list(vertical)
    elif steady is not None:
        notes.append(f"a constant-speed zone under {2 * SETTLE_S:g} s: the vertical figure "
                     "includes the weighted tail of the acceleration")
    out["vertical_z"] = _p2p(t, weight(ride["acc_z"], "Wk", fs), vertical)
    if steady is None:
        notes.append("no constant-speed zone (found fewer than four jerk phases): no vertical "
                     "vibration or sound figures")
    acc, jerk = kin["acceleration_10hz"], kin["jerk"]
    ride_acc = _in(t, acc, motion)
    mid = 0.5 * (motion[0] + motion[1])
    first, second = _in(t, acc, (motion[0], mid)), _in(t, acc, (mid, motion[1]))
    plateau_a = _in(t, acc, zones.get("constant_acceleration"))
    plateau_d = _in(t, -acc, zones.get("constant_deceleration"))
    motion_figures = {
        "max_acceleration_m_s2": float(first.max()) if first is not None else None,
        "a95_acceleration_m_s2": float(np.percentile(plateau_a, 95))
        if plateau_a is not None else None,
        "max_deceleration_m_s2": float(-second.min()) if second is not None else None,
        "a95_deceleration_m_s2": float(np.percentile(plateau_d, 95))
        if plateau_d is not None else None,
        "max_jerk_m_s3": float(np.abs(_in(t, jerk, motion)).max())
        if ride_acc is not None else None,
        "v_max_m_s": float(np.max(np.abs(kin["velocity"]))),
    }
    if ride.invalid.get("kinematics"):
        notes.append(ride.invalid["kinematics"])
        motion_figures = {k: None for k in motion_figures}
    out.update(motion_figures)
    if ride.has("sound_dba"):
        level = _in(t, ride["sound_dba"], steady)
        out["sound_dba"] = None if level is None else {
            "max_dba": float(level.max()), "a95_dba": float(np.percentile(level, 95))}
    else:
        out["sound_dba"] = None
        notes.append("no sound column (sound_dba: an analyser's dB(A), or a phone's)")
    out["notes"] = notes
    return out


ROWS = [  # (label, how to read it from the iso18738 block, format)
    ("horizontal x p2p [mg], max / A95", ("horizontal_x", "max_mg", "a95_mg"), ".1f"),
    ("horizontal y p2p [mg], max / A95", ("horizontal_y", "max_mg", "a95_mg"), ".1f"),
    ("vertical z p2p [mg], constant speed, max / A95", ("vertical_z", "max_mg", "a95_mg"),
     ".1f"),
    ("acceleration [m/s²], max / A95", ("max_acceleration_m_s2", "a95_acceleration_m_s2"),
     ".3f"),
    ("deceleration [m/s²], max / A95", ("max_deceleration_m_s2", "a95_deceleration_m_s2"),
     ".3f"),
    ("jerk [m/s³], max", ("max_jerk_m_s3",), ".3f"),
    ("V max [m/s]", ("v_max_m_s",), ".3f"),
    ("sound [dB(A)], constant speed, max / A95", ("sound_dba", "max_dba", "a95_dba"), ".1f"),
]


def iso_values(iso: dict) -> list[tuple[str, list, str]]:
    """The summary as (label, values, format) rows."""
    out = []
    for label, key, fmt in ROWS:
        if len(key) == 3:
            block = iso.get(key[0])
            values = [None, None] if block is None else [block[key[1]], block[key[2]]]
        else:
            values = [iso.get(k) for k in key]
        out.append((label, values, fmt))
    return out


def table(iso: dict) -> list[str]:
    """The summary as an analyser prints it."""
    def cells(values, fmt):
        shown = ["-" if v is None else format(v, fmt) for v in values]
        return shown + [""] * (2 - len(shown))

    lines = [f"    {'ISO 18738-1':38}{'max':>10}{'A95':>10}"]
    for label, values, fmt in iso_values(iso):
        a, b = cells(values, fmt)
        lines.append(f"    {label.replace(', max / A95', '').replace(', max', ''):38}"
                     f"{a:>10}{b:>10}")
    lines += [f"    note: {n}" for n in iso["notes"]]
    return lines
