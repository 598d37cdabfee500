"""`cosim thesis-check`: every checkable figure of the thesis beside ours.

Runs the load cases (`system_specs/loadcases/`) and Elevator 1 rides with and without the
effects that make the thesis' spectral lines, measures them (`cosim.loadcases`, spectra) and
writes one table: the thesis' figure and value, ours, the ratio, the tolerance, whether ours
is within it, and the row's class: calibrated (a parameter was set from this very figure:
which), predicted (nothing was fitted to it) or not reproducible (the thesis lacks what it
depends on: what). DIR gets thesis_check.json, thesis_check.md, the runs and figures.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import yaml
from scipy.signal import welch

from cosim.elevator import QUIET
from cosim.elevator.loadcases import (
    buffer_run,
    energy_balance,
    impact_pulse,
    kinetic_energy,
    sag_bounce,
)
from cosim.master.observer import sidecar_path
from cosim.master.results import Results, read_results
from cosim.master.run import fingerprint, prepare, simulate
from cosim.resources import SPECS
from cosim.spec.load import load_spec
from cosim.spec.yamlsrc import YamlError, safe_load

# the effects behind the thesis' lines, at plausible sizes (ripple 3-5 % of the ~300 N.m
# nominal torque, 0.3 mm run-out, a 0.2 mm flat), with the white noise off so that the lines
# are measured and not the noise
LINES = {"drive.ripple_supply": 15, "drive.ripple_supply2": 8, "drive.ripple_slot": 10,
         "hoisting.sheave_eccentricity_h": 3e-4, "car.flat_roller_depth": 2e-4, **QUIET}
ONE_PAD, FULL = {"safety.brake2_torque": 0}, {"constants.load": 630}
# the rope held on the sheave: e^(f pi) = 535, so no tension ratio of a buffer run slips it
# (ours is an undercut groove's f = 0.2, e^(f pi) = 1.87: the ropes slip over the braked
# sheave when the counterweight falls back); the thesis' Fig. 51 is a rope that holds
HELD = {"hoisting.traction_mu": 2.0}
RUNS = {  # name: (spec, overrides, stop time or None)
    "sag_bounce": ("loadcases/sag_bounce.yaml", {}, None),
    "car_buffer_2pads_0kg": ("loadcases/car_buffer.yaml", {}, None),
    "car_buffer_1pad_0kg": ("loadcases/car_buffer.yaml", ONE_PAD, None),
    "car_buffer_2pads_630kg": ("loadcases/car_buffer.yaml", FULL, None),
    "car_buffer_1pad_630kg": ("loadcases/car_buffer.yaml", {**FULL, **ONE_PAD}, None),
    "car_buffer_2pads_0kg_held": ("loadcases/car_buffer.yaml", HELD, None),
    "car_buffer_1pad_0kg_held": ("loadcases/car_buffer.yaml", {**HELD, **ONE_PAD}, None),
    "cwt_buffer_0kg": ("loadcases/cwt_buffer.yaml", {}, None),
    "cwt_buffer_630kg": ("loadcases/cwt_buffer.yaml", FULL, None),
    "nominal": ("elevator1.yaml", {}, 17.5),
    "parked": ("elevator1.yaml", {"controller.t_call": 1e3}, 6.0),  # no call: brakes held
    "lines_1.0": ("elevator1.yaml", LINES, 17.5),
    "lines_0.63": ("elevator1.yaml", {**LINES, "constants.speed": 0.63}, 17.5),
}
WINDOW = (5.0, 17.0)  # constant speed of the 18 m ride at 1 and at 0.63 m/s


@dataclass
class Row:
    figure: str
    quantity: str
    thesis: str
    ours: float
    unit: str
    ratio: float | None
    tolerance: str
    within: bool | None
    kind: str          # calibrated / predicted / not reproducible
    why: str


def run_all(out: Path, progress: Callable[[str], None] = print) -> dict[str, Results]:
    """Run every case into out/runs. A run finished before is kept only where its sidecar's
    fingerprint is this run's (the same spec, changes, FMUs and experiment): a run of
    another model is run again, never reported as this one's."""
    runs = out / "runs"
    runs.mkdir(parents=True, exist_ok=True)
    results = {}
    for name, (spec, sets, stop) in RUNS.items():
        csv = runs / f"{name}.csv"
        plan = prepare(SPECS / spec, overrides=sets, stop_time=stop)
        why = _stale(sidecar_path(csv), plan)
        if why is not None:
            progress(f"running {name} ({spec} "
                     f"{' '.join(f'{k}={v}' for k, v in sets.items())}{why})")
            simulate(plan, csv)
        results[name] = read_results(csv)
    return results


