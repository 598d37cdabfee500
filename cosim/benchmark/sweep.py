"""How the benchmark's scores move when a threshold moves: each of the decision thresholds
at 0.8 and 1.2 of its value, the finished cases' verdicts made again from what their
diagnoses kept (no simulation), scored and summarised (`cosim gap-benchmark --sweep`).

What can be made again without running: the verdict (which fitted candidate the held-out
rides confirm: `min_shrink`, `left_z`, `strong_shrink`, `confused`, `separated`,
`pair_beats`), and the significance test in one direction: a diagnosis that found a gap is
"no significant gap" under a stricter `significant`, `max_z` or `false_alarm`. A case that
stopped at "no significant gap" is kept as it was under a looser one (its screening never
ran): those rows say how many such cases would have gone on. Thresholds of the screening
and the fit (probe, shortlist, the fit's steps) need the diagnoses run again.

Preconditions: DIR holds a finished benchmark (its cases' diagnosis.json and score.json).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

from cosim.benchmark.cases import Case, load_book, make_cases, truth_specs
from cosim.benchmark.score import score, summarise
from cosim.diagnosis.catalogue import load_catalogue
from cosim.diagnosis.nominal import beyond_floor
from cosim.diagnosis.result import Candidate, DiagnosisResult
from cosim.diagnosis.thresholds import THRESHOLDS, Thresholds
from cosim.diagnosis.verdict import verdict
from cosim.errors import BenchmarkError
from cosim.gap.metric import shrink

VERDICT = ("min_shrink", "left_z", "strong_shrink", "confused", "separated", "pair_beats")
SIGNIFICANCE = ("significant", "max_z", "false_alarm")
FACTORS = (0.8, 1.2)


@dataclass(frozen=True)
class _Total:
    """A residual as the verdict reads it: its G and its number of features."""

    g: float
    n: int

    def total(self) -> float:
        return self.g

    @property
    def keys(self) -> range:
        return range(self.n)


@dataclass(frozen=True)
class Floors:
    """The numbers of a diagnosis' baseline the verdict reads, from its diagnosis.json."""

    r0: _Total
    h0: _Total
    floor: float
    h_floor: float
    j0: float
    h_j0: float
    j_floor: float
    h_j_floor: float

    def shrink_j(self, j0: float, j1: float, held: bool = False) -> float:
        return shrink(j0, j1, self.h_j_floor if held else self.j_floor)

    @classmethod
    def of(cls, r: DiagnosisResult) -> Floors:
        return cls(_Total(r.gap_before, 0), _Total(r.held_gap_before, r.held_features),
                   r.floor, r.held_floor, r.j_before, r.held_j_before, r.j_floor,
                   r.held_j_floor)


def _candidate(row: dict) -> Candidate:
    held = row.get("held_gap")
    ok = held is not None and not (isinstance(held, float) and math.isnan(held))
    return Candidate(tuple(row["effects"]), dict(row["parameters"]), dict(row["severity"]),
                     dict(row.get("sigma") or {}), fit_gap=row["fit_gap"],
                     fit_j=row["fit_J"], held_gaps=[held] if ok else [],
                     held_j=row["held_J"] if ok else math.nan,
                     held_z=row.get("held_max_z", 0.0), held_where=row.get("held_where", []),
                     group_shrink=_number(row.get("group_shrink")))


def _number(x) -> float:
    """A kept number (None or absent in a diagnosis.json of before it was kept: nan)."""
    return math.nan if x is None else float(x)


def _gap_left(r: DiagnosisResult, t: Thresholds) -> bool:
    """The significance test again, from what the diagnosis kept (`nominal.significant`)."""
    sig = r.significance or {}
    return beyond_floor(r.gap_before, r.floor, r.held_gap_before, r.held_floor, r.max_z,
                        sig["p"] * sig["groups"] if sig else 1.0, t)


