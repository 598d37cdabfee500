"""The grouped significance test against Monte Carlo (no simulation): its p follows the
exact null of correlated features, a null residual passes about as often as the false-alarm
rate says, a gap in three of 200 features that J averages away is caught, and the
tolerance draws' signs estimate a feature's tolerance variance better than random signs."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.stats import chi2

from cosim.diagnosis.nominal import sign_design
from cosim.diagnosis.residual import Residual
from cosim.diagnosis.significance import every_group, group_test, strongest


def _correlated(rng, noise, tol, draws):
    """Draws of features with variance 1 each: a diagonal noise part and the tolerance
    draws' outer products (the null `group_test` assumes)."""
    k = tol.shape[0]
    e = rng.standard_normal((draws, tol.shape[1])) * np.sqrt(noise)[None, :]
    return e + rng.standard_normal((draws, k)) @ tol / np.sqrt(k)


@pytest.mark.parametrize("shares", [(0.9, 0.1), (0.2, 0.8), (0.5, 0.5)])
def test_a_groups_p_follows_the_null_of_correlated_features(shares):
    """Six features, their tolerance part from four draws pointing one way or several: the
    share of null sums beyond the p = 0.01 and 0.001 points is that (Satterthwaite's two
    moments; a binomial 3 sd for 40000 draws, and 30 % for the tail's approximation)."""
    rng = np.random.default_rng(5)
    n, k = 6, 4
    tol = rng.standard_normal((k, n))
    tol *= np.sqrt(shares[1] / np.mean(tol ** 2, axis=0))[None, :]  # mean square: the share
    noise = 1.0 - np.mean(tol ** 2, axis=0)
    z = _correlated(rng, noise, tol, 40000)
    _, c, nu, _ = group_test(z[0], tol, noise)  # the null's c and nu: the same for every z
    p = chi2.sf(np.sum(z ** 2, axis=1) / c, nu)
    for level in (0.01, 0.001):
        sd = np.sqrt(level * (1 - level) / len(p))
        assert abs(np.mean(p < level) - level) < 3 * sd + 0.3 * level, (level, np.mean(p < level))


def _keys():
    """A recording's 200 features as the gap names them: three channels, phases, bands."""
    keys = [("rec", ch, ph, f"band_{b}Hz") for ch in ("acc_x", "acc_y", "acc_z")
            for ph in ("constant_speed", "deceleration") for b in range(30)]
    keys += [("rec", "acc_z", ph, m) for ph in ("jerk_in", "jerk_out") for m in ("p2p", "a95")]
    keys += [("rec", "motor_torque", ph, "level") for ph in
             ("constant_acceleration", "constant_speed", "deceleration")]
    return keys + [("rec", "motor_torque", "ride", "rms_difference")] + [
        ("rec", "acc_z", "moving", f"travel_{b}/m") for b in range(13)]


def test_a_null_passes_at_the_false_alarm_rate_and_a_concentrated_gap_is_caught():
    rng = np.random.default_rng(11)
    keys = _keys()
    n = len(keys)
    torque = np.array([k[1] == "motor_torque" for k in keys])
    tol = np.zeros((4, n))
    tol[:, torque] = 0.8 * rng.choice([-1.0, 1.0], size=(4, 1))  # the masses: all together
    noise = 1.0 - np.mean(tol ** 2, axis=0)
    white = np.ones(n)
    draws = [Residual(keys, t, np.ones(n)) for t in tol]
    passed = 0
    for z in _correlated(rng, noise, tol, 400):
        passed += strongest(every_group(Residual(keys, z, np.ones(n)), white, draws), 0.02)[0]
    assert passed <= 8 + 3 * np.sqrt(8), passed  # a false-alarm rate of 0.02 at most
    # the torque's four features 5 sd off, the rest noise: J = mean square about 1.4
    z = _correlated(rng, noise, tol, 1)[0] + 5.0 * torque
    assert np.mean(z ** 2) < 1.6
    found, best = strongest(every_group(Residual(keys, z, np.ones(n)), white, draws), 0.001)
    assert found and best.group[1] == "motor_torque", best
    # one band lifted 4 sd in both phases it has: the measure across phases catches it
    z = _correlated(rng, noise, tol, 1)[0]
    band = np.array([k[1] == "acc_y" and k[3] == "band_12Hz" for k in keys])
    found, best = strongest(every_group(Residual(keys, z + 4.5 * band, np.ones(n)), white, draws),
                            0.001)
    assert found and best.group == ("rec", "acc_y", "band_12Hz"), best


