"""`cosim gap-benchmark`: three fixed cases of the withheld-truth benchmark (a cogging torque
in the truth's drive, a null case, a motor-bearing defect outside the catalogue) and their
verdicts, and a rail joint's step whose bottom-shoe pass falls in the acceleration (its
height fitted); the resume; and the cases the benchmark draws. The truth rides come from the truth
FMUs under benchmarks/truth/ (another model of the elevator), diagnosed with our nominal
spec."""

from __future__ import annotations

import json
import math
from dataclasses import asdict

import pytest
import yaml

from cosim.benchmark.cases import load_book, make_cases, truth_specs
from cosim.benchmark.gap_benchmark import gap_benchmark
from cosim.errors import BenchmarkError
from cosim.spec.load import load_spec

SEED = 20261214
FIXED = ["00_effect_slot_torque_ripple_E1", "12_null_none_E1", "13_outside_bearing_defect_E1"]
STEP_SEED, STEP = 20261217, "10_effect_rail_joint_step_E1"  # the step at 5.40 m: E1's fitting
# ride goes down from 6 m, its acceleration ends 1.39 m below, so the bottom shoes (0.05 m
# over the floor) pass it accelerating, the top ones (2.55 m) at constant speed


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    summary = gap_benchmark(out, seed=SEED, only=FIXED, workers=2, log=lambda m: None)
    return out, summary


def test_three_fixed_cases_get_their_verdicts(bench):
    out, s = bench
    rows = {r["case"]: r for r in s["cases"]}
    assert set(rows) == set(FIXED)
    slot = rows[FIXED[0]]
    # named first (the supply ripple, confusable with it, may be named beside it where the
    # held-out features do not tell them apart: right by class, as the issue scores it)
    assert slot["named"][0] == "slot_torque_ripple" and slot["top1"], slot["verdict"]
    fitted, sd, true = slot["fitted"]["drive.ripple_slot"]
    # the truth's cogging has a second harmonic (15 %) and reaches the car through the
    # truth's ropes and pulleys, whose inertia our hoisting lacks (10 % of the sheave's):
    # its acc_z per N.m may sit up to 15 % below ours (seen here: 23.1 for 23.9 N.m)
    assert abs(fitted - true) <= 0.15 * true, (fitted, sd, true)
    assert slot["held_shrink"] >= 0.5
    assert rows[FIXED[1]]["verdict"] == "no significant gap"
    # scored or not by the truth's own rides (with and without the cogging), not by the J of
    # the diagnosis under test; a null case has no effect to show
    assert slot["truth_observability"] >= 1.0 and rows[FIXED[1]]["truth_observability"] is None
    outside = rows[FIXED[2]]
    assert outside["verdict"] == "unexplained" and outside["localised"], outside
    assert s["false_attributions"] == {"null": 0, "outside": 0, "leave_one_out": 0}
    text = (out / "benchmark.md").read_text()
    assert FIXED[0] in text and "top1" in text
    assert (out / "specs" / "E1.yaml").read_text().count("benchmarks/truth/truth_") == 3
    for case in FIXED:  # the recordings do not tell the noise they carry; the truth waited
        folder = out / "cases" / case
        for role in ("fit", "held"):
            assert "noise" not in (folder / f"{role}.yaml").read_text(), (case, role)
        truth = folder / "truth.json"
        assert truth.stat().st_mtime >= (folder / "diagnosis" / "diagnosis.json").stat().st_mtime
        assert json.loads(truth.read_text())["id"] == case
        # nor the truth's load: the load as stated, to the nearest 10 kg
        stated = yaml.safe_load((folder / "fit.yaml").read_text())["load_kg"]
        load = json.loads(truth.read_text())["load"]
        assert stated % 10 == 0 and abs(stated - load) <= 5.0 and stated != load, (stated, load)


