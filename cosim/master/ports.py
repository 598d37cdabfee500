"""A component's variables as the spec names them: looked up in its FMU (with what could be
mapped instead when a name is missing), seen through the spec's unit, factor and offset,
and a parameter's value checked against its FMI type."""

from __future__ import annotations

import dataclasses

from cosim.fmi.description import FmuInfo, Variable
from cosim.spec.model import ComponentSpec
from cosim.spec.units import UnitError, conversion, parse_unit


def lookup(comp: ComponentSpec, info: FmuInfo, name: str, where: str, what: str,
            problems: list[str], want: tuple[str, ...] = ("input", "output")
            ) -> Variable | None:
    var = info.variables.get(comp.fmu_name(name))
    if var is None:
        mapped = f" (mapped to {comp.fmu_name(name)!r})" if name in comp.variables else ""
        problems.append(f"{where}: {what}: component {comp.name!r} ({info.path.name}) has no "
                        f"variable {name!r}{mapped}{candidates(comp, info, want)}")
        return None
    return view(comp, name, var, problems)


def candidates(comp: ComponentSpec, info: FmuInfo, causality: tuple[str, ...]) -> str:
    """The FMU's variables of that causality no name of the spec maps to: what to map."""
    taken = set(comp.variables.values())
    free = [f"{v.name} [{v.unit.name if v.unit else v.type}]" for v in info.variables.values()
            if v.causality in causality and v.name not in taken]
    if not free:
        return ""
    return (f"; its unmatched {'/'.join(causality)}s: {', '.join(free)} (map one with "
            f"components.{comp.name}.variables)")


def view(comp: ComponentSpec, name: str, var: Variable, problems: list[str]) -> Variable:
    """An FMU's variable as the spec sees it through `variables: {name: {unit, factor,
    offset}}`: in the spec's unit, its number scaled (`Variable.scale`)."""
    scale = comp.scales.get(name)
    if scale is None:
        return var
    where = f"{comp.where}: components.{comp.name}.variables.{name}"
    if var.type != "Real":
        problems.append(f"{where}: {var.name} is {var.type}; only Real variables take a unit, "
                        "factor or offset")
        return var
    factor = 1.0 if scale["factor"] is None else float(scale["factor"])
    offset = float(scale["offset"])
    unit = var.unit
    if scale["unit"] is not None:
        try:
            unit = parse_unit(scale["unit"])
        except UnitError as exc:
            problems.append(f"{where}.unit: {exc}")
            return var
        if var.unit is not None and var.unit.compatible(unit):
            g, o = conversion(var.unit, unit)
            factor, offset = factor * g, factor * o + offset
        elif scale["factor"] is None:
            have = var.unit.name if var.unit is not None else "no unit"
            problems.append(f"{where}: the FMU's {var.name} is in {have!r}, which does not "
                            f"convert to {unit.name!r}: give `factor:` (the spec's value = "
                            "factor * the FMU's number + offset)")
            return var
    return dataclasses.replace(var, unit=unit, unit_problem=None, scale=(factor, offset))


def check_value(comp: str, var: Variable, value: object, where: str, problems: list[str]):
    ok = {"Real": (int, float), "Integer": (int,), "Boolean": (bool,), "String": (str,)}
    if isinstance(value, bool) and var.type in ("Real", "Integer") or \
            not isinstance(value, ok[var.type]):
        problems.append(f"{where}: parameters.{var.name}: {value!r} is not a valid "
                        f"{var.type} for {comp}.{var.name}")


def with_article(word: str) -> str:
    """'an input', 'a parameter': a causality in a message."""
    return f"{'an' if word[:1] in 'aeiou' else 'a'} {word}"