def test_orthogonal_tolerance_signs_estimate_the_variance_better_than_random_ones():
    """A feature moved by three of the eight tolerances (the car's masses and the
    counterweight's move the torque), linearly: the mean square of its change over four
    designed draws as an estimate of the sum of squares, against four random-sign draws
    and the two random ones before, over many seeds: all unbiased, the designed one never
    counts a pair twice (two random draws aligned the three masses in every case)."""
    rng = np.random.default_rng(3)
    est = {"design": [], "random4": [], "random2": []}
    for seed in range(2000):
        a = np.zeros(8)
        a[rng.choice(8, 3, replace=False)] = rng.standard_normal(3)
        truth = float(np.sum(a ** 2))
        s = sign_design(8, 4, seed)
        assert len({tuple(c) for c in s.T * s[0][:, None]}) == 8  # no column repeats
        est["design"].append(np.mean((s @ a) ** 2) / truth - 1)
        for k in (4, 2):
            est[f"random{k}"].append(np.mean((rng.choice([-1.0, 1.0], (k, 8)) @ a) ** 2)
                                     / truth - 1)
    err = {k: np.sqrt(np.mean(np.square(v))) for k, v in est.items()}
    assert all(abs(np.mean(v)) < 0.05 for v in est.values()), err
    assert err["design"] < 0.8 * err["random4"] and err["random4"] < 0.8 * err["random2"], err
    # the worst: four random signs can triple a feature's variance, the design double it
    assert max(est["design"]) <= 1.0 + 1e-9 < max(est["random4"]), err


def test_two_rides_are_tested_together_draw_by_draw():
    """The fitting and the held-out recording joined: a channel over both rides is a group
    of its own, and a joined tolerance draw is the same draw in both rides."""
    from cosim.diagnosis.significance import families, joined

    keys = _keys()
    n = len(keys)
    fit = Residual([("fit", *k[1:]) for k in keys], np.zeros(n), np.ones(n))
    held = Residual([("held", *k[1:]) for k in keys], np.ones(n), np.ones(n))
    draws = [Residual(fit.keys, np.full(n, 0.1 * k), np.ones(n)) for k in range(4)]
    h_draws = [Residual(held.keys, np.full(n, 0.2 * k), np.ones(n)) for k in range(4)]
    r, white, tol = joined([(fit, np.ones(n), draws), (held, 2 * np.ones(n), h_draws)])
    assert len(r.keys) == 2 * n and white[n] == 2.0 and len(tol) == 4
    assert tol[3].values[0] == pytest.approx(0.3) and tol[3].values[n] == pytest.approx(0.6)
    groups = families(r.keys)
    assert len(groups[("rides", "motor_torque", "level")]) == 6
    assert ("rides", "acc_z") in groups and ("rides", "acc_z") not in families(fit.keys)


def test_a_measure_over_both_rides_is_tested_across_the_tolerances_patterns():
    """The torque's three levels going down and coming back (six features), tolerances in
    two patterns: an imbalance (every level of both rides alike) and an inertia (the
    accelerating and the braking levels opposite), each a third of the variance. The
    Mahalanobis p of null draws follows its null (the share beyond 0.01 and 0.001, 3 sd of
    a binomial and 30 % for the draws' finite count); a friction of 1.5 sd per level (one
    way going down, the other coming up) is caught at p < 1e-6, where the sum of squares
    leaves it at 1e-3 or more."""
    from cosim.diagnosis.significance import mahalanobis

    rng = np.random.default_rng(7)
    imbalance = np.full(6, 1.0)
    inertia = np.array([1.0, 0.0, -1.0, 1.0, 0.0, -1.0])
    tol = sign_design(2, 4, 1) @ np.vstack([imbalance, inertia])  # four draws of both
    tol *= np.sqrt((2 / 3) / np.mean(tol ** 2, axis=0))[None, :]
    noise = 1.0 - np.mean(tol ** 2, axis=0)
    z = _correlated(rng, noise, tol, 40000)
    p = np.array([mahalanobis(x, tol, noise)[3] for x in z])
    for level in (0.01, 0.001):
        sd = np.sqrt(level * (1 - level) / len(p))
        assert abs(np.mean(p < level) - level) < 3 * sd + 0.3 * level, (level, np.mean(p < level))
    friction = 1.5 * np.array([1.0, 1.0, 1.0, -1.0, -1.0, -1.0])
    assert mahalanobis(friction, tol, noise)[3] < 1e-6
    assert group_test(friction, tol, noise)[3] > 1e-3


