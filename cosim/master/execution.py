"""The execution: FMU instances and their buffers, created from a plan and always freed.

Each `Simulator` wraps one fmpy `FMU2Slave` and calls the raw FMI functions with value
references and ctypes buffers prepared once, so a step costs one setReal, one doStep and one
getReal, with no Python objects made per call. Outputs are read straight into the shared
value array (`Execution.values`), where every component's outputs sit side by side.
"""

from __future__ import annotations

import ctypes
from collections import deque
from contextlib import ExitStack

import numpy as np
from fmpy.fmi2 import FMU2Slave, fmi2LastSuccessfulTime, fmi2Terminated

from cosim.errors import SimulationError
from cosim.fmi.adapter import STATUS, callbacks_for, raw_functions
from cosim.fmi.unzip import extracted, prepare_python_host
from cosim.master import beacon
from cosim.master.beacon import stepping
from cosim.master.plan import Plan

_DOUBLE_P = ctypes.POINTER(ctypes.c_double)


def _uint_array(values: list[int]):
    return (ctypes.c_uint * max(1, len(values)))(*values)


class Log(deque):
    """An FMU's last log lines, counting the error and fatal ones."""

    errors = 0

    def append(self, line: str) -> None:
        if line.startswith(("[error]", "[fatal]")):
            self.errors += 1
        super().append(line)


class EndRequested(Exception):  # noqa: N818 (not an error: a component ends the run)
    """A component asked to end the run (fmi2Discard with terminateSimulation) at `time`."""

    def __init__(self, component: str, time: float):
        self.component, self.time = component, time
        super().__init__(f"component {component!r} ended the run at t = {time:.6g} s")


def numeric_outputs(info) -> list:
    """An FMU's outputs that live in the shared value array (all but String ones)."""
    return [v for v in info.of("output") if v.type != "String"]


def text_of(value: bytes | str | None) -> str:
    """An fmi2String as read through fmpy (bytes; NULL as None) as text."""
    if value is None:
        return ""
    return value.decode("utf-8", errors="replace") if isinstance(value, bytes) else value


