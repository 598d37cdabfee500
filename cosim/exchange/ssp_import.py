"""`cosim import-ssp IN.ssp OUT.yaml`: an SSP 1.0 package read back into a system spec.

Reads the SystemStructure.ssd of any SSP 1.0 writer: components (`source` inside the
package), their parameters (ParameterBindings to a .ssv in the package, or inline
ParameterValues), connections (with a LinearTransformation, taken as the whole
transformation: the unit conversion our master applies is divided out of it), the
DefaultExperiment and the base step (libcosim's or OMSimulator's annotation; without either,
1 ms, and the spec says so), each component's step (libcosim's StepSizeHint) and the
master's algorithm (our own annotation; Jacobi without it, as fixed-step SSP masters are). The FMUs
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


def _spec(z, root, where, stage: Path, fmu_folder: str) -> dict:
    if root.tag != f"{{{NS['ssd']}}}SystemStructureDescription":
        raise SspError(f"{where}: SystemStructure.ssd: the root must be "
                       "ssd:SystemStructureDescription (SSP 1.0)")
    system = root.find("ssd:System", NS)
    if system is None:
        raise SspError(f"{where}: SystemStructure.ssd has no ssd:System")
    default = root.find("ssd:DefaultExperiment", NS)
    step = _float(default.find(".//osp:FixedStepAlgorithm", NS) if default is not None
                  else None, "baseStepSize", where)
    if step is None and default is not None:
        step = _float(default.find(".//oms:FixedStepMaster", NS), "stepSize", where)
    notes = [] if step is not None else ["no base step in the package: 1 ms assumed"]
    step = step or 1e-3
    (stage / "fmus").mkdir()
    components, infos = {}, {}
    for comp in system.findall("ssd:Elements/ssd:Component", NS):
        name, source = comp.get("name"), comp.get("source")
        if not name or not source:
            raise SspError(f"{where}: a Component needs name and source")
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
        entry = {"fmu": f"{fmu_folder}/{target.name}",
                 "parameters": _parameters(z, comp, f"{where}: component {name!r}")}
        hint = comp.find("ssd:Annotations/ssc:Annotation/osp:StepSizeHint", NS)
        if hint is not None:
            entry["interval"] = _float(hint, "value", where)
        components[name] = entry
        connectors = {c.get("name") for c in comp.findall("ssd:Connectors/ssd:Connector", NS)}
        components[name]["_connectors"] = connectors
    connections = []
    for c in system.findall("ssd:Connections/ssd:Connection", NS):
        ends = [(c.get("startElement"), c.get("startConnector")),
                (c.get("endElement"), c.get("endConnector"))]
        for element, connector in ends:
            if element not in components:
                raise SspError(f"{where}: connection {ends[0]} -> {ends[1]}: no component "
                               f"{element!r} (components: {', '.join(components)})")
            known = components[element]["_connectors"] | set(infos[element].variables)
            if connector not in known:
                raise SspError(f"{where}: connection {ends[0]} -> {ends[1]}: component "
                               f"{element!r} has no connector {connector!r}")
        (se, sc), (ee, ec) = ends
        item = {"from": f"{se}.{sc}", "to": f"{ee}.{ec}"}
        lt = c.find("ssc:LinearTransformation", NS)
        if lt is not None:
            factor, offset = _float(lt, "factor", where, 1.0), _float(lt, "offset", where, 0.0)
            ug, uo = _unit_conversion(infos[se].variables[sc], infos[ee].variables[ec])
            gain = factor / ug
            item.update(gain=gain, offset=offset - gain * uo)
        connections.append(item)
    for entry in components.values():
        del entry["_connectors"]
        if not entry["parameters"]:
            del entry["parameters"]
    ours = default.find(".//cosim:Master", NS) if default is not None else None
    exp = {"start": _float(default, "startTime", where, 0.0) if default is not None else 0.0,
           "step": step,  # a fixed-step SSP master steps all components at once: Jacobi
           "algorithm": ours.get("algorithm", "jacobi") if ours is not None else "jacobi"}
    stop = _float(default, "stopTime", where) if default is not None else None
    if stop is not None:
        exp["stop"] = stop
    spec = {"name": system.get("name") or root.get("name") or "imported",
            "description": (system.get("description") or "") + (
                f" (imported from an SSP package; {'; '.join(notes)})" if notes else
                " (imported from an SSP package)"),
            "components": components, "connections": connections, "experiment": exp}
    return spec


def _unit_conversion(src, dst) -> tuple[float, float]:
    """The gain and offset our master applies between these variables' units."""
    if src.unit is None or dst.unit is None:
        return 1.0, 0.0
    try:
        return conversion(src.unit, dst.unit)
    except Exception:
        return 1.0, 0.0
