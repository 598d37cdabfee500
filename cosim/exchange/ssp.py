"""`cosim export-ssp`: a spec as an SSP 1.0 package (System Structure and Parameterization).

OUT.ssp is a zip: SystemStructure.ssd (the system: one Component per FMU with its
connectors and units, the connections with the unit conversion as a LinearTransformation,
a ParameterBinding per component to resources/NAME.ssv, and a DefaultExperiment), the FMUs
under resources/, and the parameter values (after constants and expressions, with each
component's seed as the master would give it) in the .ssv files.

Written so that OMSimulator opens it unpatched and libcosim runs it, and valid against the
SSP 1.0 schemas (fmpy's copies):
- The base step: libcosim's annotation in the DefaultExperiment (osp:FixedStepAlgorithm
  baseStepSize), OMSimulator's in the System's own annotations (oms:FixedStepMaster
  stepSize: OMSimulator reads it there only), our master's algorithm in ours
  (org.elevator-cosim) for `cosim import-ssp`.
- No annotations inside a Component (OMSimulator refuses them), except libcosim's
  osp:StepSizeHint where a component steps more coarsely than the base step (a note says
  that OMSimulator then cannot open the package).
- String parameters: OMSimulator reads Real, Integer and Boolean from an .ssv, not String.
  A component with String parameters gets its own copy of its FMU whose modelDescription
  carries them as start values (our FMUs start from those; see elevator_fmu_kit), and the
  .ssv holds the others. A String naming a file (an absolute path that exists) has the file
  packed into that FMU's resources/ (resources/data/NAME), the value relative to it: the
  package travels and runs where it is unpacked.
"""

from __future__ import annotations

import io
import os
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from cosim.errors import UserError
from cosim.master.plan import Plan

NS = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
      "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
      "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
      "osp": "http://opensimulationplatform.com/SSP/OSPAnnotations",
      "oms": "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd",
      "cosim": "urn:elevator-cosim:ssp"}
for _prefix, _uri in NS.items():
    ET.register_namespace(_prefix, _uri)
TYPES = {"Real": "Real", "Integer": "Integer", "Boolean": "Boolean", "String": "String"}


def _q(tag: str) -> str:
    prefix, name = tag.split(":")
    return f"{{{NS[prefix]}}}{name}"


def _sub(parent: ET.Element, tag: str, **attrs) -> ET.Element:
    return ET.SubElement(parent, _q(tag), {k: str(v) for k, v in attrs.items()})


def _value_element(value, var_type: str) -> tuple[str, str]:
    if var_type == "Real":
        return "Real", repr(float(value))
    if var_type == "Integer":
        return "Integer", str(int(value))
    if var_type == "Boolean":
        return "Boolean", "true" if value in (True, 1, "true", "1") else "false"
    return "String", str(value)


def _values(plan: Plan, comp: str) -> dict[str, object]:
    """A component's parameters as the FMU's numbers (after mappings), with its seed."""
    values = dict(plan.parameters.get(comp, {}))
    if comp in plan.seeds:
        values[plan.spec.components[comp].fmu_name("seed")] = plan.seeds[comp]
    return values


def string_parameters(plan: Plan, comp: str) -> dict[str, str]:
    info = plan.infos[comp]
    return {n: str(v) for n, v in _values(plan, comp).items()
            if info.variables[n].type == "String"}


def parameter_set(plan: Plan, comp: str) -> ET.Element:
    """The .ssv of one component: its spec parameters and its seed, but the String ones
    (those travel in the component's FMU copy)."""
    info = plan.infos[comp]
    root = ET.Element(_q("ssv:ParameterSet"), {"version": "1.0", "name": comp})
    params = _sub(root, "ssv:Parameters")
    for name, value in _values(plan, comp).items():
        if info.variables[name].type == "String":
            continue
        kind, text = _value_element(value, info.variables[name].type)
        p = _sub(params, "ssv:Parameter", name=name)
        _sub(p, f"ssv:{kind}", value=text)
    return root


def fmu_with_strings(fmu: Path, strings: dict[str, str]) -> bytes:
    """A copy of an FMU whose modelDescription has these String start values; a value that
    names an existing file (absolute) has that file packed at resources/data/ and becomes
    the relative path data/NAME."""
    packed, starts = {}, {}
    for name, value in strings.items():
        if os.path.isabs(value) and Path(value).is_file():
            rel = f"data/{name}{Path(value).suffix}"
            packed[f"resources/{rel}"] = Path(value)
            value = rel
        starts[name] = value
    buf = io.BytesIO()
    with zipfile.ZipFile(fmu) as zin, zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = _with_string_starts(data, starts)
            if item.filename not in packed:
                zout.writestr(item, data)
        for name, path in packed.items():
            zout.write(path, name)
    return buf.getvalue()