class Simulator:
    """One FMU instance, with the buffers of its inputs and outputs."""

    def __init__(self, name: str, plan: Plan, values: np.ndarray, out_offset: int,
                 stack: ExitStack, strings: dict[tuple[str, str], str]):
        info = plan.infos[name]
        comp = plan.spec.components[name]
        self.name, self.info, self.log = name, info, Log(maxlen=50)
        self._out_offset = out_offset
        self.index, self._page = list(plan.infos).index(name), beacon.CURRENT
        self.unzip = extracted(info.path, info.sha256)
        args = dict(guid=info.md.guid, unzipDirectory=str(self.unzip),
                    modelIdentifier=info.md.coSimulation.modelIdentifier, instanceName=name)
        if comp.isolate:  # in a child process of its own (cosim.isolation)
            from cosim.master.isolation import IsolatedSlave

            self.slave = IsolatedSlave(**args, log=self.log)
            stack.callback(self.slave.close)
        else:
            prepare_python_host(self.unzip)
            self.slave = FMU2Slave(**args)
        stack.callback(self._free)
        self._instantiated = False
        self.worst = 0  # worst status returned: after error only free, after fatal nothing
        self._callbacks = callbacks_for(name, self.log)
        try:
            self.slave.instantiate(callbacks=self._callbacks, loggingOn=True)
        except Exception as exc:
            raise self.fail(0.0, f"fmi2Instantiate failed ({exc}) for {info.path}") from None
        self._instantiated = True
        f = raw_functions(self.slave)
        self._get_real, self._set_real = f["fmi2GetReal"], f["fmi2SetReal"]
        self._do_step, self.component = f["fmi2DoStep"], self.slave.component
        # outputs into values[out_offset:...]: first the real outputs another component
        # reads ("hot": read after every step), then the other real outputs ("cold": read
        # only when recorded), then non-real outputs (as floats, read after every step).
        # A component stepping over several base steps reads all after every step.
        outs = numeric_outputs(info)
        # String outputs: read after every step into `strings` (component, FMU name) -> text
        self.string_outs = [v for v in info.of("output") if v.type == "String"]
        self.string_out_vr = [v.vr for v in self.string_outs]
        self.strings = strings
        read = {lk.src_var.name for lk in plan.links if lk.src == name}
        every = plan.decimation[name] > 1
        hot = [v for v in outs if v.type == "Real" and (every or v.name in read)]
        cold = [v for v in outs if v.type == "Real" and v not in hot]
        self.n_real_out, self.n_cold = len(hot), len(cold)
        self.out_vr = _uint_array([v.vr for v in hot])
        self.cold_vr = _uint_array([v.vr for v in cold])
        self.out_ptr = ctypes.cast(values.ctypes.data + 8 * out_offset, _DOUBLE_P)
        self.cold_ptr = ctypes.cast(values.ctypes.data + 8 * (out_offset + len(hot)), _DOUBLE_P)
        first_other = out_offset + len(hot) + len(cold)
        self.other_outs = [(first_other + i, v)
                           for i, v in enumerate(v for v in outs if v.type != "Real")]
        order = hot + cold + [v for _, v in self.other_outs]
        self.out_index = {comp.spec_name(v.name): out_offset + i for i, v in enumerate(order)}
        self.cold_names = {comp.spec_name(v.name) for v in cold}
        self.n_out = len(outs)
        # connected inputs
        links = plan.inputs_of(name)
        self.real_links = [lk for lk in links if lk.dst_var.type == "Real"]
        self.other_links = [lk for lk in links if lk.dst_var.type in ("Integer", "Boolean")]
        self.string_links = [lk for lk in links if lk.dst_var.type == "String"]
        n = len(self.real_links)
        self.in_vr = _uint_array([lk.dst_var.vr for lk in self.real_links])
        self.in_buf = (ctypes.c_double * max(1, n))()
        self.in_np = np.ctypeslib.as_array(self.in_buf)[:n]
        self.n_in = n
        self.gain = np.array([lk.gain for lk in self.real_links])
        self.offset = np.array([lk.offset for lk in self.real_links])
        self.plain = bool(np.all(self.gain == 1.0) and np.all(self.offset == 0.0))
        self.src_idx = np.zeros(n, dtype=np.intp)  # filled by Execution once all are laid out
        self.extrapolated = [i for i, lk in enumerate(self.real_links) if lk.extrapolate]

    # -- FMI calls with status checks -------------------------------------------------------
    def fail(self, time: float, what: str) -> SimulationError:
        return SimulationError(self.name, time, what, list(self.log))

    def call(self, time: float, what: str, fn, *args):
        try:
            return fn(*args)
        except Exception as exc:  # fmpy raises on status > warning
            self.worst = max(self.worst, getattr(exc, "status", 3))
            raise self.fail(time, f"{what}: {exc}") from None

    def set_parameters(self, values: dict[str, object], time: float) -> None:
        comp = self.info
        by_type: dict[str, tuple[list[int], list]] = {}
        for name, value in values.items():
            var = comp.variables[name]
            vrs, vals = by_type.setdefault(var.type, ([], []))
            vrs.append(var.vr)
            vals.append(value)
        setters = {"Real": self.slave.setReal, "Integer": self.slave.setInteger,
                   "Boolean": self.slave.setBoolean, "String": self.slave.setString}
        for vtype, (vrs, vals) in by_type.items():
            self.call(time, f"setting parameters {sorted(values)}", setters[vtype], vrs, vals)

    def step(self, t: float, h: float) -> None:
        if self._page is not None:  # a watched run: where it is, in case it dies here
            stepping(self._page, self.index, t)
        errors = self.log.errors
        status = self._do_step(self.component, t, h, 1)
        if status == 2 and self.log.errors == errors and self._asks_to_end():
            raise EndRequested(self.name, self._last_successful(t))
        if status > 1:
            self.worst = max(self.worst, status)
            raise self.fail(t, f"fmi2DoStep({t:.6g}, {h:.6g}) returned "
                               f"{STATUS[status] if status < 6 else status}")

    def _asks_to_end(self) -> bool:
        """After fmi2Discard: whether the FMU set terminateSimulation (fmi2Terminated), a
        normal end of the run at its last successful time (FMI 2.0, 4.2.3). Not where the
        step logged an error: pythonfmu 0.7 reports terminated after any discard, and its
        FMUs fail by logging an error and returning False."""
        try:
            return bool(self.slave.getBooleanStatus(fmi2Terminated))
        except Exception:  # a slave that cannot say (an isolated one): a failure
            return False

    def _last_successful(self, t: float) -> float:
        try:
            return float(self.slave.getRealStatus(fmi2LastSuccessfulTime))
        except Exception:
            return t

    def set_inputs(self, values: np.ndarray, t: float) -> None:
        if self.n_in:
            np.take(values, self.src_idx, out=self.in_np)
            if not self.plain:
                self.in_np *= self.gain
                self.in_np += self.offset
            status = self._set_real(self.component, self.in_vr, self.n_in, self.in_buf)
            if status > 1:
                self.worst = max(self.worst, status)
                raise self.fail(t, "fmi2SetReal of its inputs failed")
        for link in self.other_links:
            v = values[self._other_src[id(link)]] * link.gain + link.offset
            setter = self.slave.setInteger if link.dst_var.type == "Integer" else \
                self.slave.setBoolean
            self.call(t, f"setting {link.dst_var.name}", setter, [link.dst_var.vr],
                      [int(round(v)) if link.dst_var.type == "Integer" else bool(v)])
        if self.string_links:
            self.call(t, "setting its String inputs", self.slave.setString,
                      [lk.dst_var.vr for lk in self.string_links],
                      [self.strings[(lk.src, lk.src_var.name)] for lk in self.string_links])

    def get_outputs(self, t: float) -> None:
        if self.n_real_out:
            status = self._get_real(self.component, self.out_vr, self.n_real_out, self.out_ptr)
            if status > 1:
                self.worst = max(self.worst, status)
                raise self.fail(t, "fmi2GetReal of its outputs failed")
        for index, var in self.other_outs:
            getter = {"Integer": self.slave.getInteger, "Boolean": self.slave.getBoolean}
            self.out_ptr[index - self._out_offset] = float(
                self.call(t, f"reading {var.name}", getter[var.type], [var.vr])[0])
        if self.string_outs:
            texts = self.call(t, "reading its String outputs", self.slave.getString,
                              self.string_out_vr)
            for var, text in zip(self.string_outs, texts):
                self.strings[(self.name, var.name)] = text_of(text)

    def read_cold(self, t: float) -> None:
        """Read the outputs no other component reads (for the recorder)."""
        if self.n_cold:
            status = self._get_real(self.component, self.cold_vr, self.n_cold, self.cold_ptr)
            if status > 1:
                self.worst = max(self.worst, status)
                raise self.fail(t, "fmi2GetReal of its recorded outputs failed")

    def get_reals(self, vrs, buf, n: int, t: float) -> None:
        if self._get_real(self.component, vrs, n, buf) > 1:
            raise self.fail(t, "fmi2GetReal failed")

    # -- rollback ---------------------------------------------------------------------------
    def save_state(self, t: float):
        return self.call(t, "fmi2GetFMUstate", self.slave.getFMUstate)

    def restore_state(self, state, t: float) -> None:
        self.call(t, "fmi2SetFMUstate", self.slave.setFMUstate, state)

    def free_state(self, state) -> None:
        self.slave.freeFMUstate(state)

    def _free(self) -> None:
        """Terminate and free, as FMI allows after the worst status seen. The library stays
        loaded: unloading pythonfmu binaries has crashed the host at exit (PythonFMU #228)."""
        if not self._instantiated or self.worst >= 4:  # fatal: no further call is allowed
            return
        if self.worst < 3:
            try:
                self.slave.terminate()
            except Exception:  # a failed FMU may refuse to terminate; it is freed all the same
                pass
        self.slave.fmi2FreeInstance(self.component)
        self._instantiated = False


