"""The diagnosis fit's one-dimensional step: the parabola through the best three points of
J(a), its minimum and its J there, checked on exact parabolas; the first step of levels at
neutral on exact linear features (no simulation)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from cosim.diagnosis.linear import level_first as _level_first
from cosim.diagnosis.linear import parabola_min as _parabola_min


def _j(a: float) -> float:
    return 3.0 * (a - 0.7) ** 2 + 1.2


def test_the_step_is_the_parabola_s_minimum_and_its_value():
    a, j = _parabola_min({x: _j(x) for x in (0.0, 1.0, 2.0, 5.0)}, 0.0, 4.0)
    assert a == pytest.approx(0.7, abs=1e-9)
    assert j == pytest.approx(1.2, abs=1e-9)


def test_a_minimum_beyond_the_bound_is_clipped_with_the_parabola_s_value_there():
    a, j = _parabola_min({x: _j(x) for x in (0.0, 1.0, 2.0)}, 0.9, 4.0)
    assert a == 0.9
    assert j == pytest.approx(_j(0.9), abs=1e-9)


def test_without_a_minimum_it_steps_on_past_the_best_point_and_predicts_nothing():
    a, j = _parabola_min({0.0: 4.0, 1.0: 3.0, 2.0: 1.0}, 0.0, 10.0)  # concave: no minimum
    assert (a, j) == (6.0, None)  # twice the span of the points past the best
    a, j = _parabola_min({0.0: 4.0, 1.0: 3.0}, 0.0, 10.0)  # two points
    assert (a, j) == (2.0, None)


def test_levels_at_neutral_step_first_the_one_that_alone_gains_most():
    """Features r + jac a: column 0 alone at a = 2 leaves 0.1 of r (the least); column 1
    alone less; the joint least squares would move both."""
    rng = np.random.default_rng(0)
    c0, c1 = rng.normal(size=50), rng.normal(size=50)
    r = -2.0 * c0 + 0.3 * c1
    jac = np.column_stack([c0, c0 + 0.5 * c1])
    du = _level_first(jac, r, np.ones(50), np.zeros(2), np.full(2, 10.0))
    assert du[1] == 0.0
    assert du[0] == pytest.approx(-float(r @ c0) / float(c0 @ c0), rel=1e-12)
    # within bounds: each best scale is clipped to the bound before they are compared
    du = _level_first(jac, r, np.ones(50), np.zeros(2), np.full(2, 1.0))
    assert du[0] == 1.0 and du[1] == 0.0


class _Runs:
    """Runs whose features are an exact function of the rope factor: a mode at sqrt(p) of
    its frequency, seen in ten bands (Gaussian), as the ln of its level against a truth at
    p = 0.5 (as the gap's band features are)."""

    def __init__(self):
        from cosim.diagnosis.thresholds import THRESHOLDS

        self.t, self.log, self.fits, self.made = THRESHOLDS, [], ["fit"], []
        self.centres = np.linspace(0.5, 1.3, 10)

    def bands(self, p: float) -> np.ndarray:
        return 0.01 + np.exp(-((self.centres - np.sqrt(p)) / 0.15) ** 2)

    def gaps(self, recs, sets_list, seed):
        self.made += sets_list
        return [s["hoisting.rope_factor"] for s in sets_list]

    def on(self, recs, p, ref=None):
        from cosim.diagnosis.residual import Residual

        return Residual([("b", k) for k in range(10)], np.log(self.bands(p) / self.bands(0.5)),
                        np.ones(10))


def test_a_mode_whose_gap_lies_across_neutral_is_probed_on_that_side():
    """A rope 50 % softer, probed 12.5 % stiffer: the bands' best multiple of the probe is
    negative, extrapolated across neutral (here it predicts 20 %); the screening probes
    12.5 % softer too (one run) and goes on from there, where it predicts more (54 %)."""
    from types import SimpleNamespace

    from cosim.diagnosis.catalogue import Effect
    from cosim.diagnosis.screening import Screening
    from cosim.gap.metric import shrink

    runs = _Runs()
    e = Effect("rope_stiffness", {"hoisting.rope_factor": (1.0, 1.125)}, -4.8, 4.0,
               bounds={"hoisting.rope_factor": (-4.8, 4.0)})
    assert e.mirrored().sets(2.0) == e.sets(-2.0) == {"hoisting.rope_factor": 0.75}
    assert (e.mirrored().lo, e.mirrored().hi) == (-4.0, 4.8)
    base = SimpleNamespace(white=np.ones(10), shrink_j=lambda j0, j1, held=False:
                           shrink(j0, j1, 0.0))
    r0 = runs.on(None, 1.0)
    row = Screening(runs, base).screen([e], r0, 1)[0]
    first = runs.on(None, 1.125).values - r0.values
    a_first = -float(r0.values @ first) / float(first @ first)
    assert a_first < 0  # the first probe's best multiple: across neutral
    pred_first = shrink(r0.chi(base.white), float(np.mean((r0.values + a_first * first) ** 2)),
                        0.0)
    assert [s["hoisting.rope_factor"] for s in runs.made] == [1.125, 0.875]
    assert row["probe"] == {"hoisting.rope_factor": 0.875} and row["a_linear"] > 0
    assert row["predicted_shrink"] > pred_first


def test_an_effect_of_one_parameter_is_probed_towards_its_bound_with_more_room():
    """Rope stiffness (1 in 0.4..1.5) and the mount's (5.6e6 in 1e6..2e7) have more room
    below as ratios: probed softer; the balance (1/3 in 0.2..0.6) above; an effect of two
    parameters (the floor mode) towards its upper bounds, its second probe sign-flipped."""
    from cosim.diagnosis.catalogue import effects_from, load_catalogue
    from cosim.spec.load import load_spec

    spec = load_spec(Path(__file__).resolve().parent.parent / "system_specs" / "elevator1.yaml")
    probes = {e.name: e.sets(1.0) for e in effects_from(load_catalogue(), spec, set(), {})}
    assert probes["rope_stiffness"] == {"hoisting.rope_factor": pytest.approx(0.85)}
    assert probes["motor_mount_stiffness"]["hoisting.mount_stiffness"] == pytest.approx(4.45e6)
    assert probes["counterweight_mass"]["constants.balance"] == pytest.approx(0.4)
    assert probes["floor_mode"]["car.floor_frequency"] == pytest.approx(95.25)


def test_a_fit_s_batch_of_runs_is_made_only_where_the_budget_keeps_its_held_out_run(tmp_path):
    """The budget (40) with 37 runs made and 3 kept back (the best fit's held-out ride and
    the sd's two replicas) leaves none: a two-parameter fit's Jacobian (one new probe per
    parameter but the last) is refused before it runs, where it once ran two probes past
    the budget and left the best fit without its held-out ride. A run made before costs
    nothing, and a batch that names one setting twice costs it once."""
    from types import SimpleNamespace

    from cosim.diagnosis.catalogue import Effect
    from cosim.diagnosis.fitting import Fitter
    from cosim.diagnosis.residual import Residual
    from cosim.diagnosis.runs import Runs, Simulations
    from cosim.diagnosis.thresholds import THRESHOLDS

    sims = Simulations(tmp_path / "spec.yaml", tmp_path, 1)
    rec = SimpleNamespace(path=tmp_path / "fit.csv")
    runs = Runs(tmp_path / "spec.yaml", None, [rec], [], sims, 1, THRESHOLDS)
    a, b = {"car.x": 1.0}, {"car.y": 1.0}
    sims.count = THRESHOLDS.budget - 1 - THRESHOLDS.replicas - 2  # two runs left
    assert runs.affords([a, b, a], 1, 1 + THRESHOLDS.replicas)
    assert not runs.affords([a, b, {"car.z": 1.0}], 1, 1 + THRESHOLDS.replicas)
    sims.count += 1  # one left: two new runs do not fit, one new and one made before do
    assert not runs.affords([a, b], 1, 1 + THRESHOLDS.replicas)
    sims._cache[sims._key(rec, a, 1)] = None
    assert runs.affords([a, b], 1, 1 + THRESHOLDS.replicas)
    assert sims.cost([(rec, a, 1), (rec, b, 1), (rec, b, 1), (rec, b, 2)]) == 2

    sims.count += 1  # none left: the Jacobian of three parameters (two probes) is refused
    e = Effect("three", {"car.x": (0.0, 1.0), "car.y": (0.0, 1.0), "car.z": (0.0, 1.0)},
               -1.0, 1.0, bounds={p: (-1.0, 1.0) for p in ("car.x", "car.y", "car.z")})
    r0 = Residual([("f", 0)], np.ones(1), np.ones(1))
    made = sims.count
    fit = Fitter(runs, SimpleNamespace(white=np.ones(1))).fit_each(e, {"d": -np.ones(1)},
                                                                   r0, 1)
    assert fit is None and sims.count == made
    assert runs.log[-1] == "three: the budget leaves no runs for its Jacobian; not fitted " \
                           "per parameter"


def test_a_fit_refuted_held_out_leaves_the_next_its_held_out_ride(tmp_path):
    """Two fits that shrink J on the fitting ride, one run left beyond the sd's two: the
    better fit's held-out ride refutes it (J grows), so the sd's runs, which serve only a
    confirmed cause, go to the next fit's held-out ride; once a fit is confirmed they are
    kept back and a third fit gets none."""
    from types import SimpleNamespace

    from cosim.diagnosis.engine import Diagnosis
    from cosim.diagnosis.result import Candidate
    from cosim.diagnosis.thresholds import THRESHOLDS

    held = {"cwt": 30.0, "roller": 1.0, "rope": 1.0}  # held-out J after each (before: 10)
    made = []
    runs = SimpleNamespace(t=THRESHOLDS, log=[], count=THRESHOLDS.budget - THRESHOLDS.replicas
                           - 1)
    runs.left = lambda keep: THRESHOLDS.budget - runs.count - keep

    def held_one(c, base):
        runs.count += 1
        made.append(c.effects[0])
        c.held_gaps, c.held_j, c.held_z = [0.1], held[c.effects[0]], 0.0

    d = object.__new__(Diagnosis)
    d.runs, d.t, d._held_one = runs, THRESHOLDS, held_one
    base = SimpleNamespace(j0=10.0, h_j0=10.0, shrink_j=lambda j0, j1, h=False: 1 - j1 / j0)
    cands = [Candidate((name,), {}, {}, fit_j=j) for name, j in
             (("roller", 1.2), ("cwt", 1.0), ("rope", 1.5))]
    d._held_out(cands, base, 1)
    assert made == ["cwt", "roller"]  # the refuted best, then the next on the sd's runs
    assert runs.log == ["held out: the budget leaves no run for rope"]
