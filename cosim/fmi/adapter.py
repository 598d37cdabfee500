"""The one place that reaches into fmpy's private parts: the FMI callback structs (its
logger thunk kept alive for the process) and a slave's raw function table."""

from __future__ import annotations

from collections import deque
from functools import partial

from fmpy.fmi2 import defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

STATUS = ["ok", "warning", "discard", "error", "fatal", "pending"]


# The FMI callback structs live as long as the process: a native FMU may still call its
# logger after fmi2FreeInstance (at process exit, say), and a collected ctypes thunk would
# then be freed memory. One struct per component name, reused by later runs in the process
# (a study runs thousands): the logger writes into the log of the instance now using it.
_CALLBACKS: dict[str, tuple[fmi2CallbackFunctions, list]] = {}


def _log_into(sink: list, env, instance, status, category, message) -> None:
    # FMI's message is a printf format; ctypes cannot take its arguments, so it is shown as
    # it is, a doubled '%' as one (our FMUs' C front passes the text so, formatted)
    text = message.decode("utf-8", "replace").replace("%%", "%") if message else ""
    sink[0].append(f"[{STATUS[status] if 0 <= status < 6 else status}] {text}")


def callbacks_for(name: str, log: deque) -> fmi2CallbackFunctions:
    if name not in _CALLBACKS:
        sink: list = [log]
        callbacks = fmi2CallbackFunctions()
        callbacks.logger = fmi2CallbackLoggerTYPE(partial(_log_into, sink))
        callbacks.allocateMemory = defaultCallbacks.allocateMemory
        callbacks.freeMemory = defaultCallbacks.freeMemory
        _CALLBACKS[name] = (callbacks, sink)
    callbacks, sink = _CALLBACKS[name]
    sink[0] = log
    return callbacks


def raw_functions(slave) -> dict:
    """The slave's FMI functions by name, called with ctypes buffers prepared once (fmpy
    keeps them in a private table; its wrappers allocate per call)."""
    return slave._functions
