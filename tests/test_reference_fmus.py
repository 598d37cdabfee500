"""The Modelica Reference FMUs (all six) against fmpy, an independent master: each alone
at its default experiment gives fmpy's numbers bit for bit; Feedthrough's String variables
are set, scheduled, connected and recorded; Stair ends the run itself at 9 s (fmi2Discard
with terminateSimulation), a normal end with its last row, as fmpy's `simulate_fmu` ends
it."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu

from cosim import read_results, simulate
from cosim.master.run import simulate_in_memory

REF = Path(__file__).resolve().parent / "fixtures" / "reference-fmus"
STAIR = REF / "Stair.fmu"


@pytest.mark.parametrize("model, stop, step", [
    ("BouncingBall", 3.0, 0.01), ("Dahlquist", 10.0, 0.1), ("Resource", 1.0, 0.1),
    ("VanDerPol", 20.0, 0.01), ("Feedthrough", 2.0, 0.1), ("Stair", 8.0, 0.2)])
def test_each_reference_fmu_alone_gives_fmpys_numbers(tmp_path, model, stop, step):
    fmu = REF / f"{model}.fmu"
    spec = tmp_path / "one.yaml"
    spec.write_text(f"name: one\ncomponents:\n  m:\n    fmu: {fmu}\n"
                    f"experiment: {{stop: {stop}, step: {step}}}\n", encoding="utf-8")
    ours = read_results(simulate(spec, tmp_path / "r.csv").csv)
    theirs = simulate_fmu(str(fmu), fmi_type="CoSimulation", stop_time=stop,
                          output_interval=step)
    assert ours.meta["status"] == "completed"
    np.testing.assert_array_equal(ours.time, theirs["time"])
    names = [n for n in theirs.dtype.names if n != "time"]
    assert names and {f"m.{n}" for n in names} <= set(ours.columns)
    for name in names:
        np.testing.assert_array_equal(ours[f"m.{name}"], theirs[name].astype(float),
                                      err_msg=name)


def test_strings_are_set_scheduled_connected_and_recorded(tmp_path):
    """Feedthrough copies each input to its output within the step: a's String input is a
    parameter, then scheduled at 0.5 s; b reads a's String output through a connection.
    The change log (time, variable, value) has each value where it first appears, in the
    file and in memory alike; the numbers pass through as before."""
    fmu = REF / "Feedthrough.fmu"
    spec = tmp_path / "ft.yaml"
    spec.write_text(f"""name: strings
components:
  a: {{fmu: {fmu}, parameters: {{String_input: "élan, \\"quoted\\""}}}}
  b: {{fmu: {fmu}}}
connections:
  - {{from: a.String_output, to: b.String_input}}
  - {{from: a.Int32_output, to: b.Int32_input}}
experiment:
  stop: 1.0
  step: 0.1
  algorithm: gauss-seidel
  schedule:
    - {{at: 0.5, set: {{a.String_input: "bye"}}}}
    - {{at: 0.3, set: {{a.Int32_input: 7}}}}
""", encoding="utf-8")
    run = simulate(spec, tmp_path / "r.csv")
    ours = read_results(run.csv)
    first = 'élan, "quoted"'
    # a value set at a tick shows in the outputs read after the next step, a String as a
    # number (the Int32 set at 0.3 s reads 7 from 0.4 s); b, after a (Gauss-Seidel), reads
    # a's new output in the same step
    t = ours.time
    np.testing.assert_array_equal(ours["b.Int32_output"][[0, 3, 4, 10]], [0, 0, 7, 7])
    assert ours.strings["a.String_output"] == [(0.0, first), (t[6], "bye")]
    assert ours.strings["b.String_output"] == [(0.0, first), (t[6], "bye")]
    assert (tmp_path / "r.strings.csv").is_file()
    mem, _ = simulate_in_memory(spec)
    assert mem.strings == ours.strings


def test_a_string_to_a_number_is_refused_by_check(tmp_path):
    from cosim.errors import CheckError
    from cosim.master.run import prepare

    fmu = REF / "Feedthrough.fmu"
    spec = tmp_path / "bad.yaml"
    spec.write_text(f"name: bad\ncomponents:\n  a: {{fmu: {fmu}}}\n  b: {{fmu: {fmu}}}\n"
                    "connections:\n  - {from: a.String_output, to: b.Float64_continuous_input}\n"
                    "experiment: {stop: 1.0, step: 0.1}\n", encoding="utf-8")
    with pytest.raises(CheckError, match="String -> Real does not convert.*a String connects "
                                         "to a String"):
        prepare(spec)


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
