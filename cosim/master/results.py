"""Reading our results files back: columns as float arrays (NaN where not sampled)."""

from __future__ import annotations

import io
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cosim.spec.yamlsrc import safe_load


@dataclass
class Results:
    time: np.ndarray
    columns: dict[str, np.ndarray]
    meta: dict

    def __getitem__(self, name: str) -> np.ndarray:
        return self.time if name == "time" else self.columns[name]

    def unit(self, name: str) -> str:
        return self.meta.get("columns", {}).get(name, {}).get("unit", "")


def read_results(path: str | Path) -> Results:
    """Read a results CSV and its sidecar; a file cut short by a crash reads up to its last
    complete row. Empty fields (a column not sampled at that row) read as NaN."""
    path = Path(path)
    text = path.read_text(encoding="utf-8")
    head, _, body = text.partition("\n")
    header = head.strip().split(",")
    body = body[:body.rfind("\n") + 1]  # a partial last line from a run killed mid-write
    if body.strip():
        for _ in range(2):  # twice: ",,," holds two empty fields
            body = body.replace(",,", ",nan,")
        body = body.replace(",\n", ",nan\n")
        data = np.loadtxt(io.StringIO(body), delimiter=",", ndmin=2, dtype=float)
    else:
        data = np.empty((0, len(header)))
    data = data.reshape(-1, len(header))
    side = path.with_suffix(".yaml")
    meta = safe_load(side.read_text(encoding="utf-8"), str(side)) if side.is_file() else {}
    return Results(data[:, 0], {h: data[:, i] for i, h in enumerate(header) if i}, meta or {})
