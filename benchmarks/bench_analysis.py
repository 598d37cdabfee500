"""Analysing a 30 s ride sampled at 1 kHz: every measure, without and with the figures.

Targets (ride-analysis issue): under 1 s without figures, under 5 s with them. The ride is a
simulated Elevator 1 run of 30 s (reading its file included); medians of repeats.

    python benchmarks/bench_analysis.py [--repeats 5]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    from cosim.master.run import simulate
    from cosim.rides.report import run_analysis

    tmp = Path(tempfile.mkdtemp(prefix="bench_analysis_"))
    ride = simulate(ROOT / "system_specs" / "elevator1.yaml", tmp / "ride.csv",
                    stop_time=30.0).csv
    spec = ROOT / "system_specs" / "elevator1.yaml"
    plain, full = [], []
    for i in range(args.repeats):
        t0 = time.perf_counter()
        run_analysis([ride], tmp / f"a{i}", spec, figures=False)
        plain.append(time.perf_counter() - t0)
        t0 = time.perf_counter()
        run_analysis([ride], tmp / f"b{i}", spec, figures=True)
        full.append(time.perf_counter() - t0)
    figures = {"ride_s": 30.0, "rate_hz": 1000, "without_figures_s": statistics.median(plain),
               "with_figures_s": statistics.median(full), "repeats": args.repeats}
    print(f"30 s at 1 kHz: {figures['without_figures_s']:.2f} s without figures "
          f"(target < 1 s), {figures['with_figures_s']:.2f} s with (target < 5 s)")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
