"""Hostile and unlucky input: each case and the one line it gets (the file, the field or the
variable named, and what would be valid), its exit code, and what it leaves behind."""

from __future__ import annotations

import signal
import subprocess
import sys
import tempfile
import time
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np
import pytest
from elevator_helpers import SPECS

from cosim import read_results
from cosim.cli.main import main
from cosim.errors import YamlError
from cosim.spec.yamlsrc import load_yaml

BOMB = """a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]
b: &b [*a,*a,*a,*a,*a,*a,*a,*a,*a]
c: &c [*b,*b,*b,*b,*b,*b,*b,*b,*b]
d: &d [*c,*c,*c,*c,*c,*c,*c,*c,*c]
e: &e [*d,*d,*d,*d,*d,*d,*d,*d,*d]
f: &f [*e,*e,*e,*e,*e,*e,*e,*e,*e]
g: &g [*f,*f,*f,*f,*f,*f,*f,*f,*f]
h: &h [*g,*g,*g,*g,*g,*g,*g,*g,*g]
i: &i [*h,*h,*h,*h,*h,*h,*h,*h,*h]
name: bomb
"""


def _spec_with(tmp: Path, fixture_fmus, extra: dict | None = None, experiment: str = "") -> Path:
    import yaml

    doc = {"name": "one", "components": {"a": {"fmu": str(fixture_fmus["osc_mass_a"]),
                                               **(extra or {})}},
           "experiment": {"stop": 1.0, "step": 0.001}}
    text = yaml.safe_dump(doc, sort_keys=False) + experiment
    path = tmp / "one.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def _evil_fmu(src: Path, dst: Path, entry: str) -> Path:
    """A copy of a real FMU with one more entry, named `entry`."""
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.infolist():
            zout.writestr(item, zin.read(item.filename))
        info = zipfile.ZipInfo("placeholder")
        info.filename = entry  # (ZipInfo would normalise it away)
        zout.writestr(info, "escaped")
    return dst


# (name, command line, the line it must print, exit code)
def _cases(tmp: Path, fx) -> list[tuple[str, list[str], str, int]]:
    bomb = tmp / "bomb.yaml"
    bomb.write_text(BOMB, encoding="utf-8")
    rec = tmp / "self.yaml"
    rec.write_text("a: &a [1, *a]\n", encoding="utf-8")
    spec = _spec_with(tmp, fx)
    (tmp / "inf").mkdir()
    inf_spec = _spec_with(tmp / "inf", fx)
    inf_spec.write_text(inf_spec.read_text().replace("stop: 1.0", "stop: .inf"))
    (tmp / "dotdot").mkdir()
    dotdot = _spec_with(tmp / "dotdot", fx, {"fmu": str(_evil_fmu(
        fx["osc_mass_a"], tmp / "dotdot.fmu", "../escaped.txt"))})
    (tmp / "abs").mkdir()
    absolute = _spec_with(tmp / "abs", fx, {"fmu": str(_evil_fmu(
        fx["osc_mass_a"], tmp / "abs.fmu", "/tmp/escaped.txt"))})
    return [
        ("alias bomb", ["check", str(bomb)], "its aliases expand to more than", 1),
        ("recursive alias", ["check", str(rec)], "an alias refers to the node that holds it",
         1),
        ("infinite --set", ["check", str(spec), "--set", "a.k=1e999"],
         "--set 'a.k=1e999': components.a.parameters.k: inf (valid: a finite number)", 1),
        ("nan --set", ["check", str(spec), "--set", "a.k=.nan"],
         "components.a.parameters.k: nan (valid: a finite number)", 1),
        ("infinite stop in a spec", ["check", str(inf_spec)],
         "experiment.stop: inf (valid: a finite number)", 1),
        ("--stop-time inf", ["run", str(spec), "--stop-time", "inf"],
         "argument --stop-time: inf: valid is a finite number above 0", 2),
        ("--stop-time nan", ["run", str(spec), "--stop-time", "nan"],
         "argument --stop-time: nan: valid is a finite number above 0", 2),
        ("--stop-time -1", ["run", str(spec), "--stop-time", "-1"],
         "argument --stop-time: -1: valid is a finite number above 0", 2),
        ("--seed -5", ["run", str(spec), "--seed", "-5"],
         "argument --seed: -5: valid is a whole number >= 0", 2),
        ("an FMU entry with ..", ["check", str(dotdot)],
         "entry '../escaped.txt' would be extracted outside its folder", 1),
        ("an absolute FMU entry", ["check", str(absolute)],
         "entry '/tmp/escaped.txt' would be extracted outside its folder", 1),
    ]