def _stale(side: Path, plan) -> str | None:
    """None where the kept run of this sidecar is this plan's; else why not, as the
    progress line's tail ('' where there is no readable sidecar)."""
    try:
        kept = safe_load(side.read_text(encoding="utf-8"), str(side)) if side.is_file() \
            else None
    except (OSError, yaml.YAMLError, YamlError):
        kept = None
    if not isinstance(kept, dict):
        return ""
    if kept.get("status") != "completed":
        return f", the kept one {kept.get('status')}"
    return None if kept.get("fingerprint") == fingerprint(plan) else \
        ", the kept one of another model"


def _spectrum(res: Results, channel: str) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of a channel at constant speed (Hann, zero-padded to 2^18)."""
    w = (res.time > WINDOW[0]) & (res.time < WINDOW[1])
    x = res[channel][w]
    x = (x - x.mean()) * np.hanning(len(x))
    n = 1 << 18
    return np.fft.rfftfreq(n, float(np.median(np.diff(res.time[w])))), np.abs(
        np.fft.rfft(x, n))


def _peak(res: Results, channel: str, lo: float, hi: float) -> float:
    """Largest spectral peak of a channel in (lo, hi) Hz at constant speed."""
    f, amp = _spectrum(res, channel)
    band = (f > lo) & (f < hi)
    return float(f[band][np.argmax(amp[band])])


def _comb(res: Results, channel: str, lo: float, hi: float, harmonics: int = 6) -> float:
    """Fundamental in (lo, hi) Hz of a periodic train of impulses: the frequency whose
    first harmonics carry the most amplitude together (a harmonic sum)."""
    f, amp = _spectrum(res, channel)
    cand = np.arange(lo, hi, 0.005)
    score = sum(np.interp(k * cand, f, amp) for k in range(1, harmonics + 1))
    return float(cand[int(np.argmax(score))])


def _mode(res: Results, lo: float, hi: float) -> float:
    """Peak of car.acc_z's Welch spectrum in (lo, hi) Hz at constant speed."""
    w = (res.time > WINDOW[0]) & (res.time < 20.0)
    f, p = welch(res["car.acc_z"][w], fs=1000.0, nperseg=4096)
    band = (f > lo) & (f < hi)
    return float(f[band][np.argmax(p[band])])


def profile_time(distance: float, v: float, a: float, j: float) -> float:
    """Time to cover `distance` from rest on a jerk-limited profile that reaches v and a
    (the symmetric start covers v (v/a + a/j) / 2 by the time it reaches v)."""
    t_acc = v / a + a / j
    return t_acc + (distance - v * t_acc / 2) / v


def _row(figure, quantity, thesis, ours, unit, tol, kind, why, ref=None) -> Row:
    """tol: (lo, hi) on the ratio to ref, ('abs', x) against ref, a bool, or None."""
    ratio = ours / ref if ref else None
    if isinstance(tol, tuple) and tol[0] == "abs":
        within, text = abs(ours - ref) <= tol[1], f"|ours - {ref:g}| <= {tol[1]:g}"
    elif isinstance(tol, tuple):
        within, text = tol[0] <= ratio <= tol[1], f"ratio {tol[0]:g}-{tol[1]:g}"
    elif isinstance(tol, bool):
        within, text = tol, "holds"
    else:
        within, text = None, "-"
    return Row(figure, quantity, thesis, float(ours), unit, ratio, text,
               None if within is None else bool(within), kind, why)


