"""A component in its own process (`isolate: true` in the spec), as libcosim's proxy does.

`IsolatedSlave` stands where fmpy's FMU2Slave would: the same methods, and in `_functions`
the three hot calls (fmi2SetReal, fmi2DoStep, fmi2GetReal) as Python callables with the C
signatures, each forwarded over a pipe to a child process that holds the real FMU. Inputs
are sent without waiting (an error comes back with the next reply); a step and a read wait.
If the child dies (a segfault, an abort), the next reply never comes: the run stops with a
`SimulationError` that names the component, the simulation time, the signal and what the
FMU logged, and the results up to then stay on disk.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import signal
from collections import deque

from fmpy.fmi2 import FMU2Slave

_DEAD = "process died"


class _Failed(Exception):
    def __init__(self, message: str, status: int = 3):
        super().__init__(message)
        self.status = status


class IsolatedSlave:
    """fmpy's FMU2Slave interface over a child process that holds the FMU."""

    def __init__(self, guid: str, unzipDirectory: str, modelIdentifier: str,
                 instanceName: str, log: deque):
        self.name, self.log, self.t = instanceName, log, 0.0
        ctx = multiprocessing.get_context("spawn")
        self._conn, child = ctx.Pipe()
        self._proc = ctx.Process(target=_serve, name=f"cosim-isolated-{instanceName}",
                                 args=(child, guid, unzipDirectory, modelIdentifier,
                                       instanceName), daemon=True)
        self._proc.start()
        child.close()
        self.dead: str | None = None
        self._prefetched: dict[str, tuple] = {}  # reads answered with the last step
        self._used: list[str] = []  # which of them the parent took
        self._sets: list[tuple[bytes, bytes]] = []  # inputs to set before the next request
        self.component = 1  # the child's instance; a handle only
        self._functions = {"fmi2SetReal": self._set_real, "fmi2DoStep": self._do_step,
                           "fmi2GetReal": self._get_real}

    # -- the pipe -------------------------------------------------------------------------
    def _died(self, what: str):
        from cosim.errors import SimulationError

        if self.dead is None:
            self._proc.join(2.0)
            code = self._proc.exitcode
            if code is not None and code < 0:
                try:
                    how = f"signal {-code}, {signal.Signals(-code).name}"
                except ValueError:
                    how = f"signal {-code}"
            else:
                how = f"exit code {code}"
            self.dead = f"its isolated {_DEAD} ({how}) in {what}"
        return SimulationError(self.name, self.t, self.dead, list(self.log))

    def _send(self, msg: tuple, what: str) -> None:
        if self.dead is not None:
            raise self._died(what)
        sets, self._sets = self._sets, []
        try:
            self._conn.send((msg, sets))
        except (BrokenPipeError, ConnectionResetError, EOFError, OSError):
            raise self._died(what) from None

    def _reply(self, what: str):
        try:
            reply = self._conn.recv()
        except (EOFError, ConnectionResetError, OSError):
            raise self._died(what) from None
        status, value, lines = reply
        self.log.extend(lines)
        return status, value

    def _request(self, msg: tuple, what: str):
        self._send(msg, what)
        return self._reply(what)

    def _read(self, msg: tuple, what: str):
        """A read: from the values the last step's reply carried, else asked for."""
        key = repr(msg)
        hit = self._prefetched.pop(key, None)
        if hit is not None:
            self._used.append(key)
            return hit
        return self._request(msg, what)

    # -- the hot calls, with the C signatures our execution uses -----------------------------
    def _set_real(self, component, vrs, n: int, values) -> int:
        self._prefetched.clear()
        self._sets.append((ctypes.string_at(vrs, 4 * n), ctypes.string_at(values, 8 * n)))
        return 0

    def _do_step(self, component, t: float, h: float, no_prior: int) -> int:
        self.t = t
        used, self._used = self._used, []
        status, reads = self._request(("step", t, h, used), f"fmi2DoStep({t:.6g}, {h:.6g})")
        self._prefetched = reads
        return status

    def _get_real(self, component, vrs, n: int, out) -> int:
        status, data = self._read(("get", ctypes.string_at(vrs, 4 * n)), "fmi2GetReal")
        if status <= 1:
            ctypes.memmove(out, data, 8 * n)
        return status

    # -- everything else: by name ---------------------------------------------------------
    def _call(self, name: str, *args):
        msg = ("call", name, args)
        if name.startswith("get") and name != "getFMUstate":
            status, value = self._read(msg, name)
        else:
            self._prefetched.clear()
            status, value = self._request(msg, name)
        if status > 1:
            raise _Failed(f"{name} failed: {value}", status)
        return value

    def instantiate(self, callbacks=None, loggingOn: bool = False, visible: bool = False):
        return self._call("instantiate", loggingOn, visible)

    def __getattr__(self, name: str):
        if name.startswith("_"):
            raise AttributeError(name)
        return lambda *args: self._call(name, *args)

    def terminate(self):
        return None if self.dead else self._call("terminate")

    def fmi2FreeInstance(self, component) -> None:
        if not self.dead:
            self._call("fmi2FreeInstance")

    def close(self) -> None:
        """Stop the child (it is also a daemon: it cannot outlive this process)."""
        if self.dead is None and self._proc.is_alive():
            try:
                self._conn.send((("close",), []))
            except OSError:
                pass
        self._proc.join(5.0)
        if self._proc.is_alive():
            self._proc.kill()
            self._proc.join()
        self._conn.close()


