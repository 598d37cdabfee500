"""What a diagnosis produces: its candidates (fitted effects, with what they leave) and
`DiagnosisResult`, the one value the report and the benchmark read; `to_json` is
DIR/diagnosis.json, `from_json` reads it back."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field, fields

import numpy as np

from cosim.diagnosis.residual import Residual


@dataclass
class Candidate:
    effects: tuple[str, ...]
    sets: dict[str, float]
    severity: dict[str, float]  # effect -> a
    sigma: dict[str, float] = field(default_factory=dict)  # parameter -> 1 sd
    fit_gap: float = math.nan
    fit_j: float = math.nan
    held_gaps: list[float] = field(default_factory=list)
    held_j: float = math.nan
    held_z: float = math.nan  # the largest held-out feature it moved and left, in scatters
    held_where: list[dict] = field(default_factory=list)  # where the held-out gap is left
    # how far it closes the nominal's significant group (`significance.group_shrink`; nan:
    # no group passed, or not run held out)
    group_shrink: float = math.nan
    jac: np.ndarray | None = None  # the features' Jacobian in the last effect's severities
    jac_params: dict[str, float] = field(default_factory=dict)  # their parameters' scales
    cov: np.ndarray | None = None  # the severities' covariance
    res: Residual | None = None  # the fitted features
    held_res: Residual | None = None  # the held-out features with it


# diagnosis.json's keys for the fields whose names differ
_JSON = {"j_before": "J_before", "j_floor": "J_floor", "held_j_before": "held_J_before",
         "held_j_floor": "held_J_floor"}


@dataclass
class DiagnosisResult:
    """A diagnosis from start to verdict. `chosen`, `candidates` and `ranking` are rows as
    diagnosis.json holds them (a candidate's effects, parameters, sigma, shrinks ...)."""

    fit: list[str]  # the fitting recordings' labels
    held_out: list[str]
    split: bool  # no held-out recording: fitted on each ride's first part, checked on its second
    gap_before: float
    floor: float
    held_gap_before: float
    held_floor: float
    j_before: float
    j_floor: float
    held_j_before: float
    held_j_floor: float
    max_z: float
    where: list[dict]  # the features that carry the most of J
    warnings: list[str]
    verdict: str = ""
    causes: list[str] = field(default_factory=list)
    chosen: dict | None = None
    candidates: list[dict] = field(default_factory=list)
    ranking: list[dict] = field(default_factory=list)
    log: list[str] = field(default_factory=list)
    simulations: int = 0
    simulations_by_stage: dict[str, int] = field(default_factory=dict)
    failed_runs: list[str] = field(default_factory=list)  # what the failed simulations said
    summary: str = ""
    significance: dict = field(default_factory=dict)  # the group test with the least p
    held_features: int = 0  # the held-out residual's features (the verdict counts them)
    positions: dict = field(default_factory=dict)  # effect -> its fitted position's row

    def to_json(self) -> dict:
        out = {_JSON.get(k, k): v for k, v in asdict(self).items()}
        if self.chosen is None:
            out.pop("chosen")
        out["failed_simulations"] = len(self.failed_runs)
        return out

    @classmethod
    def from_json(cls, data: dict) -> DiagnosisResult:
        back = {v: k for k, v in _JSON.items()}
        names = {f.name for f in fields(cls)}
        return cls(**{back.get(k, k): v for k, v in data.items() if back.get(k, k) in names})


def plain(x):
    """numpy's scalars and arrays as JSON's numbers and lists."""
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    if isinstance(x, np.ndarray):
        return x.tolist()
    return str(x)