def _sag_rows(res: Results, spec) -> list[Row]:
    m = sag_bounce(res, 5.0, 15.0)
    why = ("hitch, mount and pad stiffnesses are assumed (elevator_base.yaml), rope_EA "
           "calibrated on the simulated sag")
    # what the sag is made of: the series of the car-side ropes (with the hitch), the mount
    # (over R^2) and the pads; rope_EA is the one set from it
    h = spec.components["hoisting"].parameters
    c = spec.components["car"].parameters
    R, force = h["roping"], 89.0 * spec.constants["gravity"]
    lc = R * (h["sheave_height"] - (c["initial_position"] - h["beam_offset"]))
    rope = force * lc / (R * R * h["n_ropes"] * h["rope_EA"] * h["rope_factor"])
    set_by = (f"; rope_EA {h['rope_EA']:.3g} N a rope ({h['rope_EA'] / 26e-6 / 1e9:.0f} GPa "
              f"on the assumed 26 mm² of steel, a stranded rope's 65-100 GPa) set from this "
              f"figure: the ropes give {1e3 * rope:.2f} of the {m['sag_mm']:.2f} mm")
    return [
        _row("4.3.1", "sag, simulated", "2.24 mm", m["sag_mm"], "mm", (0.9, 1.1), "calibrated",
             why + set_by, 2.24),
        _row("4.3.1", "sag, measured", "< 2.4 mm", m["sag_mm"], "mm", m["sag_mm"] < 2.4,
             "calibrated", why + " (at 2.24 mm, so this row follows)"),
        _row("Fig. 50", "bounce p2p at loading (vs measured 99.25)", "97.34 mg sim, 99.25 mg "
             "measured", m["bounce_loading_p2p_mg"], "mg", (0.85, 1.15), "predicted", why
             + "; includes the seeded white noise", 99.25),
        _row("Fig. 50", "bounce p2p at unloading", "-", m["bounce_unloading_p2p_mg"], "mg",
             None, "not reproducible", "the thesis gives neither the unloading time nor the "
             "blend's range (ours: 0.2 s, xi from -1 to 1)"),
    ]


