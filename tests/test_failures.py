"""An FMU that fails mid-run: a clear message, a readable partial result, nothing left over."""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pytest

from cosim import read_results, simulate
from cosim.errors import SimulationError


def _leftovers() -> set[str]:
    return {p.name for p in Path(tempfile.gettempdir()).glob("cosim_*_*")
            if not p.name.startswith(("cosim_test_build_", "cosim_build_"))}


def failing_spec(fixture_fmus, t_fail=0.5):
    return {
        "name": "fails",
        "components": {
            "ramp": {"fmu": str(fixture_fmus["fails_at"]), "parameters": {"t_fail": t_fail}},
            "g": {"fmu": str(fixture_fmus["loop_gain"])},
        },
        "connections": ["ramp.y -> g.u"],
        "experiment": {"stop": 2.0, "step": 0.01, "flush_interval": 0.05},
    }


def test_failure_names_component_time_and_log(fixture_fmus, write_spec, tmp_path):
    out = tmp_path / "r.csv"
    with pytest.raises(SimulationError) as err:
        simulate(write_spec(failing_spec(fixture_fmus)), out)
    msg = str(err.value)
    assert "component 'ramp' failed at t = 0.5 s" in msg
    assert "discard" in msg and "planted failure at t=0.510 s" in msg
    r = read_results(out)
    assert r.meta["status"] == "failed" and "ramp" in r.meta["error"]
    # everything up to the failure is on disk: 51 rows, t = 0 .. 0.5
    np.testing.assert_allclose(r.time, np.arange(51) * 0.01, atol=1e-12)
    np.testing.assert_allclose(r["ramp.y"][1:], r.time[1:], atol=1e-12)


def test_failed_run_leaves_no_folders(fixture_fmus, write_spec, tmp_path):
    """FMUs are extracted once per process; a process that ends, by a failed run too,
    leaves no extracted folder behind."""
    import subprocess
    import sys

    before = _leftovers()
    proc = subprocess.run([sys.executable, "-m", "cosim.cli", "run",
                           str(write_spec(failing_spec(fixture_fmus))), "--out",
                           str(tmp_path / "r.csv")], capture_output=True, text=True)
    assert proc.returncode == 1 and "component 'ramp' failed" in proc.stderr
    assert _leftovers() == before


def _extract_in_worker(fmu: str) -> tuple[int, bool]:
    import os

    from cosim.fmi.unzip import extracted
    return os.getpid(), extracted(Path(fmu), "worker's own").is_dir()


def test_a_pool_worker_leaves_no_folders(fixture_fmus):
    """A diagnosis' or study's worker process ends through os._exit, which runs no atexit
    handler: its extracted FMUs are removed all the same (333 of them had gathered in a day's
    /tmp before), and a forked worker removes none of its parent's."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    from cosim.fmi.unzip import extracted

    mine = extracted(Path(fixture_fmus["loop_gain"]), "the parent's")
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork")) as ex:
        pid, made = ex.submit(_extract_in_worker, str(fixture_fmus["fails_at"])).result()
    assert made and pid != __import__("os").getpid()
    assert not list(Path(tempfile.gettempdir()).glob(f"cosim_*_{pid}_*"))
    assert mine.is_dir()


def test_cli_reports_failure_in_one_line(fixture_fmus, write_spec, tmp_path, capsys):
    from cosim.cli.main import main

    code = main(["run", str(write_spec(failing_spec(fixture_fmus))), "--out",
                 str(tmp_path / "r.csv")])
    err = capsys.readouterr().err
    assert code == 1
    assert err.startswith("error: component 'ramp' failed at t = 0.5 s")


def test_killed_run_leaves_readable_results(fixture_fmus, write_spec, tmp_path):
    """SIGKILL from outside: what was flushed (every flush_interval of wall time) stays."""
    import os
    import signal
    import subprocess
    import sys
    import time

    from conftest import two_mass_spec

    spec = two_mass_spec(fixture_fmus, stop=600.0)
    spec["experiment"]["flush_interval"] = 0.1
    out = tmp_path / "r.csv"
    proc = subprocess.Popen([sys.executable, "-m", "cosim.cli", "run",
                             str(write_spec(spec)), "--out", str(out)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=dict(os.environ))
    try:
        deadline = time.time() + 30
        while time.time() < deadline and (not out.exists() or out.stat().st_size < 50_000):
            time.sleep(0.05)
        time.sleep(0.3)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    r = read_results(out)
    assert r.meta["status"] == "running"
    assert len(r.time) > 100
    np.testing.assert_allclose(np.diff(r.time), 0.001, atol=1e-9)


def test_output_never_overwrites_the_spec(fixture_fmus, write_spec, tmp_path):
    from conftest import two_mass_spec

    spec = write_spec(two_mass_spec(fixture_fmus, stop=0.1), "r.yaml")
    with pytest.raises(ValueError, match="would overwrite the spec"):
        simulate(spec, tmp_path / "r.csv")
    (tmp_path / "notes.yaml").write_text("my notes\n")
    with pytest.raises(ValueError, match="is not a results sidecar"):
        simulate(spec, tmp_path / "notes.csv")
    assert (tmp_path / "notes.yaml").read_text() == "my notes\n"
