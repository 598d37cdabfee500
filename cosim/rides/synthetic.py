"""Any run as a measured recording: the car's sensor channels (and position, velocity, motor
torque) in the measured-ride format (`shared/measured-ride-format.md`), with its sidecar.

At a chosen sample rate (linear interpolation of the 1 kHz channels; a rate above theirs is
refused), with gravity included or not (a DC accelerometer at rest reads +9.81 on z), with
optional white sensor noise of a stated one-sided PSD, (m/s²)²/Hz over 0 .. rate / 2, and
quantisation to a stated step. The noise takes its own seed, so the same run and seed give
the same bits.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import yaml

from cosim.errors import UserError
from cosim.master.results import Results, read_results
from cosim.rides.recording import OUR_COLUMNS, G
from cosim.spec.rides import landings_of

# the recording's channels, from the same map the reader uses for our results files
CHANNELS = {ours: col for col, ours in OUR_COLUMNS.items()
            if ours in ("acc_x", "acc_y", "acc_z", "position", "velocity", "motor_torque")}


def write_recording(results_csv: Path | Results, out: Path, *, rate: float = 1000.0,
                    gravity_included: bool = False, noise_psd: float = 0.0,
                    quantum: float = 0.0, seed: int = 0, spec=None,
                    clock_offset: float = 0.0, disclose_noise: bool = True,
                    stated_load: float | None = None) -> Path:
    """Write OUT.csv and OUT.yaml from a results file (or results read already); returns
    the CSV's path. clock_offset (s, >= 0): the recorder's clock ran that far ahead.
    disclose_noise=False: the sidecar does not say the sensor noise added nor its seed (a
    benchmark's recording, whose diagnosis must find its noise as with a real one).
    stated_load: the load the sidecar states (kg) where it is not the spec's own (a
    technician's figure, not the truth's)."""
    if isinstance(results_csv, Results):
        res, source = results_csv, str(results_csv.meta.get("spec", "results in memory"))
    else:
        res = read_results(results_csv)
        source = f"the run of {res.meta.get('spec')} ({Path(results_csv).name})"
    if clock_offset < 0:
        raise UserError(f"clock_offset {clock_offset:g} s: valid is >= 0 (a recording "
                         "starts at time 0 or later)")
    missing = [c for c in ("car.acc_x", "car.acc_y", "car.acc_z") if c not in res.columns]
    if missing:
        raise UserError(f"{source}: a recording needs {', '.join(missing)} recorded")
    rows = np.isfinite(res["car.acc_z"])
    t_src = res.time[rows]
    step = float(np.median(np.diff(t_src)))
    if rate <= 0 or rate > 1.0 / step * (1 + 1e-9):
        raise UserError(f"--rate {rate:g} Hz: valid is up to the recorded {1 / step:g} Hz")
    t = np.arange(t_src[0], t_src[-1] + 1e-12, 1.0 / rate)
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x5E45]))
    sigma = math.sqrt(noise_psd * rate / 2.0) if noise_psd > 0 else 0.0
    data = {"time": t + clock_offset}
    for name, col in CHANNELS.items():
        if col not in res.columns:
            continue
        v = res[col]
        ok = np.isfinite(v)
        x = np.interp(t, res.time[ok], v[ok])
        if name.startswith("acc_"):
            if name == "acc_z" and gravity_included:
                x = x + G
            if sigma:
                x = x + sigma * rng.standard_normal(len(t))
            if quantum > 0:  # whole steps, written without binary fractions
                digits = max(0, math.ceil(-math.log10(quantum)) + 1)
                x = np.round(np.round(x / quantum) * quantum, digits)
        data[name] = x
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    header = list(data)
    block = np.column_stack([data[h] for h in header])
    tmp = out.with_name(f".{out.name}.tmp")
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(f"# simulated recording from {source}\n")
        f.write(",".join(header) + "\n")
        for row in block.tolist():
            f.write(",".join(repr(x) for x in row) + "\n")
    tmp.replace(out)
    _sidecar(res, out, rate, gravity_included, noise_psd if disclose_noise else None, quantum,
             seed if disclose_noise else None, spec, source, stated_load)
    return out


def _sidecar(res, out: Path, rate, gravity, noise_psd, quantum, seed, spec, source,
             stated_load: float | None = None) -> None:
    pos = res["car.position"][np.isfinite(res["car.position"])] if "car.position" in \
        res.columns else np.array([0.0, 0.0])
    moved = pos[-1] - pos[0]
    direction = "none" if abs(moved) < 0.05 else ("up" if moved > 0 else "down")
    side: dict = {"elevator": res.meta.get("name", "?"),
                  "run": {"direction": direction},
                  "sensor": {"location": "floor_centre", "gravity_included": bool(gravity),
                             "quantum_m_s2": quantum},
                  "units": {}, "columns": {},
                  "notes": f"simulated at {rate:g} Hz from {source}"}
    if noise_psd is not None:
        side["sensor"].update(noise_psd_m2_s4_hz=noise_psd, noise_seed=seed)
    if spec is not None and "controller" in spec.components:
        p = spec.components["controller"].parameters
        floors = landings_of(spec) or []
        side["run"]["from_floor"] = p.get("start_floor")
        side["run"]["to_floor"] = p.get("target_floor")
        side["profile"] = {k: p[k] for k in ("speed", "acceleration", "jerk") if k in p}
        if floors:
            side["landings_m"] = floors
    if spec is not None and "car" in spec.components:
        side["load_kg"] = spec.components["car"].parameters.get("load")
    if stated_load is not None:
        side["load_kg"] = float(stated_load)
    tmp = out.with_name(f".{out.stem}.yaml.tmp")
    tmp.write_text(yaml.safe_dump(side, sort_keys=False), encoding="utf-8")
    tmp.replace(out.with_suffix(".yaml"))
