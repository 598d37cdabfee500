"""Extracted FMUs, one folder per FMU content per process, removed when the process ends
(the main one's exit, and a multiprocessing worker's, which runs no `atexit` handler).

Extracting once per process keeps repeated runs (tests, sweeps) from loading a new copy of
each binary every time. For pythonfmu FMUs the host is this Python process: a module of the
FMU's name that an earlier FMU left in `sys.modules` (from another folder, perhaps deleted,
perhaps older code) would be used in place of this FMU's own; `prepare_python_host` drops
such stale modules before the FMU is instantiated.
"""

from __future__ import annotations

import atexit
import multiprocessing.util
import os
import shutil
import sys
import tempfile
import zipfile
from pathlib import Path, PurePosixPath

import fmpy

from cosim.errors import FmuError

_FOLDERS: dict[str, Path] = {}


def unsafe_entry(names: list[str]) -> str | None:
    """The first archive entry that would land outside the folder it is extracted into
    (absolute, a drive, or with '..'), or None."""
    for name in names:
        p = PurePosixPath(name.replace("\\", "/"))
        if p.is_absolute() or name.startswith(("/", "\\")) or ".." in p.parts or \
                (p.parts and ":" in p.parts[0]):
            return name
    return None


def extracted(fmu: Path, sha256: str) -> Path:
    """The folder holding this FMU's content, extracted on first use in this process."""
    folder = _FOLDERS.get(sha256)
    if folder is None or not folder.is_dir():
        with zipfile.ZipFile(fmu) as z:
            bad = unsafe_entry(z.namelist())
        if bad is not None:
            raise FmuError(f"{fmu}: entry {bad!r} would be extracted outside its folder "
                           "(absolute or with '..'): refused, nothing extracted")
        # the process in the name: a watcher removes what a crashed run left (`sweep`)
        folder = Path(tempfile.mkdtemp(prefix=f"cosim_{fmu.stem}_{os.getpid()}_"))
        fmpy.extract(str(fmu), str(folder))
        _FOLDERS[sha256] = folder
        # a pool's worker leaves through os._exit, past atexit; multiprocessing runs its own
        # finalizers there (and forgets a forked parent's, so none removes another's folder)
        multiprocessing.util.Finalize(None, _remove_own, args=(folder, os.getpid()),
                                      exitpriority=0)
    return folder


def _remove_own(folder: Path, pid: int) -> None:
    """Remove a folder this process extracted (a forked child inherits none to remove)."""
    if os.getpid() == pid:
        shutil.rmtree(folder, ignore_errors=True)


def sweep(pid: int) -> None:
    """Remove the extracted folders of process `pid` (one that died without its exit
    handlers: a crash, a kill)."""
    for folder in Path(tempfile.gettempdir()).glob(f"cosim_*_{pid}_*"):
        shutil.rmtree(folder, ignore_errors=True)


def clear() -> None:
    """Remove every extracted folder (also done at exit)."""
    for folder in _FOLDERS.values():
        shutil.rmtree(folder, ignore_errors=True)
    _FOLDERS.clear()


atexit.register(clear)


def _same_source(module, resources: Path) -> bool:
    """Whether a loaded module's file is byte for byte this FMU's copy of it (our FMUs all
    carry the same helper kit: re-importing it for each would only churn memory)."""
    origin = getattr(module, "__file__", None)
    rel = module.__name__.replace(".", "/")
    mine = resources / f"{rel}.py"
    if not mine.is_file():
        mine = resources / rel / "__init__.py"
    try:
        return bool(origin) and mine.is_file() and Path(origin).read_bytes() == mine.read_bytes()
    except OSError:
        return False


def prepare_python_host(folder: Path) -> None:
    """Drop modules that would shadow this pythonfmu FMU's own script and packages (unless
    they are the same code)."""
    resources = (folder / "resources").resolve()
    marker = resources / "slavemodule.txt"
    if not marker.is_file():
        return
    names = {marker.read_text().strip()}
    names |= {p.name for p in resources.iterdir() if (p / "__init__.py").is_file()}
    names.discard("pythonfmu")  # the host's own pythonfmu serves every FMU (pinned version)
    for key in list(sys.modules):
        if key.split(".")[0] in names:
            origin = getattr(sys.modules[key], "__file__", None) or ""
            if not Path(origin).resolve().is_relative_to(resources) and not _same_source(
                    sys.modules[key], resources):
                del sys.modules[key]
