"""A study's report: bar charts of the max p2p at constant speed per case and elevator (like
the thesis' Fig. 33-45) and the trend table: each trend the thesis reports (4.2, 4.1.3),
the thesis' figure, ours, the seeds' spread, and whether they agree.

Agreement is judged by size, not only by sign. Where both cases of a trend ran with the
same two seeds or more (`seeds.repeats`, common random numbers: seed s of either case has
the same noise), the change is the mean over the seeds of the paired differences (a pair:
both cases' rides in one direction on one seed; each direction has its own seeds, so the
down and the up rides are independent samples of the trend), and it
counts when a paired t-test finds it at 95 % (|mean| > t(0.975, n - 1) sd / sqrt(n), the
differences' sd at least 0.5 mg): the spread of the trend itself, which common random
numbers keep far below the level's. Otherwise (one seed a case) the seeds' spread is the
run-to-run standard deviation of the default case's level over its seeds (`seeds.noise`,
per axis, at least 0.5 mg), and a change counts when it exceeds twice that. A trend agrees
when:
- `sign` (the thesis gives a direction only): the change has that sign and counts;
- `ratio` (the thesis gives a factor, "about 2.5x"): our factor is within 1.5x of it either
  way, and the change counts;
- `at_least` ("-50 % or more"): our relative change is in that direction and at least the
  thesis' size divided by 1.5, and the change counts;
- `delta` ("-28.5 mg"): our change is within 1.5x of it either way, and counts;
- `within` ("falls, within 1 mg", "under 1 mg"): the change is no larger than 1.5x that
  bound in size (a change that small need not exceed the spread);
- `unchanged`: the change does not count;
- `least` ("least vertical p2p at 50 % balance"): the case is below every other case of its
  group by more than the spread.
Down and up runs are both used: the thesis' statements name no direction.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

AXES = ("acc_x", "acc_y", "acc_z")
ACCEL = ("acceleration",)  # from rest to the end of jerk-out (cosim.studies.runner)
SIZE = 1.5  # a size agrees within this factor of the thesis' figure (issue #23's rule)


def _seeds(table, base: str, case: str, axis: str, phases=("constant_speed",)
           ) -> dict[tuple[str, int], float]:
    """The case's max p2p (mg) per (direction, seed), down runs first."""
    rows = table[(table["base"] == base) & (table["case"] == case)
                 & (table["status"] == "ok")]
    cols = [f"p2p_{axis}_{p}_mg" for p in phases if f"p2p_{axis}_{p}_mg" in table]
    if rows.empty or not cols:
        return {}
    return {(str(r["direction"]), int(r["seed"])): float(np.nanmax([r[c] for c in cols]))
            for _, r in rows.sort_values(["direction", "seed"]).iterrows()}


def _p2p(table, base: str, case: str, axis: str, phases=("constant_speed",)) -> float | None:
    by_seed = _seeds(table, base, case, axis, phases)
    return next(iter(by_seed.values())) if by_seed else None  # the common seed


def _paired(a: dict, b: dict, level_sd: float) -> tuple[float, float, float, int]:
    """(before, after, threshold, pairs): the means over the (direction, seed) pairs both
    cases ran and the change a paired t-test needs at 95 %; with fewer than two such pairs,
    the first pair's values and twice the level's spread."""
    from scipy.stats import t as student

    common = sorted(set(a) & set(b))
    if len(common) < 2:
        first_a, first_b = next(iter(a.values())), next(iter(b.values()))
        return first_a, first_b, 2 * level_sd, 1
    d = np.array([b[s] - a[s] for s in common])
    n = len(common)
    sd = max(float(np.std(d, ddof=1)), 0.5)  # mg: below it, a p2p's own resolution
    return (float(np.mean([a[s] for s in common])), float(np.mean([b[s] for s in common])),
            float(student.ppf(0.975, n - 1)) * sd / np.sqrt(n), n)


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


def judge(kind: str, target, before: float, after: float, threshold: float,
          others: list[float] | None = None) -> tuple[str, str]:
    """(verdict, why) of one trend; `target` as the kind needs it (a sign +1/-1, a factor,
    a change in mg, a bound in mg, or (sign, relative size))."""
    delta = after - before
    counts = abs(delta) > threshold
    ratio = after / before if before else float("nan")
    if kind == "unchanged":
        return ("agree", "within the spread") if not counts else (
            "disagree", f"changes by {delta:+.1f} mg, beyond the spread")
    if kind == "within":
        ok = abs(delta) <= SIZE * target and delta <= threshold
        return ("agree" if ok else "disagree",
                f"{delta:+.1f} mg against a fall of at most {target:g} mg")
    if kind == "least":
        gap = min(others) - after if others else float("nan")
        if gap > threshold:
            return "agree", f"{gap:.1f} mg below the next lowest case"
        return "disagree", ("not the lowest" if gap < 0 else "lowest, within the spread")
    if not counts:
        return "within noise", f"{delta:+.1f} mg, within the spread ({threshold:.1f} mg)"
    if kind == "sign":
        ok = np.sign(delta) == target
        return ("agree" if ok else "disagree", f"{delta:+.1f} mg")
    if kind == "ratio":
        ok = target / SIZE <= ratio <= target * SIZE
        return ("agree" if ok else "disagree", f"x{ratio:.2f} against x{target:g}")
    if kind == "at_least":
        sign, size = target
        rel = delta / before if before else float("nan")
        ok = np.sign(rel) == sign and abs(rel) >= size / SIZE
        return ("agree" if ok else "disagree",
                f"{100 * rel:+.0f} % against {100 * sign * size:+.0f} % or more")
    if kind == "delta":
        ok = np.sign(delta) == np.sign(target) and abs(target) / SIZE <= abs(delta) <= \
            abs(target) * SIZE
        return ("agree" if ok else "disagree", f"{delta:+.1f} mg against {target:+g} mg")
    raise ValueError(f"unknown trend kind {kind!r}")


