"""Units as FMI 2.0 defines them: exponents of the SI base units (and rad), a factor, an offset.

A value v in a unit is `factor * v + offset` in SI. Two units convert into each other when
their exponents agree. FMUs that carry `BaseUnit` elements are read from them; for names
without a definition `parse_unit` understands products and quotients of the usual atoms
("mm/s", "N.m", "kg.m2", "m/s^2", "rad/s", "rpm", "%").
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass

from cosim.errors import UnitError

BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


@dataclass(frozen=True)
class Unit:
    name: str
    exponents: tuple[int, ...]
    factor: float = 1.0
    offset: float = 0.0

    def compatible(self, other: Unit) -> bool:
        return self.exponents == other.exponents


def _e(**kw: int) -> tuple[int, ...]:
    return tuple(kw.get(b, 0) for b in BASE)


_G = 9.80665
# atom: (exponents, factor); SI prefixes apply to the atoms in _PREFIXABLE.
_ATOMS: dict[str, tuple[tuple[int, ...], float]] = {
    "1": (_e(), 1.0), "-": (_e(), 1.0), "%": (_e(), 0.01),
    "m": (_e(m=1), 1.0), "g": (_e(kg=1), 1e-3), "s": (_e(s=1), 1.0), "A": (_e(A=1), 1.0),
    "K": (_e(K=1), 1.0), "mol": (_e(mol=1), 1.0), "cd": (_e(cd=1), 1.0),
    "rad": (_e(rad=1), 1.0), "deg": (_e(rad=1), math.pi / 180), "rev": (_e(rad=1), 2 * math.pi),
    "N": (_e(kg=1, m=1, s=-2), 1.0), "Nm": (_e(kg=1, m=2, s=-2), 1.0),
    "Pa": (_e(kg=1, m=-1, s=-2), 1.0),
    "J": (_e(kg=1, m=2, s=-2), 1.0), "W": (_e(kg=1, m=2, s=-3), 1.0),
    "V": (_e(kg=1, m=2, s=-3, A=-1), 1.0), "Ohm": (_e(kg=1, m=2, s=-3, A=-2), 1.0),
    "H": (_e(kg=1, m=2, s=-2, A=-2), 1.0), "Wb": (_e(kg=1, m=2, s=-2, A=-1), 1.0),
    "T": (_e(kg=1, s=-2, A=-1), 1.0), "Hz": (_e(s=-1), 1.0),
    "min": (_e(s=1), 60.0), "h": (_e(s=1), 3600.0),
    "rpm": (_e(rad=1, s=-1), 2 * math.pi / 60),
    # Elevator practice: vibration in milli-g (the thesis' "gal"); not milligram.
    "mg": (_e(m=1, s=-2), 1e-3 * _G), "g_n": (_e(m=1, s=-2), _G),
}
_PREFIXABLE = {"m", "g", "s", "A", "N", "Pa", "J", "W", "V", "Ohm", "H", "Wb", "Hz", "rad"}
_PREFIX = {"n": 1e-9, "u": 1e-6, "µ": 1e-6, "m": 1e-3, "c": 1e-2, "k": 1e3, "M": 1e6, "G": 1e9}
_TOKEN = re.compile(r"^(?P<atom>[A-Za-zµΩ%_]+|1|-)(?:\^?(?P<exp>-?\d+))?$")


def _atom(text: str) -> tuple[tuple[int, ...], float]:
    text = text.replace("Ω", "Ohm")
    if text in _ATOMS:
        return _ATOMS[text]
    if len(text) > 1 and text[0] in _PREFIX and text[1:] in _PREFIXABLE:
        exps, factor = _ATOMS[text[1:]]
        return exps, factor * _PREFIX[text[0]]
    raise UnitError(f"unknown unit {text!r}")


def parse_unit(name: str) -> Unit:
    """Parse a unit string such as 'mm/s', 'N.m', 'kg.m2', 'm/s^2' or 'degC'."""
    text = name.strip()
    if text in ("", "1", "-"):
        return Unit(name, _e())
    if text == "degC":
        return Unit(name, _e(K=1), 1.0, 273.15)
    exps = [0] * len(BASE)
    factor = 1.0
    parts = re.split(r"(/)", text)
    sign = 1
    for part in parts:
        if part == "/":
            sign = -1
            continue
        for tok in re.split(r"[.*·]", part):
            m = _TOKEN.match(tok)
            if not tok or m is None:
                raise UnitError(f"cannot read unit {name!r} (at {tok!r})")
            atom, power = m["atom"], int(m["exp"] or 1)
            a_exps, a_factor = _atom(atom)
            for i, e in enumerate(a_exps):
                exps[i] += sign * power * e
            factor *= a_factor ** (sign * power)
    return Unit(name, tuple(exps), factor)


def conversion(src: Unit, dst: Unit) -> tuple[float, float]:
    """(gain, offset) with v_dst = gain * v_src + offset."""
    if not src.compatible(dst):
        raise UnitError(f"'{src.name}' does not convert to '{dst.name}'")
    gain = src.factor / dst.factor
    return gain, (src.offset - dst.offset) / dst.factor


def base_unit_attributes(name: str) -> dict[str, str]:
    """The attributes of an FMI `<BaseUnit>` element for a unit name."""
    unit = parse_unit(name)
    attrs = {b: str(e) for b, e in zip(BASE, unit.exponents) if e}
    if unit.factor != 1.0:
        attrs["factor"] = repr(unit.factor)
    if unit.offset != 0.0:
        attrs["offset"] = repr(unit.offset)
    return attrs
