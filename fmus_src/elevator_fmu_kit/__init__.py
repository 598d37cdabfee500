"""Shared helpers for the project's pythonfmu sources.

Travels inside every FMU as a project file, so its package name must be unique in any host.
`CosimSlave` adds what pythonfmu 0.7.0 leaves out: a unit on every real variable, declared
output dependencies, outputs with an `initial` attribute, a rollback that saves the whole
state (not only the registered variables), String parameters that start from the FMU's own
modelDescription.xml (so that a package which sets them there, for a host that cannot set
Strings, is honoured), and files named relative to the FMU's resources folder.
"""

from __future__ import annotations

import copy
import os
from operator import attrgetter
from typing import Any

from pythonfmu import Boolean, Fmi2Causality, Fmi2Initial, Fmi2Slave, Fmi2Variability, Integer, Real
from pythonfmu import String as _String

__all__ = ["CosimSlave", "Fmi2Causality", "Fmi2Variability"]

_OUT = Fmi2Causality.output
_PAR = Fmi2Causality.parameter
_IN = Fmi2Causality.input
_CAUSALITY = {"input": _IN, "output": _OUT, "parameter": _PAR, "local": Fmi2Causality.local}
# Attributes of Fmi2Slave that are bookkeeping, not model state.
_NOT_STATE = frozenset({"vars", "log_queue", "instance_name", "resources", "visible", "guid",
                        "_md_starts", "_real_gets", "_real_sets"})


class CosimSlave(Fmi2Slave):
    """Base class of the project's FMUs: declare variables with `real`, `integer`, `boolean`."""

    can_roll_back = True

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        self._units: dict[str, str] = {}
        self._deps: dict[str, tuple[str, ...]] = {}
        self._real_gets: dict[tuple, Any] = {}  # value references -> their reader
        self._real_sets: dict[tuple, list[str]] = {}  # value references -> attribute names

    # -- declarations -------------------------------------------------------------------
    def _declare(self, cls, name, causality, start, description, depends_on, tunable):
        caus = _CAUSALITY[causality]
        if start is not None:
            setattr(self, name, start)
        kw: dict[str, Any] = {"causality": caus, "description": description}
        if caus is _OUT:
            kw["initial"] = Fmi2Initial.exact
            self._deps[name] = tuple(depends_on or ())
        elif caus is _PAR:
            kw["variability"] = Fmi2Variability.tunable if tunable else Fmi2Variability.fixed
        if cls is not Real and caus is not _PAR:
            kw["variability"] = Fmi2Variability.discrete  # FMI: no continuous non-reals
        self.register_variable(cls(name, **kw))

    def real(self, name: str, causality: str, unit: str, start: float | None = 0.0,
             description: str | None = None, depends_on: tuple[str, ...] | None = None,
             tunable: bool = False) -> None:
        """Declare a real variable with its unit ('1' if dimensionless).

        Outputs list the inputs they feed through directly (`depends_on`); an output computed
        from inputs at get time (a property, start=None) must name them.
        """
        self._units[name] = unit
        start = None if start is None else float(start)
        self._declare(Real, name, causality, start, description, depends_on, tunable)

    def integer(self, name: str, causality: str, start: int = 0, description: str | None = None,
                depends_on: tuple[str, ...] | None = None, tunable: bool = False) -> None:
        self._declare(Integer, name, causality, int(start), description, depends_on, tunable)

    def boolean(self, name: str, causality: str, start: bool = False,
                description: str | None = None, depends_on: tuple[str, ...] | None = None,
                tunable: bool = False) -> None:
        self._declare(Boolean, name, causality, bool(start), description, depends_on, tunable)

    def string(self, name: str, causality: str, start: str = "",
               description: str | None = None) -> None:
        """A String; a parameter starts from the modelDescription's start value where that
        differs from the declared one (pythonfmu writes the declared one at build time)."""
        if causality == "parameter":
            start = self._described_starts().get(name, start)
        self._declare(_String, name, causality, str(start), description, None, False)

    def _described_starts(self) -> dict[str, str]:
        """The String start values of this FMU's modelDescription.xml (none at build time)."""
        if not hasattr(self, "_md_starts"):
            self._md_starts = {}
            md = os.path.join(os.path.dirname(str(self.resources or "").rstrip("/")),
                              "modelDescription.xml")
            if self.resources and os.path.isfile(md):
                from xml.etree.ElementTree import parse

                for sv in parse(md).getroot().iter("ScalarVariable"):
                    typ = sv.find("String")
                    if typ is not None and typ.get("start") is not None:
                        self._md_starts[sv.get("name")] = typ.get("start")
        return self._md_starts

    def resource_file(self, path: str) -> str:
        """A file a parameter names: absolute as given; relative to the FMU's resources
        folder (where a package puts the files it carries); empty stays empty."""
        if not path or os.path.isabs(path):
            return path
        return os.path.join(str(self.resources), path)

    # -- fmi2GetReal / fmi2SetReal: resolved once per list of value references -------------
    # pythonfmu 0.7 looks every variable up, checks its type and calls a lambda per value on
    # every call (about 0.5 us a value; its C++ wrapper costs more, and that stays); the
    # master asks the same lists every step, so each list is resolved to its names once. The
    # values are those pythonfmu returns and takes, bit for bit; a list holding anything but
    # plain Reals of this object (a wrong type, an output without a setter, a nested name
    # "sub.x" that pythonfmu reads from an attribute's attribute) takes pythonfmu's own path
    # and its error.
    def get_real(self, vrs):
        try:
            get = self._real_gets[tuple(vrs)]
        except KeyError:
            get = self._resolve_get(tuple(vrs))
            if get is None:
                return super().get_real(vrs)
        return get(self)

    def set_real(self, vrs, values):
        try:
            names = self._real_sets[tuple(vrs)]
        except KeyError:
            names = self._resolve_set(tuple(vrs))
            if names is None:
                return super().set_real(vrs, values)
        for name, value in zip(names, values):
            setattr(self, name, value)

    def _plain_reals(self, vrs: tuple, setting: bool) -> list[str] | None:
        names = []
        for vr in vrs:
            var = self.vars.get(vr)
            if not isinstance(var, Real) or "." in var.name or (setting and var.setter is None):
                return None
            names.append(var.local_name)
        return names

    def _resolve_get(self, vrs: tuple):
        names = self._plain_reals(vrs, False)
        if names is None:
            return None
        if len(names) == 1:
            one = attrgetter(names[0])
            get = lambda s: [float(one(s))]  # noqa: E731
        else:
            many = attrgetter(*names)
            get = lambda s: list(map(float, many(s)))  # noqa: E731
        self._real_gets[vrs] = get
        return get

    def _resolve_set(self, vrs: tuple) -> list[str] | None:
        names = self._plain_reals(vrs, True)
        if names is not None:
            self._real_sets[vrs] = names
        return names

    # -- model description ----------------------------------------------------------------
    def to_xml(self, model_options: dict[str, str] | None = None):
        opts = {"needsExecutionTool": False, "canGetAndSetFMUstate": self.can_roll_back}
        opts.update(model_options or {})
        root = super().to_xml(opts)
        _add_units(root, self._units)
        _add_dependencies(root, self._deps)
        return root

    # -- rollback: the whole state, deep-copied both ways -----------------------------------
    def _get_fmu_state(self) -> dict[str, Any]:
        return {k: copy.deepcopy(v) for k, v in self.__dict__.items() if k not in _NOT_STATE}

    def _set_fmu_state(self, state: dict[str, Any]) -> None:
        self.__dict__.update(copy.deepcopy(state))


