"""`cosim gap`: where a measured ride and the model of its elevator disagree, and by how much.

The recording is read and checked; the same run is simulated with the nominal model (load,
floors, direction and profile from the sidecar; the command line's --set wins, with a
warning); a second simulation with another noise seed gives the noise floor; the rides are
aligned in time, and both simulations carry the recording's sensor noise (beyond the model's,
from its standstill: `sensor_noise`). Outputs: DIR/gap.json, a self-contained
DIR/report.html, a summary.
"""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy.signal import welch

from cosim.errors import GapError
from cosim.gap.metric import Gap, gap
from cosim.gap.reproduce import align, reproduction, sensor_noise, shift, with_sensor_noise
from cosim.gap.shaft import along_shaft, line_differences
from cosim.master.run import simulate
from cosim.rides.analysis import AXES, filtered, kinematics
from cosim.rides.recording import Ride, read_ride
from cosim.spec.load import load_spec


def _report_html(out: Path, result: dict, measured: Ride, simulated: Ride, g: Gap,
                 kins: tuple[dict, dict]) -> None:
    from cosim.rides.figures import _plt, png_base64

    plt = _plt()
    imgs = []
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for ax, axis in zip(axes, AXES):
        ax.plot(measured.t, filtered(measured, axis, "thesis"), lw=0.6, label="measured")
        ax.plot(simulated.t, filtered(simulated, axis, "thesis"), lw=0.6, label="simulated")
        ax.set_ylabel(f"{axis} [m/s²]")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time [s] (aligned)")
    imgs.append(("Measured and simulated accelerations", png_base64(fig, dpi=80)))
    plt.close(fig)
    fig, axes = plt.subplots(3, 1, figsize=(11, 8), sharex=True)
    for ride, label, kin in ((measured, "measured", kins[0]), (simulated, "simulated",
                                                               kins[1])):
        a0, a1 = kin["phases"].get("constant_speed", (ride.t[0], ride.t[-1]))
        m = (ride.t >= a0) & (ride.t <= a1)
        for ax, axis in zip(axes, AXES):
            x = ride[axis][m]
            f, p = welch(x - x.mean(), fs=ride.fs, nperseg=int(min(len(x), 2 * ride.fs)))
            if p.max() > 0:
                ax.semilogy(f, p, lw=0.7, label=label)
    for d in result["lines"]:
        ax = axes[AXES.index(d["axis"])]
        ax.axvline(d["frequency_hz"], color="grey", lw=0.5, ls=":")
        order = f" ({d['order']:.1f} f_rot)" if "order" in d else ""
        ax.annotate(f"{d['frequency_hz']:.1f} Hz{order}", (d["frequency_hz"], 1e-6),
                    fontsize=7, rotation=90)
    for ax, axis in zip(axes, AXES):
        ax.set_ylabel(f"{axis} PSD")
        ax.set_xlim(0, min(120.0, 0.45 * min(measured.fs, simulated.fs)))
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
    axes[-1].set_xlabel("frequency [Hz], constant speed")
    imgs.append(("Spectra, with the lines found in one ride only", png_base64(fig, dpi=80)))
    plt.close(fig)
    bands = sorted({k[2] for k in g.features if k[2].startswith("band_")},
                   key=lambda s: float(s[5:-2]))
    phases = sorted({k[1] for k in g.features if k[2].startswith("band_")})
    fig, axes = plt.subplots(1, 3, figsize=(13, 5), sharey=True)
    for ax, axis in zip(axes, AXES):
        m = np.full((len(bands), len(phases)), np.nan)
        for i, b in enumerate(bands):
            for j, ph in enumerate(phases):
                m[i, j] = g.features.get((axis, ph, b), np.nan)
        im = ax.imshow(m, aspect="auto", cmap="RdBu_r", vmin=-2, vmax=2, origin="lower")
        ax.set_xticks(range(len(phases)), phases, rotation=40, fontsize=7)
        ax.set_title(axis)
    axes[0].set_yticks(range(len(bands)), [b[5:] for b in bands], fontsize=6)
    fig.colorbar(im, ax=axes, label="ln(measured / simulated band RMS)")
    imgs.append(("Gap map: third-octave bands by phase", png_base64(fig, dpi=80)))
    plt.close(fig)
    rows = "".join(f"<tr><td>{html.escape(' / '.join(k))}</td><td>{v:+.3f}</td>"
                   f"<td>{100 * s:.1f} %</td></tr>" for k, v, s in g.top(15))
    body = "".join(f"<h2>{html.escape(t)}</h2><img src='data:image/png;base64,{b}'/>"
                   for t, b in imgs)
    lines = "".join(f"<tr><td>{d['axis']}</td><td>{d['frequency_hz']:.2f}</td>"
                    f"<td>{d['in']}</td><td>{d['amplitude_ratio']:.1f}</td>"
                    f"<td>{d.get('order', float('nan')):.2f}</td></tr>"
                    for d in result["lines"])
    from cosim.files import write_atomic
    from cosim.rides.page import page

    text = page("Gap report",
                f"<h1>Gap: {result['gap']:.3f} (noise floor {result['floor']:.3f})</h1>"
            f"<p>{html.escape(result['summary'])}</p>"
            f"<h2>Largest features</h2><table border=1><tr><th>where</th><th>ln ratio</th>"
            f"<th>share</th></tr>{rows}</table>"
            f"<h2>Spectral lines in one ride only</h2><table border=1><tr><th>axis</th>"
            f"<th>Hz</th><th>in</th><th>ratio</th><th>order of f_rot</th></tr>{lines}</table>"
            f"{body}")
    write_atomic(out / "report.html", text)