def test_a_rail_step_is_found_where_it_is_in_any_phase(tmp_path):
    """The step's height is fitted on both shoe passes, not guessed from the bin of the
    largest lateral gap (which put a step met accelerating 2 m off, fitted at a third of its
    size and rejected): named, its height within 2 sd and 5 cm (the fit's grid is 1 cm, a
    5 cm error is 50 ms of travel), its size within 2 sd and 25 % (the truth's rollers are
    unilateral and preloaded, ours linear springs)."""
    s = gap_benchmark(tmp_path, seed=STEP_SEED, only=[STEP], workers=2, log=lambda m: None)
    row, = s["cases"]
    assert row["top1"] and row["named"] == ["rail_joint_step"], row["verdict"]
    fitted, sd, true = row["fitted"]["car.rail_step_height"]
    assert 4.61 + 0.05 < true < 6.0 + 0.05  # the bottom pass is in the acceleration
    assert abs(fitted - true) <= min(2 * sd, 0.05), (fitted, sd, true)
    fitted, sd, true = row["fitted"]["car.rail_step"]
    assert abs(fitted - true) <= 2 * sd and abs(fitted - true) <= 0.25 * abs(true), (
        fitted, sd, true)
    assert row["held_shrink"] >= 0.5


def test_a_rerun_resumes_and_keeps_its_seed(bench, monkeypatch):
    out, s = bench
    import cosim.diagnosis.report as report

    def no(*args, **kwargs):
        raise AssertionError("a finished case was diagnosed again")
    monkeypatch.setattr(report, "run_diagnose", no)
    again = gap_benchmark(out, only=FIXED, log=lambda m: None)  # the seed kept in DIR
    assert again["cases"] == s["cases"] and again["seed"] == SEED
    rescored = gap_benchmark(out, only=FIXED, log=lambda m: None, rescore=True)
    assert [r["top1"] for r in rescored["cases"]] == [r["top1"] for r in s["cases"]]
    with pytest.raises(BenchmarkError, match=f"seed {SEED}"):
        gap_benchmark(out, seed=SEED + 1, only=FIXED, log=lambda m: None)
    with pytest.raises(BenchmarkError, match="no such case"):
        gap_benchmark(out, only=["99_nothing"], log=lambda m: None)


def test_the_threshold_sweep_makes_the_verdicts_again_without_a_run(bench):
    from cosim.benchmark.sweep import FACTORS, SIGNIFICANCE, VERDICT, sweep

    out, s = bench
    result = sweep(out)
    assert result["cases"] == 3 and result["replayed_as_run"] == 3  # as run: as diagnosed
    assert len(result["rows"]) == len(FACTORS) * len(VERDICT + SIGNIFICANCE)
    assert result["as_run"]["top1"] == s["top1"]
    assert "| min_shrink | 1.2 |" in (out / "sweep.md").read_text()


def test_the_cases_cover_every_effect_three_times_and_follow_their_seed(tmp_path):
    book = load_book()
    specs = truth_specs(book, tmp_path)
    a, b, c = (make_cases(book, specs, seed) for seed in (1, 1, 2))
    assert [asdict(x) for x in a] == [asdict(x) for x in b] != [asdict(x) for x in c]
    assert len(a) >= 30
    assert {x.kind for x in a} == {"effect", "pair", "null", "outside", "leave_one_out"}
    for name in book["effects"]:
        assert sum(name in x.effects for x in a if x.kind in ("effect", "pair")) >= 3, name
    supply = next(x for x in a if x.effects == ["supply_torque_ripple"])
    assert supply.truth_sets["drive.sensor_offset_a"] * 37.0 == pytest.approx(
        supply.equivalent["drive.ripple_supply"])
    for x in a:  # nuisance: the truth's masses jittered, a load, noise, clock offsets
        assert "constants.body_mass" in x.truth_sets and 0 <= x.load <= 300
        assert 0.5e-6 <= x.noise_psd <= 2e-6 and all(0 <= o <= 0.3 for o in x.clock_offsets)
    # the ride without the effect keeps the nuisance's draws but derives from the nominal:
    # a heavier counterweight's mass is the balance's (cwt = car + balance x rated load), and
    # without it the counterweight is back at the nominal balance, 1/3 (a jittered mass
    # once kept the effect's counterweight in the ride that was meant to lack it)
    for x in (x for x in a if x.effects == ["counterweight_mass"]):
        balance, cwt = x.truth_sets["constants.balance"], x.truth_sets["hoisting.cwt_mass"]
        bare = x.without_sets["hoisting.cwt_mass"]
        assert "constants.balance" not in x.without_sets
        assert x.without_sets["constants.body_mass"] == x.truth_sets["constants.body_mass"]
        # both jittered by one factor (sd 0.7 %): their difference is the balance's, to 3 sd
        rated = load_spec(specs[x.elevator]).constants["rated_load"]
        assert cwt - bare == pytest.approx((balance - 1 / 3) * rated, rel=0.021)
    with pytest.raises(BenchmarkError, match="effects.yaml"):
        load_book(tmp_path)
    # pairs and leave-one-out cases name their elevator (where each effect is observable)
    assert {(x.kind, x.elevator) for x in a if x.effects == ["sensor_tilt"]} >= {
        ("leave_one_out", "E1")}
    text = (book["_dir"] / "effects.yaml").read_text()
    (tmp_path / "effects.yaml").write_text(text.replace(
        "{effects: [sheave_eccentricity, floor_mode], elevator: E1}",
        "{effects: [sheave_eccentricity, floor_mode], elevator: E7}"))
    with pytest.raises(BenchmarkError, match=r"pairs: .*elevator: one of E1, E3"):
        load_book(tmp_path)