def _car_buffer_rows(results: dict[str, Results], spec) -> list[Row]:
    m = {k: buffer_run(results[f"car_buffer_{k}"]) for k in (
        "2pads_0kg", "1pad_0kg", "2pads_630kg", "1pad_630kg", "2pads_0kg_held",
        "1pad_0kg_held")}
    c = spec.constants
    top = spec.components["safety"].parameters["car_buffer_top"]
    start = spec.components["car"].parameters["initial_position"]
    analytic = profile_time(start - top, c["speed"], c["acceleration"], c["jerk"])
    sp = spec.components["safety"].parameters
    mu = spec.components["hoisting"].parameters["traction_mu"]
    buffer = (f"a Kelvin-Voigt buffer, F_k = {sp['car_buffer_coefficients']} (c1..c7) plus "
              f"{sp['car_buffer_damping']:g} N.s/m; the thesis gives neither its polynomial "
              "nor its damping, nor the brake delays (ours 0.15 / 0.2 s)")
    one, two = m["1pad_0kg"], m["2pads_0kg"]
    h1, h2 = m["1pad_0kg_held"], m["2pads_0kg_held"]
    apart = ("in the thesis car, counterweight and sheave move together at 15.90 s (0.7 m/s "
             "= 7.2 rad/s x 0.097 m/rad): a rope held on the sheave; in ours (groove friction "
             f"{mu:g}) the ropes slip over the braked sheave ({one['slip_to_rebound_m'] or 0:.2f}"
             " m by the rebound), so the counterweight falls back faster than the car rises "
             "and the sheave turns slower; held (the rows 'rope held'): "
             f"{h1['cwt_min_velocity_m_s']:.2f} m/s, {h1['sheave_max_reverse_rad_s']:.2f} rad/s"
             "; ")
    held = (f"traction_mu {HELD['hoisting.traction_mu']:g}: a rope that cannot slip (the "
            "thesis' Fig. 51, see the rows above); ")
    run = results["car_buffer_2pads_0kg"]
    t_imp = two["impact_s"]
    balance = energy_balance(run, t_imp - 0.3, float(run.time[-1]))
    ke = kinetic_energy(run, t_imp, {"car.velocity": c["car_mass"] + c["load"],
                                     "hoisting.cwt_velocity": c["cwt_mass"],
                                     "hoisting.sheave_speed": c["sheave_inertia"]})
    return [
        _row("4.3.2", "car buffer run: energy balance error, % of the kinetic energy at "
             "impact", "-", 100 * balance["error"] / ke, "%", abs(balance["error"]) < 0.05 * ke,
             "predicted", f"{ke:.0f} J at impact; stored {balance['stored_change']:.0f} J, "
             f"put in {balance['work_in']:.0f} J, lost {balance['lost']:.0f} J (buffer "
             f"{balance['buffers']:.0f} J); the rest is the integrators' loss in the ropes' "
             "snatches"),
        _row("4.3.2", "car buffer impact, from motion start", "15.54 s (with an unknown "
             "start delay)", one["impact_from_start_s"], "s", ("abs", 0.05), "predicted",
             "against the profile's kinematics to the buffer: "
             f"{start - top:.2f} m at {c['speed']} m/s, {c['acceleration']} m/s², "
             f"{c['jerk']} m/s³", analytic),
        *_fig51("", one, two, (
            f"{one['car_rebound_after_impact_s']:.2f} s after impact (thesis 0.36 s): the "
            "counterweight, thrown up on slipping ropes, falls back onto its short ropes and "
            "its snatch lifts the car; " + buffer, apart + buffer, apart + buffer,
            f"one pad {one['car_rebound_m_s']:.3f} m/s: either brake stops the sheave "
            "before the rebound, and the ropes then slip over the held sheave "
            f"({two['slip_to_rebound_m'] or 0:.2f} m from impact to the rebound's peak with "
            "two pads): the counterweight's snatch lifts the car through the slip (at "
            f"groove friction {mu:g} the car side keeps 1 / e^(f pi) of it), so the pads "
            f"change little; the sheave stops {two['sheave_stop_after_impact_s']:.2f} s "
            f"after impact with two pads, {one['sheave_stop_after_impact_s']:.2f} s with one"
            f"; held (the rows 'rope held'): {h2['car_rebound_m_s']:.3f} against "
            f"{h1['car_rebound_m_s']:.3f} m/s")),
        *_fig51("rope held: ", h1, h2, (
            held + f"{h1['car_rebound_after_impact_s']:.2f} s after impact (thesis 0.36 s): "
            "the counterweight's flight sets it, and with it the brake delays (assumed); "
            + buffer, held + buffer, held + buffer,
            held + f"one pad {h1['car_rebound_m_s']:.3f} m/s; two pads leave the buffer's "
            f"own rebound ({h2['car_rebound_after_impact_s']:.2f} s after impact), the "
            "held sheave keeps the counterweight's fall from the car")),
        _row("Fig. 52", "peak car buffer force, 0 kg", "about 4e4 N",
             two["peak_force_N"], "N", (0.8, 1.2), "calibrated", "the buffer's damping: c "
             "times the 1 m/s impact; " + buffer, 4e4),
        _row("Fig. 52", "peak car buffer force, 630 kg", "about 4e4 N",
             m["2pads_630kg"]["peak_force_N"], "N", (0.8, 1.2), "predicted",
             "the damping's c v at first contact carries the peak whatever the mass (a "
             "spring alone would give 1.5x the 0 kg peak for 1.8x the impact energy); "
             + buffer, 4e4),
    ]


def _fig51(label: str, one: dict, two: dict, why: tuple[str, str, str, str]) -> list[Row]:
    """Fig. 51's four rows (one pad's car rebound, counterweight and sheave speeds; two pads
    against one) of a pair of buffer runs, each with its reason."""
    return [
        _row("Fig. 51", f"{label}car rebound, one pad", "0.7 m/s", one["car_rebound_m_s"],
             "m/s", ("abs", 0.15), "predicted", why[0], 0.7),
        _row("Fig. 51", f"{label}counterweight velocity after impact, one pad", "-0.7 m/s",
             one["cwt_min_velocity_m_s"], "m/s", ("abs", 0.15), "predicted", why[1], -0.7),
        _row("Fig. 51", f"{label}sheave speed after impact, one pad", "7.2 rad/s",
             one["sheave_max_reverse_rad_s"], "rad/s", (0.8, 1.2), "predicted", why[2], 7.2),
        _row("Fig. 51", f"{label}two pads: at most half the rebound of one (car, m/s)",
             "much less", two["car_rebound_m_s"], "m/s",
             two["car_rebound_m_s"] <= 0.5 * one["car_rebound_m_s"], "predicted", why[3]),
    ]


