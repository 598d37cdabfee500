"""The thesis' load cases and `cosim thesis-check`: the load curve against eqs. (12)-(15), the
sag against the static series stiffness, the buffer runs (brakes, torque cut), and every
thesis row with our value, the predicted ones within their tolerances. One thesis check runs
for the module (about 1 min); the load-case tests read its runs."""

from __future__ import annotations

import json
import shutil

import numpy as np
import pytest
import yaml
from elevator_helpers import SPECS, sampled

from cosim import load_spec, read_results
from cosim.elevator.loadcases import buffer_run, energy_balance, kinetic_energy
from cosim.elevator.thesis_check import RUNS, run_all, thesis_check

G = 9.81
# rows where our physics and the thesis' figure part, each with the words of its reason in
# the row's "why" (the note on issue #23 gives the runs)
DISAGREE = {
    "two pads: at most half the rebound of one (car, m/s)": "the pads change little",
    "counterweight velocity after impact, one pad": "the ropes slip over the braked sheave",
    "sheave speed after impact, one pad": "the ropes slip over the braked sheave",
    "rope held: car rebound, one pad": "the brake delays (assumed)",
}


@pytest.fixture(scope="module")
def check(tmp_path_factory):
    out = tmp_path_factory.mktemp("thesis_check")
    rows = thesis_check(out, progress=lambda _: None)
    return out, rows


def _run(check, name):
    return read_results(check[0] / "runs" / f"{name}.csv")


def test_load_curve_follows_eq12_and_the_hermite_blend(check):
    """m(mu) = m_c (3 mu - mu^3) / 2 over 0.2 s from 5 s, then m_c; from 15 s m_c H1(xi) with
    H1 = (2 - 3 xi + xi^3) / 4, xi from -1 to 1 over 0.2 s; sampled at every 1 ms."""
    t, m = sampled(_run(check, "sag_bounce"), "load.load_change")
    mu = np.clip((t - 5.0) / 0.2, 0.0, 1.0)
    xi = np.clip(-1.0 + 2.0 * (t - 15.0) / 0.2, -1.0, 1.0)
    expected = np.where(t < 15.0, 89.0 * (3 * mu - mu ** 3) / 2,
                        89.0 * (2 - 3 * xi + xi ** 3) / 4)
    np.testing.assert_allclose(m, expected, atol=1e-9)
    assert m[(t > 5.2) & (t < 15.0)].min() == pytest.approx(89.0)
    assert m[t > 15.2].max() == pytest.approx(0.0, abs=1e-9)


def test_sag_is_the_static_series_stiffness(check):
    """89 kg on the car at the lowest landing: the car floor sinks by F / R² over the car-side
    rope (EA x 0.6 over its length, in series with the hitch), F / R² over the mount (which the
    rope tension also pulls down) and F over the pads; within 5 %."""
    spec = load_spec(SPECS / "loadcases" / "sag_bounce.yaml")
    h, c = spec.components["hoisting"].parameters, spec.components["car"].parameters
    R = h["roping"]
    lc = R * (h["sheave_height"] - (c["initial_position"] - h["beam_offset"]))
    k_rope = 1.0 / (lc / (h["n_ropes"] * h["rope_EA"] * h["rope_factor"])
                    + 1.0 / h["hitch_stiffness"])
    force = 89.0 * G
    sag = force * (1.0 / (R * R * k_rope) + 1.0 / (R * R * h["mount_stiffness"])
                   + 1.0 / c["pad_stiffness"])
    row = next(r for r in check[1] if r.quantity == "sag, simulated")
    assert row.ours == pytest.approx(1e3 * sag, rel=0.05)
    assert 1.5 < row.ours < 2.4  # the thesis: 2.24 mm simulated, < 2.4 mm measured


def test_buffer_runs_cut_the_torque_and_slip_passes_the_counterweights_snatch(check):
    """Two pads stop the sheave sooner and hold its reverse turn lower. The car's rebound is
    the counterweight's snatch: with the groove's friction the ropes slip over the braked
    sheave (over 0.3 m from the impact to the rebound's peak) and pass it to the car whatever
    the pads, within 15 %; with a rope held on the sheave (no slip, under 1 mm) two pads keep
    the counterweight's fall from the car: at most half the rebound of one pad, the thesis'
    Fig. 51. The buffer's damping carries its peak force: c v at contact within 15 % at 0
    and 630 kg (a spring alone gives 1.5x between them)."""
    damping = load_spec(SPECS / "loadcases" / "car_buffer.yaml").components[
        "safety"].parameters["car_buffer_damping"]
    for load in ("0kg", "630kg"):
        one = buffer_run(_run(check, f"car_buffer_1pad_{load}"))
        two = buffer_run(_run(check, f"car_buffer_2pads_{load}"))
        assert two["sheave_stop_after_impact_s"] < one["sheave_stop_after_impact_s"], load
        assert two["sheave_max_reverse_rad_s"] < 0.8 * one["sheave_max_reverse_rad_s"], load
        assert min(one["slip_to_rebound_m"], two["slip_to_rebound_m"]) > 0.3, load
        assert two["car_rebound_m_s"] == pytest.approx(one["car_rebound_m_s"], rel=0.15), load
        assert two["peak_force_N"] == pytest.approx(
            damping * abs(two["impact_velocity_car_m_s"]), rel=0.15), load
    one = buffer_run(_run(check, "car_buffer_1pad_0kg_held"))
    two = buffer_run(_run(check, "car_buffer_2pads_0kg_held"))
    assert max(one["slip_to_rebound_m"], two["slip_to_rebound_m"]) < 1e-3
    assert two["car_rebound_m_s"] < 0.5 * one["car_rebound_m_s"]
    res = _run(check, "car_buffer_2pads_0kg")
    t, torque = sampled(res, "drive.torque")
    t_imp = buffer_run(res)["impact_s"]
    assert np.abs(torque[(t > t_imp - 0.5) & (t < t_imp - 0.01)]).min() > 10.0
    assert np.all(torque[t > t_imp + 0.003] == 0.0)  # safe torque off from the contact on
    tb, brake = sampled(res, "safety.brake_torque")
    assert brake[(tb > t_imp - 3.0) & (tb < t_imp)].max() == 0.0  # lifted while running
    assert brake[tb > t_imp + 0.21].min() == 700.0  # both pads after their delays


