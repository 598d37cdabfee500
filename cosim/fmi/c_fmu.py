"""Build an FMU from C sources: a folder with `modelDescription.xml` and `*.c` files.

This is how a vendor's FMU (or a test fixture) made outside pythonfmu comes about here: the
C files are compiled with gcc against fmpy's FMI 2.0 headers into
`binaries/<platform>/<modelIdentifier>.so`, zipped with the model description and checked
with `fmpy validate`. Rebuilt only when the folder's content or the compiler changes.
"""

from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
import tempfile
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET

from cosim.fmi.build import BuildError, default_build_dir
from cosim.fmi.platform import platform_folder


def _sources(folder: Path) -> list[Path]:
    return sorted(folder.glob("*.c")) + sorted(folder.glob("*.h"))


def _hash(folder: Path, gcc: str) -> str:
    h = hashlib.sha256(f"c-fmu/1|{gcc}|".encode())
    for f in [folder / "modelDescription.xml", *_sources(folder)]:
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def build_c_fmu(folder: str | Path, build_dir: str | Path | None = None,
                force: bool = False) -> Path:
    """The FMU of a C source folder, compiled first if needed; returns its path."""
    import fmpy
    from fmpy.validation import validate_fmu

    folder = Path(folder).resolve()
    md_file = folder / "modelDescription.xml"
    if not md_file.is_file():
        raise BuildError(f"{folder}: no modelDescription.xml (a C FMU folder holds it and "
                         "its *.c files)")
    cs = ET.parse(md_file).getroot().find("CoSimulation")
    if cs is None or not cs.get("modelIdentifier"):
        raise BuildError(f"{md_file}: no <CoSimulation modelIdentifier=...>")
    model = cs.get("modelIdentifier")
    gcc = shutil.which("gcc")
    if gcc is None:
        raise BuildError(f"{folder}: building a C FMU needs gcc on the PATH")
    out_dir = Path(build_dir or default_build_dir())
    out_dir.mkdir(parents=True, exist_ok=True)
    dest, stamp = out_dir / f"{model}.fmu", out_dir / f"{model}.sha256"
    digest = _hash(folder, gcc)
    if not force and dest.is_file() and stamp.is_file() and stamp.read_text().strip() == digest:
        return dest
    plat, ext = platform_folder()
    with tempfile.TemporaryDirectory(prefix="cosim_c_fmu_") as tmp:
        lib = Path(tmp) / f"{model}{ext}"
        cmd = [gcc, "-shared", "-fPIC", "-O2", "-Wall", "-I",
               str(Path(fmpy.__file__).parent / "c-code"),
               *map(str, sorted(folder.glob("*.c"))), "-o", str(lib), "-lm"]
        proc = subprocess.run(cmd, capture_output=True, text=True)
        if proc.returncode != 0:
            raise BuildError(f"{folder}: gcc failed:\n{proc.stderr.strip()}")
        part = dest.with_name(f".{dest.name}.{os.getpid()}.tmp")
        try:
            with zipfile.ZipFile(part, "w", zipfile.ZIP_DEFLATED) as zf:
                zf.write(md_file, "modelDescription.xml")
                zf.write(lib, f"binaries/{plat}/{model}{ext}")
                for src in _sources(folder):
                    zf.write(src, f"sources/{src.name}")
            problems = validate_fmu(str(part))
            if problems:
                raise BuildError(f"{folder}: the FMU fails fmpy validate:\n  "
                                 + "\n  ".join(problems))
            os.replace(part, dest)
        finally:
            part.unlink(missing_ok=True)
    stamp.write_text(digest + "\n")
    return dest