# (trend, elevators or None for all, axes, from, to, kind, target, thesis' words)
TRENDS = [
    ("more load: p2p falls (roller shoes)", ("E1", "E3"), AXES, "default", "load_630",
     "sign", -1, "falls in all axes (4.2)"),
    ("travel 18 -> 55 m: more vibration", None, AXES, "default", "travel_55", "sign", 1,
     "more lateral and vertical (4.2)"),
    ("compensation chain 0 -> 3 kg/m: p2p falls, within 1 mg", None, AXES, "default",
     "chain_3", "within", 1.0, "falls by under 1 mg (4.2)"),
    ("speed 1 -> 0.63 m/s: lateral p2p -50 % or more", None, ("acc_x", "acc_y"), "default",
     "speed_0.63", "at_least", (-1, 0.5), "-50 % or more (4.2)"),
    ("speed 1 -> 1.75 m/s: lateral about 2.5x", None, ("acc_x", "acc_y"), "default",
     "speed_1.75", "ratio", 2.5, "about 2.5x (4.2)"),
    ("balancing 50 %: lateral unchanged", None, ("acc_x", "acc_y"), "default", "balance_50",
     "unchanged", None, "unchanged (4.2)"),
    ("4 -> 6 ropes: vertical p2p falls by about 10 mg", ("E3",), ("acc_z",), "default",
     "ropes_6", "delta", -10.0, "about -10 mg (4.2)"),
    ("4 -> 6 ropes: lateral falls by under 1 mg", ("E3",), ("acc_y",), "default", "ropes_6",
     "within", 1.0, "under -1 mg (4.2)"),
]
ACCEL_PEAK = {"E1": -28.5, "E2": -32.8, "E3": -41.7, "E4": -38.8}  # mg, thesis 4.2
# the thesis' ten statements (issue #23's table), each the trends that make it up: a
# statement agrees when every row of its trends agrees
STATEMENTS = {
    "more load: p2p falls in all axes (roller shoes)": (
        "more load: p2p falls (roller shoes)",),
    "sliding shoes: least vertical p2p near half load": (
        "more load, sliding shoes: least vertical p2p near half load",),
    "4 -> 6 ropes (E3): vertical about -10 mg, lateral under 1 mg": (
        "4 -> 6 ropes: vertical p2p falls by about 10 mg",
        "4 -> 6 ropes: lateral falls by under 1 mg"),
    "speed 1 -> 0.63 m/s: lateral -50 % or more": (
        "speed 1 -> 0.63 m/s: lateral p2p -50 % or more",),
    "speed 1 -> 1.75 m/s: lateral about 2.5x": ("speed 1 -> 1.75 m/s: lateral about 2.5x",),
    "travel 18 -> 55 m: more lateral and vertical": ("travel 18 -> 55 m: more vibration",),
    "acceleration 0.5 -> 0.3 m/s²: the acceleration phase's peak falls by 28.5-41.7 mg": (
        "acceleration 0.5 -> 0.3 m/s²: acceleration-phase peak falls",),
    "balance 50 %: least vertical, lateral unchanged": (
        "balancing 50 %: least vertical p2p", "balancing 50 %: lateral unchanged"),
    "compensation chain 0 -> 3 kg/m: p2p falls, within 1 mg": (
        "compensation chain 0 -> 3 kg/m: p2p falls, within 1 mg",),
    "roller -> sliding shoes (4.1.3): sliding x higher, y and z lower": (
        "roller -> sliding shoes (4.1.3)",),
}
SLIDING = ("E2", "E4")  # the thesis' sliding-shoe elevators (Table 3)


