"""`cosim gap`: where a measured ride and the model of its elevator disagree, and by how much.

The recording is read and checked; the same run is simulated with the nominal model (load,
floors, direction and profile from the sidecar; the command line's --set wins, with a
warning); a second simulation with another noise seed gives the noise floor; the two rides
are aligned in time. Outputs: DIR/gap.json, a self-contained DIR/report.html, a summary.
"""

from __future__ import annotations

import base64
import html
import json
import math
from pathlib import Path

import numpy as np
from scipy.signal import find_peaks, welch

from cosim.errors import GapError
from cosim.gap.metric import Gap, gap
from cosim.master.run import simulate
from cosim.rides.analysis import AXES, filtered, kinematics
from cosim.rides.recording import Ride, read_ride
from cosim.rides.report import landings_of
from cosim.spec.model import load_spec


def _landings(spec) -> list[float]:
    floors = landings_of(spec)
    if not floors:
        raise GapError(f"{spec.file}: the spec has no controller with landings: it cannot "
                       "reproduce a ride")
    return floors


def reproduction(spec_path: Path, ride: Ride, sets: list[str]) -> tuple[list[str], list[str],
                                                                         float]:
    """The --set overrides that make the spec run the recorded ride, warnings, stop time."""
    spec = load_spec(spec_path)
    floors = _landings(spec)
    side = ride.meta or {}
    warnings_: list[str] = []
    named = side.get("elevator")
    if named and named != spec.name:
        warnings_.append(f"the recording's sidecar names elevator {named!r}; the spec given is "
                         f"{spec.name!r} ({spec.file.name}): the spec is used")
    run = side.get("run") or {}
    warnings: list[str] = warnings_
    wanted: dict[str, str] = {}
    f0, f1 = run.get("from_floor"), run.get("to_floor")
    if f0 is None or f1 is None:
        raise GapError("the recording's sidecar gives no run.from_floor / run.to_floor: "
                       "the model cannot know which ride to simulate")
    for f in (f0, f1):
        if not isinstance(f, int) or not 1 <= f <= len(floors):
            raise GapError(f"run floors {f0} -> {f1}: the spec {spec.file.name} has floors "
                           f"1..{len(floors)} (the run is outside its shaft)")
    want_dir = "up" if f1 > f0 else "down"
    if ride.direction in ("up", "down") and ride.direction != want_dir:
        raise GapError(f"run.direction {ride.direction} but floors {f0} -> {f1} go {want_dir}")
    wanted["controller.start_floor"] = str(f0)
    wanted["controller.target_floor"] = str(f1)
    x0 = floors[f0 - 1]
    wanted["car.initial_position"] = repr(x0)
    wanted["hoisting.initial_position"] = repr(x0)
    if side.get("load_kg") is not None:
        wanted["constants.load"] = repr(float(side["load_kg"]))
    prof = side.get("profile") or {}
    for k in ("speed", "acceleration", "jerk"):
        if k in prof:
            wanted[f"constants.{k}"] = repr(float(prof[k]))
    given = {s.split("=", 1)[0].strip(): s.split("=", 1)[1].strip() for s in sets}
    for key, value in wanted.items():
        if key in given and given[key] != value:
            warnings.append(f"--set {key}={given[key]} wins over the sidecar's {value}")
    merged = {**wanted, **given}
    v = float(merged.get("constants.speed", 1.0))
    a = float(merged.get("constants.acceleration", 0.5))
    j = float(merged.get("constants.jerk", 0.64))
    distance = abs(floors[f1 - 1] - x0)
    stop = distance / v + v / a + a / j + 6.0
    return [f"{k}={v}" for k, v in merged.items()], warnings, stop


def _align(measured: Ride, simulated: Ride) -> float:
    """The clock offset (s) to add to the simulation's time to match the recording: the
    moments the car passes 5 % of its top speed (a creep of a few mm/s as the brake opens
    would move the start of motion by tenths of a second)."""
    def going(ride: Ride) -> float:
        v = np.abs(kinematics(ride)["velocity"])
        return float(ride.t[int(np.argmax(v > 0.05 * v.max()))]) if v.max() > 0 else 0.0
    return going(measured) - going(simulated)


