"""YAML with its origins: every mapping and list remembers the file and line of each entry."""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml

from cosim.errors import YamlError


class Located:
    """Mixin: where the node itself stands, and `origins[key]` = (file, line) of each entry.

    Entries keep their own origin when specs are merged, so a merged mapping can hold keys
    from several files.
    """

    file: str = "?"
    line: int | None = None
    origins: dict[Any, tuple[str, int]]

    def where(self, key: Any = None) -> str:
        if key is not None and key in self.origins:
            file, line = self.origins[key]
            return f"{file}:{line}" if line else file  # line 0: not from a file (--set)
        return f"{self.file}:{self.line}" if self.line else self.file

    def file_of(self, key: Any) -> str:
        return self.origins.get(key, (self.file, 0))[0]


class LDict(dict, Located):
    def __init__(self, *args: Any, file: str = "?", line: int | None = None, **kw: Any):
        super().__init__(*args, **kw)
        self.file, self.line, self.origins = file, line, {}


class LList(list, Located):
    def __init__(self, *args: Any, file: str = "?", line: int | None = None):
        super().__init__(*args)
        self.file, self.line, self.origins = file, line, {}


class _Loader(yaml.SafeLoader):
    """SafeLoader that reads 2.6e6 and 1e-3 as numbers (YAML 1.2), not strings."""


_FAST = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when present
# Aliases may expand a file to at most this many nodes: the largest spec or sidecar we write
# (a results sidecar with its merged spec) has about 1,200; an alias bomb of ten lines
# expands to 10^9, which would take the machine's memory in the walk that reads it.
MAX_NODES = 200_000


def check_expansion(root: yaml.Node, where: str) -> None:
    """Refuse a document whose aliases expand beyond MAX_NODES nodes or refer to their own
    anchor (a recursive structure), before anything walks it; the file and line named."""
    sizes: dict[int, int] = {}
    path: set[int] = set()

    def size(node: yaml.Node) -> int:
        key = id(node)
        if key in sizes:
            return sizes[key]
        if key in path:
            raise YamlError(f"{where}:{node.start_mark.line + 1}: an alias refers to the "
                            "node that holds it (a recursive structure): not allowed")
        path.add(key)
        if isinstance(node, yaml.MappingNode):
            n = 1 + sum(size(k) + size(v) for k, v in node.value)
        elif isinstance(node, yaml.SequenceNode):
            n = 1 + sum(size(v) for v in node.value)
        else:
            n = 1
        path.discard(key)
        if n > MAX_NODES:
            raise YamlError(f"{where}:{node.start_mark.line + 1}: its aliases expand to more "
                            f"than {MAX_NODES} nodes (valid: a document of fewer; an alias "
                            "bomb is refused)")
        sizes[key] = n
        return n
    try:
        size(root)
    except RecursionError:
        raise YamlError(f"{where}: nested too deeply to read") from None


def safe_load(text: str, where: str, loader: type = _FAST) -> Any:
    """A YAML document as plain Python (safe types only), its alias expansion checked
    first (`check_expansion`); `where` names it in errors."""
    ld = loader(text)
    try:
        node = ld.get_single_node()
        if node is None:
            return None
        check_expansion(node, where)
        return ld.construct_document(node)
    finally:
        ld.dispose()


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^(?:[-+]?(?:[0-9][0-9_]*)\.[0-9_]*(?:[eE][-+]?[0-9]+)?
                  |[-+]?(?:[0-9][0-9_]*)(?:[eE][-+]?[0-9]+)
                  |\.[0-9_]+(?:[eE][-+]?[0-9]+)?
                  |[-+]?\.(?:inf|Inf|INF)
                  |\.(?:nan|NaN|NAN))$""", re.X),
    list("-+0123456789."))


def _convert(node: yaml.Node, loader: yaml.SafeLoader, file: str) -> Any:
    line = node.start_mark.line + 1
    if isinstance(node, yaml.MappingNode):
        out = LDict(file=file, line=line)
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True)
            if key in out:
                raise YamlError(f"{file}:{key_node.start_mark.line + 1}: duplicate key {key!r}")
            out[key] = _convert(value_node, loader, file)
            out.origins[key] = (file, key_node.start_mark.line + 1)
        return out
    if isinstance(node, yaml.SequenceNode):
        seq = LList(file=file, line=line)
        for i, item in enumerate(node.value):
            seq.append(_convert(item, loader, file))
            seq.origins[i] = (file, item.start_mark.line + 1)
        return seq
    return loader.construct_object(node, deep=True)


def load_yaml(path: Path) -> Any:
    """Load one YAML file into LDict/LList/scalars; errors name the file and line."""
    try:
        text = Path(path).read_text(encoding="utf-8")
    except OSError as exc:
        raise YamlError(f"{path}: cannot read ({exc.strerror})") from None
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        check_expansion(node, str(path))
        return _convert(node, loader, str(path))
    except yaml.YAMLError as exc:
        raise YamlError(f"{path}: not valid YAML: {exc}") from None
    except RecursionError:
        raise YamlError(f"{path}: nested too deeply to read") from None
    finally:
        loader.dispose()


def load_scalar(text: str) -> Any:
    """One value as the spec files read it (YAML 1.2 numbers), e.g. from --set."""
    try:
        return yaml.load(text, Loader=_Loader)
    except yaml.YAMLError as exc:
        raise YamlError(f"not a valid value {text!r}: {exc}") from None


def plain(obj: Any) -> Any:
    """LDict/LList back to plain dicts and lists (for dumping)."""
    if isinstance(obj, dict):
        return {k: plain(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [plain(v) for v in obj]
    return obj
