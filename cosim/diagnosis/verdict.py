"""The verdict: which candidate, if any, the held-out rides confirm as the cause, and which
confusable effects are named with it. Pure: no simulation here (testable on candidates
made by hand).
"""

from __future__ import annotations

import math

import numpy as np

from cosim.diagnosis.catalogue import confusable
from cosim.diagnosis.nominal import Baseline
from cosim.diagnosis.result import Candidate
from cosim.diagnosis.thresholds import THRESHOLDS, Thresholds
from cosim.gap.metric import shrink


def verdict(cands: list[Candidate], base: Baseline, ranking: list, catalogue: dict,
            t: Thresholds = THRESHOLDS) -> dict:
    """The candidates' rows (held-out shrink first) and the cause they name, if any."""
    r0, h0, floor, h_floor = base.r0, base.h0, base.floor, base.h_floor
    j0, h_j0 = base.j0, base.h_j0
    rows = []
    for c in cands:
        ok = bool(c.held_gaps)
        rows.append({
            "effects": list(c.effects), "parameters": c.sets, "sigma": c.sigma,
            "severity": c.severity, "fit_gap": c.fit_gap, "fit_J": c.fit_j,
            "fit_shrink_gap": shrink(r0.total(), c.fit_gap, floor),
            "fit_shrink": base.shrink_j(j0, c.fit_j),
            "held_gap": c.held_gaps[0] if ok else math.nan,
            "held_J": c.held_j if ok else math.nan,
            "held_shrink_gap": shrink(h0.total(), c.held_gaps[0], h_floor) if ok
            else math.nan,
            "held_shrink": base.shrink_j(h_j0, c.held_j, True) if ok else math.nan,
            "held_max_z": c.held_z, "held_where": c.held_where,
            "group_shrink": c.group_shrink})
    order = sorted(range(len(rows)), key=lambda i: -np.nan_to_num(rows[i]["held_shrink"],
                                                                  nan=-9))
    named = [rows[i] for i in order if names(cands[i], base, t)]
    rows = [rows[i] for i in order]
    if named and len(named[0]["effects"]) > 1:  # a pair only if it beats its first alone
        single = [r for r in named if r["effects"] == named[0]["effects"][:1]]
        if single and named[0]["held_shrink"] < single[0]["held_shrink"] + t.pair_beats:
            named.remove(named[0])
    screen = [{"effect": s["name"], "predicted_shrink": s["predicted_shrink"],
               "probe": s["probe"], "probe_J": s["probe_J"]} for s in ranking]
    if not named:
        return {"verdict": "unexplained", "causes": [], "candidates": rows,
                "ranking": screen}
    top = named[0]
    causes = list(top["effects"])
    # confusable effects that do as well are named with it, unless the held-out features
    # tell them apart: their chi-square difference (the features' count times the J
    # difference, deflated by the excess J the better one leaves) beyond t.separated
    excess = max(1.0, top["held_J"] / base.h_j_floor)
    for other in named[1:]:
        apart = len(h0.keys) * abs(other["held_J"] - top["held_J"]) / excess
        if len(other["effects"]) == 1 and len(causes) == 1 and apart < t.separated and \
                abs(other["held_shrink"] - top["held_shrink"]) < t.confused and \
                confusable(catalogue, causes[0], other["effects"][0]):
            causes.append(other["effects"][0])
    if len(top["effects"]) == 1 and len(causes) > 1:  # "A or B": the held-out rides
        # cannot tell them apart; the one with fewer parameters first, its fit
        # reported (the simpler explanation)
        group = sorted((r for r in named if r["effects"][0] in causes and
                        len(r["effects"]) == 1), key=lambda r: len(r["sigma"]))
        top, causes = group[0], [r["effects"][0] for r in group]
    joined = " + ".join(causes) if len(top["effects"]) > 1 else " or ".join(causes)
    return {"verdict": joined, "causes": causes, "chosen": top, "candidates": rows,
            "ranking": screen}


def names(c: Candidate, base: Baseline, t: Thresholds = THRESHOLDS) -> bool:
    """Whether c could be named: it shrinks J by min_shrink on the fit and held out,
    leaving no feature it moves left_z scatters off unless it closes strong_shrink; and
    where a group of features made the gap significant, it closes that group's excess by
    min_shrink too (fitting and held-out rides together). J's shrink over hundreds of
    features near their floor is noise's to give: a stiffer motor mount closed 55 % of a
    J 1.1 floors (held out 90 %) and left the motor torque's levels, the one group beyond
    its null, where they were (seed 777, development: a roller preload's friction)."""
    held = base.shrink_j(base.h_j0, c.held_j, True) if c.held_gaps else math.nan
    return held >= t.min_shrink and base.shrink_j(base.j0, c.fit_j) >= t.min_shrink and (
        c.held_z < t.left_z or held >= t.strong_shrink) and not (
        c.group_shrink < t.min_shrink)