def run_gap(spec_path: Path, measured_path: Path, out: Path,
            sets: Mapping[str, object] | None = None, figures: bool = True) -> dict:
    measured = read_ride(measured_path)
    try:
        overrides, warnings, stop = reproduction(spec_path, measured, sets or {})
    except GapError as exc:
        raise GapError(f"{measured_path}: {exc}") from None
    out.mkdir(parents=True, exist_ok=True)
    seed = int(load_spec(spec_path).experiment.seed)
    sims = []
    for k in (0, 1):
        r = simulate(spec_path, out / f"simulated_{k}.csv", overrides=overrides,
                     stop_time=round(stop, 3), seed=seed + k)
        sims.append(read_ride(r.csv))
    offset = align(measured, sims[0])
    # the recording's measuring chain on both simulations: a quiet phase (a parked or
    # slowly rolling car) compares the sensor with the sensor, not with the model's silence
    sims = [shift(s, offset) for s in sims]
    sd = sensor_noise(measured, sims[0])
    sims = [with_sensor_noise(s, sd, [seed, k]) for k, s in enumerate(sims)]
    g, floor = gap(measured, sims[0]), gap(sims[1], sims[0]).total
    km, ks = kinematics(measured), kinematics(sims[0])  # once, for the maps below
    spec = load_spec(spec_path, overrides)
    f_rot = None
    if "hoisting" in spec.components:
        p = spec.components["hoisting"].parameters
        v = km["figures"]["max_speed_m_s"]
        f_rot = v * float(p.get("roping", 2.0)) / (2 * math.pi * float(p.get("sheave_radius",
                                                                               0.17)))
    shaft = along_shaft(measured, sims[0], km, ks)
    scatter: dict[str, list[float]] = {}  # the two seeds' bins: what noise alone gives
    for d in along_shaft(sims[1], sims[0], kinematics(sims[1]), ks):
        scatter.setdefault(d["axis"], []).append(d["log_rms_ratio"])
    lines = line_differences(measured, sims[0], km, ks, f_rot)
    top = g.top(5)
    where = ", ".join(f"{'/'.join(k)} ({100 * s:.0f} %)" for k, _, s in top[:3])
    summary = (f"gap {g.total:.3f} against a noise floor of {floor:.3f}"
               + (f"; most of it in {where}" if top else "")
               + (f"; clock offset {offset:+.2f} s removed" if abs(offset) > 1e-3 else ""))
    shaft_top = sorted(shaft, key=lambda d: -abs(d["log_rms_ratio"]))[:5]
    if g.dropped:
        summary += "; dropped: " + "; ".join(g.dropped)
    result = {"gap": g.total, "floor": floor, "summary": summary, "warnings":
              measured.warnings + warnings, "dropped": g.dropped,
              "clock_offset_s": offset, "overrides": overrides,
              "features": [{"channel": k[0], "phase": k[1], "feature": k[2], "value": v,
                            "share": g.share(k)} for k, v in g.features.items()],
              "top": [{"where": list(k), "value": v, "share": s} for k, v, s in g.top(10)],
              "along_shaft": shaft, "along_shaft_top": shaft_top,
              "along_shaft_scatter": {a: float(np.sqrt(np.mean(np.square(v))))
                                      for a, v in scatter.items()}, "lines": lines,
              "f_rot_hz": f_rot}
    (out / "gap.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    if figures:
        _report_html(out, result, measured, sims[0], g, (km, ks))
    return result


SHAFT_SCATTERS = 3.0  # an event's |ln ratio| is this many times two seeds' scatter of the
# same bins at least: about 0.3 % of noise bins pass (Gaussian, two-sided), 0.1 false events
# a ride of 15 bins in three axes


def _peaks(along: list[dict], thresholds: dict[str, float], default: float) -> list[dict]:
    """The along-shaft bins that are events: |ln ratio| above the axis' threshold (or the
    default) and at least its neighbours' (1 m above and below, same axis). The ringing
    after an impulse spans several bins, trailing the car's direction (a rail bump on
    Elevator 1: 4.5-10.5 m, 8.8-14.8 s down); a run of raised bins would match a ride the
    other way by height and by time at once, and its peak is where the event is."""
    level = {(d["axis"], round(d["height_m"], 3)): abs(d["log_rms_ratio"]) for d in along}
    out = []
    for d in along:
        v, h = abs(d["log_rms_ratio"]), d["height_m"]
        near = [level.get((d["axis"], round(h + dh, 3)), 0.0) for dh in (-1.0, 1.0)]
        if v > thresholds.get(d["axis"], default) and v >= max(near):
            out.append(d)
    return out


def locking(rides: list[dict], threshold: float = 0.3) -> list[dict]:
    """Events seen in two or more rides: along-shaft bins where the measured RMS is
    e^threshold off the model's, or SHAFT_SCATTERS times the noise floor's scatter of the
    bins (a ride's `along_shaft_scatter`, per axis) where more, and a peak along the shaft
    (`_peaks`). Locked to the shaft if they recur at one car height, to time if they recur at
    one time after the start (rides in other directions or at other speeds)."""
    if len(rides) < 2:
        return [{"verdict": "one ride: whether events are locked to the shaft or to time "
                            "needs rides in both directions or at two speeds"}]
    events = [_peaks(r["along_shaft"], {axis: max(threshold, SHAFT_SCATTERS * v) for axis, v
                                        in r.get("along_shaft_scatter", {}).items()},
                     threshold) for r in rides]
    out = []
    for e in events[0]:
        for other in events[1:]:
            same_axis = [d for d in other if d["axis"] == e["axis"]]
            by_height = [d for d in same_axis if abs(d["height_m"] - e["height_m"]) < 0.75]
            by_time = [d for d in same_axis
                       if abs(d["time_after_start_s"] - e["time_after_start_s"]) < 0.75]
            if by_height and not by_time:
                out.append({"axis": e["axis"], "verdict": "locked to the shaft",
                            "height_m": e["height_m"]})
            elif by_time and not by_height:
                out.append({"axis": e["axis"], "verdict": "locked to time",
                            "time_after_start_s": e["time_after_start_s"]})
    seen, unique = set(), []
    for d in out:
        key = (d["axis"], d["verdict"], round(d.get("height_m", d.get("time_after_start_s")))
               if "height_m" in d or "time_after_start_s" in d else 0)
        if key not in seen:
            seen.add(key)
            unique.append(d)
    return unique


def run_gaps(spec_path: Path, measured: list[Path], out: Path,
             sets: Mapping[str, object] | None = None, figures: bool = True) -> dict:
    """`cosim gap` over one or more rides of one elevator; with several, event locking."""
    if len(measured) == 1:
        result = run_gap(spec_path, measured[0], out, sets, figures)
        result["locking"] = locking([result])
    else:
        results = [run_gap(spec_path, m, out / Path(m).stem, sets, figures) for m in measured]
        result = {"rides": {Path(m).stem: r for m, r in zip(measured, results)},
                  "locking": locking(results),
                  "summary": "; ".join(f"{Path(m).stem}: {r['summary']}"
                                       for m, r in zip(measured, results)),
                  "warnings": [w for r in results for w in r["warnings"]],
                  "along_shaft_top": results[0]["along_shaft_top"],
                  "lines": results[0]["lines"]}
        out.mkdir(parents=True, exist_ok=True)
    (out / "gap.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    return result
