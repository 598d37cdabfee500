"""Self-contained HTML pages of a ride analysis, as an analyser's report looks: DIR/report.html
for a ride (the ISO 18738-1 summary, the ride's facts, time signals with the zones,
spectra on a log axis with the lines the spec predicts, the spectrogram); for two rides
DIR/report.html compares them (both summaries side by side with their differences, the
overlaid figures) and DIR/report_NAME.html is each ride's own page. Figures are embedded as
PNG (no file beside the page); the style keeps every element within the page width."""

from __future__ import annotations

import base64
import html
from pathlib import Path

from cosim.rides.iso18738 import iso_values

STYLE = ("body{font-family:sans-serif;max-width:1100px;margin:1em auto;padding:0 1em;"
         "color:#222}img{max-width:100%;height:auto;display:block;margin:0.5em 0}"
         "table{border-collapse:collapse;margin:0.5em 0;max-width:100%}"
         "td,th{padding:3px 10px;border-bottom:1px solid #ddd;text-align:right}"
         "td:first-child,th:first-child{text-align:left}.note{color:#a33}"
         "h1{font-size:1.5em}h2{font-size:1.15em;margin-top:1.4em}"
         "p,li{overflow-wrap:anywhere}")


def page(title: str, body: str) -> str:
    return (f"<!doctype html><html><head><meta charset='utf-8'><meta name='viewport' "
            f"content='width=device-width'><title>{html.escape(title)}</title><style>"
            f"{STYLE}</style></head><body>{body}</body></html>")


def img(path: Path, caption: str) -> str:
    data = base64.b64encode(Path(path).read_bytes()).decode()
    return (f"<h2>{html.escape(caption)}</h2><img alt='{html.escape(caption)}' "
            f"src='data:image/png;base64,{data}'>")


def _num(v, fmt: str) -> str:
    return "-" if v is None else format(v, fmt)


def _summary_table(iso: dict) -> str:
    rows = "".join(f"<tr><td>{html.escape(label)}</td>"
                   + "".join(f"<td>{_num(v, fmt)}</td>" for v in values)
                   + ("<td></td>" if len(values) == 1 else "") + "</tr>"
                   for label, values, fmt in iso_values(iso))
    notes = "".join(f"<li class='note'>{html.escape(n)}</li>" for n in iso["notes"])
    zones = ", ".join(f"{k.replace('_', ' ')} {a:.2f}-{b:.2f} s"
                      for k, (a, b) in iso["zones_s"].items())
    return (f"<table><tr><th>ISO 18738-1</th><th>max</th><th>A95</th></tr>{rows}</table>"
            f"<p>Zones: {html.escape(zones)}.</p>" + (f"<ul>{notes}</ul>" if notes else ""))


def _facts(label: str, m: dict) -> str:
    k = m["kinematics"]
    facts = [("source", m["source"]), ("direction", m["direction"]),
             ("sample rate", f"{m['sample_rate_hz']:.0f} Hz"),
             ("duration", f"{m['duration_s']:.1f} s"), ("velocity", m["velocity_source"])]
    if k.get("valid", True):
        facts += [("travel", f"{k['travel_m']:.2f} m"),
                  ("ride time", f"{k['ride_time_s']:.2f} s")]
        if k.get("levelling_error_m") is not None:
            facts.append(("levelling error", f"{1000 * k['levelling_error_m']:+.1f} mm"))
    rows = "".join(f"<tr><td>{html.escape(a)}</td><td>{html.escape(str(b))}</td></tr>"
                   for a, b in facts)
    warn = "".join(f"<li class='note'>{html.escape(w)}</li>" for w in m["warnings"])
    if not k.get("valid", True):
        warn += f"<li class='note'>kinematics not reported: {html.escape(k['reason'])}</li>"
    return (f"<h1>Ride quality: {html.escape(label)}</h1><table>{rows}</table>"
            + (f"<ul>{warn}</ul>" if warn else ""))


def ride_page(label: str, m: dict, figures: dict[str, Path]) -> str:
    body = _facts(label, m) + "<h2>ISO 18738-1 summary</h2>" + _summary_table(m["iso18738"])
    for caption, path in figures.items():
        body += img(path, caption)
    return page(f"ride quality: {label}", body)


def compare_page(a: tuple[str, dict], b: tuple[str, dict], figures: dict[str, Path]) -> str:
    (la, ma), (lb, mb) = a, b
    head = (f"<tr><th>ISO 18738-1</th><th>{html.escape(la)}</th><th>{html.escape(lb)}</th>"
            f"<th>{html.escape(la)} - {html.escape(lb)}</th></tr>")
    rows = ""
    for (label, va, fmt), (_, vb, _) in zip(iso_values(ma["iso18738"]),
                                           iso_values(mb["iso18738"])):
        for i, (x, y) in enumerate(zip(va, vb)):
            name = label if len(va) == 1 else label.replace(", max / A95", "") + (
                ", max" if i == 0 else ", A95")
            diff = None if x is None or y is None else x - y
            rows += (f"<tr><td>{html.escape(name)}</td><td>{_num(x, fmt)}</td>"
                     f"<td>{_num(y, fmt)}</td><td>{_num(diff, '+' + fmt)}</td></tr>")
    notes = "".join(f"<li class='note'>{html.escape(lab)}: {html.escape(n)}</li>"
                    for lab, m in ((la, ma), (lb, mb)) for n in m["iso18738"]["notes"])
    body = (f"<h1>Ride quality: {html.escape(la)} and {html.escape(lb)}</h1>"
            f"<table>{head}{rows}</table>" + (f"<ul>{notes}</ul>" if notes else ""))
    for caption, path in figures.items():
        body += img(path, caption)
    return page(f"ride quality: {la} and {lb}", body)
