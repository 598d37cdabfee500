"""The verdict on candidates made by hand (no simulation): a cause is named only where the
held-out rides confirm it; confusable twins that the held-out rides cannot tell apart are
named together, the one with fewer parameters first; a pair must beat its first effect
alone; a cause that leaves a feature it moves far off is not named."""

from __future__ import annotations

import numpy as np

from cosim.diagnosis.nominal import Baseline
from cosim.diagnosis.residual import Residual
from cosim.diagnosis.result import Candidate
from cosim.diagnosis.verdict import verdict

CATALOGUE = {"slot": {"confusable": {"supply": "its 2nd harmonic sits near the slots"}},
             "supply": {}, "tilt": {}}


def _base(j0: float = 10.0, floor: float = 1.0, n: int = 100) -> Baseline:
    """A baseline of n features each sqrt(j0) scatters off (J = j0), floors of 1."""
    r = Residual([("f", i) for i in range(n)], np.full(n, np.sqrt(j0)), np.ones(n))
    white = np.ones(n)
    return Baseline(r, r, white, white, floor, floor, 1.0, 1.0, [])


def _cand(effects, fit_j, held_j, sets=None, z=0.0) -> Candidate:
    sets = sets or {f"{e}.a": 1.0 for e in effects}
    return Candidate(tuple(effects), sets, {e: 1.0 for e in effects},
                     {p: 0.1 for p in sets}, fit_gap=1.0, fit_j=fit_j, held_gaps=[1.0],
                     held_j=held_j, held_z=z)


def test_a_cause_the_held_out_rides_confirm_is_named():
    v = verdict([_cand(["tilt"], 1.5, 1.6)], _base(), [], CATALOGUE)
    assert v["verdict"] == "tilt" and v["chosen"]["held_shrink"] > 0.9


def test_a_fit_the_held_out_rides_do_not_confirm_is_unexplained():
    v = verdict([_cand(["tilt"], 1.5, 8.0)], _base(), [], CATALOGUE)  # held out: 22 %
    assert v["verdict"] == "unexplained" and v["causes"] == []


def test_confusable_twins_are_named_together_fewer_parameters_first():
    slot = _cand(["slot"], 1.4, 1.52)
    supply = _cand(["supply"], 1.3, 1.5, {"supply.a": 1.0, "supply.b": 2.0})
    v = verdict([supply, slot], _base(), [], CATALOGUE)
    assert v["verdict"] == "slot or supply" and v["chosen"]["effects"] == ["slot"]


def test_a_pair_must_beat_its_first_effect_alone():
    single, pair = _cand(["tilt"], 2.0, 1.3), _cand(["tilt", "slot"], 1.2, 1.25)
    assert verdict([pair, single], _base(), [], CATALOGUE)["verdict"] == "tilt"
    better = _cand(["tilt", "slot"], 1.1, 1.0)
    assert verdict([better, _cand(["tilt"], 3.0, 4.0)], _base(), [], CATALOGUE)["verdict"] \
        == "tilt + slot"


def test_a_cause_that_leaves_a_feature_it_moves_far_off_is_not_named():
    v = verdict([_cand(["tilt"], 2.5, 3.5, z=8.0)], _base(), [], CATALOGUE)  # 72 % held out
    assert v["verdict"] == "unexplained"
    assert verdict([_cand(["tilt"], 1.2, 1.5, z=8.0)], _base(), [], CATALOGUE)["verdict"] == \
        "tilt"  # unless it closes 90 % or more


