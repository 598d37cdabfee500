"""`cosim diagnose` on recordings made by our own model with an effect injected, with sensor
noise and another noise seed (a check of the pipeline: the withheld-truth benchmark needs the
separate truth model, see the issue): a slot ripple is found and fitted, a null pair shows no
significant gap, a resonance no catalogue effect has is "unexplained" where it lies, and so
is the slot ripple's gap with the slot ripple left out of the catalogue; a flat roller with a
sensor tilt is found as the pair; an eccentricity's fit is refined with what the budget
leaves."""

from __future__ import annotations

import ast
import math
import os
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from browser import assert_reads_well
from elevator_helpers import SPECS
from scipy.signal import iirpeak, lfilter

from cosim.diagnosis.report import run_diagnose
from cosim.diagnosis.thresholds import THRESHOLDS
from cosim.master.run import simulate
from cosim.rides.synthetic import write_recording

E1 = SPECS / "elevator1.yaml"
DOWN = ["controller.start_floor=3", "controller.target_floor=1", "car.initial_position=6.0",
        "hoisting.initial_position=6.0"]
UP = ["controller.start_floor=1", "controller.target_floor=3", "car.initial_position=0.0",
      "hoisting.initial_position=0.0"]

TILT = ["car.sensor_tilt_x=0.02", "car.sensor_tilt_y=-0.015"]
FLAT = ["car.flat_roller_depth=0.0008"]
# 0.7 mm at a phase of 1 rad: (0.7 cos 1, 0.7 sin 1) mm
ECC = ["hoisting.sheave_eccentricity_h=0.000378", "hoisting.sheave_eccentricity_v=0.000589"]


TRUTH = Path(__file__).resolve().parent.parent / "benchmarks" / "truth"
_GUARD = {"on": False}


def _no_truth(event: str, args: tuple) -> None:
    """An audit hook: while on, opening or listing anything under benchmarks/truth fails
    (as root, file permissions cannot make the folder unreadable; the hook can, in forked
    workers too)."""
    if _GUARD["on"] and event in ("open", "os.listdir", "os.scandir") and args and \
            isinstance(args[0], (str, bytes, Path)) and \
            str(TRUTH) in str(Path(os.fsdecode(args[0])).resolve()):
        raise PermissionError(f"the diagnosis read the truth: {args[0]}")


sys.addaudithook(_no_truth)


@pytest.fixture(autouse=True)
def truth_unreadable():
    """Every diagnosis here runs with the benchmark's truth out of reach."""
    _GUARD["on"] = True
    yield
    _GUARD["on"] = False


def _recording(tmp: Path, name: str, ride: list[str], sets: list[str], seed: int) -> Path:
    run = simulate(E1, tmp / f"sim_{name}.csv", overrides=ride + sets, stop_time=14.0,
                   seed=seed)
    return write_recording(run.csv, tmp / f"{name}.csv", rate=1000.0, noise_psd=1e-6,
                           seed=seed, spec=run.plan.spec)


