"""`cosim analyze`: one or two rides -> metrics.json, a terminal table, figures and
self-contained pages (report.html: the ride, or the two compared; report_NAME.html each)."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

from cosim.rides.analysis import AXES, FILTERS, PHASES, analyze
from cosim.rides.recording import read_ride
from cosim.spec.load import load_spec
from cosim.spec.rides import landings_of


def table(label: str, m: dict) -> list[str]:
    k = m["kinematics"]
    lines = [f"{label}: {m['source']} ride {m['direction']}, {m['sample_rate_hz']:.0f} Hz, "
             f"{m['duration_s']:.1f} s"]
    if k.get("valid", True):
        lines.append(
            f"  travel {k['travel_m']:.2f} m in {k['ride_time_s']:.2f} s; max speed "
            f"{k['max_speed_m_s']:.3f} m/s, acc {k['max_acceleration_m_s2']:.3f}, dec "
            f"{k['max_deceleration_m_s2']:.3f} m/s², jerk {k['max_jerk_m_s3']:.3f} m/s³"
            + (f"; levelling {1000 * k['levelling_error_m']:+.1f} mm"
               if k.get("levelling_error_m") is not None else ""))
    else:
        lines.append(f"  kinematics not reported: {k['reason']}")
    from cosim.rides.iso18738 import table as iso_table

    lines += iso_table(m["iso18738"])
    for setting in FILTERS:
        lines.append(f"  max p2p [mg], {setting} filter:")
        head = "    " + f"{'phase':22}" + "".join(f"{a:>10}" for a in AXES)
        lines.append(head)
        for phase in PHASES:
            row = [m["vibration"][setting][a].get(phase, {}).get("max_p2p_mg") for a in AXES]
            if all(v is None for v in row):
                continue
            lines.append("    " + f"{phase:22}" + "".join(
                f"{v:10.1f}" if v is not None else f"{'-':>10}" for v in row))
    for w in m["warnings"]:
        lines.append(f"  warning: {w}")
    return lines


def run_analysis(inputs: list[Path], out: Path, spec_path: Path | None = None,
                 figures: bool = True) -> dict:
    spec = load_spec(spec_path) if spec_path else None
    rides = []
    for path in inputs:
        ride = read_ride(path)
        rides.append((Path(path).stem, ride, analyze(ride, spec, landings_of(spec))))
    out.mkdir(parents=True, exist_ok=True)
    metrics = {"inputs": {label: m for label, _, m in rides}}
    if len(rides) == 2:
        (la, _, a), (lb, _, b) = rides
        metrics["difference"] = {
            axis: {ph: a["vibration"]["thesis"][axis][ph]["max_p2p_mg"]
                   - b["vibration"]["thesis"][axis][ph]["max_p2p_mg"]
                   for ph in a["vibration"]["thesis"][axis]
                   if ph in b["vibration"]["thesis"][axis]}
            for axis in AXES}
        metrics["difference_note"] = f"max p2p [mg], thesis filter: {la} minus {lb}"
    tmp = out / ".metrics.json.tmp"
    tmp.write_text(json.dumps(metrics, indent=1))
    tmp.replace(out / "metrics.json")
    if figures:
        from cosim.files import write_atomic
        from cosim.rides import figures as fg
        from cosim.rides.page import compare_page, ride_page

        pages = {}
        for label, ride, m in rides:  # each ride alone, for its own page
            alone = out / f".{label}_figures"
            alone.mkdir(exist_ok=True)
            pages[label] = ride_page(label, m, {
                "Time signals, phases and ISO 18738 zones":
                    fg.time_signals([(label, ride, m)], alone),
                "Spectra": fg.spectra([(label, ride, m)], alone),
                "Spectrogram (z)": fg.spectrogram(ride, alone)})
        both = {"Time signals": fg.time_signals(rides, out), "Spectra": fg.spectra(rides, out)}
        for label, ride, _ in rides:
            fg.spectrogram(ride, out, f"spectrogram_{label}.png")
        if len(rides) == 1:  # report.html: the ride's page; with two, their comparison
            write_atomic(out / "report.html", pages[rides[0][0]])
        else:
            for label, text in pages.items():
                write_atomic(out / f"report_{label}.html", text)
            (la, _, a), (lb, _, b) = rides
            write_atomic(out / "report.html", compare_page((la, a), (lb, b), both))
        for label, _, _ in rides:
            shutil.rmtree(out / f".{label}_figures", ignore_errors=True)
    return metrics
