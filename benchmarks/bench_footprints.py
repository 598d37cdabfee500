"""Where each catalogue effect shows: the channels whose features it moves beyond their
noise and tolerances, at its catalogue bound, against the channels the catalogue names for it
(`channels:`; the diagnosis' screening probes only effects with a channel that carries a gap).

A recording of our own nominal Elevator 1 (the benchmark's fitting ride, 3rd floor to the 1st,
its sensor noise), a diagnosis baseline of it (its noise replicas and tolerance draws, as
`cosim diagnose` makes them), then each effect at its bound (the way from neutral to the upper
bound, or to the lower where it has more room), with the nominal's noise: its change of the
features, tested channel by channel as the significance tests a gap (sum of squares in
scatters against c chi2(nu), the false-alarm rate over every group looked at). A channel it
moves that the catalogue does not name is a footprint too small: the screening could leave
out the effect that explains a gap.

    python benchmarks/bench_footprints.py [--seed 5] [--out DIR] [--workers 2]

Prints one row per effect: the channels moved (-log10 p of each channel group), the named ones,
and OK or MISSING. About 31 rides (3 min on a quiet 2-core machine).
"""

from __future__ import annotations

import argparse
import math
import tempfile
from pathlib import Path

import numpy as np

from cosim.benchmark.cases import rides_of
from cosim.diagnosis.catalogue import effects_from, load_catalogue, load_tolerances
from cosim.diagnosis.engine import Diagnosis
from cosim.diagnosis.nominal import nominal
from cosim.diagnosis.residual import Residual
from cosim.diagnosis.runs import load_recordings
from cosim.diagnosis.significance import channel_of, every_group
from cosim.diagnosis.thresholds import THRESHOLDS
from cosim.master.run import simulate_in_memory
from cosim.resources import SPECS
from cosim.rides.synthetic import write_recording
from cosim.spec.load import load_spec

E1 = SPECS / "elevator1.yaml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=5)
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--workers", type=int, default=2)
    a = ap.parse_args()
    out = a.out or Path(tempfile.mkdtemp(prefix="footprints_"))
    out.mkdir(parents=True, exist_ok=True)
    fit_sets, held_sets = rides_of(E1, [3, 1])
    paths = []
    for name, sets, seed in (("fit", fit_sets, a.seed), ("held", held_sets, a.seed + 1)):
        res, plan = simulate_in_memory(E1, overrides=sets, stop_time=14.0, seed=seed)
        paths.append(write_recording(res, out / f"{name}.csv", noise_psd=1e-6,
                                     seed=seed + 2, spec=load_spec(E1, sets)))
    fits = load_recordings(E1, [paths[0]], {}, "fit")
    holds = load_recordings(E1, [paths[1]], {}, "held")
    d = Diagnosis(E1, fits, holds, out / "diagnosis", a.workers)
    base = nominal(d.runs, load_tolerances())
    catalogue = load_catalogue()
    effects = effects_from(catalogue, d.runs.spec, set(), {}, {"normal ride"}, 1.0)
    gaps = d.runs.gaps(d.runs.fits, [e.sets(1.0) for e in effects], d.seed)
    bar = THRESHOLDS.false_alarm
    print(f"seed {a.seed}; {len(effects)} effects at their bound; a channel moves where one of its "
          f"groups' p x groups < {bar:g}")
    missing = 0
    for e, g in zip(effects, gaps):
        named = set(catalogue[e.name].get("channels") or ())
        if g is None:
            print(f"{e.name:24} did not run")
            continue
        r1 = d.runs.on(d.runs.fits, g, base.r0)
        change = Residual(base.r0.keys, r1.values - base.r0.values, base.r0.weights)
        found = every_group(change, base.white, base.tol_fit)
        chans: dict[str, float] = {}
        for x in found:  # each channel's least p over its groups (a phase, a measure too)
            c = channel_of(x)
            if c is not None:
                chans[c] = min(chans.get(c, 1.0), x.p * len(found))
        moved = {c for c, p in chans.items() if p < bar}
        gone = moved - named
        missing += bool(gone)
        shown = ", ".join(f"{c} {-math.log10(max(p, 1e-300)):.0f}" for c, p in
                          sorted(chans.items(), key=lambda kv: kv[1]) if p < bar) or "none"
        print(f"{e.name:24} moves {shown:48} named {', '.join(sorted(named)) or '-':40} "
              f"{'MISSING ' + ', '.join(sorted(gone)) if gone else 'OK'}")
    print(f"{missing} effects move a channel the catalogue does not name; "
          f"{d.runs.sims.count} simulations; rides in {out}")
    raise SystemExit(1 if missing else 0)


if __name__ == "__main__":
    np.seterr(all="ignore")
    main()
