"""`cosim import-ssp IN.ssp OUT.yaml`: an SSP 1.0 package read back into a system spec.

Reads the SystemStructure.ssd of any SSP 1.0 writer: components (`source` inside the
package), their parameters (ParameterBindings to a .ssv in the package, or inline
ParameterValues), connections (with a LinearTransformation, taken as the whole
transformation: the unit conversion our master applies is divided out of it), the
DefaultExperiment and the base step (libcosim's annotation, or OMSimulator's in the System or
the DefaultExperiment; without any, 1 ms, and the spec says so), each component's step
(libcosim's StepSizeHint) and the master's algorithm (our own annotation; else Gauss-Seidel
for OMSimulator's packages, Jacobi for others). Nested systems are flattened (component
NAME of system SUB becomes SUB_NAME); system connectors pass signals through, and the values
a system's ParameterBindings give them become the parameters (or input values) of the
components they connect to, overriding the components' own. The FMUs
go into OUT_fmus/ beside the spec. The archive is checked before anything is extracted:
entries with absolute paths or `..` are refused; on any problem nothing is left behind.
"""

from __future__ import annotations

import io
import os
import shutil
import tempfile
import zipfile
from pathlib import Path, PurePosixPath
from xml.etree import ElementTree as ET

import yaml

from cosim.errors import SspError
from cosim.exchange.ssp import NS
from cosim.fmi.description import FmuError, load_fmu_info
from cosim.fmi.unzip import unsafe_entry
from cosim.spec.units import conversion


def _safe_names(z: zipfile.ZipFile, where: str) -> list[str]:
    """The package's entries, refused whole where one (or one inside an FMU it carries)
    would be extracted outside its folder."""
    names = z.namelist()
    bad = unsafe_entry(names)
    if bad is not None:
        raise SspError(f"{where}: entry {bad!r} would be extracted outside the package "
                       "(absolute or with '..'): refused, nothing extracted")
    for name in names:
        if name.lower().endswith(".fmu"):
            try:
                with zipfile.ZipFile(io.BytesIO(z.read(name))) as inner:
                    bad = unsafe_entry(inner.namelist())
            except zipfile.BadZipFile:
                raise SspError(f"{where}: {name} is not an FMU (not a zip archive)") from None
            if bad is not None:
                raise SspError(f"{where}: {name}: entry {bad!r} would be extracted outside "
                               "the FMU's folder (absolute or with '..'): refused, nothing "
                               "extracted")
    return names


def _float(el, attr: str, where: str, default=None):
    value = el.get(attr) if el is not None else None
    if value is None:
        return default
    try:
        return float(value)
    except ValueError:
        raise SspError(f"{where}: {attr}={value!r} is not a number") from None


def _parameters(z: zipfile.ZipFile, comp: ET.Element, where: str) -> dict:
    out = {}
    for binding in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding", NS):
        source = binding.get("source")
        if source:
            try:
                root = ET.fromstring(z.read(source))
            except KeyError:
                raise SspError(f"{where}: ParameterBinding source {source!r} is not in the "
                               "package") from None
        else:
            root = binding.find("ssd:ParameterValues/ssv:ParameterSet", NS)
            if root is None:
                continue
        for p in root.findall("ssv:Parameters/ssv:Parameter", NS):
            for kind, cast in (("Real", float), ("Integer", int), ("Boolean", None),
                               ("String", str)):
                v = p.find(f"ssv:{kind}", NS)
                if v is not None:
                    raw = v.get("value")
                    out[p.get("name")] = (raw in ("true", "1")) if cast is None else cast(raw)
    return out


def import_ssp(ssp: str | Path, out: str | Path) -> Path:
    """Write OUT.yaml (and OUT_fmus/) from an SSP package; returns the spec's path."""
    ssp, out = Path(ssp), Path(out)
    where = str(ssp)
    if not zipfile.is_zipfile(ssp):
        raise SspError(f"{where}: not an SSP package (an .ssp is a zip archive)")
    fmu_dir = out.with_name(f"{out.stem}_fmus")
    stage = Path(tempfile.mkdtemp(prefix=".ssp_import_", dir=out.parent))
    try:
        with zipfile.ZipFile(ssp) as z:
            names = _safe_names(z, where)
            if "SystemStructure.ssd" not in names:
                raise SspError(f"{where}: no SystemStructure.ssd in the package")
            try:
                root = ET.fromstring(z.read("SystemStructure.ssd"))
            except ET.ParseError as exc:
                raise SspError(f"{where}: SystemStructure.ssd is not valid XML: {exc}") from None
            spec = _spec(z, root, where, stage, fmu_dir.name)
        fmus = stage / "fmus"
        spec_text = yaml.safe_dump(spec, sort_keys=False)
        if fmu_dir.exists():
            shutil.rmtree(fmu_dir)
        os.replace(fmus, fmu_dir)
        tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
        tmp.write_text(spec_text, encoding="utf-8")
        os.replace(tmp, out)
        return out
    finally:
        shutil.rmtree(stage, ignore_errors=True)


