"""`cosim diagnose`: which unmodelled effect opens the gap between model and measured rides,
how far adding it closes the gap, checked on recordings the fit did not see.

The engine orders the parts and keeps the budget; each part is its own module:

1. `nominal`: each recording simulated as recorded with three noise seeds, and twice more
   with the nominal parameters jittered within their tolerances: the gap G, its floor,
   each feature's scatter (`residual.whitening`); J is the mean square of the features in
   units of that scatter. With no held-out recording, the fit uses the first part of each
   ride and the check the second (`gap.metric.PARTS`), and it says so.
2. `position`: where a lateral gap is significant, the rail height of an effect that acts at
   one (a rail joint's step) fitted on every shoe pass (one template run per recording).
3. `screening`: each catalogue effect that can show in a channel carrying a gap
   (`by_channel`) simulated once at a probe severity; its change of the features predicts
   how far it would close J.
4. `fitting`: the shortlist's severities fitted on the fitting recordings.
5. `pairs`: where the best of the first `pair_after` fits leaves a significant gap, a second
   effect fitted jointly with it, before the rest of the shortlist is fitted.
6. Held out (here): every candidate whose fit could name it, run on the held-out
   recordings; `verdict` names a cause only where they confirm it.
7. The named cause's fit refined with what the budget leaves (here), and its sd from the
   tolerances and the held-out rides (`uncertainty`).

Every threshold is in `thresholds.Thresholds`, with its reason; `docs/diagnosis.md` has the
whole design.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from cosim.diagnosis.catalogue import Effect, effects_from, load_catalogue, load_tolerances
from cosim.diagnosis.linear import per_parameter
from cosim.diagnosis.nominal import Baseline, left_gap, nominal, significant
from cosim.diagnosis.pairs import Pairs
from cosim.diagnosis.position import fit_passes
from cosim.diagnosis.residual import left_z, where
from cosim.diagnosis.result import Candidate, DiagnosisResult
from cosim.diagnosis.runs import Recording, Runs, Simulations
from cosim.diagnosis.screening import Screening, by_channel
from cosim.diagnosis.significance import every_group, group_shrink, joined
from cosim.diagnosis.thresholds import THRESHOLDS, Thresholds
from cosim.diagnosis.uncertainty import Uncertainty
from cosim.diagnosis.verdict import names, verdict
from cosim.rides.analysis import kinematics
from cosim.spec.load import load_spec


class Diagnosis:
    """One diagnosis of fitting (and held-out) recordings against a spec; `run` once."""

    def __init__(self, spec: Path, fits: list[Recording], holds: list[Recording], out: Path,
                 workers: int = 2, catalogue: dict | None = None,
                 exclude: set[str] | None = None, seed: int | None = None,
                 tolerances: dict[str, float] | None = None,
                 thresholds: Thresholds = THRESHOLDS, keep_runs: bool = False):
        spec_path, self.out = Path(spec), Path(out)
        model = load_spec(spec)
        self.split = not holds
        if self.split:  # fit on the first part of each ride, check on the second
            holds = [replace(r, label=r.label + "/second", part="second") for r in fits]
            fits = [replace(r, label=r.label + "/first", part="first") for r in fits]
        self.t = thresholds
        sims = Simulations(spec_path, self.out, workers, keep_runs)
        self.runs = Runs(spec_path, model, fits, holds, sims, int(
            model.experiment.seed if seed is None else seed), thresholds)
        self.catalogue = load_catalogue() if catalogue is None else catalogue
        self.tolerances = load_tolerances() if tolerances is None else tolerances
        self.exclude = set(exclude or ())
        self._group = None  # the nominal's significant group (`nominal.significant`), in run

    @property
    def fits(self) -> list[Recording]:
        return self.runs.fits

    @property
    def seed(self) -> int:
        return self.runs.seed

    @property
    def sims(self) -> Simulations:
        return self.runs.sims

    def run(self) -> DiagnosisResult:
        runs, t, seed = self.runs, self.t, self.runs.seed
        fits, holds = runs.fits, runs.holds
        base = nominal(runs, self.tolerances)
        runs.stages = {"nominal and floor": runs.sims.count}
        z = np.sqrt(base.white) * np.abs(base.r0.values)
        result = DiagnosisResult(
            [r.label for r in fits], [r.label for r in holds], self.split, base.r0.total(),
            base.floor, base.h0.total(), base.h_floor, base.j0, base.j_floor, base.h_j0,
            base.h_j_floor, float(z.max()), where(base.r0, base.white),
            [w for r in fits + holds for w in r.warnings], log=runs.log)
        result.held_features = len(base.h0.keys)
        gap_left, result.significance, self._group = significant(base, t)
        if not gap_left:
            return self._end(result, verdict="no significant gap")
        # full rides (four jerk phases each): effects that show only in others are not tried
        normal = all(len(kinematics(r.ride)["phases"]) > 2 for r in fits + holds)
        result.positions = fit_passes(runs, base, self.catalogue, self.exclude)
        runs.stage("positions")
        effects = by_channel(effects_from(self.catalogue, runs.spec, self.exclude,
                                          result.positions, {"normal ride"} if normal
                                          else None, t.probe),
                             self.catalogue, base, t, runs.log)
        ranking = sorted(Screening(runs, base).screen(effects, base.r0, seed),
                         key=lambda s: -s["predicted_shrink"])
        runs.stage("screening")
        fitter = Pairs(runs, base)
        short = [s for s in ranking if s["predicted_shrink"] > t.shortlist_shrink][:t.shortlist]
        cands = [c for c in (fitter.fit(s["effect"], s, base.r0, seed)
                             for s in short[:t.pair_after]) if c]
        pair = None
        if cands:  # a second effect on top of the best one, where it leaves a gap
            best = min(cands, key=lambda c: c.fit_j)
            pair = fitter.second(best, ranking, base.r0, seed, cands) \
                if left_gap(best.res, base, t) else None
        cands += [c for c in (fitter.fit(s["effect"], s, base.r0, seed)
                              for s in short[t.pair_after:]) if c]
        if pair is not None:
            cands.append(pair)
        runs.stage("fits")
        self._held_out(cands, base, seed)
        runs.stage("held out")
        named = verdict(cands, base, ranking, self.catalogue, t)
        named = self._refine(named, cands, effects, base, ranking, fitter, seed)
        runs.stage("the named cause refined")
        chosen = named.get("chosen")
        for c in cands if chosen else ():
            if list(c.effects) == chosen["effects"] and c.sets == chosen["parameters"]:
                u = Uncertainty(runs, base, self.catalogue, self.tolerances)
                chosen["sigma"].update(u.tolerance_sigma(c, base.r0, seed))
                multiple, spread = u.held_spread(c, base.h0)
                chosen["held_out_multiple"] = multiple
                chosen["sigma"].update({p: math.hypot(chosen["sigma"][p], v)
                                        for p, v in spread.items() if p in chosen["sigma"]})
        for name in chosen["effects"] if chosen else ():  # a fitted position's sd
            pos = result.positions.get(name) or {}
            for p in pos.get("parameters") or {}:
                if p in chosen["parameters"] and (self.catalogue[name]["parameters"][p]
                                                  .get("located") == "height"):
                    chosen["sigma"][p] = pos["sd"]
        runs.stage("the named cause's sd")
        return self._end(result, **named)

    def _end(self, result: DiagnosisResult, **named) -> DiagnosisResult:
        for k, v in named.items():
            setattr(result, k, v)
        result.simulations = self.runs.sims.count
        result.simulations_by_stage = self.runs.stages
        result.failed_runs = list(self.runs.sims.errors)
        return result

    def _held_out(self, cands: list[Candidate], base: Baseline, seed: int) -> None:
        """Each candidate whose fit could name it, run on the held-out recordings (no run
        for the others): a pair first, then its first effect alone, then the others, the
        least fitted J first; where the pair closes the held-out gap to the floor and beats
        its first by pair_beats, no single one can do better beyond the noise, and the
        others are not run. The sd's replicas are kept back once a candidate is confirmed
        held out, not before."""
        runs, t = self.runs, self.t
        j0, h_j0 = base.j0, base.h_j0
        pair = next((c for c in cands if len(c.effects) > 1), None)
        first = pair.effects[:1] if pair else ()
        # then the better fits first: where the budget runs out, the best fit was checked
        # (a slot ripple fitted 0.71 was left unchecked behind a supply ripple's 0.65)
        todo = sorted(cands, key=lambda c: (c is not pair, c.effects != first, c.fit_j))
        for i, c in enumerate(todo):
            if base.shrink_j(j0, c.fit_j) < t.min_shrink:
                continue
            # the sd's replicas serve only a cause the held-out rides confirm: until one is,
            # a held-out ride may take their runs (a counterweight fitted 1.11 and refuted
            # held out once left the truth, a roller preload fitted 0.88, unchecked)
            confirmed = any(x.held_gaps and names(x, base, t) for x in todo[:i])
            if runs.left(t.replicas if confirmed else 0) < 1:
                runs.log.append(f"held out: the budget leaves no run for {' + '.join(c.effects)}")
                continue
            self._held_one(c, base)
            if c.effects == first and pair.held_res is not None and c.held_res is not None and \
                    names(pair, base, t) and base.shrink_j(h_j0, pair.held_j, True) >= \
                    max(1.0, base.shrink_j(h_j0, c.held_j, True) + t.pair_beats):
                rest = [" + ".join(x.effects) for x in todo[i + 1:]
                        if base.shrink_j(j0, x.fit_j) >= t.min_shrink]
                if rest:
                    runs.log.append("held out: the pair closes the gap to the floor; not run "
                                    "there: " + ", ".join(rest))
                return

    def _held_one(self, c: Candidate, base: Baseline) -> None:
        """c run on the held-out recordings: its gap, J and what it leaves there."""
        holds, h0 = self.runs.holds, base.h0
        held = self.runs.gaps(holds, [c.sets], self.runs.seed)[0]
        if held is not None:
            rh = self.runs.on(holds, held, h0)
            c.held_gaps, c.held_j, c.held_res = [rh.total()], rh.chi(base.h_white), rh
            c.held_z = left_z(h0, rh, base.h_white)
            c.held_where = where(rh, base.h_white, 3)
            if self._group is not None and c.res is not None:
                c.group_shrink = group_shrink(self._group, every_group(*joined([
                    (c.res, base.white, base.tol_fit), (rh, base.h_white, base.tol_held)])))

    def _refine(self, named: dict, cands: list[Candidate], effects: list[Effect],
                base: Baseline, ranking: list, fitter: Pairs, seed: int) -> dict:
        """The named cause's fit (one effect, each parameter its own a) goes on from where it
        stopped with the runs the budget leaves (its held-out run and the sd's kept back);
        taken, verdict and all, where it lowers J and the verdict names the same cause."""
        runs = self.runs
        chosen, room = named.get("chosen"), runs.left(fitter.keep())
        c = next((x for x in cands if chosen and list(x.effects) == chosen["effects"] and
                  x.sets == chosen["parameters"]), None)
        e = next((x for x in effects if c and (x.name,) == c.effects), None)
        start = per_parameter(c, e) if e is not None and len(e.params) > 1 else None
        if room < 1 or start is None or c.res is None:
            return named
        better = fitter.descend(e, start[0], c.res, start[1], [], {}, seed, room, base.r0,
                                new_start=True)
        if better is None or better.fit_j >= c.fit_j:
            return named
        self._held_one(better, base)
        redone = verdict([better if x is c else x for x in cands], base, ranking,
                         self.catalogue, self.t)
        if redone.get("causes") == named["causes"]:
            runs.log.append(f"{e.name}: refined with {room} runs at most (J "
                            f"{c.fit_j / base.j_floor:.2f} -> "
                            f"{better.fit_j / base.j_floor:.2f} floors)")
            cands[cands.index(c)] = better
            return {**named, **redone}
        runs.log.append(f"{e.name}: a refined fit would name {redone['verdict']}; kept")
        return named
