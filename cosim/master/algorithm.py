"""The master algorithm: integer ticks of the base step, a decimation factor per component.

At tick k a component with decimation d steps when k % d == 0, from t = start + k*h over
d*h (the last step shortened to end at stop). Inputs are held between updates; a connection
may extrapolate its source linearly to the destination's communication point instead.
Gauss-Seidel steps the stages in order, each reading the newest outputs; Jacobi sets every
due component's inputs from the same point, then steps them all. A stage of several
components is an algebraic loop, iterated by rollback until its connections agree.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from cosim.errors import LoopError, SimulationError
from cosim.master.execution import Execution, Simulator, text_of
from cosim.master.plan import Plan


class _Extrapolation:
    """Linear extrapolation of one input from its source's last two updates."""

    def __init__(self, sim: Simulator, i: int, src: str, idx: int):
        self.sim, self.i, self.src, self.idx = sim, i, src, idx
        self.t0 = self.t1 = None
        self.v0 = self.v1 = 0.0

    def source_updated(self, t: float, values: np.ndarray) -> None:
        self.t0, self.v0 = self.t1, self.v1
        self.t1, self.v1 = t, float(values[self.idx])

    def apply(self, t: float) -> None:
        if self.t0 is None or self.t1 == self.t0:
            return
        slope = (self.v1 - self.v0) / (self.t1 - self.t0)
        link = self.sim.real_links[self.i]
        self.sim.in_np[self.i] = (self.v1 + slope * (t - self.t1)) * link.gain + link.offset