def _with_string_starts(md: bytes, starts: dict[str, str]) -> bytes:
    root = ET.fromstring(md)
    for sv in root.iter("ScalarVariable"):
        typ = sv.find("String")
        if typ is not None and sv.get("name") in starts:
            typ.set("start", starts[sv.get("name")])
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def system_structure(plan: Plan, sources: dict[str, str]) -> ET.Element:
    spec, exp = plan.spec, plan.spec.experiment
    root = ET.Element(_q("ssd:SystemStructureDescription"), {"version": "1.0",
                                                              "name": spec.name})
    system = _sub(root, "ssd:System", name=spec.name)
    if spec.description:
        system.set("description", spec.description)
    elements = _sub(system, "ssd:Elements")
    used = {(lk.src, lk.src_var.name) for lk in plan.links} | {
        (lk.dst, lk.dst_var.name) for lk in plan.links}
    for comp, info in plan.infos.items():
        el = _sub(elements, "ssd:Component", name=comp, source=sources[comp],
                  type="application/x-fmu-sharedlibrary")
        connectors = _sub(el, "ssd:Connectors")
        for var in info.md.modelVariables:
            if var.causality not in ("input", "output") and (comp, var.name) not in used:
                continue
            kind = var.causality if var.causality in ("input", "output") else "parameter"
            c = _sub(connectors, "ssd:Connector", name=var.name, kind=kind)
            t = _sub(c, f"ssc:{TYPES.get(var.type, 'Real')}")
            if var.type == "Real" and var.unit:
                t.set("unit", var.unit)
        bindings = _sub(el, "ssd:ParameterBindings")
        _sub(bindings, "ssd:ParameterBinding", source=f"resources/{comp}.ssv")
        if plan.decimation[comp] > 1:  # libcosim's; OMSimulator refuses any annotation here
            notes = _sub(el, "ssd:Annotations")
            osp = _sub(notes, "ssc:Annotation", type="com.opensimulationplatform")
            _sub(osp, "osp:StepSizeHint", value=repr(plan.decimation[comp] * exp.step))
    connections = _sub(system, "ssd:Connections")
    for lk in plan.links:
        c = _sub(connections, "ssd:Connection", startElement=lk.src,
                 startConnector=lk.src_var.name, endElement=lk.dst,
                 endConnector=lk.dst_var.name)
        if lk.gain != 1.0 or lk.offset != 0.0:
            _sub(c, "ssc:LinearTransformation", factor=repr(lk.gain), offset=repr(lk.offset))
    oms = _sub(_sub(system, "ssd:Annotations"), "ssc:Annotation", type="org.openmodelica")
    _sub(_sub(_sub(oms, "oms:Annotations"), "oms:SimulationInformation"),
         "oms:FixedStepMaster", description="oms-ma", stepSize=repr(exp.step))
    _units(root, plan)
    default = _sub(root, "ssd:DefaultExperiment", startTime=repr(exp.start),
                   stopTime=repr(exp.stop))
    notes = _sub(default, "ssd:Annotations")
    osp = _sub(notes, "ssc:Annotation", type="com.opensimulationplatform")
    _sub(_sub(osp, "osp:Algorithm"), "osp:FixedStepAlgorithm", baseStepSize=repr(exp.step))
    ours = _sub(notes, "ssc:Annotation", type="org.elevator-cosim")
    _sub(ours, "cosim:Master", algorithm=exp.algorithm)
    return root


BASE = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")


def _units(root: ET.Element, plan: Plan) -> None:
    """ssd:Units: every unit a connector names, with its SI base-unit exponents."""
    units = {}
    for info in plan.infos.values():
        for u in info.md.unitDefinitions:
            units.setdefault(u.name, u)
    if not units:
        return
    parent = _sub(root, "ssd:Units")
    for name, u in units.items():
        el = _sub(parent, "ssc:Unit", name=name)
        base = _sub(el, "ssc:BaseUnit")
        b = u.baseUnit
        for key in BASE + ("factor", "offset"):
            value = getattr(b, key, None) if b is not None else None
            if value not in (None, 0, 0.0) and not (key == "factor" and value == 1.0):
                base.set(key, repr(value) if isinstance(value, float) else str(value))


def _xml(root: ET.Element) -> bytes:
    ET.indent(root, space="  ")
    return ET.tostring(root, encoding="UTF-8", xml_declaration=True)


def export_ssp(plan: Plan, out: str | Path) -> Path:
    """Write the plan's system as OUT.ssp (atomically: nothing half-written is left)."""
    out = Path(out)
    if out.suffix != ".ssp":
        raise UserError(f"{out}: an SSP package is a .ssp file")
    strings = {comp: string_parameters(plan, comp) for comp in plan.infos}
    sources = {comp: f"resources/{comp}_{info.path.name}" if strings[comp] else
               f"resources/{info.path.name}" for comp, info in plan.infos.items()}
    tmp = out.with_name(f".{out.name}.{os.getpid()}.tmp")
    try:
        with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
            z.writestr("SystemStructure.ssd", _xml(system_structure(plan, sources)))
            shared = {sources[c]: i.path for c, i in plan.infos.items() if not strings[c]}
            for source, path in shared.items():
                z.write(path, source)  # each FMU once, however many components use it
            for comp, info in plan.infos.items():
                if strings[comp]:
                    z.writestr(sources[comp], fmu_with_strings(info.path, strings[comp]))
                z.writestr(f"resources/{comp}.ssv", _xml(parameter_set(plan, comp)))
        os.replace(tmp, out)
    finally:
        tmp.unlink(missing_ok=True)
    return out
