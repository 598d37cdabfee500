"""Two of the thesis' vertical statements against one pair of runs, reported (not tested):
Elevator 3 with six ropes instead of four (thesis 4.2.2: about -10 mg, one pair with the same
white noise) and Elevator 1 at 50 % balance instead of 33 % (4.2.6: least vertical, runs with
the noise drawn afresh). Vertical max peak-to-peak at constant speed (80 Hz), down, for each
seed: the change under the same noise (a paired difference, as the thesis' rope pair) and
under another draw (run i of the variant against run i + 1 of the default, as the thesis'
study, whose noise was not held), with the sd of each over the seeds.

    python benchmarks/report_vertical_pairs.py [--seeds 11 12 13 14 15 16] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor

import numpy as np

CASES = {"E3, 4 -> 6 ropes (thesis: about -10 mg)": ("elevator3.yaml", {"constants.n_ropes": 6}),
         "E1, balance 33 -> 50 % (thesis: least)": ("elevator1.yaml", {"constants.balance": 0.5})}


def vertical(job: tuple) -> float:
    from cosim.master.run import simulate_in_memory
    from cosim.resources import SPECS
    from cosim.rides.recording import ride_of
    from cosim.studies.runner import measures_of

    spec, overrides, seed = job
    res, _ = simulate_in_memory(SPECS / spec, overrides=overrides, seed=seed)
    return measures_of(ride_of(res), ["p2p"])["p2p_acc_z_constant_speed_mg"]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, nargs="+", default=[11, 12, 13, 14, 15, 16])
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    out = {}
    with ProcessPoolExecutor(args.workers) as pool:
        for name, (spec, overrides) in CASES.items():
            base = np.array(list(pool.map(vertical, [(spec, {}, s) for s in args.seeds])))
            var = np.array(list(pool.map(vertical, [(spec, overrides, s) for s in args.seeds])))
            paired, other = var - base, var - np.roll(base, -1)
            out[name] = {"default_mg": base.round(2).tolist(), "variant_mg": var.round(2).tolist(),
                         "same_noise_mean_mg": float(paired.mean()),
                         "same_noise_sd_mg": float(paired.std(ddof=1)),
                         "other_noise_mean_mg": float(other.mean()),
                         "other_noise_sd_mg": float(other.std(ddof=1))}
            r = out[name]
            print(f"{name}: same noise {r['same_noise_mean_mg']:+.2f} +- "
                  f"{r['same_noise_sd_mg']:.2f} mg, another draw {r['other_noise_mean_mg']:+.2f}"
                  f" +- {r['other_noise_sd_mg']:.2f} mg (seeds {args.seeds})", flush=True)
    print(json.dumps(out))


if __name__ == "__main__":
    main()
