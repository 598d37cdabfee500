"""`cosim diagnose` end to end: recordings in, DIR/diagnosis.json, a self-contained
DIR/report.html and a short verdict out (`cosim.diagnosis.engine` does the work)."""

from __future__ import annotations

import html
import json
import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np
from scipy.signal import welch

from cosim.diagnosis.engine import Diagnosis
from cosim.diagnosis.result import DiagnosisResult, plain
from cosim.diagnosis.runs import load_recordings
from cosim.diagnosis.thresholds import THRESHOLDS
from cosim.files import write_atomic
from cosim.gap.metric import gap
from cosim.rides.analysis import AXES, filtered, kinematics
from cosim.rides.figures import png_base64


def run_diagnose(spec: Path, measured: list[Path], holdout: list[Path], out: Path,
                 sets: Mapping[str, object] | None = None, workers: int = 2,
                 exclude: list[str] | None = None, catalogue: dict | None = None,
                 figures: bool = True, keep_runs: bool = False) -> DiagnosisResult:
    """Diagnose the recordings against the spec (`sets`: overrides that win over the
    recordings' sidecars); writes DIR/diagnosis.json and DIR/report.html."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    fits = load_recordings(spec, measured, dict(sets or {}), "fit")
    holds = load_recordings(spec, holdout, dict(sets or {}), "held")
    d = Diagnosis(spec, fits, holds, out, workers, catalogue, set(exclude or ()),
                  keep_runs=keep_runs)
    result = d.run()
    result.summary = summary(result)
    write_atomic(out / "diagnosis.json", json.dumps(result.to_json(), indent=1, default=plain))
    write_atomic(out / "report.html", _html(d, result, figures))
    return result


def summary(result: DiagnosisResult) -> str:
    head = (f"gap {result.gap_before:.3f} (floor {result.floor:.3f}) on the fitting "
            f"recording(s), {result.held_gap_before:.3f} (floor {result.held_floor:.3f})"
            " held out")
    if result.failed_runs:
        head += f"; {len(result.failed_runs)} simulations failed"
    if result.split:
        head += " (no held-out recording: fitted on the first part of each ride, checked on " \
                "the second)"
    where = ", ".join(f"{'/'.join(map(str, w['where'][1:]))} ({100 * w['share']:.0f} %)"
                      for w in result.where[:3])
    verdict = result.verdict
    if verdict == "no significant gap":
        return f"verdict: no significant gap; {head}"
    if verdict == "unexplained":
        return f"verdict: unexplained; {head}; the gap lies in {where}"
    c = result.chosen
    params = ", ".join(f"{k} = {v:.4g} ± {c['sigma'].get(k, math.nan):.2g}"
                       for k, v in c["parameters"].items() if k in c["sigma"])
    left = [w for w in c.get("held_where") or [] if w["z"] >= THRESHOLDS.left_z]
    leaves = "; it leaves " + ", ".join(f"{'/'.join(map(str, w['where'][1:]))} "
                                        f"{w['z']:.1f} scatters off" for w in left) \
        if left else ""
    return (f"verdict: {verdict} ({params}); gap shrinks {100 * c['fit_shrink']:.0f} % "
            f"fitted, {100 * c['held_shrink']:.0f} % held out{leaves}; {head}; "
            f"{result.simulations} simulations")


def _png(fig) -> str:
    return png_base64(fig, dpi=90, bbox_inches="tight")


def _figures(d: Diagnosis, result: DiagnosisResult) -> list[tuple[str, str]]:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rec = d.fits[0]
    chosen = result.chosen
    sets = chosen["parameters"] if chosen else {}
    before, after = d.sims.rides([(rec, {}, d.seed), (rec, sets, d.seed)])
    rides = [("measured", rec.ride), ("model before", before)]
    if chosen:
        rides.append(("model after", after))
    imgs = []
    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for ax, axis in zip(axes, AXES):
        for label, ride in rides:
            ax.plot(ride.t, filtered(ride, axis, "thesis"), lw=0.5, label=label)
        ax.set_ylabel(f"{axis} [m/s²]")
    axes[0].legend(loc="upper right")
    axes[-1].set_xlabel("time [s]")
    imgs.append((f"Accelerations of {rec.label}", _png(fig)))
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.5))
    for ax, axis in zip(axes, AXES):
        for label, ride in rides:
            t0, t1 = kinematics(ride)["phases"].get("constant_speed", (ride.t[0], ride.t[-1]))
            m = (ride.t >= t0) & (ride.t <= t1)
            f, p = welch(ride[axis][m] - ride[axis][m].mean(), fs=ride.fs,
                         nperseg=min(4096, int(m.sum())))
            ax.semilogy(f, np.sqrt(p), lw=0.7, label=label)
        ax.set_xlim(0, min(120, 0.45 * rec.ride.fs))
        ax.set_title(f"{axis} at constant speed")
        ax.set_xlabel("Hz")
    axes[0].legend()
    imgs.append(("Spectra (amplitude spectral density)", _png(fig)))
    g0 = gap(rec.ride, before, rec.part, d.runs.per_rev)
    keys = [k for k, _, _ in g0.top(12)]
    fig, ax = plt.subplots(figsize=(10, 3.8))
    x = np.arange(len(keys))
    ax.bar(x - 0.2, [g0.features[k] for k in keys], 0.4, label="before")
    if chosen:
        g1 = gap(rec.ride, after, rec.part, d.runs.per_rev)
        ax.bar(x + 0.2, [g1.features.get(k, 0.0) for k in keys], 0.4, label="after")
    ax.set_xticks(x, ["/".join(k) for k in keys], rotation=60, ha="right", fontsize=7)
    ax.set_ylabel("ln(measured / model)")
    ax.legend()
    imgs.append(("The gap map: its largest features, before and after", _png(fig)))
    return imgs


def _html(d: Diagnosis, result: DiagnosisResult, figures: bool) -> str:
    rows = "".join(
        f"<tr><td>{html.escape(s['effect'])}</td><td>{100 * s['predicted_shrink']:.0f} %</td>"
        f"<td>{html.escape(', '.join(f'{k}={v:.3g}' for k, v in s['probe'].items()))}</td></tr>"
        for s in result.ranking)
    cands = "".join(
        f"<tr><td>{html.escape(' + '.join(c['effects']))}</td><td>"
        + html.escape(", ".join(f"{k} = {v:.4g} ± {c['sigma'].get(k, math.nan):.2g}"
                                for k, v in c["parameters"].items() if k in c["sigma"]))
        + f"</td><td>{100 * c['fit_shrink']:.0f} %</td><td>"
        + ("not run (fit shrink too small)" if math.isnan(c["held_shrink"]) else
           f"{100 * c['held_shrink']:.0f} %") + "</td></tr>"
        for c in result.candidates)
    where = "".join(f"<li>{html.escape('/'.join(map(str, w['where'])))}: "
                    f"{w['value']:+.2f} ({100 * w['share']:.0f} %)</li>"
                    for w in result.where)
    imgs = ""
    if figures:
        try:
            imgs = "".join(f"<h2>{html.escape(t)}</h2><img src='data:image/png;base64,{b}'>"
                           for t, b in _figures(d, result))
        except ImportError:
            imgs = "<p>(figures need matplotlib: the `figures` extra)</p>"
    from cosim.rides.page import page

    return page("diagnosis",
                f"<h1>Diagnosis: {html.escape(result.verdict)}</h1>"
                f"<p>{html.escape(result.summary)}</p>"
                f"<h2>Where the gap lies (before)</h2><ul>{where}</ul>"
                f"<h2>Fitted candidates</h2><table><tr><th>effects</th><th>parameters (1 sd)"
                f"</th><th>shrink, fitted</th><th>shrink, held out</th></tr>{cands}</table>"
                f"<h2>Screening (probe runs: predicted shrink)</h2><table><tr><th>effect</th>"
                f"<th>predicted</th><th>probe</th></tr>{rows}</table>{imgs}")
