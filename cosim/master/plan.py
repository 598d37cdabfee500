"""From a spec and its FMUs to a checked connection graph and a step plan.

Every problem is collected (file, component, variable, what would be valid) and reported at
once. The plan holds resolved connections (value references, unit conversion folded into
gain and offset), each component's decimation factor, the Gauss-Seidel stages (a stage of
several components is an algebraic loop to iterate) and the recorded columns.
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field

import networkx as nx
import numpy as np

from cosim.errors import CheckError
from cosim.fmi.description import FmuError, FmuInfo, Variable, load_fmu_info, resolve
from cosim.master.ports import check_value, lookup, view, with_article
from cosim.master.schedule import Scheduled, plan_schedule
from cosim.spec.model import ConnectionSpec, SystemSpec
from cosim.spec.units import UnitError, conversion

_TICK_TOL = 1e-9


@dataclass
class Link:
    src: str
    src_var: Variable
    dst: str
    dst_var: Variable
    gain: float
    offset: float
    extrapolate: bool
    spec: ConnectionSpec


@dataclass
class Column:
    component: str
    name: str  # spec name
    var: Variable
    decimation: int


@dataclass
class Plan:
    spec: SystemSpec
    infos: dict[str, FmuInfo]
    decimation: dict[str, int]
    links: list[Link]
    stages: list[tuple[str, ...]]
    graph: nx.DiGraph
    ports: nx.DiGraph
    columns: list[Column]
    n_ticks: int
    seeds: dict[str, int]
    unconnected: list[tuple[str, str, object]] = field(default_factory=list)
    loops: list[list[str]] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)
    parameters: dict[str, dict[str, object]] = field(default_factory=dict)  # FMU names, numbers
    schedule: list[Scheduled] = field(default_factory=list)  # timed sets (a manipulator)
    string_columns: list[Column] = field(default_factory=list)  # recorded as a change log

    def variable(self, name: str) -> Variable | None:
        """A `component.variable` of the spec as the spec sees it (its unit, its scale
        through the component's `variables:` mapping), or None."""
        comp, _, var = name.partition(".")
        spec = self.spec.components.get(comp)
        found = self.infos[comp].variables.get(spec.fmu_name(var)) \
            if spec is not None and comp in self.infos else None
        return None if found is None else view(spec, var, found, [])

    def inputs_of(self, comp: str) -> list[Link]:
        return [link for link in self.links if link.dst == comp]


def _ticks(value: float, step: float) -> int | None:
    n = value / step
    k = round(n)
    return k if k >= 1 and abs(n - k) <= _TICK_TOL * max(1.0, abs(n)) else None


def component_seed(experiment_seed: int, name: str) -> int:
    """A component's own seed: from the experiment seed and its name, not its position."""
    ss = np.random.SeedSequence([experiment_seed, *name.encode("utf-8")])
    return int(ss.generate_state(1)[0] & 0x7FFFFFFF)


def build_plan(spec: SystemSpec) -> Plan:
    """Resolve FMUs, check everything, and plan the steps. Raises CheckError with all problems."""
    problems: list[str] = []
    notes: list[str] = []
    exp = spec.experiment
    infos: dict[str, FmuInfo] = {}
    for comp in spec.components.values():
        try:
            infos[comp.name] = load_fmu_info(resolve(comp.fmu))
        except FmuError as exc:
            problems.append(f"{comp.where}: components.{comp.name}.fmu: {exc}")

    n_ticks = _ticks(exp.stop - exp.start, exp.step)
    if n_ticks is None:
        problems.append(f"{spec.file}: experiment: stop - start ({exp.stop - exp.start:g} s) "
                        f"must be a whole multiple of the step ({exp.step:g} s)")
        n_ticks = 1
    decimation: dict[str, int] = {}
    for comp in spec.components.values():
        interval = comp.interval or exp.step
        d = _ticks(interval, exp.step)
        if d is None:
            problems.append(f"{comp.interval_where}: components.{comp.name}.interval: "
                            f"{interval:g} s is "
                            f"not a positive whole multiple of the base step {exp.step:g} s")
            d = 1
        decimation[comp.name] = d

    # parameters (as the FMUs' numbers), name maps
    seeds: dict[str, int] = {}
    parameters: dict[str, dict[str, object]] = {}
    for comp in spec.components.values():
        info = infos.get(comp.name)
        if info is None:
            continue
        for ours, theirs in comp.variables.items():
            if theirs not in info.variables:
                problems.append(f"{comp.where}: components.{comp.name}.variables.{ours}: "
                                f"{info.path.name} has no variable {theirs!r} (it has: "
                                f"{', '.join(sorted(info.variables))})")
        for name, value in comp.parameters.items():
            where = comp.param_where.get(name, comp.where)
            var = lookup(comp, info, name, where, f"components.{comp.name}.parameters",
                          problems, ("parameter",))
            if var is None:
                continue
            if var.causality not in ("parameter", "input"):
                problems.append(f"{where}: components.{comp.name}.parameters.{name}: "
                                f"{var.causality} variables cannot be set (only parameters "
                                "and input start values)")
                continue
            check_value(comp.name, var, value, where, problems)
            a, b = var.scale
            raw = value if (a, b) == (1.0, 0.0) or not isinstance(value, (int, float)) \
                else (value - b) / a
            parameters.setdefault(comp.name, {})[var.name] = raw
        seed_var = info.variables.get(comp.fmu_name("seed"))
        if seed_var is not None and seed_var.causality == "parameter" and \
                seed_var.type == "Integer" and "seed" not in comp.parameters:
            seeds[comp.name] = component_seed(exp.seed, comp.name)

    links = _links(spec, infos, problems)
    graph, ports = _graphs(spec, infos, links, notes)
    stages, loops = _stages(spec, infos, graph, ports, decimation, problems)
    columns, string_columns = _columns(spec, infos, decimation, problems)
    unconnected = []
    for comp in spec.components.values():
        info = infos.get(comp.name)
        connected = {link.dst_var.name for link in links if link.dst == comp.name}
        for var in info.of("input") if info else []:
            if var.name not in connected:
                name = comp.spec_name(var.name)
                start = comp.parameters.get(name, var.start)
                unconnected.append((comp.name, name, start))
    connected = {c: {lk.dst_var.name for lk in links if lk.dst == c} for c in spec.components}
    schedule = plan_schedule(spec, infos, connected, n_ticks, problems)
    if problems:
        raise CheckError(problems, notes)
    return Plan(spec, infos, decimation, links, stages, graph, ports, columns, n_ticks, seeds,
                unconnected, loops, notes, parameters, schedule, string_columns)


def _links(spec: SystemSpec, infos: dict[str, FmuInfo], problems: list[str]) -> list[Link]:
    links: list[Link] = []
    seen: dict[tuple[str, str], ConnectionSpec] = {}
    for conn in spec.connections:
        ends = []
        for (cname, vname), want in ((conn.src, ("output", "parameter")), (conn.dst, ("input",))):
            comp = spec.components.get(cname)
            if comp is None:
                problems.append(f"{conn.where}: connection {conn}: no component {cname!r} "
                                f"(components: {', '.join(spec.components)})")
                ends.append(None)
                continue
            info = infos.get(cname)
            ends.append(None if info is None else
                        lookup(comp, info, vname, conn.where, f"connection {conn}", problems,
                                want))
        src, dst = ends
        if src is None or dst is None:
            continue
        if src.causality not in ("output", "parameter", "calculatedParameter"):
            problems.append(f"{conn.where}: connection {conn}: the source is "
                            f"{with_article(src.causality)} (valid: an output or a parameter)")
            continue
        if dst.causality != "input":
            problems.append(f"{conn.where}: connection {conn}: the destination is "
                            f"{with_article(dst.causality)} (valid: an input)")
            continue
        key = (conn.dst[0], dst.name)
        if key in seen:
            problems.append(f"{conn.where}: connection {conn}: input {conn.key} already has a "
                            f"source ({seen[key]}, {seen[key].where}); an input takes one")
            continue
        seen[key] = conn
        if (src.type == "String") != (dst.type == "String"):
            problems.append(f"{conn.where}: connection {conn}: {src.type} -> {dst.type} does "
                            "not convert (valid: a String connects to a String)")
            continue
        if src.type == "String" and (conn.gain, conn.offset) != (1.0, 0.0):
            problems.append(f"{conn.where}: connection {conn}: a String takes no gain or "
                            "offset")
            continue
        if src.type != dst.type and not (dst.type == "Real"):
            problems.append(f"{conn.where}: connection {conn}: {src.type} -> {dst.type} does "
                            f"not convert (valid: the same type, or any -> Real)")
            continue
        gain, offset = conn.gain, conn.offset
        for var, end in ((src, conn.src), (dst, conn.dst)):
            if var.unit_problem:
                problems.append(f"{conn.where}: connection {conn}: {end[0]}.{end[1]}: "
                                f"{var.unit_problem}")
        if src.unit is not None and dst.unit is not None:
            try:
                ug, uo = conversion(src.unit, dst.unit)
            except UnitError as exc:
                problems.append(f"{conn.where}: connection {conn}: units do not match: {exc} "
                                "(valid: units of the same dimension; or read the FMU's "
                                "number in another unit: variables: {NAME: {name: ..., unit: "
                                "..., factor: ...}})")
                continue
            # dst = gain * (ug * src + uo) + offset
            gain, offset = conn.gain * ug, conn.gain * uo + conn.offset
        (fs, os_), (fd, od) = src.scale, dst.scale
        if (fs, os_, fd, od) != (1.0, 0.0, 1.0, 0.0):  # the FMUs' numbers, not the spec's
            gain, offset = gain * fs / fd, (gain * os_ + offset - od) / fd
        links.append(Link(conn.src[0], src, conn.dst[0], dst, gain, offset, conn.extrapolate,
                          conn))
    return links


def _graphs(spec: SystemSpec, infos: dict[str, FmuInfo], links: list[Link],
            notes: list[str]) -> tuple[nx.DiGraph, nx.DiGraph]:
    graph = nx.DiGraph()
    ports = nx.DiGraph()
    for comp in spec.components.values():
        info = infos.get(comp.name)
        graph.add_node(comp.name, fmu=str(comp.fmu.name))
        if info is None:
            continue
        declared = comp.dependencies
        for out, deps in info.dependencies.items():
            sname = comp.spec_name(out)
            if declared is not None and sname in declared:
                deps = [comp.fmu_name(d) for d in declared[sname]]
            elif deps is None:
                notes.append(f"{comp.name}: {info.path.name} declares no dependencies for "
                             f"output {sname!r}: assumed to depend on every input (declare "
                             f"components.{comp.name}.dependencies in the spec if it does not)")
                deps = [v.name for v in info.of("input")]
            for d in deps:
                ports.add_edge(f"{comp.name}.{comp.spec_name(d)}", f"{comp.name}.{sname}",
                               kind="feedthrough")
    for link in links:
        s = f"{link.src}.{spec.components[link.src].spec_name(link.src_var.name)}"
        d = f"{link.dst}.{spec.components[link.dst].spec_name(link.dst_var.name)}"
        ports.add_edge(s, d, kind="connection")
        if graph.has_edge(link.src, link.dst):
            graph[link.src][link.dst]["connections"].append(str(link.spec))
        else:
            graph.add_edge(link.src, link.dst, connections=[str(link.spec)])
    return graph, ports


def _feeds_through(ports: nx.DiGraph, comp: str) -> bool:
    return any(d.get("kind") == "feedthrough" and u.startswith(comp + ".")
               for u, _, d in ports.edges(data=True))


def _stages(spec: SystemSpec, infos: dict[str, FmuInfo], graph: nx.DiGraph, ports: nx.DiGraph,
            decimation: dict[str, int], problems: list[str]
            ) -> tuple[list[tuple[str, ...]], list[list[str]]]:
    """Gauss-Seidel stages: topological where possible, loops broken at components without
    direct feedthrough; what stays cyclic is an algebraic loop."""
    exp = spec.experiment
    rank = {name: i for i, name in enumerate(exp.order or [])}
    if exp.order:
        for name in exp.order:
            if name not in spec.components:
                problems.append(f"{spec.file}: experiment.order: no component {name!r}")
    spec_pos = {name: i for i, name in enumerate(spec.components)}

    def key(n: str) -> tuple[int, int]:
        return (rank.get(n, len(rank)), spec_pos[n])

    # Algebraic loops: cycles through connections and direct feedthrough.
    loops = []
    for scc in nx.strongly_connected_components(ports):
        if len(scc) > 1:
            cycle = nx.find_cycle(ports.subgraph(scc))
            loops.append([u for u, _ in cycle])
    loop_of: dict[str, int] = {}
    for i, loop in enumerate(loops):
        comps = sorted({p.split(".")[0] for p in loop}, key=key)
        described = " -> ".join([*loop, loop[0]])
        if not exp.loops.solve:
            problems.append(f"{spec.file}: algebraic loop (direct feedthrough all the way "
                            f"round): {described}. Break it, or set experiment.loops.solve: "
                            "true to iterate it within each step")
        else:
            for c in comps:
                info = infos.get(c)
                if info is not None and not info.can_roll_back:
                    problems.append(f"{spec.components[c].where}: components.{c}: sits in the "
                                    f"algebraic loop {described} but its FMU cannot roll back "
                                    "(canGetAndSetFMUstate is false), so the loop cannot be "
                                    "iterated")
            if len({decimation[c] for c in comps}) > 1:
                problems.append(f"{spec.file}: algebraic loop {described}: its components "
                                "must share one communication interval")
        for c in comps:
            loop_of.setdefault(c, i)

    # Group loop members, then order the groups.
    groups: dict[str, tuple[str, ...]] = {}
    for i in set(loop_of.values()):
        members = tuple(sorted([c for c, j in loop_of.items() if j == i], key=key))
        for c in members:
            groups[c] = members
    if exp.order:
        missing = [c for c in spec.components if c not in rank]
        if missing:
            problems.append(f"{spec.file}: experiment.order: lists {', '.join(exp.order)} but "
                            f"not {', '.join(missing)} (give every component once, or no order)")
        stages = []
        for c in sorted(spec.components, key=key):
            g = groups.get(c, (c,))
            if g not in stages:
                stages.append(g)
        return stages, loops
    cond = nx.DiGraph()
    for n in graph.nodes:
        cond.add_node(groups.get(n, (n,)))
    for u, v in graph.edges:
        gu, gv = groups.get(u, (u,)), groups.get(v, (v,))
        if gu != gv:
            cond.add_edge(gu, gv)
    # Break feedback cycles, preferably at a component without direct feedthrough: it can
    # go first, since its outputs do not depend on this step's inputs.
    while not nx.is_directed_acyclic_graph(cond):
        cycle = nx.find_cycle(cond)
        cond.remove_edge(*max(cycle, key=lambda e: (len(e[1]) == 1 and not _feeds_through(
            ports, e[1][0]), key(e[1][0])))[:2])
    stages = list(nx.lexicographical_topological_sort(cond, key=lambda g: key(g[0])))
    return stages, loops


def _columns(spec: SystemSpec, infos: dict[str, FmuInfo], decimation: dict[str, int],
             problems: list[str]) -> tuple[list[Column], list[Column]]:
    """The recorded columns, and the recorded String variables (a change log beside them)."""
    exp = spec.experiment
    taken: dict[str, Column] = {}
    strings: dict[str, Column] = {}
    for group in exp.record:
        every = exp.step if group.interval is None else group.interval
        d = _ticks(every, exp.step)
        if d is None:
            problems.append(f"{group.where}: experiment.record: interval {every:g} s is not a "
                            f"whole multiple of the base step {exp.step:g} s")
            continue
        for pattern in group.patterns:
            wildcard = any(ch in pattern for ch in "*?[")
            hits = 0
            for comp in spec.components.values():
                info = infos.get(comp.name)
                if info is None:
                    continue
                for var in info.variables.values():
                    name = f"{comp.name}.{comp.spec_name(var.name)}"
                    if not fnmatch.fnmatchcase(name, pattern):
                        continue
                    if wildcard and var.causality != "output":
                        continue
                    hits += 1
                    sname = comp.spec_name(var.name)
                    column = Column(comp.name, sname, view(comp, sname, var, problems), d)
                    (strings if var.type == "String" else taken).setdefault(name, column)
            if hits == 0 and all(c in infos for c in spec.components):
                problems.append(f"{group.where}: experiment.record: {pattern!r} matches no "
                                "variable (patterns with * match outputs; plain names any "
                                "variable, as component.variable)")
    return list(taken.values()), list(strings.values())