def trends(table) -> list[dict]:
    """The thesis' trends against the study (rows only where the study has the cases)."""
    sd = noise(table)
    rows = []

    def add(trend, base, axis, a, b, kind, target, thesis, phases=("constant_speed",),
            others=None, base_b=None, label=None):
        sa = _seeds(table, base, a, axis, phases)
        sb = _seeds(table, base_b or base, b, axis, phases)
        if not sa or not sb:
            return
        pa, pb, thr, n = _paired(sa, sb, sd[axis])
        if others is not None:  # the least: each other case, paired, against this one
            found = [_seeds(table, base, c, axis, phases) for c in others]
            other = [_paired(sc, sb, sd[axis]) for sc in found if sc]
            others = [o[0] for o in other]
            thr = max([o[2] for o in other] + [0.0])
        verdict, why = judge(kind, target, pa, pb, thr, others)
        rows.append({"trend": trend, "elevator": label or base, "axis": axis, "from": a,
                     "to": b, "p2p_from_mg": pa, "p2p_to_mg": pb, "change_mg": pb - pa,
                     "ratio": pb / pa if pa else None, "threshold_mg": thr, "seeds": n,
                     "thesis": thesis, "rule": kind, "verdict": verdict, "why": why})

    bases = sorted(set(table["base"]))
    for trend, only, axes, a, b, kind, target, thesis in TRENDS:
        for base in bases:
            if only is None or base in only:
                for axis in axes:
                    add(trend, base, axis, a, b, kind, target, thesis)
    for base in bases:
        add("balancing 50 %: least vertical p2p", base, "acc_z", "default", "balance_50",
            "least", None, "least vertical p2p (4.2)", others=("default", "balance_40"))
        if base in SLIDING:
            add("more load, sliding shoes: least vertical p2p near half load", base, "acc_z",
                "default", "load_315", "least", None, "least vertical near half load (4.2)",
                others=("default", "load_630"))
        if base in ACCEL_PEAK:
            add("acceleration 0.5 -> 0.3 m/s²: acceleration-phase peak falls", base, "acc_z",
                "default", "acceleration_0.3", "delta", ACCEL_PEAK[base],
                f"{ACCEL_PEAK[base]:+g} mg (4.2)", phases=ACCEL)
    # 4.1.3: same platform, shoes differ. The thesis compares Elevators 1 and 2; its x and y
    # follow the shoes' stiffness (325 / 175 N/mm against 250), which Elevators 3 and 4 share,
    # its z the floor's (96 Hz on the sliding car against 87), which they reverse (81 against
    # 94 Hz): there the thesis' reason asks the opposite, so z is judged on 1 -> 2 only
    for base_r, base_s, axes in (("E1", "E2", "xyz"), ("E3", "E4", "xy")):
        for axis, sign, words in (("acc_x", 1, "sliding x higher"),
                                  ("acc_y", -1, "sliding y lower"),
                                  ("acc_z", -1, "sliding z lower")):
            if axis[-1] not in axes:
                continue
            add("roller -> sliding shoes (4.1.3)", base_r, axis, "default", "default",
                "sign", sign, f"{words} (4.1.3)", base_b=base_s,
                label=f"{base_r} -> {base_s}")
    return rows


def statements(rows: list[dict]) -> list[dict]:
    """The thesis' ten statements from the trend rows: each with its rows' count, how many
    agree, and its verdict (agree: every row agrees; no rows: the study lacks its cases)."""
    out = []
    for statement, names in STATEMENTS.items():
        mine = [r for r in rows if r["trend"] in names]
        agree = sum(r["verdict"] == "agree" for r in mine)
        verdict = ("not run" if not mine else "agree" if agree == len(mine) else "disagree")
        failing = sorted({f"{r['elevator']} {r['axis']}" for r in mine
                          if r["verdict"] != "agree"})
        out.append({"statement": statement, "rows": len(mine), "agree": agree,
                    "verdict": verdict, "failing": failing})
    return out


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
    md = ["| trend | elevator | axis | p2p from | p2p to | change | counts beyond | pairs | "
          "thesis | ours | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    md += [f"| {r['trend']} | {r['elevator']} | {r['axis']} | {r['p2p_from_mg']:.1f} | "
           f"{r['p2p_to_mg']:.1f} | {r['change_mg']:+.1f} | {r['threshold_mg']:.1f} | "
           f"{r['seeds']} | {r['thesis']} | {r['why']} | {r['verdict']} |" for r in rows]
    agree = sum(r["verdict"] == "agree" for r in rows)
    md += ["", f"{agree} of {len(rows)} rows agree (size within {SIZE}x of the thesis' figure "
           "where it gives one, and beyond the seeds' spread: a paired t-test at 95 % over "
           "the (direction, seed) pairs both cases ran, or twice the level's spread with one "
           "seed)."]
    said = statements(rows)
    (out / "statements.json").write_text(json.dumps(said, indent=1), encoding="utf-8")
    md += ["", "| statement (thesis 4.2, 4.1.3) | rows agreeing | verdict | rows that do not |",
           "|---|---|---|---|"]
    md += [f"| {r['statement']} | {r['agree']} of {r['rows']} | {r['verdict']} | "
           f"{', '.join(r['failing'])} |" for r in said]
    md += ["", f"{sum(r['verdict'] == 'agree' for r in said)} of {len(said)} statements "
           "agree in every row."]
    (out / "trends.md").write_text("\n".join(md) + "\n", encoding="utf-8")
    if figures and "p2p_acc_z_constant_speed_mg" in table:
        bar_charts(table, out)
    return rows
