"""How a component's FMU variables meet the spec: for `cosim check`, per FMU that the spec
maps (`variables:`), each input, output and set parameter with its unit, the spec's name
and unit, the scale between them, and what is left unmatched."""

from __future__ import annotations

from cosim.master.plan import Plan
from cosim.master.ports import view


def _unit(var) -> str:
    return f" [{var.unit.name}]" if var.unit is not None else f" ({var.type})"


def _scale(var) -> str:
    a, b = var.scale
    if (a, b) == (1.0, 0.0):
        return ""
    return f", the spec's = {a:g} x the FMU's" + (f" {'+' if b >= 0 else '-'} {abs(b):g}"
                                                  if b else "")


def _link(plan: Plan, lk, causality: str) -> str:
    """The other end of a link and the factor from the FMU's numbers to the other's."""
    other, ovar = (lk.src, lk.src_var) if causality == "input" else (lk.dst, lk.dst_var)
    oname = plan.spec.components[other].spec_name(ovar.name)
    conv = ""
    if (lk.gain, lk.offset) != (1.0, 0.0):  # the destination's number = gain x the source's
        conv = f" (destination = {lk.gain:g} x source" + (f" + {lk.offset:g})" if lk.offset
                                                           else ")")
    return f"{'<-' if causality == 'input' else '->'} {other}.{oname}{_unit(ovar)}{conv}"


def match_report(plan: Plan) -> list[str]:
    """Lines describing every mapped component's variables."""
    lines: list[str] = []
    for name, comp in plan.spec.components.items():
        if not comp.variables:
            continue
        info = plan.infos[name]
        lines.append(f"  {name} ({info.path.name}): its variables against the spec")
        set_params = plan.parameters.get(name, {})
        unmatched = []
        for var in info.variables.values():
            ours = comp.spec_name(var.name)
            seen = view(comp, ours, var, [])
            mapped = var.name in comp.variables.values()
            if var.causality in ("input", "output"):
                links = [lk for lk in plan.links if (lk.dst, lk.dst_var.name) == (name, var.name)
                         or (lk.src, lk.src_var.name) == (name, var.name)]
                if not links and not mapped:
                    unmatched.append(f"{var.causality} {var.name}{_unit(var)}")
                    continue
                state = "; ".join(_link(plan, lk, var.causality) for lk in links) or \
                    "not connected"
            elif var.causality == "parameter" and var.name in set_params:
                state = f"set to {set_params[var.name]!r}{_unit(var)}"
            else:
                continue
            spec_side = f"{ours}{_unit(seen)}" if mapped else "(same name)"
            lines.append(f"    {var.causality:9} {var.name}{_unit(var)} = {spec_side}"
                         f"{_scale(seen)}; {state}")
        for item in unmatched:
            lines.append(f"    unmatched: {item}"
                         + (" keeps its start value" if item.startswith("input") else
                            " is not used"))
    return lines