@pytest.fixture(scope="module")
def recordings(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("recordings")
    slot = ["drive.ripple_slot=20.0"]
    return {"slot": _recording(tmp, "slot", DOWN, slot, 7),
            "slot_held": _recording(tmp, "slot_held", UP, slot, 8),
            "pair": _recording(tmp, "pair", DOWN, FLAT + TILT, 11),
            "pair_held": _recording(tmp, "pair_held", UP, FLAT + TILT, 12),
            "ecc": _recording(tmp, "ecc", DOWN, ECC, 13),
            "ecc_held": _recording(tmp, "ecc_held", UP, ECC, 14),
            "null": _recording(tmp, "null", DOWN, [], 9),
            "null_held": _recording(tmp, "null_held", UP, [], 10)}


def _door_mode(src: Path, dst: Path, seed: int, f0: float = 34.0, rms: float = 0.08) -> Path:
    """A door-panel resonance near 35 Hz in acc_y while the car moves: in no catalogue."""
    lines = src.read_text().splitlines()
    cols = lines[1].split(",")
    data = np.loadtxt(src, delimiter=",", skiprows=2)
    fs = 1.0 / (data[1, 0] - data[0, 0])
    b, a = iirpeak(f0, 20.0, fs=fs)
    x = lfilter(b, a, np.random.default_rng(seed).normal(size=len(data)))
    moving = np.abs(data[:, cols.index("velocity")]) > 0.05
    x = x * moving * rms / np.sqrt(np.mean(x[moving] ** 2))
    data[:, cols.index("acc_y")] += x
    with open(dst, "w", encoding="utf-8") as f:
        f.write("\n".join(lines[:2]) + "\n")
        np.savetxt(f, data, delimiter=",", fmt="%.10g")
    shutil.copy(src.with_suffix(".yaml"), dst.with_suffix(".yaml"))
    return dst


def test_a_slot_ripple_is_found_fitted_and_checked(recordings, tmp_path):
    r = run_diagnose(E1, [recordings["slot"]], [recordings["slot_held"]], tmp_path,
                     figures=True)
    # named first; the supply ripple (confusable: its 2nd harmonic at 40 x rotation sweeps
    # through the same bands as the slots' 36 x while the car decelerates) may be named with it
    assert r.causes[0] == "slot_torque_ripple" and set(r.causes) <= {
        "slot_torque_ripple", "supply_torque_ripple"}, r.summary
    c = r.chosen
    fitted, sd = c["parameters"]["drive.ripple_slot"], c["sigma"]["drive.ripple_slot"]
    assert abs(fitted - 20.0) < 2 * sd < 0.5 * fitted, (fitted, sd)  # within 2 sd, a tight sd
    assert c["held_shrink"] >= 0.7 and c["fit_shrink"] >= 0.7
    assert r.simulations <= 40
    assert (tmp_path / "diagnosis.json").is_file()
    page = (tmp_path / "report.html").read_text()
    assert "slot_torque_ripple" in page and page.count("data:image/png;base64") == 3
    assert_reads_well(tmp_path / "report.html", images=3)  # as a person sees it


def test_two_effects_at_once_are_found_and_fitted_together(recordings, tmp_path):
    """A flat roller (a lateral line at its revolution) and a sensor tilt of opposite signs
    in x and y (the standstill means): one explains part of the gap, the other what it
    leaves; both are named, each fitted within 2 sd, within the simulation budget."""
    r = run_diagnose(E1, [recordings["pair"]], [recordings["pair_held"]], tmp_path,
                     figures=False)
    assert set(r.causes) == {"sensor_tilt", "flat_roller"}, r.summary
    c = r.chosen
    for name, truth in (("car.flat_roller_depth", 8e-4), ("car.sensor_tilt_x", 0.02),
                        ("car.sensor_tilt_y", -0.015)):
        fitted, sd = c["parameters"][name], c["sigma"][name]
        assert abs(fitted - truth) < 2 * sd < 0.5 * abs(fitted), (name, fitted, sd)
    assert c["held_shrink"] >= 0.7 and c["fit_shrink"] >= 0.7
    assert r.simulations <= 40


def test_the_named_cause_is_refined_within_the_budget(recordings, tmp_path):
    """A sheave eccentricity of 0.7 mm at a phase of 1 rad, fitted as its two components
    (horizontal, vertical at the start): each within 2 sd of the truth, so the phase is
    found, not only the size; refined with what the budget leaves unless the fit reached
    the floor; at most 40 simulations."""
    r = run_diagnose(E1, [recordings["ecc"]], [recordings["ecc_held"]], tmp_path,
                     figures=False)
    assert r.causes == ["sheave_eccentricity"], r.summary
    c = r.chosen
    for name, truth in (("hoisting.sheave_eccentricity_h", 3.78e-4),
                        ("hoisting.sheave_eccentricity_v", 5.89e-4)):
        fitted, sd = c["parameters"][name], c["sigma"][name]
        # within 2 sd, and the sd small against the run-out's size (0.7 mm)
        assert abs(fitted - truth) < 2 * sd < 0.5 * 7e-4, (name, fitted, sd)
    # the phase, within 2 of its sd propagated from the components' (first order), and
    # that sd under 0.1 rad: the gap's order features see the line's phase against the
    # sheave's angle (before them it showed only in the torque's course below 2 Hz, and
    # a fresh benchmark case's fit stayed at the probe's phase)
    h, v = (c["parameters"][f"hoisting.sheave_eccentricity_{x}"] for x in "hv")
    sh, sv = (c["sigma"][f"hoisting.sheave_eccentricity_{x}"] for x in "hv")
    phase_sd = math.hypot(v * sh, h * sv) / (h * h + v * v)
    assert abs(math.atan2(v, h) - 1.0) < 2 * phase_sd < 0.2, (math.atan2(v, h), phase_sd)
    assert r.simulations <= 40
    # the refinement runs where the fit left something to gain; with the order features the
    # fit reaches the floor in its own steps (shrink 100 %), and a step predicted to gain
    # less than stop_chi2 is not run
    assert r.simulations_by_stage["the named cause refined"] >= 1 or c["fit_shrink"] >= 0.95, \
        r.log


def test_with_the_true_effect_left_out_no_wrong_cause_is_named(recordings, tmp_path):
    """Leave-one-out: without the slot ripple's class in the catalogue (the slot ripple and
    what the catalogue calls confusable with it: the supply ripple, whose 2nd harmonic at
    40 x rotation these rides cannot tell from the slots' 36 x, and the floor mode), what is
    left explains part of the gap at most: "unexplained", not a confident wrong cause."""
    left_out = ["slot_torque_ripple", "supply_torque_ripple", "floor_mode"]
    r = run_diagnose(E1, [recordings["slot"]], [recordings["slot_held"]], tmp_path,
                     exclude=left_out, figures=False)
    assert r.verdict == "unexplained", r.summary
    assert all(e not in c["effects"] for c in r.candidates for e in left_out)


def test_a_null_pair_has_no_significant_gap(recordings, tmp_path):
    r = run_diagnose(E1, [recordings["null"]], [recordings["null_held"]], tmp_path,
                     figures=False)
    assert r.verdict == "no significant gap" and r.causes == []
    t = THRESHOLDS  # the nominal, its noise replicas and tolerance draws, each for 2 rides
    assert r.simulations == 2 * (1 + t.replicas + t.tolerance_draws) == 14
    # without a held-out recording: the two parts of the one ride, and it says so
    r = run_diagnose(E1, [recordings["null"]], [], tmp_path / "split", figures=False)
    assert r.split and "no held-out recording" in r.summary
    assert r.verdict == "no significant gap"


def test_a_mode_outside_the_catalogue_is_unexplained_where_it_lies(recordings, tmp_path):
    fit = _door_mode(recordings["null"], tmp_path / "door.csv", 3)
    held = _door_mode(recordings["null_held"], tmp_path / "door_held.csv", 4)
    r = run_diagnose(E1, [fit], [held], tmp_path / "out", figures=False)
    assert r.verdict == "unexplained" and r.causes == []
    top = r.where[0]["where"]
    assert top[1] == "acc_y" and top[3] in ("band_31.6Hz", "band_39.8Hz")
    assert "acc_y" in r.summary and "31.6Hz" in r.summary


def test_the_diagnosis_code_never_imports_the_truth_model():
    """The benchmark's truth (benchmarks/truth/) must stay out of what it scores."""
    root = Path(__file__).resolve().parent.parent / "cosim"
    for path in root.rglob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            assert not any("truth" in n or n.startswith("benchmarks") for n in names), path
            assert not any(n.startswith("cosim.benchmark") for n in names) or \
                "diagnosis" not in path.parts, path