class Master:
    def __init__(self, plan: Plan, execution: Execution):
        self.plan, self.ex = plan, execution
        exp = plan.spec.experiment
        self.h, self.start, self.n_ticks = exp.step, exp.start, plan.n_ticks
        sims = execution.simulators
        self.stages = [[sims[c] for c in stage] for stage in plan.stages]
        self.dec = {c: d for c, d in plan.decimation.items()}
        self.extrap: dict[str, list[_Extrapolation]] = {c: [] for c in sims}
        self.extrap_src: dict[str, list[_Extrapolation]] = {c: [] for c in sims}
        for sim in sims.values():
            for i in sim.extrapolated:
                link = sim.real_links[i]
                e = _Extrapolation(sim, i, link.src, int(sim.src_idx[i]) % execution.size)
                self.extrap[sim.name].append(e)
                self.extrap_src[link.src].append(e)
        self.jacobi = exp.algorithm == "jacobi"
        self.loops = exp.loops
        self.iterations = 0  # total loop iterations, for reports

    # -- initialisation ---------------------------------------------------------------------
    def initialise(self) -> None:
        plan, exp, values = self.plan, self.plan.spec.experiment, self.ex.values
        for name, sim in self.ex.simulators.items():
            comp = plan.spec.components[name]
            sim.call(exp.start, "fmi2SetupExperiment", sim.slave.setupExperiment, None,
                     exp.start, exp.stop)
            params = dict(plan.parameters.get(name, {}))
            if name in plan.seeds:
                params[comp.fmu_name("seed")] = plan.seeds[name]
            if params:
                sim.set_parameters(params, exp.start)
            sim.call(exp.start, "fmi2EnterInitializationMode", sim.slave.enterInitializationMode)
        for sim in self.ex.simulators.values():
            sim.call(exp.start, "fmi2ExitInitializationMode", sim.slave.exitInitializationMode)
        getters = {"Real": "getReal", "Integer": "getInteger", "Boolean": "getBoolean"}
        for src, var in self.ex.string_params:
            sim = self.ex.simulators[src]
            self.ex.strings[(src, var.name)] = text_of(
                sim.call(exp.start, f"reading {var.name}", sim.slave.getString, [var.vr])[0])
        for slot, src, var in self.ex.param_slots:
            sim = self.ex.simulators[src]
            values[slot] = float(sim.call(exp.start, f"reading {var.name}",
                                          getattr(sim.slave, getters[var.type]), [var.vr])[0])
        # outputs, then one Gauss-Seidel pass so outputs with direct feedthrough see inputs
        for sim in self.ex.simulators.values():
            sim.get_outputs(exp.start)
        self.ex.held[:] = values
        for stage in self.stages:
            self._exchange(stage, exp.start)
        for sim in self.ex.simulators.values():
            for e in self.extrap_src[sim.name]:
                e.source_updated(exp.start, values)

    def _exchange(self, stage: list[Simulator], t: float) -> None:
        """Set inputs and read outputs without stepping (iterated to a fixed point in loops)."""
        values, held, store = self.ex.values, self.ex.held, self.ex.store
        for _ in range(self.loops.max_iterations if len(stage) > 1 else 1):
            before = values.copy()
            for sim in stage:
                sim.set_inputs(store, t)
                sim.get_outputs(t)
                held[:] = values
            if len(stage) == 1 or np.allclose(values, before, rtol=0,
                                              atol=self.loops.tolerance):
                return

    # -- stepping ---------------------------------------------------------------------------
    def run(self, on_tick: Callable[[int], None], progress: Callable[[float], None] | None = None
            ) -> None:
        """Step from start to stop; `on_tick(k)` runs after every tick (observers)."""
        self.advance(0, self.n_ticks, on_tick, progress)

    def advance(self, k0: int, k1: int, on_tick: Callable[[int], None] | None = None,
                progress: Callable[[float], None] | None = None) -> None:
        """Step ticks k0 .. k1 - 1 (the system as an FMU steps a stretch at a time); a
        component stepping over d ticks steps where k is a multiple of d."""
        h, start, n = self.h, self.start, self.n_ticks
        stages = [(st if len(st) > 1 else st[0], self.dec[st[0].name]) for st in self.stages]
        held = bool(self.ex.held_slices)
        values = self.ex.values
        last_report = time.perf_counter()
        for k in range(k0, k1):
            t = start + k * h
            if self.jacobi:
                due = [(s, d) for s, d in stages if k % d == 0]
                for s, _ in due:
                    if not isinstance(s, list):
                        self._set_inputs(s, t)
                for s, d in due:
                    hk = min(d, n - k) * h
                    if isinstance(s, list):
                        self._iterate(s, t, hk)
                    else:
                        s.step(t, hk)
                for s, d in due:
                    if not isinstance(s, list):
                        self._get_outputs(s, t + min(d, n - k) * h)
            else:
                for s, d in stages:
                    if k % d:
                        continue
                    hk = min(d, n - k) * h
                    if isinstance(s, list):
                        self._iterate(s, t, hk)
                        continue
                    self._set_inputs(s, t)
                    s.step(t, hk)
                    self._get_outputs(s, t + hk)
            if held:
                self.ex.publish(k + 1, n)
            if not math.isfinite(values.sum()):  # (1 us a tick: a sum carries nan and inf)
                self._not_finite(start + (k + 1) * h)
            if on_tick is not None:
                on_tick(k + 1)
            if progress is not None and k % 1000 == 0:
                now = time.perf_counter()
                if now - last_report > 0.5:
                    progress((k + 1) / n)
                    last_report = now

    def _not_finite(self, t: float) -> None:
        """An output turned nan or infinite (an FMU that diverged, a division by zero):
        the run stops, naming the component, the variable and the time."""
        values = self.ex.values
        finite = np.isfinite(values)
        if finite.all():
            return  # large finite outputs whose sum overflowed: nothing is wrong
        bad = int(np.flatnonzero(~finite)[0])
        for sim in self.ex.simulators.values():
            for name, i in sim.out_index.items():
                if i == bad:
                    raise sim.fail(t, f"its output {name} is {values[bad]} (valid: a finite "
                                      "number; the run stops here)")
        raise SimulationError("?", t, f"a value the master holds is {values[bad]}", [])

    def _set_inputs(self, sim: Simulator, t: float) -> None:
        sim.set_inputs(self.ex.store, t)
        if self.extrap[sim.name]:
            for e in self.extrap[sim.name]:
                e.apply(t)
            if sim._set_real(sim.component, sim.in_vr, sim.n_in, sim.in_buf) > 1:
                raise sim.fail(t, "fmi2SetReal of its extrapolated inputs failed")

    def _get_outputs(self, sim: Simulator, t: float) -> None:
        sim.get_outputs(t)
        for e in self.extrap_src[sim.name]:
            e.source_updated(t, self.ex.values)

    def _iterate(self, members: list[Simulator], t: float, hk: float) -> None:
        """Fixed-point iteration of an algebraic loop over one step, with rollback."""
        values, store, tol = self.ex.values, self.ex.store, self.loops.tolerance
        size = self.ex.size
        states = [m.save_state(t) for m in members]
        try:
            guess = store.copy()
            for _ in range(self.loops.max_iterations):
                self.iterations += 1
                for m in members:
                    m.set_inputs(guess, t)
                for m in members:
                    m.step(t, hk)
                for m in members:
                    m.get_outputs(t + hk)
                residual = float(np.max(np.abs(values - guess[:size])))
                if residual <= tol * (1.0 + float(np.max(np.abs(values)))):
                    for m in members:
                        for e in self.extrap_src[m.name]:
                            e.source_updated(t + hk, values)
                    return
                guess = store.copy()
                for m, s in zip(members, states):
                    m.restore_state(s, t)
            names = ", ".join(m.name for m in members)
            raise LoopError(f"algebraic loop of {names} did not converge at t = {t:.6g} s: "
                            f"residual {residual:.3g} after {self.loops.max_iterations} "
                            f"iterations (tolerance {tol:g}; raise "
                            "experiment.loops.max_iterations or break the loop)")
        finally:
            for m, s in zip(members, states):
                m.free_state(s)