def _step(root: ET.Element, system: ET.Element, default, where: str):
    """The base step and whether OMSimulator wrote it: libcosim's (DefaultExperiment),
    OMSimulator's (the System's own annotations, where OMSimulator writes and reads it; or
    the DefaultExperiment, where packages of ours before 2026-12 had it)."""
    osp = default.find(".//osp:FixedStepAlgorithm", NS) if default is not None else None
    oms = system.find("ssd:Annotations/ssc:Annotation//oms:FixedStepMaster", NS)
    if oms is None and default is not None:
        oms = default.find(".//oms:FixedStepMaster", NS)
    step = _float(osp, "baseStepSize", where)
    if step is None:
        step = _float(oms, "stepSize", where)
    return step, oms is not None


class _Systems:
    """The package's systems, nested ones flattened: a component of system `sub` is
    `sub_name`; system connectors are pass-through points, their values (from the system's
    ParameterBindings) sources of the components' parameters and inputs they connect to."""

    def __init__(self, z, where: str):
        self.z, self.where = z, where
        self.components: dict[str, ET.Element] = {}  # flat name -> Component
        self.comp_at: dict[tuple, str] = {}  # (system path, name) -> flat name
        self.nested: set[tuple] = set()  # system paths
        self.values: dict[tuple, object] = {}  # ("sys", path, connector) -> value
        self.params: dict[str, dict] = {}  # flat component -> parameters from systems
        self.edges: dict[tuple, tuple] = {}  # destination node -> (source node, f, o)

    def walk(self, system: ET.Element, path: tuple) -> None:
        self.nested.add(path)
        for el in system.findall("ssd:Elements/*", NS):
            name = el.get("name")
            if el.tag == f"{{{NS['ssd']}}}System":
                self.walk(el, path + (name,))
            elif el.tag == f"{{{NS['ssd']}}}Component":
                if not name or not el.get("source"):
                    raise SspError(f"{self.where}: a Component needs name and source")
                flat = "_".join(path + (name,))
                if flat in self.components:
                    raise SspError(f"{self.where}: component {name!r} of system "
                                   f"{'.'.join(path)!r} flattens to {flat!r}, which another "
                                   "component already is")
                self.components[flat], self.comp_at[(path, name)] = el, flat
        for name, value in _parameters(self.z, system, f"{self.where}: system "
                                       f"{'.'.join(path) or '(root)'}").items():
            self._assign(path, name.split("."), value)
        for c in system.findall("ssd:Connections/ssd:Connection", NS):
            ends = [self._node(path, c.get("startElement"), c.get("startConnector")),
                    self._node(path, c.get("endElement"), c.get("endConnector"))]
            lt = c.find("ssc:LinearTransformation", NS)
            f = _float(lt, "factor", self.where, 1.0) if lt is not None else 1.0
            o = _float(lt, "offset", self.where, 0.0) if lt is not None else 0.0
            self.edges[ends[1]] = (ends[0], f, o)

    def _assign(self, path: tuple, parts: list[str], value) -> None:
        head = parts[0]
        if len(parts) == 1:
            self.values[("sys", path, head)] = value
        elif (path, head) in self.comp_at:
            self.params.setdefault(self.comp_at[(path, head)], {})[".".join(parts[1:])] = value
        elif path + (head,) in self.nested:
            self._assign(path + (head,), parts[1:], value)
        else:  # a dotted connector name of this system
            self.values[("sys", path, ".".join(parts))] = value

    def _node(self, path: tuple, element: str | None, connector: str | None) -> tuple:
        if not element:
            return ("sys", path, connector)
        if (path, element) in self.comp_at:
            return ("comp", self.comp_at[(path, element)], connector)
        if path + (element,) in self.nested:
            return ("sys", path + (element,), connector)
        here = [n for (p, n) in self.comp_at if p == path]
        raise SspError(f"{self.where}: a connection in system {'.'.join(path) or '(root)'!r} "
                       f"names {element!r}, which is neither a component nor a system there "
                       f"(components: {', '.join(here) or 'none'})")

    def source(self, node: tuple) -> tuple[tuple | None, float, float]:
        """What feeds a node through system connectors: (a component's end, or a valued
        system connector, or None), with the transformation along the way."""
        f, o, seen = 1.0, 0.0, set()
        while node in self.edges and node not in seen:
            seen.add(node)
            node, f1, o1 = self.edges[node]
            f, o = f * f1, f * o1 + o  # dst = f * (f1 * src + o1) + o
            if node[0] == "comp" or node in self.values:
                return node, f, o
        return None, f, o


