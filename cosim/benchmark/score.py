"""The gap benchmark's scores: a diagnosis against its case's truth, and the summary over
cases (top-1, held-out shrink, truth within 2 sd, false attributions, localisation)."""

from __future__ import annotations

import math
import statistics
from collections import Counter

from cosim.benchmark.cases import Case
from cosim.benchmark.observability import OBSERVABLE as TRUTH_OBSERVABLE
from cosim.diagnosis.catalogue import confusable_classes
from cosim.diagnosis.result import DiagnosisResult

KINDS = ("effect", "pair", "null", "outside", "leave_one_out")


OBSERVABLE = 3.0  # a case's J before the fit, in units of its floor, to count as observable


TARGETS = {"top1": 0.9, "median_held_shrink": 0.7, "within_2sd": 0.8}


def expected(case: Case, each: dict[str, float | None] | None) -> list[str]:
    """The effects a right verdict names: a pair's effects that the truth shows beside the
    other one (`each`: their truth-side observability, `cosim.benchmark.observability`);
    all of them where each or neither is shown alone (neither alone: the pair as a whole).
    A pair whose second effect the truth's rides do not show beyond their noise (seed
    426390047, case 15: rail misalignment 2.3x beside a 23 N.m slot ripple, and its gap
    not significant in a lateral channel) asks nothing a diagnosis could give."""
    shown = [e for e in case.effects if (each or {}).get(e) is not None and
             each[e] >= TRUTH_OBSERVABLE]
    return shown if case.kind == "pair" and shown else list(case.effects)


def score(case: Case, r: DiagnosisResult, catalogue: dict,
          each: dict[str, float | None] | None = None) -> dict:
    """The diagnosis' result against the truth of the case (`each`: a pair's per effect
    truth-side observability, see `expected`)."""
    classes = confusable_classes(catalogue)

    def cls(names):
        return {classes.get(n, frozenset([n])) for n in names}

    named = list(r.causes)
    chosen = r.chosen or {}
    row = {"case": case.id, "kind": case.kind, "elevator": case.elevator,
           "truth": case.effects, "verdict": r.verdict, "named": named,
           "J_ratio": r.j_before / max(r.j_floor, 1e-12),
           "simulations": r.simulations}
    if case.kind in ("effect", "pair"):
        want = expected(case, each)
        if want != case.effects:
            row["expected"] = want
        # the shown effects named, nothing beyond the case's (naming one the truth hides
        # beside the other is no error)
        row["top1"] = _same(named, want, classes) or (
            want != case.effects and _same(named, case.effects, classes))
        order = named + [n for c in r.candidates for n in c["effects"]] + \
            [s["effect"] for s in r.ranking]
        top3 = list(dict.fromkeys(order))[:3]
        row["top3"] = all(cls([e]) & cls(top3) for e in want)
        # a miss shrinks nothing: it counts 0, not left out (that flattered the median)
        row["held_shrink"] = (chosen.get("held_shrink") or 0.0) if row["top1"] else 0.0
        sig = chosen.get("sigma") or {}
        pars = chosen.get("parameters") or {}
        # each truth parameter of the shown effects (a hidden one's, where fitted, is
        # reported beside): how many of its sd the fit is off; a parameter the verdict did
        # not fit (a wrong or no cause, a confusable twin fitted in its place) is a miss
        mine = {p for e in want for p in (catalogue.get(e) or {}).get("parameters") or {}}
        truth = case.equivalent if want == case.effects else {
            p: v for p, v in case.equivalent.items() if p in mine}
        row["z"] = {p: (abs(pars[p] - v) / sig[p] if row["top1"] and p in pars and
                        sig.get(p) else math.inf) for p, v in truth.items()}
        row["within_2sd"] = all(z <= 2 for z in row["z"].values()) if row["z"] else None
        row["fitted"] = {p: [pars.get(p), sig.get(p), v] for p, v in case.equivalent.items()}
    else:
        want = "no significant gap" if case.kind == "null" else "unexplained"
        row["top1"] = r.verdict == want
        row["false_attribution"] = bool(named)
    if case.where:
        row["localised"] = _localised(r.where, case.where)
    return row