def _case(kind="effect", effects=("slot_torque_ripple",), equivalent=None, where=None):
    from cosim.benchmark.cases import Case

    return Case("x", kind, "E1", list(effects), {}, equivalent or {"drive.ripple_slot": 20.0},
                0.0, 1e-6, [0.0, 0.0], [1, 2], [], where or {})


def _result(causes, params=None, sigma=None, shrink=0.9, where=()):
    from cosim.diagnosis.result import DiagnosisResult

    chosen = {"effects": causes, "parameters": params or {}, "sigma": sigma or {},
              "held_shrink": shrink} if causes else None
    return DiagnosisResult(["fit"], ["held"], False, 1, 1, 1, 1, 30.0, 1.0, 30.0, 1.0, 9.0,
                           list(where), [], "explained" if causes else "no significant gap",
                           list(causes), chosen)


def test_the_scores_do_not_flatter():
    """A miss counts: its held-out shrink is 0 (not left out of the median), and its truth
    parameters are outside 2 sd (not dropped); so is a parameter a confusable twin was
    fitted in place of. A band localises only where it holds the true frequency."""
    from cosim.benchmark.score import headline, score, summarise
    from cosim.diagnosis.catalogue import load_catalogue

    cat = load_catalogue()
    right = score(_case(), _result(["slot_torque_ripple"], {"drive.ripple_slot": 21.0},
                                   {"drive.ripple_slot": 1.0}), cat)
    assert right["top1"] and right["within_2sd"] and right["z"] == {"drive.ripple_slot": 1.0}
    assert right["held_shrink"] == 0.9
    twin = score(_case(), _result(["supply_torque_ripple"], {"drive.ripple_supply": 21.0},
                                  {"drive.ripple_supply": 1.0}), cat)
    assert twin["top1"]  # right by class (the catalogue calls them confusable) ...
    assert twin["within_2sd"] is False and math.isinf(twin["z"]["drive.ripple_slot"])
    miss = score(_case(), _result([]), cat)
    assert miss["top1"] is False and miss["held_shrink"] == 0.0 and miss["within_2sd"] is False
    rows = [{**r, "seconds": 1.0} for r in (right, twin, miss)]
    s = summarise(rows)
    assert s["median_held_shrink"] == pytest.approx(0.9)  # 0.9, 0.9 and the miss's 0
    assert s["parameters_within_1sd"] == pytest.approx(1 / 3)
    assert s["parameters_within_2sd"] == pytest.approx(1 / 3)
    s["seed"], s["code"] = 1, "abc"  # the cases a resume kept from other code: said, counted
    assert "MIXED" not in headline({**s, **summarise([{**r, "code": "abc"} for r in rows])})
    mixed = summarise([{**r, "code": c} for r, c in zip(rows, ("abc", "abc", "old"))])
    assert mixed["code_versions"] == {"abc": 2, "old": 1}
    assert "MIXED CODE: 2 cases on abc, 1 cases on old" in headline({**s, **mixed})
    at = {"channels": ["acc_z"], "frequency": 13.65}
    for band, ok in (("band_12.5Hz", True), ("band_16Hz", False), ("band_10Hz", False)):
        place = [{"where": ["fit", "acc_z", "constant_speed", band]}]
        r = score(_case("outside", [], {}, at), _result([], where=place), cat)
        assert r["localised"] is ok, band


