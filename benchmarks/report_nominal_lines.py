"""Whether the motor's lines would stand out of a nominal ride's car acceleration, as the
thesis' nominal FFTs show them (4.1.2, Figs. 29-30: supply 37.45 Hz, its harmonic, slots
67.4 Hz), reported (not tested): Elevator 1 down with the drive's ripple at a level L on
each line (a current sensor's offset at p, L N.m; a gain mismatch at 2p, L % of the torque,
about L N.m at the constant speed's 100 N.m; cogging at the slots, L N.m), and for each line
the car's vertical acceleration spectrum at constant speed (Welch, 4096 points at 1 kHz) at
the line over its median within 8 Hz of it (1.5 Hz left out each side): about 1 where the
line is lost in the rolling excitation's floor.

    python benchmarks/report_nominal_lines.py [--levels 0 1 4 10 20] [--seed 1] [--workers 2]
"""

from __future__ import annotations

import argparse
import json
from concurrent.futures import ProcessPoolExecutor

import numpy as np

LINES = {"supply 37.45 Hz": 37.45, "supply 2nd 74.9 Hz": 74.9, "slots 67.4 Hz": 67.4}


def ratios(job: tuple) -> dict[str, float]:
    from scipy.signal import welch

    from cosim.master.run import simulate_in_memory
    from cosim.resources import SPECS
    from cosim.rides.analysis import kinematics
    from cosim.rides.recording import ride_of

    level, seed = job
    sets = {"drive.ripple_supply": level, "drive.ripple_supply2_per_torque": level / 100.0,
            "drive.ripple_slot": level}
    res, _ = simulate_in_memory(SPECS / "elevator1.yaml", overrides=sets, seed=seed)
    ride = ride_of(res)
    t0, t1 = kinematics(ride)["phases"]["constant_speed"]
    t = np.asarray(ride.t)
    x = np.asarray(ride.channels["acc_z"])[(t >= t0) & (t <= t1)]
    f, p = welch(x - x.mean(), fs=ride.fs, nperseg=min(4096, len(x)))
    out = {}
    for name, f0 in LINES.items():
        near = np.abs(f - f0)
        around = (near < 8.0) & (near > 1.5)
        out[name] = float(p[near < 0.5].max() / np.median(p[around]))
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", type=float, nargs="+", default=[0.0, 1.0, 4.0, 10.0, 20.0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    with ProcessPoolExecutor(args.workers) as pool:
        found = list(pool.map(ratios, [(lv, args.seed) for lv in args.levels]))
    for lv, r in zip(args.levels, found):
        print(f"L = {lv:g}: " + ", ".join(f"{k} {v:.1f}x its floor" for k, v in r.items()),
              flush=True)
    print(json.dumps(dict(zip(map(str, args.levels), found))))


if __name__ == "__main__":
    main()
