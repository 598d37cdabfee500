"""The study's trend table judges by size, not only by sign (issue: the thesis' trends)."""

from __future__ import annotations

import numpy as np
import pytest

from cosim.studies.report import STATEMENTS, judge, statements, trends

pd = pytest.importorskip("pandas")


@pytest.mark.parametrize("kind, target, before, after, verdict", [
    ("sign", -1, 20.0, 15.0, "agree"),
    ("sign", -1, 20.0, 25.0, "disagree"),
    ("sign", -1, 20.0, 19.5, "within noise"),  # 0.5 mg against a 1 mg spread
    ("ratio", 2.5, 10.0, 25.0, "agree"),
    ("ratio", 2.5, 10.0, 37.0, "agree"),  # 3.7x: within 1.5x of 2.5
    ("ratio", 2.5, 10.0, 40.0, "disagree"),  # 4x: beyond 3.75
    ("ratio", 2.5, 10.0, 16.0, "disagree"),  # 1.6x: below 1.67
    ("at_least", (-1, 0.5), 20.0, 10.0, "agree"),  # -50 %
    ("at_least", (-1, 0.5), 20.0, 13.0, "agree"),  # -35 %: at least 50 % / 1.5
    ("at_least", (-1, 0.5), 20.0, 16.6, "disagree"),  # -17 %: the sign alone
    ("delta", -28.5, 60.0, 40.0, "agree"),  # -20 mg: within 1.5x of -28.5
    ("delta", -28.5, 60.0, 55.0, "disagree"),  # -5 mg: the sign alone
    ("delta", -10.0, 30.0, 28.6, "disagree"),  # -1.4 mg, beyond a 1 mg spread: too small
    ("within", 1.0, 20.0, 19.5, "agree"),
    ("within", 1.0, 20.0, 17.0, "disagree"),
    ("unchanged", None, 20.0, 20.4, "agree"),
    ("unchanged", None, 20.0, 23.0, "disagree"),
])
def test_each_rule(kind, target, before, after, verdict):
    assert judge(kind, target, before, after, threshold=1.0)[0] == verdict


def test_the_table_from_a_study(tmp_path):
    """A study table of known p2p: E1's speed trends by size, the 50 % balance the lowest,
    roller against sliding shoes by sign, the spread from the default case's seeds."""
    rows = []

    def ride(base, case, seed, x, y, z, accel=None):
        row = {"base": base, "case": case, "seed": seed, "direction": "down", "status": "ok",
               "p2p_acc_x_constant_speed_mg": x, "p2p_acc_y_constant_speed_mg": y,
               "p2p_acc_z_constant_speed_mg": z}
        row["p2p_acc_z_acceleration_mg"] = accel if accel is not None else z
        rows.append(row)

    for seed, dz in ((1, 0.0), (2, 0.4), (3, -0.4)):  # the spread: sd 0.4 -> 0.5 mg floor
        ride("E1", "default", seed, 10.0, 8.0, 20.0 + dz, accel=60.0)
        ride("E2", "default", seed, 12.0, 6.0, 15.0 + dz)
    ride("E1", "speed_0.63", 1, 4.0, 6.6, 19.0)      # x -60 % agree; y -17 % disagree
    ride("E1", "speed_1.75", 1, 26.0, 30.0, 21.0)    # x 2.6x agree; y 3.75x agree (edge)
    ride("E1", "balance_40", 1, 10.0, 8.0, 18.0)
    ride("E1", "balance_50", 1, 10.2, 8.1, 16.0)     # least z by 2 mg; lateral unchanged
    ride("E1", "acceleration_0.3", 1, 10, 8, 20, accel=35.0)  # -25 mg against -28.5: agree
    ride("E2", "load_315", 1, 12.0, 6.0, 13.0)       # sliding: least z near half load ...
    ride("E2", "load_630", 1, 12.0, 6.0, 14.5)       # ... by 1.5 mg (2 x 0.5 mg floor: 1)
    got = {(r["trend"], r["elevator"], r["axis"]): r["verdict"] for r in trends(
        pd.DataFrame(rows))}
    assert got[("speed 1 -> 0.63 m/s: lateral p2p -50 % or more", "E1", "acc_x")] == "agree"
    assert got[("speed 1 -> 0.63 m/s: lateral p2p -50 % or more", "E1", "acc_y")] == \
        "disagree"
    assert got[("speed 1 -> 1.75 m/s: lateral about 2.5x", "E1", "acc_x")] == "agree"
    assert got[("speed 1 -> 1.75 m/s: lateral about 2.5x", "E1", "acc_y")] == "agree"
    assert got[("balancing 50 %: least vertical p2p", "E1", "acc_z")] == "agree"
    assert got[("more load, sliding shoes: least vertical p2p near half load", "E2",
                "acc_z")] == "agree"
    assert ("more load, sliding shoes: least vertical p2p near half load", "E1",
            "acc_z") not in got  # roller shoes: the load's own statement
    assert got[("balancing 50 %: lateral unchanged", "E1", "acc_x")] == "agree"
    assert got[("acceleration 0.5 -> 0.3 m/s²: acceleration-phase peak falls", "E1",
                "acc_z")] == "agree"
    assert got[("roller -> sliding shoes (4.1.3)", "E1 -> E2", "acc_x")] == "agree"
    assert got[("roller -> sliding shoes (4.1.3)", "E1 -> E2", "acc_y")] == "agree"
    assert got[("roller -> sliding shoes (4.1.3)", "E1 -> E2", "acc_z")] == "agree"
    # the statements: every row of its trends must agree; the study above has no rope,
    # travel, chain or load-on-rollers cases
    said = {r["statement"]: r for r in statements(trends(pd.DataFrame(rows)))}
    assert len(said) == len(STATEMENTS) == 10
    assert said["balance 50 %: least vertical, lateral unchanged"]["verdict"] == "agree"
    assert said["balance 50 %: least vertical, lateral unchanged"]["rows"] == 3  # z, x, y
    low = said["speed 1 -> 0.63 m/s: lateral -50 % or more"]
    assert (low["verdict"], low["agree"], low["rows"], low["failing"]) == (
        "disagree", 1, 2, ["E1 acc_y"])
    assert said["4 -> 6 ropes (E3): vertical about -10 mg, lateral under 1 mg"][
        "verdict"] == "not run"
    named = {t for names in STATEMENTS.values() for t in names}
    assert {r["trend"] for r in trends(pd.DataFrame(rows))} <= named  # no row left out


