"""Where a run is, for a process that watches it from outside (`cosim run` forks the run and
waits): before each FMU step the component and the time go into a page of shared memory,
so that when the run's process dies in native code (a segfault in an FMU that was not
isolated) the watcher can still say which component, at what time, and fix the sidecar.

Preconditions: `open_page` before the fork; `CURRENT` set in the child only.
"""

from __future__ import annotations

import json
import mmap
import struct

_STEP = struct.Struct("<id")  # the component's index, the step's start time
_HEAD = 64  # bytes of the step record; the run's names and results file follow as JSON
CURRENT: mmap.mmap | None = None  # the page a run in this process writes to, if watched


def open_page() -> mmap.mmap:
    """An anonymous shared page (inherited across fork)."""
    page = mmap.mmap(-1, 1 << 16)
    _STEP.pack_into(page, 0, -1, float("nan"))
    return page


def announce(names: list[str], csv: str) -> None:
    """The run's components (by index) and its results file."""
    if CURRENT is not None:
        text = json.dumps({"names": names, "csv": csv}).encode()[: len(CURRENT) - _HEAD - 4]
        CURRENT[_HEAD:_HEAD + 4] = len(text).to_bytes(4, "little")
        CURRENT[_HEAD + 4:_HEAD + 4 + len(text)] = text


def stepping(page: mmap.mmap, index: int, t: float) -> None:
    _STEP.pack_into(page, 0, index, t)


def read(page: mmap.mmap) -> tuple[str | None, float, str | None]:
    """The component that was stepping, from when, and the results file (None: unknown)."""
    index, t = _STEP.unpack_from(page, 0)
    n = int.from_bytes(page[_HEAD:_HEAD + 4], "little")
    head = json.loads(page[_HEAD + 4:_HEAD + 4 + n]) if n else {}
    names = head.get("names") or []
    return (names[index] if 0 <= index < len(names) else None), t, head.get("csv")
