"""Observers (after libcosim's): what watches an execution, told when it has started (the
FMUs initialised, tick 0), after every base step, and once when it has ended, however.

`CsvRecorder` streams the results file: CSV with `time` and one `component.variable` column
per recorded variable; a variable recorded at a coarser interval leaves its cell empty on the
rows between its samples.
Rows gather in a fixed block and go to the file when the block is full or when
`flush_interval` seconds of wall time have passed, so memory does not grow with the run and
a run killed from outside loses at most that much (a `cosim run` whose process dies in an
FMU's native code loses none: the watcher writes the rest, `cosim.master.spill`). A sidecar
YAML with the same stem carries units, intervals, the spec, seeds, FMU hashes, the package
version and the status. String variables go to a change log beside it, `STEM.strings.csv`
(time, variable, value: a row where a value differs from the one logged before, at the
sampled ticks).
`MemoryRecorder` keeps the same samples in memory and gives them as `Results` (NaN where a
column was not sampled), bit for bit what reading the CSV back gives.
"""

from __future__ import annotations

import csv
import ctypes
import time
from pathlib import Path
from typing import Protocol

import numpy as np
import yaml

from cosim.errors import RunError, UserError
from cosim.files import write_atomic
from cosim.master.execution import Execution, text_of
from cosim.master.plan import Plan
from cosim.master.results import Results, csv_lines, strings_path
from cosim.master.spill import SharedBlock

BLOCK_ROWS = 4096
FORMAT = "cosim-results/1"
_STATUS_WIDTH = 12  # "interrupted", the longest status, and a space


def sidecar_path(csv_path: Path) -> Path:
    return csv_path.with_suffix(".yaml")


def check_output(csv_path: Path, spec_file: Path) -> None:
    """Refuse an output whose sidecar would overwrite the spec or a file that is not ours."""
    side = sidecar_path(Path(csv_path)).resolve()
    if side == Path(spec_file).resolve():
        raise UserError(f"--out {csv_path}: its sidecar {side.name} would overwrite the spec; "
                         "choose another name or folder")
    if side.is_file():
        with open(side, encoding="utf-8", errors="replace") as f:
            head = f.read(64)
        if not head.startswith(f"format: {FORMAT}"):
            raise UserError(f"--out {csv_path}: {side} exists and is not a results sidecar; "
                             "it would be overwritten (choose another name)")


class Observer(Protocol):
    """Preconditions: `started` before the first `step_complete`; `finished` exactly once,
    also after a failure (then with the error)."""

    def started(self) -> None: ...

    def step_complete(self, k: int) -> None: ...

    def finished(self, status: str, **extra: object) -> None: ...


