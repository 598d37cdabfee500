"""What switching an effect on costs: the Elevator 1 ride (13 s simulated) nominal and with
each effect whose physics takes another code path (the guide-shoe contact law, the flat
roller, the eccentric sheave, the torque ripple) and with the energy audit; wall-time medians
of interleaved repetitions in one run, as ratios to the nominal ride.

    python benchmarks/bench_effects.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path

from cosim.master.run import simulate

SPEC = Path(__file__).resolve().parent.parent / "system_specs" / "elevator1.yaml"
CASES = {
    "nominal": [],
    "roller_preload 1 mm": ["car.roller_preload=1e-3"],
    "shoe_clearance_x 1 mm": ["car.shoe_clearance_x=1e-3"],
    "flat_roller 0.2 mm": ["car.flat_roller_depth=2e-4"],
    "sheave_eccentricity 0.3 mm": ["hoisting.sheave_eccentricity_h=3e-4"],
    "supply and slot ripple": ["drive.ripple_supply=15", "drive.ripple_slot=10"],
    "energy audit": ["car.energy_audit=1", "hoisting.energy_audit=1"],
}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    times: dict[str, list[float]] = {name: [] for name in CASES}
    with tempfile.TemporaryDirectory() as tmp:
        simulate(SPEC, Path(tmp) / "warm.csv", stop_time=1.0)  # build and extract once
        for _ in range(args.repeats):
            for name, sets in CASES.items():
                t0 = time.perf_counter()
                simulate(SPEC, Path(tmp) / "ride.csv", overrides=sets, stop_time=13.0)
                times[name].append(time.perf_counter() - t0)
    base = statistics.median(times["nominal"])
    print(f"Elevator 1, 13 s simulated, medians of {args.repeats}")
    for name, ts in times.items():
        med = statistics.median(ts)
        print(f"  {name:28s} {med:6.2f} s wall  {13.0 / med:5.1f}x real time  "
              f"{med / base:5.2f}x nominal")


if __name__ == "__main__":
    main()
