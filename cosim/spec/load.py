"""Loading a spec: YAML in (`extends:` merged, overrides applied), validated (`validate`)
into the dataclasses of `model`. Overrides travel as values; the command line's `--set`
strings become values in `parse_sets`."""

from __future__ import annotations

import copy
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from cosim.errors import SpecError
from cosim.spec.model import SystemSpec
from cosim.spec.validate import validate
from cosim.spec.yamlsrc import LDict, LList, YamlError, load_scalar, load_yaml

Overrides = Mapping[str, Any] | Sequence[str]  # values by c.p; or `--set` strings (the CLI)


def load_spec(path: str | Path, overrides: Overrides | None = None) -> SystemSpec:
    """Load, merge (`extends`), apply overrides and validate a spec. `overrides`: values by
    "component.parameter" (or "constants.name"), as a program passes them; a sequence of
    "c.p=v" strings is the command line's `--set` form (`parse_sets`)."""
    path = Path(path)
    problems: list[str] = []
    try:
        raw = _load_merged(path.resolve(), [])
    except (YamlError, SpecError) as exc:
        raise SpecError(getattr(exc, "problems", [str(exc)])) from None
    if overrides is not None and not isinstance(overrides, Mapping):
        items = [(t, v, f"--set {text!r}") for text in overrides
                 for t, v in _parse_set(text, problems)]
    else:
        items = [(t, v, f"override {t}={v!r}") for t, v in (overrides or {}).items()]
    for target, value, label in items:
        _apply_set(raw, target, value, label, problems)
    spec = validate(raw, path, problems)
    if problems:
        raise SpecError(problems)
    return spec


def parse_sets(texts: Sequence[str]) -> dict[str, Any]:
    """The command line's `--set c.p=v` strings as overrides (values read as the spec files
    read them: YAML 1.2 scalars); every problem at once."""
    problems: list[str] = []
    out = {t: v for text in texts for t, v in _parse_set(text, problems)}
    if problems:
        raise SpecError(problems)
    return out


def _parse_set(text: str, problems: list[str]) -> list[tuple[str, Any]]:
    target, sep, value = text.partition("=")
    comp, dot, param = target.strip().partition(".")
    if not sep or not dot or not param:
        problems.append(f"--set {text!r}: expected component.parameter=value")
        return []
    try:
        return [(target.strip(), load_scalar(value))]
    except YamlError as exc:
        problems.append(f"--set {text!r}: {exc}")
        return []


def _load_merged(path: Path, chain: list[Path]) -> LDict:
    if path in chain:
        cycle = " -> ".join(str(p) for p in [*chain, path])
        raise SpecError([f"{path}: `extends` forms a cycle: {cycle}"])
    if not path.is_file():
        where = f"{chain[-1]}: extends" if chain else "spec"
        raise SpecError([f"{where}: file {path} does not exist"])
    data = load_yaml(path)
    if not isinstance(data, dict):
        raise SpecError([f"{path}: a spec must be a YAML mapping at the top level"])
    base_name = data.pop("extends", None)
    if base_name is None:
        connections = data.get("connections")
        if isinstance(connections, dict):
            raise SpecError([f"{data.where('connections')}: connections: a spec without "
                             "`extends` lists its connections (remove:/add: edit a base)"])
        return data
    base = _load_merged((path.parent / str(base_name)).resolve(), [*chain, path])
    return _merge_spec(base, data)


def _merge_dict(base: LDict, over: LDict) -> LDict:
    out = copy.copy(base)
    out.origins = dict(base.origins)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(base.get(key), dict):
            out[key] = _merge_dict(base[key], value)
        else:
            out[key] = value
        out.origins[key] = over.origins.get(key, (over.file, over.line or 0))
    return out


def _merge_spec(base: LDict, over: LDict) -> LDict:
    out = copy.copy(base)
    out.origins = dict(base.origins)
    problems: list[str] = []
    for key, value in over.items():
        out.origins[key] = over.origins[key]
        if key == "components" and isinstance(value, dict):
            comps = copy.copy(base.get("components") or LDict(file=over.file))
            comps.origins = dict(getattr(comps, "origins", {}))
            for name, comp in value.items():
                comps.origins[name] = value.origins[name]
                if comp is None:
                    comps.pop(name, None)
                elif isinstance(comp, dict) and comp.get("replace") or name not in comps:
                    comps[name] = comp
                elif isinstance(comp, dict) and isinstance(comps[name], dict):
                    comps[name] = _merge_dict(comps[name], comp)
                else:
                    comps[name] = comp
            out[key] = comps
        elif key == "connections":
            out[key] = _edit_connections(base.get("connections") or LList(), value, over,
                                         problems)
        elif isinstance(value, dict) and isinstance(base.get(key), dict):
            out[key] = _merge_dict(base[key], value)
        else:
            out[key] = value
    if problems:
        raise SpecError(problems)
    return out


def _connection_key(item: Any) -> str | None:
    if isinstance(item, str):
        return item.split("->")[-1].strip() if "->" in item else item.strip()
    if isinstance(item, dict):
        return str(item.get("to", "")).strip()
    return None


def _edit_connections(base: LList, edit: Any, over: LDict, problems: list[str]) -> LList:
    where = over.where("connections")
    if isinstance(edit, list):
        edit = {"add": edit}
    if not isinstance(edit, dict) or set(edit) - {"remove", "add"}:
        problems.append(f"{where}: connections: in a spec with `extends`, give a mapping with "
                        "`remove:` (destinations or 'a.x -> b.u') and/or `add:` (connections)")
        return base
    out = LList(file=base.file, line=base.line)
    keep = list(enumerate(base))
    for i, item in enumerate(edit.get("remove") or []):
        key = _connection_key(item)
        hits = [j for j, (_, c) in enumerate(keep) if _connection_key(c) == key]
        if not hits:
            problems.append(f"{edit['remove'].where(i)}: connections.remove: no connection "
                            f"into {key!r} in the base spec")
        for j in reversed(hits):
            keep.pop(j)
    for j, item in keep:
        out.append(item)
        out.origins[len(out) - 1] = base.origins.get(j, (base.file, 0))
    added = edit.get("add") or LList()
    for i, item in enumerate(added):
        out.append(item)
        out.origins[len(out) - 1] = added.origins.get(i, (over.file, 0))
    return out


def _apply_set(raw: LDict, target: str, value: Any, label: str, problems: list[str]) -> None:
    comp, dot, param = target.partition(".")
    if not dot or not param:
        problems.append(f"{label}: expected component.parameter")
        return
    if isinstance(value, np.generic):  # a numpy scalar: its plain value
        value = value.item()
    if comp == "constants":
        consts = raw.get("constants")
        if not isinstance(consts, dict) or param not in consts:
            problems.append(f"{label}: no constant {param!r} (constants: "
                            f"{', '.join(consts or {}) or 'none'})")
            return
        consts[param] = value
        consts.origins[param] = (label, 0)
        return
    comps = raw.get("components") or {}
    if comp not in comps or not isinstance(comps[comp], dict):
        problems.append(f"{label}: no component {comp!r} (components: "
                        f"{', '.join(comps) or 'none'})")
        return
    params = comps[comp].get("parameters")
    if not isinstance(params, dict):
        params = LDict(file="--set")
        comps[comp]["parameters"] = params
    params[param] = value
    params.origins[param] = (label, 0)
