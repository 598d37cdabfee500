"""Where the data cosim ships is: the specs of the thesis' elevators (`SPECS`), their FMU
sources (`FMUS_SRC`), the effects catalogue (`CATALOGUE`) and the gap benchmark's truth
(`TRUTH`), found through the package (`importlib.resources`), so an installed cosim finds
them as a checkout does; and where FMUs are built (`build_dir`)."""

from __future__ import annotations

import hashlib
import os
from importlib.resources import files
from pathlib import Path

# a folder on disk in both an installed package and a checkout (where its entries are links
# to the repository's folders: resolved, so messages name the repository's files)
DATA = Path(str(files("cosim") / "data"))
SPECS = (DATA / "system_specs").resolve()
FMUS_SRC = (DATA / "fmus_src").resolve()
TRUTH = (DATA / "truth").resolve()
CATALOGUE = SPECS / "effects.yaml"
CHECKOUT = Path(__file__).resolve().parent.parent  # the repository, where cosim runs from one


def build_dir() -> Path:
    """Where `cosim build` puts FMUs: $COSIM_BUILD_DIR; in a checkout its `build/`; else the
    user's cache ($XDG_CACHE_HOME or ~/.cache, `elevator-cosim/build`)."""
    if os.environ.get("COSIM_BUILD_DIR"):
        return Path(os.environ["COSIM_BUILD_DIR"])
    if (CHECKOUT / "pyproject.toml").is_file() and (CHECKOUT / "fmus_src").is_dir():
        return CHECKOUT / "build"
    cache = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache")
    return cache / "elevator-cosim" / "build"


def code_hash(*paths: Path) -> str:
    """sha256 over these files, and the .py, .yaml and .csv files under these folders, each
    with its name, in a fixed order."""
    h = hashlib.sha256()
    for base in paths:
        files = [base] if base.is_file() else sorted(
            p for p in base.rglob("*") if p.is_file() and "__pycache__" not in p.parts
            and p.suffix in (".py", ".yaml", ".csv"))
        for f in files:
            h.update(str(f.relative_to(base.parent)).encode() + b"\0" + f.read_bytes())
    return h.hexdigest()


def code_fingerprint() -> str:
    """`code_hash` (first 12 hex digits) of what a result can follow from besides its
    inputs: the package's modules, the FMU sources, the specs and the benchmark's truth.
    Results of two checkouts with the same fingerprint came from the same code; a resumed
    run that mixes two says so."""
    return code_hash(Path(__file__).resolve().parent, FMUS_SRC, SPECS, TRUTH)[:12]