def test_seeds_of_both_cases_pair_and_test_the_change():
    """With three seeds a case (common random numbers), a change is the mean of the paired
    differences and counts by a paired t-test at 95 %: a -3 mg change on every seed counts
    though the levels spread over 8 mg (the level's rule would call it noise); a change of
    -3 mg on average whose seeds scatter from +2 to -8 mg does not (t(0.975, 2) = 4.30:
    5 mg sd / sqrt 3 x 4.30 = 12.4 mg)."""
    rows = []

    def ride(base, case, seed, x):
        rows.append({"base": base, "case": case, "seed": seed, "direction": "down",
                     "status": "ok", "p2p_acc_x_constant_speed_mg": x,
                     "p2p_acc_y_constant_speed_mg": 5.0, "p2p_acc_z_constant_speed_mg": 20.0})

    for seed, level in ((1, 10.0), (2, 14.0), (3, 18.0)):
        ride("E1", "default", seed, level)
        ride("E1", "load_630", seed, level - 3.0)
        ride("E3", "default", seed, level)
        ride("E3", "load_630", seed, level + {1: 2.0, 2: -3.0, 3: -8.0}[seed])
    got = {(r["elevator"], r["axis"]): r for r in trends(pd.DataFrame(rows))
           if r["trend"].startswith("more load")}
    e1, e3 = got[("E1", "acc_x")], got[("E3", "acc_x")]
    assert e1["verdict"] == "agree" and e1["seeds"] == 3
    assert e1["change_mg"] == pytest.approx(-3.0) and e1["threshold_mg"] == pytest.approx(
        4.303 * 0.5 / 3 ** 0.5, rel=1e-3)  # the differences' sd at its 0.5 mg floor
    assert e3["verdict"] == "within noise" and e3["change_mg"] == pytest.approx(-3.0)
    assert e3["threshold_mg"] == pytest.approx(4.303 * 5.0 / 3 ** 0.5, rel=1e-3)


def test_down_and_up_rides_are_pairs_of_their_own():
    """Each direction has its own seeds (cosim.studies.spec): a trend pairs the rides by
    (direction, seed), so three seeds down and three up are six pairs, t(0.975, 5) = 2.571;
    a pair whose direction the other case lacks does not count."""
    rows = []
    for direction, seeds in (("down", (1, 2, 3)), ("up", (4, 5, 6))):
        for seed in seeds:
            d = {1: -2.0, 2: -4.0, 3: -3.0, 4: -3.5, 5: -2.5, 6: -3.0}[seed]
            for case, x in (("default", 10.0 + seed), ("load_630", 10.0 + seed + d)):
                rows.append({"base": "E1", "case": case, "seed": seed, "direction": direction,
                             "status": "ok", "p2p_acc_x_constant_speed_mg": x,
                             "p2p_acc_y_constant_speed_mg": 5.0,
                             "p2p_acc_z_constant_speed_mg": 20.0})
    rows.append({**rows[-1], "seed": 7})  # load_630 up on seed 7: the default lacks it
    got = next(r for r in trends(pd.DataFrame(rows))
               if r["trend"].startswith("more load") and r["axis"] == "acc_x")
    diffs = [-2.0, -4.0, -3.0, -3.5, -2.5, -3.0]
    sd = float(np.std(diffs, ddof=1))
    assert got["seeds"] == 6 and got["change_mg"] == pytest.approx(np.mean(diffs))
    assert got["threshold_mg"] == pytest.approx(2.5706 * max(sd, 0.5) / 6 ** 0.5, rel=1e-4)