def replay(r: DiagnosisResult, t: Thresholds, catalogue: dict) -> DiagnosisResult:
    """The diagnosis' verdict made again under thresholds t from its candidates."""
    if r.verdict == "no significant gap" or not r.significance:
        return r  # its screening never ran; kept (see the module's note)
    if not _gap_left(r, t):
        return replace(r, verdict="no significant gap", causes=[], chosen=None)
    if not r.candidates:
        return r
    v = verdict([_candidate(c) for c in r.candidates], Floors.of(r), [], catalogue, t)
    chosen = v.get("chosen")
    if chosen and r.chosen and chosen["effects"] == r.chosen["effects"]:
        chosen = r.chosen  # the refined fit the diagnosis kept for this cause
    return replace(r, verdict=v["verdict"], causes=v["causes"], chosen=chosen)


def sweep(out: Path, truth_dir: Path | None = None) -> dict:
    """Every swept threshold at each factor: the summary of the finished cases rescored,
    beside the summary as run; DIR/sweep.json and DIR/sweep.md."""
    out = Path(out)
    seed_file = out / "benchmark_seed.json"
    if not seed_file.is_file():
        raise BenchmarkError(f"{out}: no benchmark here (valid: a DIR that "
                             "`cosim gap-benchmark --out DIR` ran)")
    book = load_book(truth_dir) if truth_dir else load_book()
    cases = make_cases(book, truth_specs(book, out), json.loads(seed_file.read_text())["seed"])
    catalogue = load_catalogue()
    done: list[tuple[Case, DiagnosisResult, dict]] = []
    for c in cases:
        folder = out / "cases" / c.id
        if (folder / "score.json").is_file() and (folder / "diagnosis" / "diagnosis.json"
                                                  ).is_file():
            r = DiagnosisResult.from_json(json.loads(
                (folder / "diagnosis" / "diagnosis.json").read_text()))
            done.append((c, r, json.loads((folder / "score.json").read_text())))
    if not done:
        raise BenchmarkError(f"{out}: no finished case to sweep")

    def summary(t: Thresholds) -> tuple[dict, int, int]:
        rows, changed, reopened = [], 0, 0
        for c, r, kept in done:
            again = replay(r, t, catalogue)
            changed += again.verdict != r.verdict
            reopened += r.verdict == "no significant gap" and bool(r.significance) and \
                _gap_left(r, t)
            rows.append({**score(c, again, catalogue, kept.get("truth_observability_each")),
                         "seconds": kept.get("seconds", 0.0),
                         "truth_observability": kept.get("truth_observability")})
        return summarise(rows), changed, reopened

    base, moved, _ = summary(THRESHOLDS)
    result = {"seed": json.loads(seed_file.read_text())["seed"], "cases": len(done),
              "replayed_as_run": len(done) - moved, "as_run": base, "rows": []}
    for name in VERDICT + SIGNIFICANCE:
        for f in FACTORS:
            value = getattr(THRESHOLDS, name) * f
            s, changed, reopened = summary(replace(THRESHOLDS, **{name: value}))
            result["rows"].append({"threshold": name, "factor": f, "value": value,
                                   "changed": changed, "reopened": reopened, "summary": s})
    (out / "sweep.json").write_text(json.dumps(result, indent=1, default=str))
    (out / "sweep.md").write_text(markdown(result))
    return result


def markdown(s: dict) -> str:
    def pct(x):
        return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else \
            f"{100 * x:.0f} %"

    def cells(m):
        fa = sum(m["false_attributions"].values())
        return f"{pct(m['top1'])} | {pct(m['median_held_shrink'])} | " \
               f"{pct(m['within_2sd'])} | {fa}"

    lines = [f"# Threshold sweep, seed {s['seed']}, {s['cases']} cases",
             "", f"The verdicts made again at the thresholds as run match {s['replayed_as_run']} "
             f"of {s['cases']} diagnoses' own.", "",
             "'would go on': cases stopped at \"no significant gap\" that this threshold "
             "would have screened (not replayed: their verdicts need the runs).", "",
             "| threshold | x | value | verdicts changed | would go on | top-1 | "
             "median held-out shrink | within 2 sd | false attributions |",
             "|---|---|---|---|---|---|---|---|---|",
             f"| (as run) | 1 | | 0 | 0 | {cells(s['as_run'])} |"]
    for row in s["rows"]:
        lines.append(f"| {row['threshold']} | {row['factor']} | {row['value']:.4g} | "
                     f"{row['changed']} | {row['reopened']} | {cells(row['summary'])} |")
    return "\n".join(lines) + "\n"
