"""What the master needs to know of one FMU: its variables, their units and dependencies.

A thin layer over `fmpy.read_model_description`, with errors that name the file and say
what would be valid. Sources (`*.py`) are built on demand.
"""

from __future__ import annotations

import hashlib
import zipfile
from dataclasses import dataclass
from pathlib import Path
from xml.etree import ElementTree as ET

from fmpy import read_model_description
from fmpy.model_description import ModelDescription, ModelVariable

from cosim.errors import FmuError
from cosim.fmi.build import BuildError, ensure_built
from cosim.fmi.platform import platform_folder
from cosim.fmi.unzip import unsafe_entry
from cosim.spec.units import BASE, Unit, UnitError, parse_unit


@dataclass
class Variable:
    name: str
    vr: int
    type: str  # Real, Integer, Boolean, String (Enumeration counts as Integer)
    causality: str
    variability: str
    start: object
    unit: Unit | None
    unit_problem: str | None = None
    scale: tuple[float, float] = (1.0, 0.0)  # the spec's value = a * the FMU's number + b


@dataclass
class FmuInfo:
    path: Path
    md: ModelDescription
    variables: dict[str, Variable]
    dependencies: dict[str, list[str] | None]  # output -> inputs; None: not declared
    sha256: str

    @property
    def can_roll_back(self) -> bool:
        return bool(self.md.coSimulation.canGetAndSetFMUstate)

    def of(self, causality: str) -> list[Variable]:
        return [v for v in self.variables.values() if v.causality == causality]


def _unit(var: ModelVariable, units: dict) -> tuple[Unit | None, str | None]:
    name = var.unit or (var.declaredType.unit if var.declaredType is not None else None)
    if not name:
        return None, None
    definition = units.get(name)
    if definition is not None and definition.baseUnit is not None:
        b = definition.baseUnit
        return Unit(name, tuple(int(getattr(b, k)) for k in BASE), float(b.factor),
                    float(b.offset)), None
    try:
        return parse_unit(name), None
    except UnitError as exc:
        return None, f"{exc} (and the FMU gives no BaseUnit for it)"


def resolve(path: Path) -> Path:
    """A `.fmu` as it is; a `.py` pythonfmu source, or a folder of C sources with its
    modelDescription.xml (`cosim.c_fmu`), built (or found up to date) first."""
    try:
        if path.suffix == ".py":
            return ensure_built(path)
        if path.is_dir():
            from cosim.fmi.c_fmu import build_c_fmu

            return build_c_fmu(path)
    except BuildError as exc:
        raise FmuError(str(exc)) from None
    return path


def load_fmu_info(path: Path) -> FmuInfo:
    """Read and check one FMU: FMI 2.0, co-simulation, with a binary for this platform."""
    path = Path(path)
    if not path.is_file():
        raise FmuError(f"{path}: file does not exist")
    if not zipfile.is_zipfile(path):
        raise FmuError(f"{path}: not an FMU (an FMU is a zip archive)")
    try:
        with zipfile.ZipFile(path) as zf:
            root = ET.fromstring(zf.read("modelDescription.xml"))
            entries = zf.namelist()
    except KeyError:
        raise FmuError(f"{path}: not an FMU (no modelDescription.xml in the archive)") from None
    except (zipfile.BadZipFile, ET.ParseError) as exc:
        raise FmuError(f"{path}: cannot read modelDescription.xml: {exc}") from None
    bad = unsafe_entry(entries)
    if bad is not None:
        raise FmuError(f"{path}: entry {bad!r} would be extracted outside its folder (absolute "
                       "or with '..'): refused")
    version = root.get("fmiVersion", "?")
    if version != "2.0":
        raise FmuError(f"{path}: FMI {version}; only FMI 2.0 co-simulation is supported")
    try:
        md = read_model_description(str(path), validate=False)
    except Exception as exc:  # fmpy raises plain Exceptions for bad archives
        raise FmuError(f"{path}: cannot read modelDescription.xml: {exc}") from None
    if md.coSimulation is None:
        raise FmuError(f"{path}: model exchange only; a co-simulation FMU is needed")
    folder, ext = platform_folder()
    binary = f"binaries/{folder}/{md.coSimulation.modelIdentifier}{ext}"
    if binary not in entries:
        have = sorted({e.split("/")[1] for e in entries
                       if e.startswith("binaries/") and e.count("/") >= 2 and e.split("/")[1]})
        raise FmuError(f"{path}: no binary for this platform ({binary}); it has "
                       + (f"binaries for {', '.join(have)}" if have else "no binaries"))
    units = {u.name: u for u in md.unitDefinitions}
    variables: dict[str, Variable] = {}
    for v in md.modelVariables:
        vtype = "Integer" if v.type == "Enumeration" else v.type
        unit, problem = _unit(v, units) if vtype == "Real" else (None, None)
        variables[v.name] = Variable(v.name, v.valueReference, vtype, v.causality,
                                     v.variability, v.start, unit, problem)
    deps: dict[str, list[str] | None] = {v.name: None for v in md.modelVariables
                                         if v.causality == "output"}
    for unknown in md.outputs:
        if unknown.dependencies is not None:
            deps[unknown.variable.name] = [d.name for d in unknown.dependencies]
    sha = hashlib.sha256(path.read_bytes()).hexdigest()
    return FmuInfo(path, md, variables, deps, sha)
