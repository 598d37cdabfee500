"""The gap's noise floor, and with nuisance: Elevator 1 nominal rides that differ only in the
noise seed, then also in nuisance a measurement campaign cannot hold fixed (load +-10 kg,
speed +-1 %, a 0.3 s later start). Prints the median of the pairwise gaps and the time one
gap takes.

    python benchmarks/bench_gap_floor.py [--pairs 3]
"""

from __future__ import annotations

import argparse
import itertools
import json
import statistics
import tempfile
import time
from pathlib import Path

from cosim.gap.metric import gap
from cosim.master.run import simulate
from cosim.rides.recording import read_ride

SPEC = Path(__file__).resolve().parent.parent / "system_specs" / "elevator1.yaml"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--pairs", type=int, default=3)
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="gap_floor_"))
    n = args.pairs + 1
    seeds = [read_ride(simulate(SPEC, tmp / f"s{k}.csv", seed=10 + k).csv) for k in range(n)]
    nuisance = []
    for k in range(n):
        sets = [f"constants.load={80 + (-10, 10)[k % 2]}",
                f"constants.speed={1.0 + (-0.01, 0.01)[(k // 2) % 2]}",
                f"controller.t_call={0.5 + 0.3 * (k % 2)}"]
        nuisance.append(read_ride(simulate(SPEC, tmp / f"n{k}.csv", seed=20 + k,
                                           overrides=sets).csv))
    t0 = time.perf_counter()
    floor = [gap(a, b).total for a, b in itertools.combinations(seeds, 2)]
    per_gap = (time.perf_counter() - t0) / len(floor)
    with_nuisance = [gap(a, b).total for a, b in itertools.combinations(nuisance, 2)]
    figures = {"floor_seed_only": statistics.median(floor),
               "floor_with_nuisance": statistics.median(with_nuisance),
               "pairs": len(floor), "seconds_per_gap": per_gap}
    print(f"G_floor (seeds only) {figures['floor_seed_only']:.3f}, with nuisance "
          f"{figures['floor_with_nuisance']:.3f} (medians of {len(floor)} pairs); "
          f"{per_gap:.2f} s per gap")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