def test_the_screening_probes_only_effects_that_can_show_where_the_gap_lies():
    """A gap in one band of acc_y (4.5 sd in both its phases, the rest noise): acc_y carries
    it, so the lateral effects are probed and the vertical ones (the catalogue's channels
    of each) left out, with a line in the log; a null residual names no channel, and every
    effect is probed (the gap, if any, is the recording's as a whole)."""
    from types import SimpleNamespace

    from cosim.diagnosis.catalogue import Effect, load_catalogue
    from cosim.diagnosis.screening import by_channel, gapped_channels
    from cosim.diagnosis.thresholds import THRESHOLDS

    rng = np.random.default_rng(7)
    keys = _keys()
    n = len(keys)
    draws = [Residual(keys, 0.3 * rng.standard_normal(n), np.ones(n)) for _ in range(4)]
    band = np.array([k[1] == "acc_y" and k[3] == "band_12Hz" for k in keys])
    z = 0.8 * rng.standard_normal(n)
    base = SimpleNamespace(r0=Residual(keys, z + 4.5 * band, np.ones(n)), white=np.ones(n),
                           tol_fit=draws)
    assert gapped_channels(base, THRESHOLDS) == {"acc_y"}
    cat = load_catalogue()
    names = ["rail_misalignment", "sensor_tilt", "floor_mode", "slot_torque_ripple",
             "counterweight_mass", "roller_preload"]
    effects = [Effect(x, {}, 0.0, 1.0) for x in names]
    log: list[str] = []
    kept = [e.name for e in by_channel(effects, cat, base, THRESHOLDS, log)]
    assert kept == ["rail_misalignment", "sensor_tilt", "roller_preload"]
    assert "floor_mode, slot_torque_ripple, counterweight_mass" in log[0]
    null = SimpleNamespace(r0=Residual(keys, z, np.ones(n)), white=np.ones(n), tol_fit=draws)
    assert gapped_channels(null, THRESHOLDS) is None
    assert len(by_channel(effects, cat, null, THRESHOLDS, [])) == len(effects)


def test_a_rail_height_is_fitted_only_for_a_lateral_gap_a_moving_car_makes():
    """A tilted sensor's gap (the lateral mean at standstill, 12 sd) names no lateral axis
    for the rail step's position fit (a step the car passes cannot move a parked car's
    mean); acc_y's bands at constant speed lifted 3 sd each (a step's ringing) do."""
    from types import SimpleNamespace

    from cosim.diagnosis.position import lateral_axis
    from cosim.diagnosis.thresholds import THRESHOLDS

    rng = np.random.default_rng(8)
    keys = _keys() + [("rec", ch, "standstill_before", "mean") for ch in ("acc_x", "acc_y")]
    n = len(keys)
    draws = [Residual(keys, 0.3 * rng.standard_normal(n), np.ones(n)) for _ in range(4)]
    z = 0.8 * rng.standard_normal(n)
    mean = np.array([k[3] == "mean" for k in keys])
    bands = np.array([k[1] == "acc_y" and k[2] == "constant_speed" for k in keys])
    for lift, axis in ((12.0 * mean, None), (3.0 * bands, "acc_y")):
        base = SimpleNamespace(r0=Residual(keys, z + lift, np.ones(n)), white=np.ones(n),
                               tol_fit=draws)
        assert lateral_axis(base, THRESHOLDS) == axis
