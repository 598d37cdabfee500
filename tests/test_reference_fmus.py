"""The Modelica Reference FMUs against fmpy, an independent master: Stair ends the run
itself at 9 s (fmi2Discard with terminateSimulation), a normal end with its last row, as
fmpy's `simulate_fmu` ends it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

from cosim import read_results, simulate

STAIR = Path(__file__).resolve().parent / "fixtures" / "reference-fmus" / "Stair.fmu"


def test_stair_ends_itself_at_nine_seconds_as_in_fmpy(tmp_path):
    spec = tmp_path / "stair.yaml"
    spec.write_text(f"name: stair\ncomponents:\n  m:\n    fmu: {STAIR}\n"
                    "experiment: {stop: 10.0, step: 0.2}\n", encoding="utf-8")
    run = simulate(spec, tmp_path / "r.csv")
    ours = read_results(run.csv)
    theirs = simulate_fmu(str(STAIR), fmi_type="CoSimulation", stop_time=10.0,
                          output_interval=0.2)
    assert ours.meta["status"] == "completed" and ours.meta["ended_at_s"] == 9.0
    assert run.ended == {"ended_by": "m", "ended_at_s": 9.0}
    np.testing.assert_array_equal(ours.time, theirs["time"])  # 0, 0.2, ... 9.0
    np.testing.assert_array_equal(ours["m.counter"], theirs["counter"])
