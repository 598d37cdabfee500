"""Run FMUs in the plain C host (fmi2_host.c beside this file), each in a bare environment,
and require a normal exit (status 0) with every printed output finite. Used by
.ci/check_install on a non-editable install in a fresh venv:

    python tests/c/run_all.py FMU [FMU ...]

Each FMU is stepped 20 times at 1 ms (10 ms for a system FMU: its base step) through its
first real output."""

from __future__ import annotations

import math
import subprocess
import sys
import tempfile
from pathlib import Path

import fmpy

HERE = Path(__file__).resolve().parent


def main(fmus: list[str]) -> int:
    work = Path(tempfile.mkdtemp(prefix="c_host_all_"))
    host = work / "fmi2_host"
    subprocess.run(["gcc", "-O2", "-I", str(Path(fmpy.__file__).parent / "c-code"),
                    str(HERE / "fmi2_host.c"), "-o", str(host), "-ldl"], check=True)
    bad = 0
    for fmu in fmus:
        md = fmpy.read_model_description(fmu)
        folder = work / Path(fmu).stem
        fmpy.extract(fmu, str(folder))
        out = next(v for v in md.modelVariables
                   if v.causality == "output" and v.type == "Real")
        step = "0.01" if (folder / "resources" / "system").is_dir() else "0.001"
        proc = subprocess.run([str(host), str(folder), md.coSimulation.modelIdentifier,
                               md.guid, str(out.valueReference), "20", step],
                              capture_output=True, text=True, timeout=300,
                              env={"PATH": "/usr/bin:/bin"})
        lines = proc.stdout.splitlines()
        values = [float(line.split()[1]) for line in lines[1:-2]]
        ok = (proc.returncode == 0 and lines[-1:] == ["ok"] and len(values) == 20
              and all(math.isfinite(v) for v in values))
        print(f"{Path(fmu).name}: exit {proc.returncode}, {out.name} = "
              f"{values[-1] if values else 'none'}" + ("" if ok else "  FAILED"))
        if not ok:
            print(proc.stderr[-2000:], file=sys.stderr)
            bad += 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