def _cwt_rows(results: dict[str, Results], spec) -> list[Row]:
    e, f = buffer_run(results["cwt_buffer_0kg"], "cwt"), buffer_run(
        results["cwt_buffer_630kg"], "cwt")
    h = spec.components["hoisting"].parameters
    # ropes cut for the empty car: at 630 kg the car side stretches more and, the car being
    # levelled, the counterweight hangs lower by that extra stretch / roping; evaluated where
    # the counterweight lands (car at cwt_position_at_bottom - cwt_buffer_top), as the car,
    # tracked on its position, carries the stretch difference of its rope length along
    y_imp = h["cwt_position_at_bottom"] - spec.components["safety"].parameters["cwt_buffer_top"]
    lc = h["roping"] * (h["sheave_height"] - (y_imp - h["beam_offset"]))
    k = 1.0 / (lc / (h["n_ropes"] * h["rope_EA"]) + 1.0 / h["hitch_stiffness"])
    drop = 630.0 * spec.constants["gravity"] / h["roping"] / k / h["roping"]
    shift = f["impact_from_start_s"] - e["impact_from_start_s"]
    shape = float(np.corrcoef(impact_pulse(results["cwt_buffer_0kg"], "cwt", 0.25),
                              impact_pulse(results["cwt_buffer_630kg"], "cwt", 0.25))[0, 1])
    return [
        _row("Fig. 53", "counterweight impact, 630 kg minus 0 kg", "shifts with load",
             1e3 * shift, "ms", ("abs", 0.5), "predicted",
             "ropes cut for the empty car: the loaded car's extra rope stretch lowers the "
             f"counterweight by {1e3 * drop:.2f} mm, so it lands sooner at "
             f"{abs(e['impact_velocity_cwt_m_s']):.2f} m/s", -1e3 * drop
             / abs(e["impact_velocity_cwt_m_s"])),
        _row("Fig. 53", "counterweight impact force shape, 630 kg vs 0 kg (correlation, "
             "first 0.25 s)", "shape unchanged", shape, "1", shape >= 0.95, "predicted",
             "the counterweight's mass and speed do not change with the car's load; later the "
             "empty car's heavier counterweight settles on its buffer, the loaded car lifts it "
             "off"),
        _row("Fig. 53", "counterweight peak buffer force, 630 kg / 0 kg", "shape unchanged",
             f["peak_force_N"], "N", (0.85, 1.15), "predicted",
             "as above; the loaded car, braking under its own imbalance once the torque is "
             "cut, pulls on the counterweight's ropes during the impact", e["peak_force_N"]),
    ]


def _parked_p2p(res: Results) -> float:
    """Vertical max p2p (thesis filter, mg) of a ride's standstill before it moves."""
    from cosim.rides.analysis import kinematics, vibration
    from cosim.rides.recording import ride_of

    ride = ride_of(res)
    kin = kinematics(ride)
    still = {"standstill_before": kin["phases"]["standstill_before"]}
    return vibration(ride, still, kin["position"])["thesis"]["acc_z"]["standstill_before"][
        "max_p2p_mg"]