def test_bad_inputs_get_their_line(fixture_fmus, tmp_path, capsys):
    for name, argv, line, code in _cases(tmp_path, fixture_fmus):
        try:
            rc = main(argv)
        except SystemExit as exc:  # argparse's usage errors
            rc = exc.code
        err = capsys.readouterr().err
        assert rc == code and line in err, (name, rc, err)
    assert not (tmp_path.parent / "escaped.txt").exists()


def test_an_alias_bomb_is_refused_fast_and_small(tmp_path):
    path = tmp_path / "bomb.yaml"
    path.write_text(BOMB, encoding="utf-8")
    tracemalloc.start()
    t0 = time.perf_counter()
    with pytest.raises(YamlError, match="bomb.yaml:6: its aliases expand"):
        load_yaml(path)
    seconds = time.perf_counter() - t0
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert seconds < 2.0 and peak < 100e6, (seconds, peak)


def test_an_ssp_that_carries_an_unsafe_fmu_is_refused(fixture_fmus, tmp_path, capsys):
    ssp = tmp_path / "evil.ssp"
    evil = _evil_fmu(fixture_fmus["osc_mass_a"], tmp_path / "a.fmu", "../../escaped.txt")
    with zipfile.ZipFile(ssp, "w") as z:
        z.writestr("SystemStructure.ssd", "<ssd:SystemStructureDescription/>")
        z.write(evil, "resources/a.fmu")
    assert main(["import-ssp", str(ssp), str(tmp_path / "out.yaml")]) == 1
    err = capsys.readouterr().err
    assert "resources/a.fmu: entry '../../escaped.txt' would be extracted outside" in err
    assert not (tmp_path / "out_fmus").exists()