def _shift(ride: Ride, offset: float) -> Ride:
    ride.t = ride.t + offset
    keep = ride.t >= 0
    ride.t = ride.t[keep]
    ride.channels = {k: v[keep] for k, v in ride.channels.items()}
    return ride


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


def _figure(fig) -> str:
    import io

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=80)
    return base64.b64encode(buf.getvalue()).decode()


def _report_html(out: Path, result: dict, measured: Ride, simulated: Ride, g: Gap,
                 kins: tuple[dict, dict]) -> None:
    from cosim.rides.figures import _plt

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
    imgs.append(("Measured and simulated accelerations", _figure(fig)))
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
    imgs.append(("Spectra, with the lines found in one ride only", _figure(fig)))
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
    imgs.append(("Gap map: third-octave bands by phase", _figure(fig)))
    plt.close(fig)
    rows = "".join(f"<tr><td>{html.escape(' / '.join(k))}</td><td>{v:+.3f}</td>"
                   f"<td>{100 * s:.1f} %</td></tr>" for k, v, s in g.top(15))
    body = "".join(f"<h2>{html.escape(t)}</h2><img src='data:image/png;base64,{b}'/>"
                   for t, b in imgs)
    lines = "".join(f"<tr><td>{d['axis']}</td><td>{d['frequency_hz']:.2f}</td>"
                    f"<td>{d['in']}</td><td>{d['amplitude_ratio']:.1f}</td>"
                    f"<td>{d.get('order', float('nan')):.2f}</td></tr>"
                    for d in result["lines"])
    page = (f"<html><head><meta charset='utf-8'><title>Gap report</title></head><body>"
            f"<h1>Gap: {result['gap']:.3f} (noise floor {result['floor']:.3f})</h1>"
            f"<p>{html.escape(result['summary'])}</p>"
            f"<h2>Largest features</h2><table border=1><tr><th>where</th><th>ln ratio</th>"
            f"<th>share</th></tr>{rows}</table>"
            f"<h2>Spectral lines in one ride only</h2><table border=1><tr><th>axis</th>"
            f"<th>Hz</th><th>in</th><th>ratio</th><th>order of f_rot</th></tr>{lines}</table>"
            f"{body}</body></html>")
    (out / "report.html").write_text(page, encoding="utf-8")


def run_gap(spec_path: Path, measured_path: Path, out: Path, sets: list[str] | None = None,
            figures: bool = True) -> dict:
    measured = read_ride(measured_path)
    overrides, warnings, stop = reproduction(spec_path, measured, sets or [])
    out.mkdir(parents=True, exist_ok=True)
    seed = int(load_spec(spec_path).experiment.seed)
    sims = []
    for k in (0, 1):
        r = simulate(spec_path, out / f"simulated_{k}.csv", overrides=overrides,
                     stop_time=round(stop, 3), seed=seed + k)
        sims.append(read_ride(r.csv))
    offset = _align(measured, sims[0])
    sims = [_shift(s, offset) for s in sims]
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
              "along_shaft": shaft, "along_shaft_top": shaft_top, "lines": lines,
              "f_rot_hz": f_rot}
    (out / "gap.json").write_text(json.dumps(result, indent=1), encoding="utf-8")
    if figures:
        _report_html(out, result, measured, sims[0], g, (km, ks))
    return result


def locking(rides: list[dict], threshold: float = 0.3) -> list[dict]:
    """Events (along-shaft bins where the measured RMS is e^threshold off the model's) seen in
    two or more rides: locked to the shaft if they recur at one car height, to time if they
    recur at one time after the start (rides in other directions or at other speeds)."""
    if len(rides) < 2:
        return [{"verdict": "one ride: whether events are locked to the shaft or to time "
                            "needs rides in both directions or at two speeds"}]
    events = [[d for d in r["along_shaft"] if abs(d["log_rms_ratio"]) > threshold]
              for r in rides]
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


def run_gaps(spec_path: Path, measured: list[Path], out: Path, sets: list[str] | None = None,
             figures: bool = True) -> dict:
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
