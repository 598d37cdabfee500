"""Our FMUs outside our master (exchange issue, first part): each built FMU passes fmpy's
validation and simulates alone in fmpy, with inputs from a CSV."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from cosim.fmi.build import build_all

SRC = Path(__file__).resolve().parents[1] / "fmus_src"
INPUTS = {  # a plausible input for each FMU, as it would come from a CSV
    "elevator_drive": {"torque_ref": 200.0, "speed": 5.0},
    "elevator_controller": {"position": 18.0},
    "elevator_hoisting": {"brake_torque": 700.0, "beam_position": 17.6,
                          "car_position": 18.0},
    "elevator_car": {"rope_force": 8400.0, "hang_force": 40.0},
    "elevator_safety": {"car_position": 9.0, "cwt_position": 9.0, "brake_lift": 1.0},
    "elevator_load": {},  # no inputs: a schedule in time
}


def test_every_fmu_source_is_covered(built):
    assert set(built) == set(INPUTS)


@pytest.fixture(scope="module")
def built():
    return {r.source.stem: r.fmu for r in build_all(SRC)}


@pytest.mark.parametrize("name", sorted(INPUTS))
def test_validates_and_simulates_alone_in_fmpy(built, name, tmp_path):
    fmu = built[name]
    assert validate_fmu(str(fmu)) == []
    md = read_model_description(str(fmu))
    names = {v.name for v in md.modelVariables if v.causality == "input"}
    values = INPUTS[name]
    assert set(values) <= names
    csv = tmp_path / "inputs.csv"
    t = np.array([0.0, 0.1, 0.2])
    csv.write_text("time," + ",".join(values) + "\n" + "".join(
        f"{ti}," + ",".join(str(v) for v in values.values()) + "\n" for ti in t))
    signals = np.genfromtxt(csv, delimiter=",", names=True) if values else None
    res = simulate_fmu(str(fmu), stop_time=0.2, step_size=1e-3, output_interval=1e-3,
                       input=signals, fmi_type="CoSimulation")
    assert len(res) >= 200
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    for out in outputs:
        assert np.all(np.isfinite(res[out])), out
    if name == "elevator_drive":  # the current loop settles on the demanded torque
        assert res["torque"][-1] == pytest.approx(200.0, rel=1e-3)


def test_the_car_takes_a_hosts_float_round_off_in_its_step(built):
    """A host that adds its step up (OMSimulator) passes 1 ms steps off by up to 7.6e-12 s
    at 25 s and ends on a 1.1e-13 s remainder: the car takes both (the remainder moves
    nothing); a step that is not a whole number of its 1 ms internal steps is refused
    (fmi2Fatal: that instance is then left alone, as FMI 2.0 says; pythonfmu 0.7 freed
    after a fatal error releases its Python objects twice)."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    fmu = str(built["elevator_car"])
    md = read_model_description(fmu)
    folder = extract(fmu)
    pos = next(v.valueReference for v in md.modelVariables if v.name == "position")

    def started():
        slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, instanceName="car",
                          modelIdentifier=md.coSimulation.modelIdentifier)
        slave.instantiate()
        slave.setupExperiment(startTime=0.0)
        slave.enterInitializationMode()
        slave.exitInitializationMode()
        return slave

    slave = started()
    t = 0.0
    for h in (0.001, 0.001 - 7.6e-12, 0.001 + 7.6e-12):
        slave.doStep(t, h)
        t += h
    before = slave.getReal([pos])[0]
    slave.doStep(t, 1.1e-13)
    assert slave.getReal([pos])[0] == before
    slave.terminate()
    slave.freeInstance()
    refused = started()
    with pytest.raises(Exception, match="status 4|fatal|error"):
        refused.doStep(0.0, 0.0015)