def _line_rows(results: dict[str, Results], spec) -> list[Row]:
    fast, slow, nominal = results["lines_1.0"], results["lines_0.63"], results["nominal"]
    roller = spec.components["car"].parameters.get("flat_roller_diameter", 0.072)
    rows = []
    for label, thesis, channel, band, param in (
            ("supply line", 37.45, "car.acc_z", 3.0, "pole_pairs = 20 from 37.45 / 1.87"),
            ("supply 2nd harmonic", 74.0, "car.acc_z", 3.0, "pole_pairs = 20 (the thesis "
             "rounds to 74 Hz; 2 x 37.45 = 74.9)"),
            ("slot line", 67.4, "car.acc_z", 3.0, "slots = 36 from 67.4 / 1.87"),
            ("sheave rotation", 1.87, "car.acc_z", 1.0, "sheave radius 0.17 m with 2:1 "
             "roping from 1.87 Hz at 1 m/s"),
            ("guide-roller line", 4.45, "car.acc_x", 1.0,
             f"flat_roller_diameter = {roller} m from v / (pi d) = 4.45 Hz")):
        find = _comb if label == "guide-roller line" else _peak
        ours = find(fast, channel, thesis - band, thesis + band)
        tol = ("abs", 1.0) if thesis == 74.0 else ("abs", 0.2)
        rows.append(_row("4.1.2 (Fig. 29)", f"{label} at 1 m/s, effect on", f"{thesis} Hz",
                         ours, "Hz", tol, "calibrated", param, thesis))
        if label in ("supply line", "slot line"):
            low = _peak(slow, channel, 0.5 * thesis, 0.75 * thesis)
            rows.append(_row("4.1.2", f"{label}: 0.63 m/s over 1 m/s", "in proportion to "
                             "speed", low / ours, "1", ("abs", 0.0063), "predicted",
                             "the line is locked to the rotor angle", 0.63))
    mount = _mode(nominal, 15.0, 35.0)
    rows.append(_row("3.2, 4.1.2", "motor-mount mode, no effects", "24 Hz (24.63 in FE)",
                     mount, "Hz", ("abs", 2.0), "calibrated", "mount_stiffness derived to "
                     "put the mount mode at 23-25 Hz", 24.0))
    rows.append(_row("4.2.9", "parked car: vertical max p2p at standstill (80 Hz low pass)",
                     "a parked car is still (issue #23: below 5 mg)",
                     _parked_p2p(results["parked"]), "mg", ("abs", 5.0), "predicted",
                     "the generic excitation (4.2.9: white forces on car and motor) rolls: "
                     "its PSD goes as the speed cubed (noise_speed), so a car with no call "
                     "and its brakes held feels none (the stationary noise gave 30 mg)",
                     0.0))
    floor_f = spec.components["car"].parameters["floor_frequency"]
    rows.append(_row("Table 4", "floor mode, no effects", f"{floor_f:g} Hz (spec)",
                     _mode(nominal, 60.0, 120.0), "Hz", ("abs", 2.0), "calibrated",
                     "floor_frequency is Table 4's", floor_f))
    return rows


def thesis_rows(results: dict[str, Results]) -> list[Row]:
    e1 = load_spec(SPECS / "elevator1.yaml")
    car = load_spec(SPECS / "loadcases" / "car_buffer.yaml")
    cwt = load_spec(SPECS / "loadcases" / "cwt_buffer.yaml")
    sag = load_spec(SPECS / "loadcases" / "sag_bounce.yaml")
    return (_sag_rows(results["sag_bounce"], sag) + _car_buffer_rows(results, car)
            + _cwt_rows(results, cwt) + _line_rows(results, e1))


def markdown(rows: list[Row]) -> str:
    head = ("| figure | quantity | thesis | ours | ratio | tolerance | within | class | why |\n"
            "|---|---|---|---|---|---|---|---|---|\n")
    body = "".join(
        f"| {r.figure} | {r.quantity} | {r.thesis} | {r.ours:.4g} {r.unit} | "
        f"{'-' if r.ratio is None else f'{r.ratio:.3f}'} | {r.tolerance} | "
        f"{'-' if r.within is None else ('yes' if r.within else 'NO')} | {r.kind} | {r.why} |\n"
        for r in rows)
    return head + body


def thesis_check(out: str | Path, progress: Callable[[str], None] = print,
                 figures: bool = True) -> list[Row]:
    """Run (or reuse) every case in out/runs, write the table and the figures."""
    out = Path(out)
    results = run_all(out, progress)
    rows = thesis_rows(results)
    (out / "thesis_check.json").write_text(json.dumps([asdict(r) for r in rows], indent=1),
                                           encoding="utf-8")
    (out / "thesis_check.md").write_text(markdown(rows), encoding="utf-8")
    if figures:
        from cosim.elevator.loadcase_figures import loadcase_figures

        loadcase_figures(results, out)
    return rows


def summary(rows: list[Row]) -> str:
    lines = [f"{r.figure:16} {r.quantity[:52]:52} thesis {r.thesis[:22]:22} ours "
             f"{r.ours:10.4g} {r.unit:5} "
             f"{'' if r.within is None else ('ok' if r.within else 'OUT'):3} {r.kind}"
             for r in rows]
    n_in = sum(r.within is True for r in rows)
    n_out = sum(r.within is False for r in rows)
    return "\n".join(lines + [f"{len(rows)} rows: {n_in} within, {n_out} outside, "
                              f"{len(rows) - n_in - n_out} not comparable"])