class _Sampler:
    """The recorded columns sampled at their intervals into a block of rows; `_emit` takes
    the block when it is full or when `flush_interval` s of wall time have passed."""

    def __init__(self, plan: Plan, execution: Execution, meta: dict):
        self.plan = plan
        self.n_ticks, exp = plan.n_ticks, plan.spec.experiment
        self.start, self.h, self.flush_interval = exp.start, exp.step, exp.flush_interval
        self.store = execution.store
        cols = plan.columns
        self.names = [f"{c.component}.{c.name}" for c in cols]
        # outputs come from the shared value array; other variables are read from their FMU
        src = np.zeros(len(cols), dtype=np.intp)
        self.extra: list[tuple] = []
        by_comp: dict[str, list[int]] = {}
        for i, c in enumerate(cols):
            if c.var.causality == "output":
                src[i] = execution.output_index(c.component, c.name)
            elif c.var.type == "Real":
                by_comp.setdefault(c.component, []).append(i)
        for comp, idx in by_comp.items():
            n = len(idx)
            vrs = (ctypes.c_uint * n)(*[cols[i].var.vr for i in idx])
            buf = (ctypes.c_double * n)()
            self.extra.append((execution.simulators[comp], vrs, buf, n, np.array(idx)))
        self.src = src
        scaled = [(i, c.var.scale) for i, c in enumerate(cols) if c.var.scale != (1.0, 0.0)]
        self.scaled = (1 + np.array([i for i, _ in scaled], dtype=np.intp),
                       np.array([a for _, (a, _) in scaled]),
                       np.array([b for _, (_, b) in scaled])) if scaled else None
        self._sims = execution.simulators
        self.other = [i for i, c in enumerate(cols)
                      if c.var.causality != "output" and c.var.type != "Real"]
        self.groups = sorted({c.decimation for c in cols})
        self.group_cols = {d: np.array([i for i, c in enumerate(cols) if c.decimation == d])
                           for d in self.groups}
        self.single = len(self.groups) == 1
        # components whose recorded outputs are not read every step: read when recording
        cold: dict[int, list] = {}
        for c in cols:
            sim = execution.simulators[c.component]
            if c.name in sim.cold_names and sim not in cold.get(c.decimation, []):
                cold.setdefault(c.decimation, []).append(sim)
        self.cold = cold
        self.block = np.empty((BLOCK_ROWS, len(cols) + 1))
        self.rows = 0
        self._shared: SharedBlock | None = None  # where a watcher can reach the block
        # rows where only some groups are due write only their cells, the others empty
        self._patterns: dict[tuple, list[int]] = {}
        self.row_cols: list = [None] * BLOCK_ROWS
        self.last_flush = time.perf_counter()
        self.meta = dict(meta)
        self.meta["columns"] = {
            n: {"unit": (c.var.unit.name if c.var.unit else ""), "causality": c.var.causality,
                "interval": c.decimation * self.h}
            for n, c in zip(self.names, cols)}
        self.meta["flush_interval_s"] = self.flush_interval
        # String variables: a change log (time, variable, text) beside the numeric rows,
        # taken at the sampled ticks: a row whenever a value differs from the last logged
        self.string_cols = [(f"{c.component}.{c.name}", c.component, c.var)
                            for c in plan.string_columns]
        self._strings = execution.strings
        self._last_text: dict[str, str] = {}
        self.string_changes: list[tuple[float, str, str]] = []
        if self.string_cols:
            self.meta["strings"] = {"file": None, "variables": [n for n, *_ in self.string_cols]}

    def started(self) -> None:
        self.step_complete(0)

    def step_complete(self, k: int, force: bool = False) -> None:
        """Sample tick k where a group is due (`force`: every group, the run's last row)."""
        if self.single:
            d = self.groups[0]
            if k % d and k != self.n_ticks and not force:
                return
            t = self.start + k * self.h
            for sim in self.cold.get(d, ()):
                sim.read_cold(t)
            self._fill(self.block[self.rows], k, t)
        else:
            due = [d for d in self.groups if k % d == 0 or k == self.n_ticks or force]
            if not due:
                return
            t = self.start + k * self.h
            for sim in {s for d in due for s in self.cold.get(d, ())}:
                sim.read_cold(t)
            self._fill(self.block[self.rows], k, t)
            pattern = tuple(due)
            cols = self._patterns.get(pattern)
            if cols is None:  # the columns of the due groups, with time
                idx = np.sort(np.concatenate([[0]] + [1 + self.group_cols[d] for d in due]))
                cols = self._patterns[pattern] = idx.tolist()
            self.row_cols[self.rows] = cols
            if self._shared is not None:
                self._shared.mask[self.rows] = False
                self._shared.mask[self.rows, cols] = True
        if self.string_cols:
            self._log_strings(t)
        self.rows += 1
        if self._shared is not None:
            self._shared.count[0] = self.rows
        if self.rows == BLOCK_ROWS or time.perf_counter() - self.last_flush > self.flush_interval:
            self.flush()

    def _fill(self, row: np.ndarray, k: int, t: float) -> None:
        """Row k's cells: time, the outputs from the shared values, the other variables
        from their FMUs, in the spec's units."""
        row[0] = t
        np.take(self.store, self.src, out=row[1:])
        if self.extra or self.other:
            self._read_extra(row, k)
        if self.scaled is not None:  # variables the spec reads in its own units
            idx, a, b = self.scaled
            row[idx] = row[idx] * a + b

    def _read_extra(self, row: np.ndarray, k: int) -> None:
        t = self.start + k * self.h
        for sim, vrs, buf, n, idx in self.extra:
            sim.get_reals(vrs, buf, n, t)
            row[1 + idx] = buf[:n]
        for i in self.other:
            c = self.plan.columns[i]
            getter = {"Integer": "getInteger", "Boolean": "getBoolean"}[c.var.type]
            s = self._sims[c.component]
            row[1 + i] = float(getattr(s.slave, getter)([c.var.vr])[0])

    def _log_strings(self, t: float) -> None:
        for name, comp, var in self.string_cols:
            if var.causality == "output":
                text = self._strings.get((comp, var.name), "")
            else:
                text = text_of(self._sims[comp].call(t, f"reading {var.name}",
                                                     self._sims[comp].slave.getString,
                                                     [var.vr])[0])
            if self._last_text.get(name) != text:
                self._last_text[name] = text
                self.string_changes.append((t, name, text))

    def flush(self) -> None:
        if self.rows:
            self._emit(self.block[:self.rows], self.row_cols[:self.rows])
            self.rows = 0
            if self._shared is not None:
                self._shared.count[0] = 0
        if self.string_changes:
            self._emit_strings(self.string_changes)
            self.string_changes = []
        self.last_flush = time.perf_counter()

    def _emit(self, rows: np.ndarray, row_cols: list) -> None:
        raise NotImplementedError

    def _emit_strings(self, changes: list[tuple[float, str, str]]) -> None:
        raise NotImplementedError