def test_a_verdict_made_again_from_diagnosis_json_moves_with_its_threshold():
    """`cosim gap-benchmark --sweep` makes verdicts again from what a diagnosis kept: a
    candidate closing 45 % of the held-out excess J is named at min_shrink 0.4 and not at
    1.2 x; a stricter significance turns the diagnosis to "no significant gap"."""
    from dataclasses import replace

    from cosim.benchmark.sweep import replay
    from cosim.diagnosis.result import DiagnosisResult
    from cosim.diagnosis.thresholds import THRESHOLDS

    cand = _cand(["tilt"], 5.5, 5.95)  # shrinks 0.5 fitted and 0.45 held out from J 10
    base = _base()
    v = verdict([cand], base, [], CATALOGUE)
    result = DiagnosisResult(
        ["fit"], ["held"], False, 2.0, 1.0, 2.0, 1.0, base.j0, 1.0, base.h_j0, 1.0, 3.0, [],
        [], verdict=v["verdict"], causes=v["causes"], chosen=v["chosen"],
        candidates=v["candidates"], held_features=100,
        significance={"p": 1e-9, "groups": 300})
    assert result.verdict == "tilt"
    again = DiagnosisResult.from_json(result.to_json())
    assert replay(again, THRESHOLDS, CATALOGUE).verdict == "tilt"
    stricter = replace(THRESHOLDS, min_shrink=1.2 * THRESHOLDS.min_shrink)
    assert replay(again, stricter, CATALOGUE).verdict == "unexplained"
    # G at 2 floors passes `significant` (1.3) but not 2.4; the group test's p does not
    tight = replace(THRESHOLDS, significant=2.4, false_alarm=1e-12)
    assert replay(again, tight, CATALOGUE).verdict == "no significant gap"
    assert replay(again, replace(THRESHOLDS, significant=2.4), CATALOGUE).verdict == "tilt"


def test_a_nominal_run_that_fails_stops_the_diagnosis_with_its_error():
    """A nominal ride the model cannot run (here a stand-in for the pool of simulations)
    ends the diagnosis with one line that carries the run's own error, not an
    AttributeError from the sensor-noise estimate that needs the ride."""
    from types import SimpleNamespace

    import pytest

    from cosim.diagnosis.nominal import nominal
    from cosim.diagnosis.thresholds import THRESHOLDS
    from cosim.errors import DiagnoseError

    sims = SimpleNamespace(errors=["CheckError: spec.yaml: components.car.fmu: not built"])
    sims.rides = lambda jobs: [None for _ in jobs]
    rec = SimpleNamespace(label="fit1", ride=None)
    runs = SimpleNamespace(fits=[rec], holds=[rec], seed=1, t=THRESHOLDS, sims=sims)
    with pytest.raises(DiagnoseError, match="does not run these rides: CheckError: spec"):
        nominal(runs, {})


def test_a_cause_must_close_the_group_that_made_the_gap_significant():
    """A fit that closes J (94 % held out) but leaves the group of features that made the
    gap significant as far beyond its null as before is not named; one that closes that
    group too is. The group's shrink: its excess over the null mean, c nu, before and after
    (a sum of squares of 60 over a null of 6 features, brought to 15: (60 - 15) / 54)."""
    import math

    import pytest

    from cosim.diagnosis.significance import Test, group_shrink

    before = Test("rides", ("motor_torque", "level"), 6, 60.0, 1.0, 6.0, 1e-10)
    after = [Test("rides", ("motor_torque", "level"), 6, 15.0, 1.0, 6.0, 0.02),
             Test("channel", ("fit", "acc_z"), 50, 500.0, 1.0, 50.0, 0.0)]
    assert group_shrink(before, after) == pytest.approx(45 / 54)
    assert group_shrink(before, after[1:]) != group_shrink(before, after[1:])  # nan: absent
    assert group_shrink(before, [Test("rides", ("motor_torque", "level"), 6, 3.0, 1.0, 6.0,
                                      0.9)]) == 1.0  # back within the null: closed
    left = _cand(["tilt"], 1.5, 1.6)
    left.group_shrink = 0.05
    assert verdict([left], _base(), [], CATALOGUE)["verdict"] == "unexplained"
    closed = _cand(["tilt"], 1.5, 1.6)
    closed.group_shrink = 45 / 54
    assert verdict([closed], _base(), [], CATALOGUE)["verdict"] == "tilt"
    assert math.isnan(_cand(["tilt"], 1.5, 1.6).group_shrink)  # no group: J decides