def test_an_output_that_turns_nan_stops_the_run_by_name(fixture_fmus, tmp_path, capsys):
    spec = _spec_with(tmp_path, fixture_fmus, {"parameters": {"k": 1e300, "x0": 1e10}})
    out = tmp_path / "r.csv"
    assert main(["run", str(spec), "--out", str(out)]) == 1
    err = capsys.readouterr().err
    assert "component 'a' failed at t = " in err and "its output" in err and "valid: a " \
        "finite number" in err, err
    r = read_results(out)
    assert r.meta["status"] == "failed" and "is nan" in r.meta["error"] or \
        "is inf" in r.meta["error"]


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_ends_the_run_as_interrupted(tmp_path, sig, code):
    """A real run stopped by SIGINT (Ctrl-C) or SIGTERM: rc 128 + the signal, one line, the
    sidecar `interrupted`, everything recorded up to then readable."""
    out = tmp_path / "r.csv"
    proc = subprocess.Popen([sys.executable, "-m", "cosim.cli", "run",
                             str(SPECS / "elevator1.yaml"), "--out", str(out)],
                            stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while time.time() - t0 < 120 and not (out.is_file() and out.stat().st_size > 100_000):
        time.sleep(0.05)
    proc.send_signal(sig)
    err = proc.communicate(timeout=120)[1]
    assert proc.returncode == code, err
    assert "interrupted at t = " in err and signal.Signals(sig).name in err
    r = read_results(out)
    assert r.meta["status"] == "interrupted" and r.time[-1] > 0.1
    assert str(round(r.time[-1], 3)) in err


def test_nothing_is_extracted_from_a_refused_fmu(fixture_fmus, tmp_path):
    from cosim.errors import FmuError
    from cosim.fmi.unzip import extracted

    bad = _evil_fmu(fixture_fmus["osc_mass_a"], tmp_path / "refused_one.fmu", "../y")
    with pytest.raises(FmuError, match="entry '../y' would be extracted outside"):
        extracted(bad, "a hash of its own")
    assert not list(Path(tempfile.gettempdir()).glob("cosim_refused_one_*"))


def test_messages_point_the_right_way(fixture_fmus, tmp_path, capsys):
    """Each bad file named, with what it is and what would be valid."""
    import numpy as np
    import yaml

    from cosim.master.run import simulate
    from cosim.rides.synthetic import write_recording

    run = simulate(SPECS / "elevator1.yaml", tmp_path / "run.csv", stop_time=2.0)
    rec = write_recording(run.csv, tmp_path / "rec.csv", rate=200.0, spec=run.plan.spec)
    lone = tmp_path / "lone.csv"  # a results file without its sidecar
    lone.write_bytes(run.csv.read_bytes())
    swapped = tmp_path / "swapped.csv"  # a recording beside a results sidecar
    swapped.write_bytes(rec.read_bytes())
    swapped.with_suffix(".yaml").write_bytes(run.sidecar.read_bytes())
    noise = tmp_path / "noise.csv"
    noise.write_bytes(np.random.default_rng(1).bytes(4000))
    no_floors = tmp_path / "no_floors.csv"  # a measured ride whose sidecar names no floors
    no_floors.write_bytes(rec.read_bytes())
    side = yaml.safe_load(rec.with_suffix(".yaml").read_text())
    side["run"] = {"direction": side["run"]["direction"]}
    no_floors.with_suffix(".yaml").write_text(yaml.safe_dump(side))
    wrong_way = tmp_path / "wrong_way.yaml"
    wrong_way.write_text(yaml.safe_dump({
        "name": "w", "components": {"a": {"fmu": str(fixture_fmus["osc_mass_a"])},
                                    "b": {"fmu": str(fixture_fmus["osc_mass_a"])}},
        "connections": ["a.x -> b.v"], "experiment": {"stop": 1.0, "step": 0.001}}))
    interval = tmp_path / "interval.yaml"
    interval.write_text("name: i\ncomponents:\n  a:\n    fmu: " + str(fixture_fmus["osc_mass_a"])
                        + "\n    parameters: {k: 1.0}\n    interval: 0.0015\nexperiment: "
                        "{stop: 1.0, step: 0.001}\n")
    out = str(tmp_path / "out")
    cases = [
        (["analyze", str(noise), "--out", out, "--no-figures"],
         f"{noise}: not a text file (byte "),
        (["analyze", str(lone), "--out", out, "--no-figures"],
         f"{lone}: a results file of cosim (its header has car.acc_z) without its sidecar "
         "lone.yaml"),
        (["analyze", str(swapped), "--out", out, "--no-figures"],
         f"{swapped}: not a results file of cosim as its sidecar swapped.yaml says"),
        (["gap", "--spec", str(SPECS / "elevator1.yaml"), "--measured", str(no_floors),
          "--out", out], f"{no_floors}: the recording's sidecar gives no run.from_floor"),
        (["check", str(wrong_way)], "the destination is an output (valid: an input)"),
        (["check", str(interval)], f"{interval}:6: components.a.interval: 0.0015 s is not"),
    ]
    for argv, line in cases:
        assert main(argv) == 1, argv
        err = capsys.readouterr().err
        assert line in err, (argv, err)


def test_figures_do_not_follow_the_noise_seed():
    """Elevator 1's ride time and phases with two noise seeds: within 10 ms (the car's
    bounce on its ropes after the stop once moved the end by 2.7 s); a study's columns are
    the same for both rides (fixed by its spec, NaN where a ride lacks a phase)."""
    from cosim.master.run import simulate_in_memory
    from cosim.rides.analysis import kinematics
    from cosim.rides.recording import ride_of
    from cosim.studies.runner import measures_of

    rides = [ride_of(simulate_in_memory(SPECS / "elevator1.yaml", seed=s)[0]) for s in (1, 7)]
    kins = [kinematics(r) for r in rides]
    (a, b) = (k["figures"]["ride_time_s"] for k in kins)
    assert abs(a - b) < 0.01, (a, b)
    for phase, (t0, t1) in kins[0]["phases"].items():
        u0, u1 = kins[1]["phases"][phase]
        assert abs(t0 - u0) < 0.01 and abs(t1 - u1) < 0.01, (phase, (t0, t1), (u0, u1))
    cols = [set(measures_of(r, ["p2p", "kinematics", "bands", "statics"])) for r in rides]
    assert cols[0] == cols[1] and "p2p_acc_z_levelling_mg" in cols[0]


def test_a_crash_outside_isolation_is_named_and_cleaned_up(tmp_path):
    """An FMU that segfaults in a run it was not isolated from: `cosim run` (its run in a
    watched child) names the component and the time, the sidecar says failed, the rows are
    kept, and no extracted folder is left behind."""
    import re

    import yaml

    spec = tmp_path / "crash.yaml"
    spec.write_text(yaml.safe_dump({
        "extends": str(SPECS / "elevator1.yaml"), "name": "crash",
        "components": {"probe": {"fmu": str(SPECS.parent / "tests" / "c" / "crash_fmu"),
                                 "parameters": {"crash_time": 1.0, "mode": 0}}},
        "connections": {"add": ["car.position -> probe.u"]}, "experiment": {"stop": 2.0}}))
    def ours():
        return {p.name for p in Path(tempfile.gettempdir()).glob("cosim_*")
                if re.match(r"cosim_.+_\d+_", p.name)}
    before = ours()
    out = tmp_path / "run" / "r.csv"
    proc = subprocess.run([sys.executable, "-m", "cosim.cli", "run", str(spec), "--out",
                           str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 1, proc.stderr
    assert "the run's process died (SIGSEGV) in component 'probe' at t = 0.999 s" in \
        proc.stderr
    r = read_results(out)
    assert r.meta["status"] == "failed" and "SIGSEGV" in r.meta["error"]
    # every row the run computed, the unflushed ones appended by the watcher: the crash is
    # in the step from 0.999 s (a 1 ms step), so the last row is the tick at 0.999 s
    assert abs(r.time[-1] - 0.999) < 1e-9 and np.all(np.diff(r.time) > 0)
    assert len(r.time) == round(0.999 / 0.001) + 1
    assert ours() <= before
    # and they are the rows themselves: the same spec run in memory to 0.999 s, bit for bit
    # (but its last row, where a run that ends there samples every column)
    from cosim.master.run import simulate_in_memory

    mem, _ = simulate_in_memory(spec, stop_time=0.999)
    assert mem.time.tolist() == r.time.tolist() and set(mem.columns) == set(r.columns)
    for name in mem.columns:
        np.testing.assert_array_equal(mem.columns[name][:-1], r.columns[name][:-1],
                                      err_msg=name)
        if not np.isnan(r.columns[name][-1]):
            assert mem.columns[name][-1] == r.columns[name][-1], name


def test_a_full_disk_names_the_file_and_the_sidecar_still_says_failed(fixture_fmus, tmp_path,
                                                                      monkeypatch):
    """The results file cannot be written (ENOSPC) and neither can a new sidecar: the error
    names the file, and the sidecar's status line, rewritten in place, says failed."""
    import errno

    import cosim.master.observer as observer
    from cosim.errors import RunError
    from cosim.master.run import simulate

    spec = _spec_with(tmp_path, fixture_fmus, experiment="")
    real_init, real_write, full = observer.CsvRecorder.__init__, observer.write_atomic, []

    class Full:  # a results file on a disk that is full once its header is written
        def __init__(self, f):
            self.f = f

        def write(self, text):
            full.append(1)
            raise OSError(errno.ENOSPC, "No space left on device")

        def flush(self):
            return self.f.flush()

        def close(self):
            return self.f.close()

    def init(self, *args):
        real_init(self, *args)
        self.file = Full(self.file)

    def no_room(path, text):
        if full:
            raise OSError(errno.ENOSPC, "No space left on device")
        return real_write(path, text)
    monkeypatch.setattr(observer.CsvRecorder, "__init__", init)
    monkeypatch.setattr(observer, "write_atomic", no_room)
    out = tmp_path / "r.csv"
    with pytest.raises(RunError, match=f"{out}: cannot write the results \\(No space left"):
        simulate(spec, out, stop_time=1.0)
    assert read_results(out).meta["status"] == "failed"
