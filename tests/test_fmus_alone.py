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


def test_a_mass_dropped_on_the_buffer_rebounds_as_an_independent_solver_says(built):
    """The safety FMU's car buffer (the specs': a progressive spring and a viscous part, the
    thesis' Kelvin-Voigt buffer) under a 760 kg mass met at 1 m/s, stepped by this test at
    0.1 ms (the FMU's force held over each step, semi-implicit Euler): rebound speed and
    peak force within 1 % of scipy's solve_ivp of the same law; the peak is the damping's
    c v at first contact (the spring then adds less than the damping loses), and the mass
    leaves at under a third of its speed (4.3.2: the car's velocity "has come to zero")."""
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave
    from scipy.integrate import solve_ivp

    from cosim import load_spec
    from cosim.resources import SPECS

    p = load_spec(SPECS / "elevator1.yaml").components["safety"].parameters
    k1, _, k3 = (float(c) for c in p["car_buffer_coefficients"].split()[:3])
    hyst, damp, top = p["car_buffer_hysteresis"], p["car_buffer_damping"], -0.35
    m, v0 = 760.0, 1.0

    def force(d, dd):  # the law as the spec states it, written here again
        return max(0.0, (k1 * d + k3 * d ** 3) * (1 + hyst * dd) + damp * dd) if d > 0 else 0.0

    def rhs(_, y):  # y = [compression, its rate]
        return [y[1], -force(y[0], y[1]) / m]

    def out(_, y):
        return y[0] if _ > 1e-4 else 1.0
    out.terminal, out.direction = True, -1
    ref = solve_ivp(rhs, (0, 1.0), [0.0, v0], events=out, rtol=1e-10, atol=1e-12,
                    max_step=1e-4, dense_output=True)
    t_ref = np.linspace(0, ref.t[-1], 4000)
    peak_ref = max(force(*ref.sol(ti)) for ti in t_ref)
    rebound_ref = -ref.y[1, -1]

    fmu = str(built["elevator_safety"])
    md = read_model_description(fmu)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(fmu), instanceName="safety",
                      modelIdentifier=md.coSimulation.modelIdentifier)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.setReal([vr["car_buffer_hysteresis"], vr["car_buffer_damping"],
                   vr["car_buffer_top"]], [hyst, damp, top])
    slave.setString([vr["car_buffer_coefficients"]], [p["car_buffer_coefficients"]])
    slave.exitInitializationMode()
    h, x, v, t, peak = 1e-4, top, -v0, 0.0, 0.0
    while t < 1.0:
        slave.setReal([vr["car_position"], vr["car_velocity"], vr["cwt_position"]],
                      [x, v, 10.0])
        slave.doStep(t, h)
        f = slave.getReal([vr["car_buffer_force"]])[0]
        peak = max(peak, f)
        v += h * f / m
        x += h * v
        t += h
        if x > top and v > 0:
            break
    slave.terminate()
    slave.freeInstance()
    assert peak == pytest.approx(peak_ref, rel=0.01)
    assert v == pytest.approx(rebound_ref, rel=0.01)
    assert peak == pytest.approx(damp * v0, rel=0.01)
    assert 0.0 < rebound_ref / v0 < 1 / 3


_SAME_AS_PYTHONFMU = r'''
import importlib, sys, tempfile, zipfile
from pathlib import Path
from pythonfmu import Fmi2Slave
from pythonfmu.variables import Integer, Real
for fmu in sys.argv[1:]:
    fmu = Path(fmu)
    folder = Path(tempfile.mkdtemp()) / "resources"
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder.parent)
    sys.path.insert(0, str(folder))
    slave = getattr(importlib.import_module(fmu.stem), fmu.stem)(
        instance_name="t", resources=str(folder), visible=False)
    reals = [vr for vr, v in slave.vars.items() if isinstance(v, Real)]
    ins = [vr for vr in reals if slave.vars[vr].causality.name == "input"]
    assert slave.get_real(reals) == Fmi2Slave.get_real(slave, reals), fmu
    assert slave.get_real(reals[:1]) == Fmi2Slave.get_real(slave, reals[:1]), fmu
    values = [0.5 + k for k in range(len(ins))]
    slave.set_real(ins, values)
    assert Fmi2Slave.get_real(slave, ins) == values, fmu
    ints = [vr for vr, v in slave.vars.items() if isinstance(v, Integer)]
    for call in (lambda: slave.get_real(reals[:1] + ints[:1]),
                 lambda: slave.set_real(ints[:1], [1.0])) if ints else ():
        try:
            call()
        except TypeError as exc:
            assert "is not of type Real" in str(exc), exc
        else:
            raise AssertionError(f"{fmu.stem}: an Integer read or set as a Real")
    print("same", fmu.stem)
'''


def test_the_kits_real_calls_are_pythonfmus(built, tmp_path):
    """fmi2GetReal / fmi2SetReal through the kit's resolved lists give and take what
    pythonfmu's own calls do on the same instance, for every Real of each FMU, one value or
    all; a list with an Integer in it still fails as pythonfmu fails (a TypeError). Run in a
    child: the FMUs' modules are imported there, not into this worker."""
    import subprocess
    import sys

    fmus = [str(built[n]) for n in ("elevator_controller", "elevator_drive",
                                     "elevator_hoisting", "elevator_car", "elevator_safety")]
    run = subprocess.run([sys.executable, "-c", _SAME_AS_PYTHONFMU, *fmus],
                         capture_output=True, text=True, timeout=300)
    assert run.returncode == 0, run.stderr[-2000:]
    assert run.stdout.count("same") == 5