def _same(named: list[str], truth: list[str], classes: dict[str, frozenset]) -> bool:
    """The named causes are the truth's: each truth effect named (or one confusable with
    it), and nothing named that is not a truth effect or confusable with one."""
    def near(n, t):
        return n in classes.get(t, frozenset([t]))
    return bool(named) and all(any(near(n, t) for n in named) for t in truth) and \
        all(any(near(n, t) for t in truth) for n in named)


BAND = 2.0 ** (1.0 / 6.0)  # a third-octave band's edges: its centre / and x this


def _localised(where: list[dict], truth: dict) -> bool:
    """One of the top three places of the gap in a right channel (and, for a band, the
    third-octave band that holds the true frequency: within a factor 2^(1/6) of its
    centre; a factor 1.5 let the bands on either side count too)."""
    for w in where[:3]:
        channel, measure = w["where"][1], w["where"][3]
        if channel not in truth["channels"]:
            continue
        if measure.startswith("band_") and truth.get("frequency"):
            f = float(measure[5:].rstrip("Hz"))
            if not 1 / BAND <= f / truth["frequency"] <= BAND:
                continue
        return True
    return False


def summarise(rows: list[dict]) -> dict:
    # which code scored the cases (a resume may have kept cases of other code)
    versions = dict(Counter(r.get("code") or "unknown" for r in rows if "failed" not in r))
    failed = [r["case"] for r in rows if "failed" in r]
    rows = [r for r in rows if "failed" not in r]

    def share(xs):
        xs = [bool(x) for x in xs if x is not None]
        return sum(xs) / len(xs) if xs else math.nan

    # the cases: an effect at a severity whose gap is 3 x the floor or more (below
    # it, a case is reported, not scored); null, outside, leave-one-out cases all count
    scored = [r for r in rows if _scored(r)]
    eff = [r for r in rows if _effect(r)]
    eff_scored = [r for r in eff if _scored(r)]

    def held(rs):
        xs = [r["held_shrink"] for r in rs if r.get("held_shrink") is not None]
        return statistics.median(xs) if xs else math.nan

    def within(rs, k):  # the share of truth parameters within k sd (a miss is outside)
        zs = [z for r in rs for z in (r.get("z") or {}).values()]
        return sum(z <= k for z in zs) / len(zs) if zs else math.nan
    return {
        "code_versions": versions,
        "n": len(rows), "kinds": {k: sum(r["kind"] == k for r in rows) for k in KINDS},
        "n_scored": len(scored),
        "top1": share(r["top1"] for r in scored),
        "top1_all": share(r["top1"] for r in rows),
        "top1_effects": share(r["top1"] for r in eff_scored),
        "top1_effects_all": share(r["top1"] for r in eff),
        "top3_effects": share(r.get("top3") for r in eff_scored),
        "median_held_shrink": held(eff_scored), "median_held_shrink_all": held(eff),
        "within_2sd": share(r.get("within_2sd") for r in eff_scored),
        "within_2sd_all": share(r.get("within_2sd") for r in eff),
        "parameters_within_1sd": within(eff_scored, 1.0),
        "parameters_within_2sd": within(eff_scored, 2.0),
        "parameters_within_1sd_all": within(eff, 1.0),
        "parameters_within_2sd_all": within(eff, 2.0),
        "effects_covered": _covered(scored),
        "localised": share(r.get("localised") for r in rows if "localised" in r),
        "false_attributions": {k: sum(bool(r.get("false_attribution")) for r in rows
                                      if r["kind"] == k) for k in ("null", "outside",
                                                                   "leave_one_out")},
        "observable": share(_scored(r) for r in rows if _effect(r)),
        "median_simulations": statistics.median(r["simulations"] for r in rows) if rows
        else math.nan,
        "max_simulations": max((r["simulations"] for r in rows), default=0),
        "median_seconds": statistics.median(r["seconds"] for r in rows) if rows else math.nan,
        "max_seconds": max((r["seconds"] for r in rows), default=0.0), "failed": failed}


def _effect(r: dict) -> bool:
    return r["kind"] in ("effect", "pair")


def _scored(r: dict) -> bool:
    """A case the targets count: every null, outside, leave-one-out case; an effect case
    whose effect the truth shows (its truth-side observability, `cosim.benchmark.
    observability`, reaches its bar); a case run before that was measured: the diagnosis'
    own J before the fit, OBSERVABLE x its floor or more."""
    if not _effect(r):
        return True
    seen = r.get("truth_observability")
    return seen >= TRUTH_OBSERVABLE if seen is not None else r["J_ratio"] >= OBSERVABLE


