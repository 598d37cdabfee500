"""What the ropes' mass costs (hoisting.rope_waves_to, issue #23): Elevator 1's down ride
over its 18 m and over a 55 m shaft, ropes with mass (the specs' cutoff) against massless
ropes (rope_waves_to = -1), in memory, seed 1.

Prints the median wall time of interleaved repetitions and the ratio of the medians, both
measured in this run.

    python benchmarks/bench_rope_mass.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPEC = ROOT / "system_specs" / "elevator1.yaml"
SHAFTS = {"18 m": {}, "55 m": {"constants.travel": 55, "controller.landings": "0 55"}}
ROPES = {"with mass": {}, "massless": {"hoisting.rope_waves_to": -1.0}}


def ride_seconds(sets: dict) -> float:
    from cosim.master.run import simulate_in_memory
    from cosim.spec.load import load_spec
    from cosim.studies.spec import ride_sets

    ride, stop = ride_sets(load_spec(SPEC, sets), "down", sets)
    t0 = time.perf_counter()
    simulate_in_memory(SPEC, overrides={**sets, **ride}, stop_time=stop, seed=1)
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    times: dict[tuple[str, str], list[float]] = {}
    for _ in range(args.repeats):  # interleaved: the machine's drift hits all alike
        for shaft, s in SHAFTS.items():
            for ropes, r in ROPES.items():
                times.setdefault((shaft, ropes), []).append(ride_seconds({**s, **r}))
    for shaft in SHAFTS:
        heavy = statistics.median(times[(shaft, "with mass")])
        light = statistics.median(times[(shaft, "massless")])
        print(f"{shaft}: with mass {heavy:.2f} s, massless {light:.2f} s, ratio "
              f"{heavy / light:.3f} (medians of {args.repeats})")


if __name__ == "__main__":
    main()
