"""The per-step cost of running a component in its own process (`isolate: true`).

Elevator 1 (6 s simulated, 1 ms steps, 6000 exchanges with the controller) with the vendor C
controller (system_specs/examples/elevator1_acme_controller.yaml) and with our pythonfmu
controller, each in-process and isolated; medians of --repeat runs, one process, so the
ratios are measured together. Prints wall times, the ratio, the cost per step in us (from
the difference between the full run and a run of one fifth of it, which cancels the child's
start-up) and that start-up.

    python benchmarks/bench_isolation.py [--repeat 3] [--stop 6]
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
from pathlib import Path

from cosim import simulate
from cosim.spec.load import load_spec

SPECS = Path(__file__).resolve().parent.parent / "system_specs"
CASES = {"vendor C controller": SPECS / "examples" / "elevator1_acme_controller.yaml",
         "pythonfmu controller": SPECS / "elevator1.yaml"}


def wall(spec_file: Path, isolate: bool, stop: float, out: Path) -> float:
    spec = load_spec(spec_file)
    spec.components["controller"].isolate = isolate
    return simulate(spec, out, stop_time=stop).wall_time


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--stop", type=float, default=6.0)
    args = ap.parse_args()
    steps = round(args.stop / 0.001)
    short = args.stop / 5
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "r.csv"
        for label, spec_file in CASES.items():
            times: dict[tuple[bool, float], list[float]] = {}
            for _ in range(args.repeat):
                for iso in (False, True):
                    for stop in (short, args.stop):
                        times.setdefault((iso, stop), []).append(
                            wall(spec_file, iso, stop, out))
            med = {k: statistics.median(v) for k, v in times.items()}
            plain, iso = med[(False, args.stop)], med[(True, args.stop)]
            per_step = ((iso - med[(True, short)]) - (plain - med[(False, short)])) \
                / (0.8 * steps)
            start = (iso - plain) - per_step * steps
            print(f"{label}: {steps} steps in-process {plain:.2f} s, isolated {iso:.2f} s "
                  f"({iso / plain:.2f}x): {1e6 * per_step:.0f} us per step and "
                  f"{start:.2f} s to start the child (medians of {args.repeat})")

if __name__ == "__main__":
    main()