class CsvRecorder(_Sampler):
    """The results CSV and its sidecar, streamed; the sidecar says how the run ended. In
    a watched run (`cosim run`) its block lies in the watcher's reach (`spill`), so that a
    run that dies in native code loses none of its rows."""

    def __init__(self, plan: Plan, execution: Execution, path: Path, meta: dict):
        super().__init__(plan, execution, meta)
        self._shared = SharedBlock.make(*self.block.shape)
        if self._shared is not None:
            self.block = self._shared.cells
            self._shared.mask[:] = True  # every cell, but where a row says otherwise
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.file = open(self.path, "w", encoding="utf-8", newline="\n")
        self.file.write(",".join(["time", *self.names]) + "\n")
        self.file.flush()
        self.strings_file = None
        if self.string_cols:
            self.strings_path = strings_path(self.path)
            self.meta["strings"]["file"] = self.strings_path.name
            self.strings_file = open(self.strings_path, "w", encoding="utf-8", newline="")
            self.strings_writer = csv.writer(self.strings_file, lineterminator="\n")
            self.strings_writer.writerow(["time", "variable", "value"])
        self._write_sidecar("running")

    def _emit_strings(self, changes: list[tuple[float, str, str]]) -> None:
        try:
            self.strings_writer.writerows((repr(t), n, v) for t, n, v in changes)
            self.strings_file.flush()
        except OSError as exc:
            raise RunError(f"{self.strings_path}: cannot write the String values "
                           f"({exc.strerror or exc}); the rows before are kept") from None

    def _emit(self, rows: np.ndarray, row_cols: list) -> None:
        try:
            self.file.write(csv_lines(rows, row_cols, self.single))
            self.file.flush()
        except OSError as exc:  # a full disk, a removed folder: the file named
            raise RunError(f"{self.path}: cannot write the results ({exc.strerror or exc}); "
                           "the rows before are kept") from None

    def finished(self, status: str, **extra: object) -> None:
        failure = None
        try:
            self.flush()
        except RunError as exc:
            failure, status, extra = exc, "failed", {**extra, "error": str(exc)}
        for f in (self.file, self.strings_file):
            try:
                if f is not None:
                    f.close()
            except OSError:
                pass
        self.meta.update(extra)
        try:
            self._write_sidecar(status)
        except OSError:  # no room for a new sidecar: its status line, rewritten in place
            with open(sidecar_path(self.path), "r+b") as f:
                f.seek(len(f"format: {FORMAT}\nstatus: "))
                f.write(status.encode().ljust(_STATUS_WIDTH))
        if failure is not None:
            raise failure

    close = finished

    def _write_sidecar(self, status: str) -> None:
        """`format` and `status` first, the status padded, so that it can be rewritten in
        place where a new file cannot be written (a full disk)."""
        head = f"format: {FORMAT}\nstatus: {status.ljust(_STATUS_WIDTH)}\n"
        write_atomic(sidecar_path(self.path), head + yaml.safe_dump(self.meta, sort_keys=False))


class MemoryRecorder(_Sampler):
    """The same samples as `CsvRecorder` writes, kept in memory: `results()` after the run."""

    def __init__(self, plan: Plan, execution: Execution, meta: dict):
        super().__init__(plan, execution, meta)
        self._blocks: list[np.ndarray] = []
        self._texts: list[tuple[float, str, str]] = []
        self.status = "running"

    def _emit_strings(self, changes: list[tuple[float, str, str]]) -> None:
        self._texts.extend(changes)

    def _emit(self, rows: np.ndarray, row_cols: list) -> None:
        block = rows.copy()
        width = block.shape[1]
        if not self.single:  # the cells of groups not due at a row: not sampled
            for i, cols in enumerate(row_cols):
                if len(cols) != width:
                    keep = block[i, cols]
                    block[i, :] = np.nan
                    block[i, cols] = keep
        self._blocks.append(block)

    def finished(self, status: str, **extra: object) -> None:
        self.flush()
        self.status = status
        self.meta.update(extra)

    def results(self) -> Results:
        data = np.concatenate(self._blocks) if self._blocks else np.empty(
            (0, len(self.names) + 1))
        meta = {"format": FORMAT, "status": self.status, **self.meta}
        strings: dict[str, list[tuple[float, str]]] = {n: [] for n, *_ in self.string_cols}
        for t, name, text in self._texts:
            strings[name].append((t, text))
        return Results(data[:, 0].copy(), {n: data[:, i + 1].copy()
                                           for i, n in enumerate(self.names)}, meta, strings)