def _add_units(root, units: dict[str, str]) -> None:
    from xml.etree.ElementTree import Element, SubElement

    used = sorted({u for u in units.values() if u})
    if used:
        defs = Element("UnitDefinitions")
        for u in used:
            SubElement(defs, "Unit", {"name": u})
        cs = list(root).index(root.find("CoSimulation"))
        root.insert(cs + 1, defs)  # schema order: CoSimulation, UnitDefinitions, ...
    for sv in root.iter("ScalarVariable"):
        unit = units.get(sv.get("name"), "")
        real = sv.find("Real")
        if real is not None and unit:
            real.set("unit", unit)


def _add_dependencies(root, deps: dict[str, tuple[str, ...]]) -> None:
    index = {sv.get("name"): i + 1 for i, sv in enumerate(root.iter("ScalarVariable"))}
    outputs = root.find("ModelStructure/Outputs")
    if outputs is None:
        return
    names = {v: k for k, v in index.items()}
    for unknown in outputs.findall("Unknown"):
        name = names[int(unknown.get("index"))]
        unknown.set("dependencies", " ".join(str(index[d]) for d in deps.get(name, ())))


# Every module of the kit, loaded with the package: a host keeps the package of the first of
# our FMUs it loads (one sys.modules), and once that FMU's unpacked folder is gone (fmpy's
# simulate_fmu removes it) an FMU loaded after it could not find a module the first never
# imported (the hoisting's ropes after the car: "No module named 'elevator_fmu_kit.ropes'").
from elevator_fmu_kit import guides, linear, noise, rails, ropes  # noqa: E402,F401