def test_a_pair_asks_for_the_effects_the_truth_shows(tmp_path):
    """A pair whose second effect the truth's rides do not show beside the first (its
    truth-side observability below the bar) is right where the shown one is named, alone
    or with the hidden one, and scored on the shown one's parameters; naming the hidden
    one alone is a miss. Where both or neither is shown alone, both must be named. The
    cases drawn carry, for each effect of a pair, the truth without it: the other effect's
    parameters and the nuisance of the case."""
    from cosim.benchmark.score import score
    from cosim.diagnosis.catalogue import load_catalogue

    cat = load_catalogue()
    effs = ("slot_torque_ripple", "rail_misalignment")
    eq = {"drive.ripple_slot": 20.0, "car.rail_scale_x": 1.6, "car.rail_scale_y": 0.9}
    pair = _case("pair", effs, eq)
    hidden = {"slot_torque_ripple": 80.0, "rail_misalignment": 0.4}
    slot = _result(["slot_torque_ripple"], {"drive.ripple_slot": 21.0},
                   {"drive.ripple_slot": 1.0})
    r = score(pair, slot, cat, hidden)
    assert r["top1"] and r["expected"] == ["slot_torque_ripple"]
    assert r["z"] == {"drive.ripple_slot": 1.0} and r["within_2sd"]
    both = _result(list(effs), {**eq, "drive.ripple_slot": 21.0},
                   {p: 1.0 for p in eq})
    assert score(pair, both, cat, hidden)["top1"]
    rails = _result(["rail_misalignment"], {"car.rail_scale_x": 1.6, "car.rail_scale_y": 0.9},
                    {"car.rail_scale_x": 0.1, "car.rail_scale_y": 0.1})
    assert not score(pair, rails, cat, hidden)["top1"]
    for shown in ({"slot_torque_ripple": 80.0, "rail_misalignment": 3.0}, {}, None,
                  {"slot_torque_ripple": 0.5, "rail_misalignment": 0.4}):
        r = score(pair, slot, cat, shown)
        assert not r["top1"] and "expected" not in r and math.isinf(r["z"]["car.rail_scale_x"])
    book = load_book()
    cases = make_cases(book, truth_specs(book, tmp_path), 12345)
    for c in (c for c in cases if c.kind == "pair"):
        assert set(c.partial_sets) == set(c.effects)
        for e, sets in c.partial_sets.items():
            other = [o for o in c.effects if o != e][0]
            mine, theirs = (set(book["effects"][n]["truth"]) for n in (e, other))
            assert theirs <= set(sets) and not (mine - theirs) & set(sets), (c.id, e)
            assert {k: v for k, v in sets.items() if k not in theirs | mine} == {
                k: v for k, v in c.without_sets.items() if k not in theirs | mine}
    assert not any(c.partial_sets for c in cases if c.kind != "pair")


def test_the_truth_side_observability_grows_with_the_effect_and_is_nil_without():
    """Rides of known content: a 10 Hz vertical line of growing amplitude on a noisy S-curve
    ride, against the same ride without it (same noise) and three other noise draws:
    nothing for no line, then growing with the line's size, past the bar (p < 0.001) for a
    line above its band's noise and below it for one under it."""
    import numpy as np

    from cosim.benchmark.observability import OBSERVABLE, observability
    from cosim.rides.recording import Ride

    def ride(line, seed):
        t = np.arange(0, 30, 1 / 200.0)
        rng = np.random.default_rng(seed)
        acc = np.interp(t, [0, 2, 3, 5, 6, 22, 23, 25, 26, 30],
                        [0, 0, 0.5, 0.5, 0, 0, -0.5, -0.5, 0, 0])
        z = acc + 0.02 * rng.standard_normal(len(t)) + line * np.sin(2 * np.pi * 10 * t)
        lat = {a: 0.01 * rng.standard_normal(len(t)) for a in ("acc_x", "acc_y")}
        return Ride(t, {**lat, "acc_z": z}, "up", f"line {line}")

    without, others = ride(0.0, 1), [ride(0.0, s) for s in (2, 3, 4)]
    got = [observability(ride(a, 1), without, others) for a in (0.0, 0.001, 0.02, 0.08)]
    assert got[0] == 0.0
    assert got[1] < got[2] < got[3]
    # the 0.02 line (0.014 m/s² RMS) stands well above its band's noise (0.02 m/s² white at
    # 200 Hz: 0.003 in the third-octave at 10 Hz): observable; 0.001 sits under it
    assert got[1] < OBSERVABLE < got[2]