def test_thesis_check_has_every_row_with_our_value(check):
    out, rows = check
    assert set(RUNS) <= {p.stem for p in (out / "runs").glob("*.csv")}
    table = json.loads((out / "thesis_check.json").read_text())
    assert len(table) == len(rows) >= 20
    assert "| figure |" in (out / "thesis_check.md").read_text()
    for name in ("fig50_sag_bounce", "fig51_car_buffer_velocities", "fig52_car_buffer_force",
                 "fig53_cwt_buffer"):
        assert (out / f"{name}.png").stat().st_size > 10_000
    for r in table:
        assert np.isfinite(r["ours"]), r
        assert r["kind"] in ("calibrated", "predicted", "not reproducible"), r
        assert r["why"], r
        if r["kind"] != "not reproducible" and r["quantity"] not in DISAGREE:
            assert r["within"] is True, r
        if r["quantity"] in DISAGREE:  # mended? then it leaves the list
            assert r["within"] is False and DISAGREE[r["quantity"]] in r["why"], r
    wanted = ["sag", "bounce", "car buffer impact", "rebound", "peak car buffer force",
              "counterweight impact", "supply line", "supply 2nd harmonic", "slot line",
              "sheave rotation", "guide-roller line", "motor-mount mode", "floor mode",
              "0.63 m/s over 1 m/s"]
    for w in wanted:
        assert any(w in r["quantity"] for r in table), w


def test_lines_scale_with_speed_within_one_percent(check):
    rows = {r.quantity: r for r in check[1]}
    for line in ("supply line", "slot line"):
        assert rows[f"{line}: 0.63 m/s over 1 m/s"].ours == pytest.approx(0.63, rel=0.01)
    assert rows["motor-mount mode, no effects"].ours == pytest.approx(24.0, abs=2.0)


def test_buffer_run_energy_balances(check):
    """From 0.3 s before the impact to the end: the change of the stored energy (kinetic,
    gravity and spring energy of car, counterweight, sheave and rotor, motor, ropes) equals
    the work put in (motor until the torque is cut, weights of ropes and cable) less the
    losses (brake, rope damping and slip, mount, pads and floor, shoes, and the buffer's
    absorbed energy), within 5 % of the kinetic energy at impact (1280 J empty, 1595 J full).
    The rest is the integrators' energy error in the ropes' snatches (symplectic Euler at
    0.5 ms loses about 3-4 % there; at 0.25 ms less): it is a loss, never a gain. The car
    FMU, stepped exactly, balances to within 0.5 J; the rope cut's two views of the ropes'
    work on the car agree within 1.5 %."""
    spec = load_spec(SPECS / "loadcases" / "car_buffer.yaml")
    c = spec.constants
    for name, load in (("car_buffer_2pads_0kg", 0.0), ("car_buffer_1pad_0kg", 0.0),
                       ("car_buffer_2pads_630kg", 630.0)):
        res = _run(check, name)
        t_imp = buffer_run(res)["impact_s"]
        b = energy_balance(res, t_imp - 0.3, float(res.time[-1]))
        ke = kinetic_energy(res, t_imp, {"car.velocity": c["car_mass"] + load,
                                         "hoisting.cwt_velocity": c["cwt_mass"],
                                         "hoisting.sheave_speed": c["sheave_inertia"]})
        assert ke > 1000.0
        assert b["buffers"] > 150.0 and b["terms"]["hoisting.loss_brake"] > 100.0
        assert b["terms"]["hoisting.loss_slip"] > 50.0  # the rope slides in the impact
        assert -0.05 * ke < b["error"] < 0.0, (name, b)
        assert abs(b["car_residual"]) < 0.5, name
        assert abs(b["cut_mismatch"]) < 0.015 * ke, name


def test_a_kept_run_of_another_model_is_run_again(check, tmp_path):
    """The check keeps a finished run only where its sidecar's fingerprint is this model's:
    with every run kept, nothing runs; a sidecar whose fingerprint is another's (a run of an
    older model) is run again, and gives the bits of the run it replaces (same spec, seed)."""
    shutil.copytree(check[0] / "runs", tmp_path / "runs")
    ran: list[str] = []
    run_all(tmp_path, ran.append)
    assert ran == []
    side = tmp_path / "runs" / "parked.yaml"
    text = side.read_text(encoding="utf-8")
    mark = yaml.safe_load(text)["fingerprint"]
    side.write_text(text.replace(mark, "0" * 64), encoding="utf-8")
    results = run_all(tmp_path, ran.append)
    assert len(ran) == 1 and ran[0].startswith("running parked") and "another model" in ran[0]
    assert yaml.safe_load(side.read_text(encoding="utf-8"))["fingerprint"] == mark
    before = _run(check, "parked")
    for col in ("car.acc_z", "car.position"):
        np.testing.assert_array_equal(sampled(results["parked"], col)[1],
                                      sampled(before, col)[1])