class Execution:
    """All simulators of a plan and the shared value store; a context manager that frees all.

    `store` has two halves of `size` slots: `values`, every output as last read (a component
    stepping over several base steps is ahead of the master time there), and `held`, the
    outputs of such components as of their last communication point. An input whose source
    steps more coarsely than its destination reads `held`: zero-order hold, no look-ahead.
    """

    def __init__(self, plan: Plan):
        self.plan = plan
        self._stack = ExitStack()
        total = sum(len(numeric_outputs(info)) for info in plan.infos.values())
        n_params = sum(1 for lk in plan.links if lk.src_var.causality != "output"
                       and lk.src_var.type != "String")
        self.size = total + n_params
        self.store = np.zeros(2 * self.size)
        self.values, self.held = self.store[:self.size], self.store[self.size:]
        self.simulators: dict[str, Simulator] = {}
        self.param_slots: list[tuple[int, str, object]] = []
        self.held_slices: list[tuple[int, int, int]] = []  # (first, end, decimation)
        # String values by (component, FMU variable name): outputs as last read, and the
        # String parameters other components read (latest value: no zero-order hold)
        self.strings: dict[tuple[str, str], str] = {}
        self.string_params: list[tuple[str, object]] = []

    def __enter__(self) -> Execution:
        try:
            self._open()
        except BaseException:
            self._stack.close()
            raise
        return self

    def __exit__(self, *exc) -> None:
        self._stack.close()

    def _open(self) -> None:
        plan, offset = self.plan, 0
        for name in plan.spec.components:
            sim = Simulator(name, plan, self.store, offset, self._stack, self.strings)
            self.simulators[name] = sim
            if plan.decimation[name] > 1:
                self.held_slices.append((offset, offset + sim.n_out, plan.decimation[name]))
            offset += sim.n_out
        # parameter sources get slots after the outputs, filled once after initialisation
        slot_of: dict[tuple[str, str], int] = {}
        for link in plan.links:
            if link.src_var.type == "String":
                if link.src_var.causality != "output":
                    self.string_params.append((link.src, link.src_var))
                continue
            if link.src_var.causality != "output":
                key = (link.src, link.src_var.name)
                if key not in slot_of:
                    slot_of[key] = offset
                    self.param_slots.append((offset, link.src, link.src_var))
                    offset += 1
        for sim in self.simulators.values():
            src = []
            for link in sim.real_links:
                src.append(self.index_of(link, slot_of))
            sim.src_idx[:] = src
            sim._other_src = {id(lk): self.index_of(lk, slot_of) for lk in sim.other_links}

    def index_of(self, link, slot_of) -> int:
        """Where in `store` a link's destination reads its source."""
        if link.src_var.causality != "output":
            return slot_of[(link.src, link.src_var.name)]
        src = self.simulators[link.src]
        i = src.out_index[self.plan.spec.components[link.src].spec_name(link.src_var.name)]
        dec = self.plan.decimation
        return i + self.size if dec[link.src] > dec[link.dst] else i

    def output_index(self, comp: str, name: str) -> int:
        """Where in `store` an output stands as of the master time (held if stepping coarsely)."""
        i = self.simulators[comp].out_index[name]
        return i + self.size if self.plan.decimation[comp] > 1 else i

    def publish(self, k: int, n_ticks: int) -> None:
        """At tick k, copy to `held` the outputs of components whose step ends there."""
        for first, end, d in self.held_slices:
            if k % d == 0 or k == n_ticks:
                self.held[first:end] = self.values[first:end]