def _spec(z, root, where, stage: Path, fmu_folder: str) -> dict:
    if root.tag != f"{{{NS['ssd']}}}SystemStructureDescription":
        raise SspError(f"{where}: SystemStructure.ssd: the root must be "
                       "ssd:SystemStructureDescription (SSP 1.0)")
    system = root.find("ssd:System", NS)
    if system is None:
        raise SspError(f"{where}: SystemStructure.ssd has no ssd:System")
    default = root.find("ssd:DefaultExperiment", NS)
    step, by_oms = _step(root, system, default, where)
    notes = [] if step is not None else ["no base step in the package: 1 ms assumed"]
    step = step or 1e-3
    systems = _Systems(z, where)
    systems.walk(system, ())
    if len(systems.nested) > 1:
        notes.append("nested systems flattened (a component of system S is S_NAME)")
    (stage / "fmus").mkdir()
    components, infos, connectors = {}, {}, {}
    for name, comp in systems.components.items():
        source = comp.get("source")
        target = stage / "fmus" / PurePosixPath(source).name
        try:
            target.write_bytes(z.read(source))
        except KeyError:
            raise SspError(f"{where}: component {name!r}: its source {source!r} is not in the "
                           "package") from None
        try:
            infos[name] = load_fmu_info(target)
        except FmuError as exc:
            raise SspError(f"{where}: component {name!r} ({source}): {exc}") from None
        params = {**_parameters(z, comp, f"{where}: component {name!r}"),
                  **systems.params.get(name, {})}
        entry = {"fmu": f"{fmu_folder}/{target.name}", "parameters": params}
        hint = comp.find("ssd:Annotations/ssc:Annotation/osp:StepSizeHint", NS)
        if hint is not None:
            entry["interval"] = _float(hint, "value", where)
        components[name] = entry
        connectors[name] = {c.get("name")
                            for c in comp.findall("ssd:Connectors/ssd:Connector", NS)}
    connections = []
    for dst in [n for n in systems.edges if n[0] == "comp"]:
        src, factor, offset = systems.source(dst)
        shown = f"{_shown(systems.edges[dst][0])} -> {_shown(dst)}"
        for node in (src, dst):
            if node is not None and node[0] == "comp":
                known = connectors[node[1]] | set(infos[node[1]].variables)
                if node[2] not in known:
                    raise SspError(f"{where}: connection {shown}: component {node[1]!r} has "
                                   f"no connector {node[2]!r}")
        (_, de, dc) = dst
        if src is None:
            continue  # fed by a system connector nothing sets: the FMU's start value
        if src[0] == "sys":  # a system connector with a value: a parameter
            value = systems.values[src]
            components[de]["parameters"][dc] = value * factor + offset \
                if isinstance(value, float) else value
            continue
        (_, se, sc) = src
        item = {"from": f"{se}.{sc}", "to": f"{de}.{dc}"}
        if (factor, offset) != (1.0, 0.0):
            ug, uo = _unit_conversion(infos[se].variables[sc], infos[de].variables[dc])
            gain = factor / ug
            item.update(gain=gain, offset=offset - gain * uo)
        connections.append(item)
    for entry in components.values():
        if not entry["parameters"]:
            del entry["parameters"]
    ours = default.find(".//cosim:Master", NS) if default is not None else None
    # OMSimulator's fixed-step master sets each component's inputs from the outputs as they
    # stand, in the order of the connections' data flow: Gauss-Seidel; other fixed-step SSP
    # masters (libcosim's) step all components at once: Jacobi
    algorithm = ours.get("algorithm") if ours is not None else (
        "gauss-seidel" if by_oms else "jacobi")
    exp = {"start": _float(default, "startTime", where, 0.0) if default is not None else 0.0,
           "step": step, "algorithm": algorithm}
    stop = _float(default, "stopTime", where) if default is not None else None
    if stop is not None:
        exp["stop"] = stop
    spec = {"name": system.get("name") or root.get("name") or "imported",
            "description": ((system.get("description") or "") + (
                f" (imported from an SSP package; {'; '.join(notes)})" if notes else
                " (imported from an SSP package)")).strip(),
            "components": components, "connections": connections, "experiment": exp}
    return spec


def _shown(node: tuple) -> str:
    kind, where, connector = node
    if kind == "comp":
        return f"({where!r}, {connector!r})"
    return f"(system {'.'.join(where) or '(root)'!r}, {connector!r})"


def _unit_conversion(src, dst) -> tuple[float, float]:
    """The gain and offset our master applies between these variables' units."""
    if src.unit is None or dst.unit is None:
        return 1.0, 0.0
    try:
        return conversion(src.unit, dst.unit)
    except Exception:
        return 1.0, 0.0
