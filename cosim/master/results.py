"""Reading our results files back: columns as float arrays (NaN where not sampled)."""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim.errors import RecordingError
from cosim.spec.yamlsrc import safe_load


def strings_path(csv_path: Path) -> Path:
    """The change log of a run's String variables, beside its results CSV."""
    return csv_path.with_name(f"{csv_path.stem}.strings.csv")


@dataclass
class Results:
    time: np.ndarray
    columns: dict[str, np.ndarray]
    meta: dict
    strings: dict[str, list[tuple[float, str]]] = field(default_factory=dict)  # changes

    def __getitem__(self, name: str) -> np.ndarray:
        return self.time if name == "time" else self.columns[name]

    def unit(self, name: str) -> str:
        return self.meta.get("columns", {}).get(name, {}).get("unit", "")


def csv_lines(rows: np.ndarray, row_cols: list, single: bool) -> str:
    """The rows as results-file lines (`row_cols`: each row's sampled cells; `single`: all).
    """
    lines = []
    width = rows.shape[1]
    for r, cols in zip(rows.tolist(), row_cols):
        if single or len(cols) == width:
            lines.append(",".join(map(repr, r)))
        else:
            cells = [""] * width
            for i in cols:
                cells[i] = repr(r[i])
            lines.append(",".join(cells))
    return "\n".join(lines).replace("nan", "") + "\n"


def read_results(path: str | Path) -> Results:
    """Read a results CSV and its sidecar; a file cut short by a crash reads up to its last
    complete row. Empty fields (a column not sampled at that row) read as NaN."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise RecordingError(f"{path}: not a text file (byte {exc.start} is not UTF-8): a "
                             "results file is a CSV") from None
    head, _, body = text.partition("\n")
    header = head.strip().split(",")
    body = body[:body.rfind("\n") + 1]  # a partial last line from a run killed mid-write
    if body.strip():
        for _ in range(2):  # twice: ",,," holds two empty fields
            body = body.replace(",,", ",nan,")
        body = body.replace(",\n", ",nan\n")
        try:
            data = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2, dtype=float)
        except ValueError as exc:
            raise RecordingError(
                f"{path}: not a results file of cosim as its sidecar "
                f"{path.with_suffix('.yaml').name} says (its rows are not numbers under one "
                f"header line: {exc}); a measured recording's sidecar has run:, sensor: and "
                "columns:, not format: cosim-results") from None
    else:
        data = np.empty((0, len(header)))
    data = data.reshape(-1, len(header))
    side = path.with_suffix(".yaml")
    meta = safe_load(side.read_text(encoding="utf-8"), str(side)) if side.is_file() else {}
    meta = meta or {}
    strings: dict[str, list[tuple[float, str]]] = {}
    if isinstance(meta.get("strings"), dict):
        strings = {n: [] for n in meta["strings"].get("variables", [])}
        log = strings_path(path)
        if log.is_file():
            with open(log, encoding="utf-8", newline="") as f:
                for row in list(csv.reader(f))[1:]:
                    if len(row) == 3 and row[1] in strings:
                        strings[row[1]].append((float(row[0]), row[2]))
    return Results(data[:, 0], {h: data[:, i] for i, h in enumerate(header) if i}, meta,
                   strings)
