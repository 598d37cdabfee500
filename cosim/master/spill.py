"""The recorder's rows not yet written, where a watcher can reach them: `cosim run` forks
its run and waits (`cosim.cli.watch`); the run's results recorder keeps its block of rows
in a shared mapping made before the fork, with the count of rows in it. When the run's
process dies in native code (a segfault in an FMU that was not isolated), the watcher
appends those rows to the results file, so that no row the run computed is lost.

The mapping is address space: a page costs memory only once the block touches it.
Preconditions: `open_area` before the fork; `CURRENT` set in the child only; `rescue` after
the child has died.
"""

from __future__ import annotations

import mmap
import struct
from pathlib import Path

import numpy as np

from cosim.master.results import csv_lines

_HEAD = struct.Struct("<qqq")  # rows in the block, its width, its capacity in rows
_DATA = 64  # bytes before the block; the block's cells (float64), then its masks (bool)
SIZE = 1 << 26  # 64 MB: a block of 4096 rows up to about 1800 columns wide
CURRENT: mmap.mmap | None = None  # the area a run in this process records into, if watched


def open_area() -> mmap.mmap:
    area = mmap.mmap(-1, SIZE)  # anonymous and shared: the child's writes reach the parent
    _HEAD.pack_into(area, 0, 0, 0, 0)
    return area


class SharedBlock:
    """A recorder's block (`cells`), which cells of each row were sampled (`mask`) and how
    many rows it holds (`count[0]`), in the area; None from `make` where it does not fit."""

    def __init__(self, area: mmap.mmap, capacity: int, width: int):
        _HEAD.pack_into(area, 0, 0, width, capacity)
        self.count = np.frombuffer(area, dtype=np.int64, count=1)
        self.cells, self.mask = _views(area, capacity, width)

    @classmethod
    def make(cls, capacity: int, width: int) -> SharedBlock | None:
        if CURRENT is None or _DATA + 9 * capacity * width > len(CURRENT):
            return None
        return cls(CURRENT, capacity, width)


def _views(area: mmap.mmap, capacity: int, width: int) -> tuple[np.ndarray, np.ndarray]:
    """The block's cells (capacity x width, float64) and its masks (bool) in the area."""
    n = capacity * width
    cells = np.frombuffer(area, dtype=np.float64, count=n, offset=_DATA)
    mask = np.frombuffer(area, dtype=np.bool_, count=n, offset=_DATA + 8 * n)
    return cells.reshape(capacity, width), mask.reshape(capacity, width)


def rescue(area: mmap.mmap, csv_path: Path) -> int:
    """Append the rows the dead run had not written to its results file; how many."""
    rows, width, capacity = _HEAD.unpack_from(area, 0)
    if not 0 < rows <= capacity:
        return 0
    cells, mask = _views(area, capacity, width)
    cols = [np.flatnonzero(m).tolist() for m in mask[:rows]]
    with open(csv_path, "a", encoding="utf-8", newline="\n") as f:
        f.write(csv_lines(cells[:rows], cols, single=False))
    return rows
