"""`cosim diagnose` on recordings made by the model it diagnoses: one case per catalogue
effect (and a null case), each a 6 m Elevator 1 ride down to fit and up to check, with
another noise seed and 1e-6 (m/s^2)^2/Hz sensor noise. The truth comes from the model
itself, so this is the upper bound of what the diagnosis can do (the withheld-truth
benchmark needs a separate truth model). Prints per case: the verdict, whether it is right,
the fitted parameters against the truth (in sd), the held-out shrink of J, simulations and
seconds; then the share right, the median held-out shrink and the share within 2 sd.

    python benchmarks/bench_diagnose_self.py [--out DIR] [--only EFFECT ...]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from cosim.diagnosis.report import run_diagnose
from cosim.master.run import simulate
from cosim.rides.synthetic import write_recording

E1 = Path(__file__).resolve().parent.parent / "system_specs" / "elevator1.yaml"
DOWN = ["controller.start_floor=3", "controller.target_floor=1", "car.initial_position=6.0",
        "hoisting.initial_position=6.0"]
UP = ["controller.start_floor=1", "controller.target_floor=3", "car.initial_position=0.0",
      "hoisting.initial_position=0.0"]
# severities an engineer would call a clear fault (half-way or so into the bounds)
CASES = {
    "null": {},
    "slot_torque_ripple": {"drive.ripple_slot": 20.0},
    "supply_torque_ripple": {"drive.ripple_supply": 20.0, "drive.ripple_supply2": 20.0},
    "sheave_eccentricity": {"hoisting.sheave_eccentricity_h": 6e-4},
    "rope_stiffness": {"hoisting.rope_factor": 0.6},
    "floor_mode": {"car.floor_frequency": 105.0, "car.floor_damping_ratio": 0.06},
    "motor_mount_stiffness": {"hoisting.mount_stiffness": 1.5e7},
    "guide_shoe_friction": {"car.shoe_mu": 0.25},
    "roller_preload": {"car.roller_preload": 0.0015},
    "flat_roller": {"car.flat_roller_depth": 5e-4},
    "rail_misalignment": {"car.rail_scale_x": 1.6, "car.rail_scale_y": 1.2},
    "load_imbalance": {"car.load_offset_x": 0.3, "car.load_offset_y": 0.2},
    "counterweight_mass": {"constants.balance": 0.5},
    # the recording's sidecar gives the profile and the reproduction runs it: this case
    # shows that ("no significant gap"), not a profile the sidecar gets wrong
    "profile_mismatch": {"constants.speed": 0.9, "constants.acceleration": 0.6,
                         "constants.jerk": 0.8},
    "sensor_tilt": {"car.sensor_tilt_x": 0.02, "car.sensor_tilt_y": 0.015},
}


def recording(tmp: Path, name: str, ride: list[str], sets: dict, seed: int) -> Path:
    over = ride + [f"{k}={v!r}" for k, v in sets.items()]
    run = simulate(E1, tmp / f"sim_{name}.csv", overrides=over, stop_time=14.0, seed=seed)
    return write_recording(run.csv, tmp / f"{name}.csv", rate=1000.0, noise_psd=1e-6,
                           seed=seed, spec=run.plan.spec)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default=None)
    ap.add_argument("--only", nargs="*", default=None)
    args = ap.parse_args()
    out = Path(args.out or tempfile.mkdtemp(prefix="diagnose_self_"))
    rows = []
    for k, (name, sets) in enumerate(CASES.items()):
        if args.only and name not in args.only:
            continue
        case = out / name
        case.mkdir(parents=True, exist_ok=True)
        done = case / "case.json"
        if done.is_file():  # resumable: a finished case is read back
            rows.append(json.loads(done.read_text()))
            continue
        fit = recording(case, "fit", DOWN, sets, 100 + 2 * k)
        held = recording(case, "held", UP, sets, 101 + 2 * k)
        t0 = time.perf_counter()
        r = run_diagnose(E1, [fit], [held], case / "diagnosis", figures=False)
        wall = time.perf_counter() - t0
        want = "no significant gap" if name == "null" else name
        right = r.verdict == want or (name != "null" and name in r.causes)
        chosen = r.chosen or {}
        within = [abs(chosen["parameters"][p] - v) <= 2 * chosen["sigma"][p]
                  for p, v in sets.items() if p in chosen.get("sigma", {})] if right else []
        row = {"case": name, "verdict": r.verdict, "right": right,
               "held_shrink": chosen.get("held_shrink"), "within_2sd": all(within) if within
               else None, "fitted": {p: (chosen["parameters"][p], chosen["sigma"][p])
                                     for p in sets if p in chosen.get("sigma", {})},
               "truth": sets, "simulations": r.simulations, "seconds": wall}
        done.write_text(json.dumps(row, indent=1))
        rows.append(row)
        held_shrink = "-" if row["held_shrink"] is None else f"{row['held_shrink']:.2f}"
        print(f"{name:24} {'right' if right else 'WRONG':5}  verdict {r.verdict!r:40} "
              f"held-out shrink {held_shrink}  2 sd: {row['within_2sd']}  "
              f"{r.simulations} sims  {wall:.0f} s", flush=True)
    effects = [r for r in rows if r["case"] != "null"]
    shrinks = [r["held_shrink"] for r in effects if r["right"]]
    cover = [r["within_2sd"] for r in effects if r["within_2sd"] is not None]
    print(f"right: {sum(r['right'] for r in rows)} of {len(rows)}; median held-out shrink of "
          f"the right ones {statistics.median(shrinks) if shrinks else float('nan'):.2f}; "
          f"truth within 2 sd: {sum(cover)} of {len(cover)}; median "
          f"{statistics.median(r['simulations'] for r in rows)} simulations, "
          f"{statistics.median(r['seconds'] for r in rows):.0f} s per case; results in {out}")


if __name__ == "__main__":
    main()