def _covered(scored: list[dict]) -> dict[str, int]:
    """How many scored (observable) cases each effect has."""
    out: dict[str, int] = {}
    for r in scored:
        for e in (r.get("expected") or r["truth"]) if _effect(r) else ():
            out[e] = out.get(e, 0) + 1
    return dict(sorted(out.items()))


def line(r: dict) -> str:
    shrink = "" if r.get("held_shrink") is None else f", held-out shrink {r['held_shrink']:.2f}"
    return (f"{r['case']:48} {'right' if r['top1'] else 'WRONG'}: {r['verdict']!r} "
            f"(J {r['J_ratio']:.1f}x floor{shrink}), {r['simulations']} sims, "
            f"{r['seconds']:.0f} s")


def headline(s: dict) -> str:
    def pct(x):
        return "-" if x != x else f"{100 * x:.0f} %"
    return (f"{s['n']} cases, {s['n_scored']} scored (the effect cases whose effect the "
            f"truth shows beyond its noise, p < 0.001, and every null, outside "
            f"and leave-one-out case): top-1 {pct(s['top1'])} (effects "
            f"{pct(s['top1_effects'])}, top-3 "
            f"{pct(s['top3_effects'])}; all {s['n']} cases {pct(s['top1_all'])}, their effects "
            f"{pct(s['top1_effects_all'])}), median held-out shrink "
            f"{pct(s['median_held_shrink'])} (all {pct(s['median_held_shrink_all'])}), truth "
            f"within 2 sd {pct(s['within_2sd'])} (all {pct(s['within_2sd_all'])}; of the "
            f"parameters {pct(s['parameters_within_1sd'])} within 1 sd, "
            f"{pct(s['parameters_within_2sd'])} within 2 sd), "
            f"localised {pct(s['localised'])}, false attributions {s['false_attributions']}, "
            f"median {s['median_simulations']} simulations and {s['median_seconds']:.0f} s a "
            f"case (at most {s['max_simulations']} and {s['max_seconds']:.0f} s)"
            + (f"; {len(s['failed'])} failed: {', '.join(s['failed'])}" if s["failed"] else "")
            + _mixed(s))


def _mixed(s: dict) -> str:
    """Where a resume put cases of other code beside this run's: how many of each."""
    versions = s.get("code_versions") or {}
    if len(versions) < 2:
        return ""
    return ("; MIXED CODE: " + ", ".join(f"{n} cases on {v}" for v, n in versions.items())
            + f" (this run's code: {s.get('code')})")


def markdown(s: dict) -> str:
    lines = ["# Gap benchmark", "", f"seed {s['seed']}; {headline(s)}", "",
             "| target | met |", "|---|---|"]
    for k, v in TARGETS.items():
        lines.append(f"| {k} >= {v} | {s[k]:.2f}: {'yes' if s[k] >= v else 'no'} |")
    lines += ["", "Scored cases per effect: " + (", ".join(
        f"{k} {v}" for k, v in s["effects_covered"].items()) or "none"), ""]
    lines += ["| case | truth | verdict | right | J / floor | truth shows | held-out shrink "
              "| 2 sd | sims | s |", "|---|---|---|---|---|---|---|---|---|---|"]
    for r in s["cases"]:
        if "failed" in r:
            lines.append(f"| {r['case']} | - | failed: {r['failed'][:80]} | - | - | - | - | - "
                         "| - | - |")
            continue
        hs = "-" if r.get("held_shrink") is None else f"{r['held_shrink']:.2f}"
        weak = not _scored(r)
        seen = r.get("truth_observability")
        hidden = [e for e in r["truth"] if e not in (r.get("expected") or r["truth"])]
        truth = " + ".join(r["truth"]) or "-"
        truth += f" ({', '.join(hidden)} not shown beside the other)" if hidden else ""
        lines.append(f"| {r['case']} | {truth} | {r['verdict']} | "
                     f"{'yes' if r['top1'] else 'no'} | {r['J_ratio']:.1f} | "
                     f"{'-' if seen is None else f'{seen:.1f}'}"
                     f"{' (not scored)' if weak else ''} | {hs} | "
                     f"{r.get('within_2sd', '-')} | {r['simulations']} | {r['seconds']:.0f} |")
    return "\n".join(lines) + "\n"
