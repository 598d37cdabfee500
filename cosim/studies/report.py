"""A study's report: bar charts of the max p2p at constant speed per case and elevator (like
the thesis' Fig. 33-45) and the trend table: each trend the thesis reports (4.2), whether
our study shows it (agree / disagree / within noise), with the numbers.

The noise is the run-to-run spread of the default case over its seeds (the study's
`seeds.noise`): a difference counts when it exceeds twice that standard deviation (at least
0.5 mg). Down runs, the thesis' default, are used.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

AXES = ("acc_x", "acc_y", "acc_z")
ACCEL = ("jerk_in", "constant_acceleration", "jerk_out")


def _p2p(table, base: str, case: str, axis: str, phases=("constant_speed",)) -> float | None:
    rows = table[(table["base"] == base) & (table["case"] == case)
                 & (table["direction"] == "down") & (table["status"] == "ok")]
    cols = [f"p2p_{axis}_{p}_mg" for p in phases if f"p2p_{axis}_{p}_mg" in table]
    if rows.empty or not cols:
        return None
    first = rows.sort_values("seed").iloc[0]  # the common seed
    return float(np.nanmax([first[c] for c in cols]))


def noise(table, case: str = "default") -> dict[str, float]:
    """Per axis: the largest standard deviation of the default case's p2p over its seeds."""
    out = {}
    for axis in AXES:
        col = f"p2p_{axis}_constant_speed_mg"
        rows = table[(table["case"] == case) & (table["direction"] == "down")
                     & (table["status"] == "ok")]
        if col not in table or rows.empty:
            out[axis] = 0.5
            continue
        spread = rows.groupby("base")[col].std(ddof=1).dropna()
        out[axis] = max(0.5, float(spread.max()) if len(spread) else 0.5)
    return out


def _verdict(delta: float, want: str, threshold: float) -> str:
    if abs(delta) <= threshold:
        return "within noise"
    return "agree" if (delta < 0) == (want == "falls") else "disagree"


def trends(table) -> list[dict]:
    """The thesis' trends against the study (rows only where the study has the cases)."""
    sd = noise(table)
    rows = []

    def add(trend, base, axis, a, b, want, thesis, phases=("constant_speed",)):
        pa, pb = _p2p(table, base, a, axis, phases), _p2p(table, base, b, axis, phases)
        if pa is None or pb is None:
            return
        thr = 2 * sd[axis]
        rows.append({"trend": trend, "elevator": base, "axis": axis, "from": a, "to": b,
                     "p2p_from_mg": pa, "p2p_to_mg": pb, "change_mg": pb - pa,
                     "threshold_mg": thr, "thesis": thesis,
                     "verdict": _verdict(pb - pa, want, thr)})

    bases = sorted(set(table["base"]))
    for base in bases:
        roller = base in ("E1", "E3")
        for axis in AXES:
            if roller:
                add("more load: p2p falls (roller shoes)", base, axis, "default", "load_630",
                    "falls", "falls in all axes")
            add("travel 18 -> 55 m: more vibration", base, axis, "default", "travel_55",
                "rises", "more lateral and vertical")
            add("compensation chain 0 -> 3 kg/m: p2p falls, within 1 mg", base, axis,
                "default", "chain_3", "falls", "falls by under 1 mg")
        for axis in ("acc_x", "acc_y"):
            add("speed 1 -> 0.63 m/s: lateral p2p -50 % or more", base, axis, "default",
                "speed_0.63", "falls", "-50 % or more")
            add("speed 1 -> 1.75 m/s: lateral about 2.5x", base, axis, "default",
                "speed_1.75", "rises", "about 2.5x")
            add("balancing 50 %: lateral unchanged", base, axis, "default", "balance_50",
                "unchanged", "unchanged")
        add("balancing 50 %: least vertical p2p", base, "acc_z", "default", "balance_50",
            "falls", "least vertical p2p")
        add("acceleration 0.5 -> 0.3 m/s²: acceleration-phase peak falls", base, "acc_z",
            "default", "acceleration_0.3", "falls",
            {"E1": "-28.5 mg", "E2": "-32.8 mg", "E3": "-41.7 mg", "E4": "-38.8 mg"}.get(
                base, "falls"), phases=ACCEL)
    add("4 -> 6 ropes: vertical p2p falls by about 10 mg", "E3", "acc_z", "default",
        "ropes_6", "falls", "about -10 mg")
    add("4 -> 6 ropes: lateral falls by under 1 mg", "E3", "acc_y", "default", "ropes_6",
        "falls", "under -1 mg")
    for r in rows:  # "unchanged" trends agree when within the noise
        if r["trend"].endswith("unchanged"):
            r["verdict"] = "agree" if r["verdict"] == "within noise" else "disagree"
    return rows


def bar_charts(table, out: Path) -> list[Path]:
    """fig_p2p_acc_{x,y,z}.png: max p2p at constant speed per case (bars per elevator)."""
    from cosim.rides.figures import _plt

    plt = _plt()
    cases = list(dict.fromkeys(table["case"]))
    bases = sorted(set(table["base"]))
    written = []
    for axis in AXES:
        fig, ax = plt.subplots(figsize=(max(8, 0.6 * len(cases)), 4.5))
        width = 0.8 / max(len(bases), 1)
        for k, base in enumerate(bases):
            vals = [_p2p(table, base, c, axis) or 0.0 for c in cases]
            ax.bar(np.arange(len(cases)) + k * width, vals, width, label=base)
        ax.set_xticks(np.arange(len(cases)) + 0.4 - width / 2)
        ax.set_xticklabels(cases, rotation=60, ha="right", fontsize=8)
        ax.set_ylabel(f"max p2p {axis}, constant speed (mg)")
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = out / f"fig_p2p_{axis}.png"
        fig.savefig(path, dpi=110)
        plt.close(fig)
        written.append(path)
    return written


def study_report(out: Path, figures: bool = True) -> list[dict]:
    """Trend table (trends.json, trends.md) and bar charts from DIR/results.parquet."""
    import pandas as pd

    table = pd.read_parquet(out / "results.parquet")
    rows = trends(table)
    (out / "trends.json").write_text(json.dumps(rows, indent=1), encoding="utf-8")
    md = ["| trend | elevator | axis | from | to | p2p from | p2p to | change | noise x2 | "
          "thesis | ours |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    md += [f"| {r['trend']} | {r['elevator']} | {r['axis']} | {r['from']} | {r['to']} | "
           f"{r['p2p_from_mg']:.1f} | {r['p2p_to_mg']:.1f} | {r['change_mg']:+.1f} | "
           f"{r['threshold_mg']:.1f} | {r['thesis']} | {r['verdict']} |" for r in rows]
    (out / "trends.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    if figures and "p2p_acc_z_constant_speed_mg" in table:
        bar_charts(table, out)
    return rows