def _serve(conn, guid: str, unzip: str, model: str, name: str) -> None:
    """The child: hold the FMU and answer the parent's requests until told to close. A
    Ctrl-C reaches the whole process group: the parent ends the run, the child waits to be
    told."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from cosim.fmi.adapter import callbacks_for, raw_functions

    log: deque = deque(maxlen=50)
    slave = FMU2Slave(guid=guid, unzipDirectory=unzip, modelIdentifier=model,
                      instanceName=name)
    f = raw_functions(slave)
    set_real, do_step, get_real = f["fmi2SetReal"], f["fmi2DoStep"], f["fmi2GetReal"]
    states: dict[int, object] = {}
    pending = 0  # the worst status of the inputs sent without a reply
    asked: dict[str, tuple] = {}  # reads since the last step, by key
    known: dict[str, tuple] = {}  # the reads sent with the last step's reply

    def drain() -> list[str]:
        lines = list(log)
        log.clear()
        return lines

    def read(msg: tuple) -> tuple:
        if msg[0] == "get":
            n = len(msg[1]) // 4
            vrs = (ctypes.c_uint * n).from_buffer_copy(msg[1])
            buf = (ctypes.c_double * n)()
            return get_real(slave.component, vrs, n, buf), bytes(buf)
        try:
            return 0, getattr(slave, msg[1])(*msg[2])
        except Exception as exc:
            return getattr(exc, "status", 3), str(exc)

    while True:
        msg, sets = conn.recv()
        for vr_bytes, value_bytes in sets:
            n = len(vr_bytes) // 4
            vrs = (ctypes.c_uint * n).from_buffer_copy(vr_bytes)
            vals = (ctypes.c_double * n).from_buffer_copy(value_bytes)
            pending = max(pending, set_real(slave.component, vrs, n, vals))
        op = msg[0]
        if op == "step":
            # the reads after the last step (asked, or taken from its reply), read again
            wanted = dict(asked)
            wanted.update((k, known[k]) for k in msg[3] if k in known)
            asked.clear()
            status = max(pending, do_step(slave.component, msg[1], msg[2], 1))
            pending = 0
            reads = {k: read(m) for k, m in wanted.items()} if status <= 1 else {}
            known = wanted
            conn.send((status, reads, drain()))
        elif op == "get" or op == "call" and msg[1].startswith("get") \
                and msg[1] != "getFMUstate":
            asked[repr(msg)] = msg
            status, value = read(msg)
            conn.send((status, value, drain()))
        elif op == "call":
            method, args = msg[1], msg[2]
            try:
                if method == "instantiate":
                    value = slave.instantiate(callbacks=callbacks_for(name, log),
                                              loggingOn=args[0], visible=args[1])
                elif method == "fmi2FreeInstance":
                    value = slave.fmi2FreeInstance(slave.component)
                elif method == "getFMUstate":
                    key = len(states) + 1 + max(states, default=0)
                    states[key] = slave.getFMUstate()
                    value = key
                elif method in ("setFMUstate", "freeFMUstate"):
                    value = getattr(slave, method)(states[args[0]])
                    if method == "freeFMUstate":
                        del states[args[0]]
                else:
                    value = getattr(slave, method)(*args)
                conn.send((0, value, drain()))
            except Exception as exc:  # the parent raises it as that call's failure
                conn.send((getattr(exc, "status", 3), str(exc), drain()))
        elif op == "close":
            break
    conn.close()
