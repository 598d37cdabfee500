"""The thesis' lateral trends, reported (not tested): lateral max peak-to-peak at constant speed
for 0.63, 1.0 and 1.75 m/s (thesis 4.2: -50 % and about 2.5x), and sliding against roller
shoes (Elevator 2 against Elevator 1, thesis Fig. 31), and 630 kg against 80 kg on Elevator
1 (thesis 4.2: falls). Thesis filter (12 Hz lateral).

    python benchmarks/report_lateral_trends.py [--rails FILE] [--quiet]

--rails: another rail profile (a file `system_specs/rails/generate_rails.py` wrote);
--quiet: every white noise off, so the rails alone excite the car.
"""

from __future__ import annotations

import argparse
import json
import tempfile
from pathlib import Path

from cosim.elevator import QUIET as ELEVATOR_QUIET
from cosim.master.run import simulate
from cosim.rides.analysis import analyze
from cosim.rides.recording import read_ride

ROOT = Path(__file__).resolve().parent.parent


def lateral(spec: str, out: Path, overrides: list[str], stop: float) -> dict[str, float]:
    result = simulate(ROOT / "system_specs" / spec, out, overrides=overrides, stop_time=stop)
    m = analyze(read_ride(result.csv))
    vib = m["vibration"]["thesis"]
    return {a: round(vib[a]["constant_speed"]["max_p2p_mg"], 2) for a in ("acc_x", "acc_y")}


QUIET = [f"{name}={value}" for name, value in ELEVATOR_QUIET.items()]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--rails", help="a rail profile CSV in place of the lab rails")
    ap.add_argument("--quiet", action="store_true", help="every white noise off")
    args = ap.parse_args()
    common = (QUIET if args.quiet else []) + (
        [f"car.rail_file=path:{Path(args.rails).resolve()}"] if args.rails else [])
    tmp = Path(tempfile.mkdtemp(prefix="lateral_trends_"))
    rows = {}
    for name, spec, sets, stop in (
            ("E1 0.63 m/s", "elevator1.yaml", ["constants.speed=0.63"], 36.0),
            ("E1 1.0 m/s", "elevator1.yaml", [], 25.0),
            ("E1 1.75 m/s (motor v2)", "elevator1.yaml",
             ["constants.speed=1.75", "constants.motor_version=2"], 17.0),
            ("E2 1.0 m/s (sliding)", "elevator2.yaml", [], 25.0),
            ("E1 1.0 m/s, 630 kg", "elevator1.yaml", ["constants.load=630"], 25.0)):
        rows[name] = lateral(spec, tmp / f"{len(rows)}.csv", common + sets, stop)
        print(f"{name:26} max p2p x {rows[name]['acc_x']:6.2f} mg, y {rows[name]['acc_y']:6.2f} mg")
    base = rows["E1 1.0 m/s"]
    for name in ("E1 0.63 m/s", "E1 1.75 m/s (motor v2)", "E2 1.0 m/s (sliding)",
                 "E1 1.0 m/s, 630 kg"):
        ratio = {a: round(rows[name][a] / base[a], 2) for a in base}
        print(f"{name:26} / E1 1.0 m/s: x {ratio['acc_x']}, y {ratio['acc_y']}")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
