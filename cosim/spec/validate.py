"""A merged spec's YAML checked key by key into `model`'s dataclasses; every problem names
its file, line and key path."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from cosim.spec.expr import ExprError, evaluate, is_expression
from cosim.spec.model import (
    ALGORITHMS,
    ComponentSpec,
    ConnectionSpec,
    ExperimentSpec,
    LoopSettings,
    RecordGroup,
    SystemSpec,
    TimedSet,
)
from cosim.spec.yamlsrc import LDict, LList, plain

_TOP_KEYS = {"name", "description", "extends", "constants", "components", "connections",
             "experiment"}


_COMP_KEYS = {"fmu", "parameters", "interval", "variables", "dependencies", "replace",
              "description", "isolate"}


_MAP_KEYS = {"name", "unit", "factor", "offset"}


_CONN_KEYS = {"from", "to", "gain", "offset", "extrapolate"}


_EXP_KEYS = {"start", "stop", "step", "algorithm", "order", "seed", "loops", "record", "schedule",
             "flush_interval"}


def _number(node: LDict, key: str, problems: list[str], *, default: Any = None,
            positive: bool = False, prefix: str = "") -> float | None:
    if key not in node or node[key] is None:
        if default is None:
            problems.append(f"{node.where()}: {prefix}{key}: required (a number)")
        return default
    value = node[key]
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        problems.append(f"{node.where(key)}: {prefix}{key}: {value!r} is not a number")
        return default
    if not math.isfinite(value):
        problems.append(f"{node.where(key)}: {prefix}{key}: {value} (valid: a finite number)")
        return default
    if positive and not value > 0:
        problems.append(f"{node.where(key)}: {prefix}{key}: must be positive, got {value}")
        return default
    return float(value)


def _unknown_keys(node: LDict, allowed: set[str], prefix: str, problems: list[str]) -> None:
    for key in node:
        if key not in allowed:
            problems.append(f"{node.where(key)}: {prefix}{key}: unknown key (valid: "
                            f"{', '.join(sorted(allowed))})")


def _endpoint(text: Any, where: str, what: str, problems: list[str]) -> tuple[str, str] | None:
    comp, dot, var = str(text).strip().partition(".")
    if not dot or not comp or not var:
        problems.append(f"{where}: {what}: {text!r} is not 'component.variable'")
        return None
    return comp, var


def _connection(item: Any, where: str, problems: list[str]) -> ConnectionSpec | None:
    if isinstance(item, str):
        src, arrow, dst = item.partition("->")
        if not arrow:
            problems.append(f"{where}: connection {item!r}: expected 'a.x -> b.u'")
            return None
        item = LDict({"from": src, "to": dst}, file=where)
    if not isinstance(item, dict):
        problems.append(f"{where}: connection: expected 'a.x -> b.u' or a mapping with from/to")
        return None
    _unknown_keys(item, _CONN_KEYS, "connection.", problems)
    src = _endpoint(item.get("from"), where, "from", problems)
    dst = _endpoint(item.get("to"), where, "to", problems)
    gain = _number(item, "gain", problems, default=1.0, prefix="connection.")
    offset = _number(item, "offset", problems, default=0.0, prefix="connection.")
    extrapolate = item.get("extrapolate", False)
    if extrapolate not in (True, False):
        problems.append(f"{where}: connection.extrapolate: expected true or false")
    if src is None or dst is None:
        return None
    return ConnectionSpec(src, dst, gain, offset, bool(extrapolate), where)


def _str_map(node: Any, where: str, what: str, problems: list[str]) -> dict[str, Any]:
    if node is None:
        return {}
    if not isinstance(node, dict):
        problems.append(f"{where}: {what}: expected a mapping")
        return {}
    return dict(node)


def _component(name: str, node: Any, where: str, problems: list[str]) -> ComponentSpec | None:
    if not isinstance(node, dict):
        problems.append(f"{where}: components.{name}: expected a mapping with at least `fmu:`")
        return None
    prefix = f"components.{name}."
    _unknown_keys(node, _COMP_KEYS, prefix, problems)
    if "fmu" not in node:
        problems.append(f"{where}: {prefix}fmu: required (a .fmu file or a fmus_src/*.py source)")
        return None
    fmu = Path(node.file_of("fmu")).parent / str(node["fmu"])
    interval = _number(node, "interval", problems, default=None, positive=True, prefix=prefix) \
        if "interval" in node else None
    params = _str_map(node.get("parameters"), node.where("parameters"), prefix + "parameters",
                      problems)
    pnode = node.get("parameters")
    param_where = {k: pnode.where(k) for k in params} if isinstance(pnode, LDict) else {}
    for key, value in params.items():  # "path:rails/x.csv": a file beside the spec that says so
        if isinstance(value, str) and value.startswith("path:"):
            origin = Path(pnode.file_of(key)) if isinstance(pnode, LDict) else None
            # a file's own value: beside that file; an override's (--set): from the cwd
            base = origin.parent if origin is not None and origin.is_file() else Path(".")
            target = (base / value[5:].strip()).resolve()
            if not target.exists():
                problems.append(f"{param_where.get(key, where)}: {prefix}parameters.{key}: "
                                f"{target} does not exist")
            params[key] = str(target)
    variables, scales = _variables(node, prefix, problems)
    isolate = node.get("isolate", False)
    if isolate not in (True, False):
        problems.append(f"{node.where('isolate')}: {prefix}isolate: expected true or false")
    deps = None
    if "dependencies" in node:
        deps = {}
        for out, ins in _str_map(node["dependencies"], node.where("dependencies"),
                                 prefix + "dependencies", problems).items():
            if not isinstance(ins, list):
                problems.append(f"{node.where('dependencies')}: {prefix}dependencies.{out}: "
                                "expected a list of input names ([] for none)")
                continue
            deps[str(out)] = [str(i) for i in ins]
    return ComponentSpec(name, fmu.resolve(), params, interval, variables, deps, where,
                         param_where, scales, bool(isolate),
                         node.where("interval") if "interval" in node else where)


def _variables(node: LDict, prefix: str, problems: list[str]
               ) -> tuple[dict[str, str], dict[str, dict[str, Any]]]:
    """`variables:` our name -> the FMU's name, or -> {name, unit, factor, offset}: the spec
    reads the FMU's number v as factor * v + offset in `unit` (the FMU's number converted to
    `unit` first where the two units convert)."""
    names: dict[str, str] = {}
    scales: dict[str, dict[str, Any]] = {}
    where = node.where("variables")
    for ours, entry in _str_map(node.get("variables"), where, prefix + "variables",
                                problems).items():
        at = f"{where}: {prefix}variables.{ours}"
        if isinstance(entry, dict):
            _unknown_keys(entry, _MAP_KEYS, f"{prefix}variables.{ours}.", problems)
            if "name" not in entry:
                problems.append(f"{at}: `name:` required (the FMU's variable)")
                continue
            scale = {"unit": entry.get("unit"), "factor": entry.get("factor"),
                     "offset": entry.get("offset", 0.0)}
            for key in ("factor", "offset"):
                v = scale[key]
                number = isinstance(v, (int, float)) and not isinstance(v, bool)
                if v is not None and not (is_expression(v) or number):
                    problems.append(f"{at}.{key}: {v!r} is not a number or an '= expression'")
            if scale["unit"] is not None:
                scale["unit"] = str(scale["unit"])
            names[str(ours)], scales[str(ours)] = str(entry["name"]), scale
        elif isinstance(entry, str):
            names[str(ours)] = entry
        else:
            problems.append(f"{at}: expected the FMU's variable name or a mapping with name, "
                            "unit, factor, offset")
    return names, scales


def _record(node: Any, where: str, problems: list[str]) -> list[RecordGroup]:
    if node is None:
        return [RecordGroup(["*"], None, where)]
    if not isinstance(node, list):
        problems.append(f"{where}: experiment.record: expected a list of "
                        "{variables: [patterns], interval: seconds}")
        return []
    groups = []
    for i, item in enumerate(node):
        at = node.where(i)
        if isinstance(item, str):
            item = LDict({"variables": [item]}, file=at)
        if not isinstance(item, dict) or "variables" not in item:
            problems.append(f"{at}: experiment.record[{i}]: expected {{variables: [...], "
                            "interval: seconds}")
            continue
        _unknown_keys(item, {"variables", "interval"}, f"experiment.record[{i}].", problems)
        pats = item["variables"]
        pats = [pats] if isinstance(pats, str) else [str(p) for p in pats]
        interval = _number(item, "interval", problems, default=None, positive=True,
                           prefix=f"experiment.record[{i}].") if "interval" in item else None
        groups.append(RecordGroup(pats, interval, at))
    return groups


def _experiment(node: Any, where: str, problems: list[str]) -> ExperimentSpec:
    if not isinstance(node, dict):
        problems.append(f"{where}: experiment: required (a mapping with stop and step)")
        return ExperimentSpec(stop=1.0, step=1.0)
    _unknown_keys(node, _EXP_KEYS, "experiment.", problems)
    start = _number(node, "start", problems, default=0.0, prefix="experiment.")
    stop = _number(node, "stop", problems, prefix="experiment.")
    step = _number(node, "step", problems, positive=True, prefix="experiment.")
    if stop is not None and start is not None and stop <= start:
        problems.append(f"{node.where('stop')}: experiment.stop: must be after start ({start})")
    algorithm = str(node.get("algorithm", "gauss-seidel"))
    if algorithm not in ALGORITHMS:
        problems.append(f"{node.where('algorithm')}: experiment.algorithm: {algorithm!r} "
                        f"(valid: {', '.join(ALGORITHMS)})")
    seed = node.get("seed", 0)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        problems.append(f"{node.where('seed')}: experiment.seed: expected a whole number >= 0")
        seed = 0
    order = node.get("order")
    if order is not None and not isinstance(order, list):
        problems.append(f"{node.where('order')}: experiment.order: expected a list of components")
        order = None
    loops = LoopSettings()
    lnode = node.get("loops")
    if lnode is not None:
        if not isinstance(lnode, dict):
            problems.append(f"{node.where('loops')}: experiment.loops: expected a mapping")
        else:
            _unknown_keys(lnode, {"solve", "tolerance", "max_iterations"}, "experiment.loops.",
                          problems)
            loops.solve = bool(lnode.get("solve", False))
            loops.tolerance = _number(lnode, "tolerance", problems, default=1e-9, positive=True,
                                      prefix="experiment.loops.")
            loops.max_iterations = int(_number(lnode, "max_iterations", problems, default=50,
                                               positive=True, prefix="experiment.loops."))
    flush = _number(node, "flush_interval", problems, default=0.2, positive=True,
                    prefix="experiment.")
    return ExperimentSpec(stop=stop or 1.0, step=step or 1.0, start=start or 0.0,
                          algorithm=algorithm, order=[str(o) for o in order] if order else None,
                          seed=seed, loops=loops,
                          record=_record(node.get("record"), node.where("record"), problems),
                          flush_interval=flush,
                          schedule=_schedule(node.get("schedule"), node.where("schedule"),
                                             problems))


def _schedule(node: Any, where: str, problems: list[str]) -> list[TimedSet]:
    """`schedule: [{at: T, set: {c.v: value, ...}}, ...]`, in time order."""
    if node is None:
        return []
    if not isinstance(node, list):
        problems.append(f"{where}: experiment.schedule: expected a list of {{at: s, set: "
                        "{component.variable: value}}")
        return []
    out = []
    for i, item in enumerate(node):
        here = node.where(i) if hasattr(node, "where") else where
        if not isinstance(item, dict) or set(item) != {"at", "set"} or not isinstance(
                item["set"], dict) or isinstance(item["at"], bool) or not isinstance(
                item["at"], (int, float)):
            problems.append(f"{here}: experiment.schedule[{i}]: expected {{at: s, set: "
                            "{component.variable: value}}")
            continue
        for target, value in item["set"].items():
            if "." not in str(target):
                problems.append(f"{here}: experiment.schedule[{i}].set.{target}: expected "
                                "component.variable")
                continue
            if isinstance(value, float) and not math.isfinite(value):
                problems.append(f"{here}: experiment.schedule[{i}].set.{target}: {value} "
                                "(valid: a finite number)")
                continue
            out.append(TimedSet(float(item["at"]), str(target), plain(value), here))
    return sorted(out, key=lambda s: s.at)


def _constants(node: Any, where: str, problems: list[str]) -> dict[str, float]:
    if node is None:
        return {}
    if not isinstance(node, dict):
        problems.append(f"{where}: constants: expected a mapping of name to number")
        return {}
    out: dict[str, float] = {}
    for name, value in node.items():
        at = node.where(name)
        try:
            if is_expression(value):
                value = evaluate(value.lstrip()[1:], out)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ExprError(f"{value!r} is not a number or an '= expression'")
            if not math.isfinite(value):
                raise ExprError(f"{value} (valid: a finite number)")
            out[str(name)] = value
        except ExprError as exc:
            problems.append(f"{at}: constants.{name}: {exc}")
    return out


def _resolve_expressions(components: dict[str, ComponentSpec], constants: dict[str, float],
                         problems: list[str]) -> None:
    for comp in components.values():
        for ours, scale in comp.scales.items():
            for key in ("factor", "offset"):
                if is_expression(scale[key]):
                    try:
                        scale[key] = evaluate(scale[key].lstrip()[1:], constants)
                    except ExprError as exc:
                        problems.append(f"{comp.where}: components.{comp.name}.variables."
                                        f"{ours}.{key}: {exc}")
            if scale["factor"] == 0:
                problems.append(f"{comp.where}: components.{comp.name}.variables.{ours}."
                                "factor: 0 (valid: any number but 0)")
        for key, value in comp.parameters.items():
            where = f"{comp.param_where.get(key, comp.where)}: components.{comp.name}." \
                    f"parameters.{key}"
            if is_expression(value):
                try:
                    value = comp.parameters[key] = evaluate(value.lstrip()[1:], constants)
                except ExprError as exc:
                    problems.append(f"{where}: {exc}")
                    continue
            if isinstance(value, float) and not math.isfinite(value):
                problems.append(f"{where}: {value} (valid: a finite number)")


def validate(raw: LDict, path: Path, problems: list[str]) -> SystemSpec:
    _unknown_keys(raw, _TOP_KEYS - {"extends"}, "", problems)
    constants = _constants(raw.get("constants"), raw.where("constants"), problems)
    comps_node = raw.get("components")
    components: dict[str, ComponentSpec] = {}
    if not isinstance(comps_node, dict) or not comps_node:
        problems.append(f"{raw.where('components')}: components: required (a mapping of name "
                        "to {fmu: ..., parameters: ...})")
    else:
        for name, node in comps_node.items():
            if "." in str(name):
                problems.append(f"{comps_node.where(name)}: components.{name}: a component "
                                "name may not contain '.'")
            comp = _component(str(name), node, comps_node.where(name), problems)
            if comp is not None:
                components[comp.name] = comp
    connections = []
    conns_node = raw.get("connections") or LList()
    if not isinstance(conns_node, list):
        problems.append(f"{raw.where('connections')}: connections: expected a list")
        conns_node = LList()
    for i, item in enumerate(conns_node):
        conn = _connection(item, conns_node.where(i), problems)
        if conn is not None:
            connections.append(conn)
    _resolve_expressions(components, constants, problems)
    experiment = _experiment(raw.get("experiment"), raw.where("experiment"), problems)
    return SystemSpec(name=str(raw.get("name", path.stem)), file=path.resolve(),
                      components=components, connections=connections, experiment=experiment,
                      description=str(raw.get("description", "")), constants=constants,
                      raw=plain(raw))
