"""The co-simulation inside an FMU (`cosim export-fmu`): a spec's system stepped a stretch at
a time by whoever hosts the FMU. The same spec → plan → execution → master as `cosim run`,
without the recorder: chosen unconnected inputs are set before each stretch, chosen outputs
read after it."""

from __future__ import annotations

import ctypes
from contextlib import ExitStack
from pathlib import Path

from cosim.errors import UserError
from cosim.fmi.description import Variable
from cosim.master.algorithm import Master
from cosim.master.execution import Execution
from cosim.master.plan import Plan

_TOL = 1e-9


class EmbeddedSystem:
    """A running system: `set_input`, `advance(t)`, `output`; `close` frees the FMUs."""

    def __init__(self, spec_file: str | Path, inputs: list[str], outputs: list[str],
                 start: float = 0.0, stop: float | None = None, seed: int | None = None):
        from cosim.master.run import prepare
        from cosim.spec.load import load_spec

        spec = load_spec(spec_file)
        spec.experiment.record = []
        spec.experiment.start = start
        if stop is not None:
            span = stop - start
            step = spec.experiment.step
            spec.experiment.stop = start + step * max(1, round(span / step + 0.5 - _TOL))
        self.plan: Plan = prepare(spec, seed=seed)
        self._stack = ExitStack()
        try:
            self.ex = self._stack.enter_context(Execution(self.plan))
            self.master = Master(self.plan, self.ex)
            self._inputs = {name: self._input_of(name) for name in inputs}
            self._reads = self._outputs_of(outputs)
            self.values = dict.fromkeys(outputs, 0.0)
            self.master.initialise()
        except BaseException:
            self._stack.close()
            raise
        self.k, self.h, self.start = 0, spec.experiment.step, start
        self._read(start)

    def _var(self, name: str) -> tuple[str, Variable]:
        """A `component.variable` of the spec as the spec sees it (its unit, its scale)."""
        return name.partition(".")[0], self.plan.variable(name)

    def _input_of(self, name: str):
        comp, var = self._var(name)
        return self.ex.simulators[comp], var

    def _outputs_of(self, names: list[str]) -> list[tuple]:
        by_comp: dict[str, list[tuple[str, Variable]]] = {}
        for name in names:
            comp, var = self._var(name)
            by_comp.setdefault(comp, []).append((name, var))
        reads = []
        for comp, items in by_comp.items():
            n = len(items)
            reads.append((self.ex.simulators[comp], [k for k, _ in items],
                          [v.scale for _, v in items], (ctypes.c_uint * n)(*[v.vr for _, v in
                                                                             items]),
                          (ctypes.c_double * n)()))
        return reads

    def set_input(self, name: str, value: float) -> None:
        sim, var = self._inputs[name]
        a, b = var.scale
        sim.call(self.start + self.k * self.h, f"setting {name}", sim.slave.setReal, [var.vr],
                 [(float(value) - b) / a])

    def advance(self, t_end: float) -> None:
        """Step the system to t_end (a whole number of base steps from the start)."""
        k_end = round((t_end - self.start) / self.h)
        if abs(self.start + k_end * self.h - t_end) > _TOL * max(1.0, abs(t_end)):
            raise UserError(f"communication point {t_end:g} s is not a whole number of the "
                             f"system's base step {self.h:g} s from {self.start:g} s")
        if k_end > self.plan.n_ticks:
            raise UserError(f"{t_end:g} s is past the experiment's stop "
                             f"{self.plan.spec.experiment.stop:g} s (set the FMU's stop time)")
        self.master.advance(self.k, k_end)
        self.k = k_end
        self._read(t_end)

    def _read(self, t: float) -> None:
        for sim, names, scales, vrs, buf in self._reads:
            sim.get_reals(vrs, buf, len(names), t)
            for name, (a, b), value in zip(names, scales, buf):
                self.values[name] = a * value + b

    def close(self) -> None:
        self._stack.close()
