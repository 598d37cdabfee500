"""The FMI calls' own cost in our FMUs: fmi2GetReal of every Real output and fmi2SetReal of
every Real input, as the master asks them each step, through the kit's resolved lists
(`elevator_fmu_kit.CosimSlave.get_real` / `set_real`) against pythonfmu 0.7's own
`Fmi2Slave.get_real` / `set_real` on the same instance, measured in one run; and the same
calls through fmpy and pythonfmu's C++ wrapper, as a host makes them.

Prints, per FMU, the medians of five repetitions (microseconds a call) and the ratio.

    python benchmarks/bench_fmi_calls.py [--calls 20000]
"""

from __future__ import annotations

import argparse
import importlib
import statistics
import sys
import tempfile
import time
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FMUS = ("elevator_controller", "elevator_drive", "elevator_hoisting", "elevator_car",
        "elevator_safety")


def per_call(f, calls: int) -> float:
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(calls):
            f()
        times.append((time.perf_counter() - t0) / calls * 1e6)
    return statistics.median(times)


def python_side(fmu: Path, calls: int) -> dict[str, float]:
    """The slave class itself, in this process: the kit's calls against pythonfmu's."""
    from pythonfmu import Fmi2Slave
    from pythonfmu.variables import Real

    folder = Path(tempfile.mkdtemp()) / fmu.stem
    with zipfile.ZipFile(fmu) as z:
        z.extractall(folder)
    res = folder / "resources"
    sys.path.insert(0, str(res))
    try:
        module = importlib.import_module(fmu.stem)
        slave = getattr(module, fmu.stem)(instance_name="bench", resources=str(res),
                                          visible=False)
    finally:
        sys.path.remove(str(res))
    reals = {vr: v for vr, v in slave.vars.items() if isinstance(v, Real)}
    outs = [vr for vr, v in reals.items() if v.causality.name == "output"]
    ins = [vr for vr, v in reals.items() if v.causality.name == "input"]
    values = Fmi2Slave.get_real(slave, ins)
    assert slave.get_real(outs) == Fmi2Slave.get_real(slave, outs)  # the same values
    out = {"outputs": len(outs), "inputs": len(ins),
           "get_kit": per_call(lambda: slave.get_real(outs), calls),
           "get_pythonfmu": per_call(lambda: Fmi2Slave.get_real(slave, outs), calls)}
    if ins:
        out["set_kit"] = per_call(lambda: slave.set_real(ins, values), calls)
        out["set_pythonfmu"] = per_call(lambda: Fmi2Slave.set_real(slave, ins, values), calls)
    return out


def through_fmi(fmu: Path, calls: int) -> dict[str, float]:
    """The same lists through fmpy and pythonfmu's C++ wrapper (the kit's calls)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(fmu))
    outs = [v.valueReference for v in md.modelVariables
            if v.type == "Real" and v.causality == "output"]
    ins = [v.valueReference for v in md.modelVariables
           if v.type == "Real" and v.causality == "input"]
    slave = FMU2Slave(guid=md.guid, unzipDirectory=extract(str(fmu)), instanceName="bench",
                      modelIdentifier=md.coSimulation.modelIdentifier)
    slave.instantiate()
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    slave.exitInitializationMode()
    values = slave.getReal(ins)
    out = {"fmi_get": per_call(lambda: slave.getReal(outs), calls)}
    if ins:
        out["fmi_set"] = per_call(lambda: slave.setReal(ins, values), calls)
    slave.terminate()
    slave.freeInstance()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--calls", type=int, default=20000)
    args = ap.parse_args()
    from cosim.fmi.build import FMUS_SRC, ensure_built

    for name in FMUS:
        fmu = ensure_built(FMUS_SRC / f"{name}.py")
        py, fmi = python_side(fmu, args.calls), through_fmi(fmu, args.calls)
        line = (f"{name:20s} getReal of {py['outputs']:2d} outputs: kit {py['get_kit']:5.2f} us,"
                f" pythonfmu {py['get_pythonfmu']:5.2f} us "
                f"({py['get_pythonfmu'] / py['get_kit']:.1f}x); via fmpy {fmi['fmi_get']:5.2f} us")
        if "set_kit" in py:
            line += (f" | setReal of {py['inputs']:2d} inputs: kit {py['set_kit']:5.2f} us, "
                     f"pythonfmu {py['set_pythonfmu']:5.2f} us "
                     f"({py['set_pythonfmu'] / py['set_kit']:.1f}x); via fmpy "
                     f"{fmi['fmi_set']:5.2f} us")
        print(line, flush=True)


if __name__ == "__main__":
    main()
