"""Timed overrides (`experiment.schedule`): a force switched on mid-run moves a mass as the
closed form says; a connected input or a time off the base-step grid is refused by name."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from cosim import CheckError, read_results, simulate
from cosim.master.run import prepare

FIXTURE = Path(__file__).resolve().parent / "fixtures" / "fmus" / "osc_mass_a.py"


def _spec(tmp: Path, schedule: str, extra: str = "") -> Path:
    path = tmp / "one_mass.yaml"
    path.write_text(f"""name: one_mass
components:
  a:
    fmu: {FIXTURE}
    parameters: {{m: 1.0, k: 100.0, d: 0.0, x0: 0.1}}
{extra}experiment:
  stop: 2.0
  step: 0.001
  schedule: {schedule}
""", encoding="utf-8")
    return path


def test_a_force_switched_on_at_one_second_follows_the_closed_form(tmp_path):
    spec = _spec(tmp_path, "[{at: 1.0, set: {a.F_c: 5.0}}]")
    res = read_results(simulate(spec, tmp_path / "r.csv").csv)
    t, x = res.time, res["a.x"]
    w, x0, f_k = 10.0, 0.1, 5.0 / 100.0
    before = x0 * np.cos(w * t)
    x1, v1 = x0 * math.cos(w), -x0 * w * math.sin(w)
    after = f_k + (x1 - f_k) * np.cos(w * (t - 1.0)) + v1 / w * np.sin(w * (t - 1.0))
    expected = np.where(t <= 1.0, before, after)
    assert np.max(np.abs(x - expected)) < 1e-6  # RK4 at 0.1 ms: its error is ~1e-9
    assert abs(x[t > 1.5] - f_k).max() > 0.01  # it oscillates about the new rest


def test_a_connected_input_or_an_off_grid_time_is_refused(tmp_path):
    other = FIXTURE.with_name("osc_mass_b.py")
    extra = f"  b:\n    fmu: {other}\nconnections:\n  - b.F_c -> a.F_c\n"
    with pytest.raises(CheckError, match=r"a\.F_c: an input that a connection sets cannot be "
                                         r"scheduled \(valid: an unconnected input"):
        prepare(_spec(tmp_path, "[{at: 1.0, set: {a.F_c: 5.0}}]", extra))
    with pytest.raises(CheckError, match=r"at 1.0005 s: valid is a whole number of base "
                                         r"steps"):
        prepare(_spec(tmp_path, "[{at: 1.0005, set: {a.F_c: 5.0}}]"))
    with pytest.raises(CheckError, match=r"a\.x: an output cannot be scheduled"):
        prepare(_spec(tmp_path, "[{at: 1.0, set: {a.x: 5.0}}]"))
