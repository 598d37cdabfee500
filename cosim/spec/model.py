"""System specs as validated dataclasses (`load.load_spec` makes them).

A spec names components (an FMU or a pythonfmu source, parameters, a communication interval,
a variable-name map), connections `a.x -> b.u` (gain, offset, linear extrapolation), and an
experiment (start, stop, base step, algorithm, seed, recording), and `constants:` that
parameters use as "= expression"; a parameter "path:FILE" is FILE relative to the spec that
writes it, passed to the FMU as an absolute path. `extends:` merges a base spec:
components merge key by key (`null` deletes one, `replace: true` replaces it), connections are
edited by destination (`remove:`, `add:`). Every error names file, line and key path.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


@dataclass
class ComponentSpec:
    name: str
    fmu: Path
    parameters: dict[str, Any] = field(default_factory=dict)
    interval: float | None = None
    variables: dict[str, str] = field(default_factory=dict)  # spec name -> FMU name
    dependencies: dict[str, list[str]] | None = None  # output -> inputs it feeds through
    where: str = "?"
    param_where: dict[str, str] = field(default_factory=dict)
    # spec name -> how the spec reads the FMU's number: {"unit", "factor", "offset"}
    scales: dict[str, dict[str, Any]] = field(default_factory=dict)
    isolate: bool = False
    interval_where: str = "?"  # where `interval:` is written (file:line)

    def fmu_name(self, name: str) -> str:
        return self.variables.get(name, name)

    def spec_name(self, fmu_name: str) -> str:
        for ours, theirs in self.variables.items():
            if theirs == fmu_name:
                return ours
        return fmu_name


@dataclass
class ConnectionSpec:
    src: tuple[str, str]
    dst: tuple[str, str]
    gain: float = 1.0
    offset: float = 0.0
    extrapolate: bool = False
    where: str = "?"

    @property
    def key(self) -> str:
        return f"{self.dst[0]}.{self.dst[1]}"

    def __str__(self) -> str:
        return f"{self.src[0]}.{self.src[1]} -> {self.dst[0]}.{self.dst[1]}"


@dataclass
class RecordGroup:
    patterns: list[str]
    interval: float | None  # None: the base step
    where: str = "?"


@dataclass
class LoopSettings:
    solve: bool = False
    tolerance: float = 1e-9
    max_iterations: int = 50


@dataclass(frozen=True)
class TimedSet:
    """`experiment.schedule`: at `at` s, the variable `target` (component.variable) takes
    `value` (a manipulator: `cosim.master.schedule`)."""

    at: float
    target: str
    value: Any
    where: str = "?"


@dataclass
class ExperimentSpec:
    stop: float
    step: float
    start: float = 0.0
    algorithm: str = "gauss-seidel"
    order: list[str] | None = None
    seed: int = 0
    loops: LoopSettings = field(default_factory=LoopSettings)
    record: list[RecordGroup] = field(default_factory=list)
    flush_interval: float = 0.2  # seconds of wall time between flushes of the results file
    schedule: list[TimedSet] = field(default_factory=list)  # timed sets, in time order


@dataclass
class SystemSpec:
    name: str
    file: Path
    components: dict[str, ComponentSpec]
    connections: list[ConnectionSpec]
    experiment: ExperimentSpec
    description: str = ""
    constants: dict[str, float] = field(default_factory=dict)
    raw: dict[str, Any] = field(default_factory=dict)


ALGORITHMS = ("jacobi", "gauss-seidel")








