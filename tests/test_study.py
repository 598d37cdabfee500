"""Studies on Dask: a local cluster of 2 workers, resuming, a failing variant, a real
`dask scheduler` + `dask worker` on loopback, common random numbers."""

from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time

import numpy as np
import pandas as pd
import pytest
import yaml
from elevator_helpers import SPECS

from cosim.errors import StudyError
from cosim.studies.runner import run_study
from cosim.studies.spec import load_study

SHORT = "controller.landings=0 6"  # a 6 m ride: 15 s simulated, 3 s at constant speed


def _study(tmp_path, name, cases, base=SPECS / "elevator1.yaml", **extra):
    doc = {"name": name, "bases": {"E1": str(base)},
           "variants": {"one_at_a_time": cases}, "directions": ["down"],
           "measures": ["p2p", "kinematics", "bands"], **extra}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def test_local_cluster_resume_and_a_failing_variant(tmp_path):
    base = tmp_path / "e1.yaml"  # a base of the user's own, changed below
    base.write_text(yaml.safe_dump({"extends": str(SPECS / "elevator1.yaml")}))
    path = _study(tmp_path, "small", {"default": [SHORT],
                                      "load_630": [SHORT, "constants.load=630"],
                                      "bad": [SHORT, "car.no_such_parameter=1"]}, base=base)
    out = tmp_path / "out"
    m = run_study(path, out, workers=2, progress=False, log=lambda _: None)
    assert m["variants"] == 3 and m["ok"] == 2 and m["failed"] == ["E1__bad__down__s1"]
    bad = json.loads((out / "variants" / "E1__bad__down__s1.json").read_text())
    assert "no_such_parameter" in bad["error"] and \
        bad["sets"]["controller.landings"] == SHORT.split("=", 1)[1]
    table = pd.read_parquet(out / "results.parquet")
    assert list(table["status"]) == ["ok", "ok", "failed"]
    assert (pd.read_csv(out / "results.csv")["id"] == table["id"]).all()
    ok = table[table["status"] == "ok"]
    assert ok["kin_max_speed_m_s"].between(0.9, 1.05).all()
    assert (ok["p2p_acc_z_constant_speed_mg"] > 1.0).all()
    pids = {json.loads((out / "variants" / f"{v}.json").read_text())["worker_pid"]
            for v in ok["id"]}
    assert os.getpid() not in pids  # ran in worker processes
    manifest = json.loads((out / "manifest.json").read_text())
    assert set(manifest["fmus"]["E1"]) == {"controller", "drive", "hoisting", "car", "safety"}
    assert manifest["package_version"]
    stamp = (out / "variants" / "E1__default__down__s1.json").stat().st_mtime_ns
    again = run_study(path, out, workers=2, progress=False, log=lambda _: None)
    assert again["ran_now"] == 1  # only the failed one is tried again
    assert (out / "variants" / "E1__default__down__s1.json").stat().st_mtime_ns == stamp
    # the base changed (softer pads): every record kept is of another model, so all run again
    base.write_text(yaml.safe_dump({"extends": str(SPECS / "elevator1.yaml"),
                                    "components": {"car": {"parameters": {
                                        "pad_stiffness": 3.0e6}}}}))
    lines: list[str] = []
    third = run_study(path, out, workers=2, progress=False, log=lines.append)
    assert third["ran_now"] == 3 and third["ok"] == 2
    assert "3 of them kept from a failed run or another model" in lines[0]
    after = pd.read_parquet(out / "results.parquet").set_index("id")
    assert after.loc["E1__default__down__s1", "p2p_acc_z_constant_speed_mg"] != \
        table.set_index("id").loc["E1__default__down__s1", "p2p_acc_z_constant_speed_mg"]


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_study_on_a_real_scheduler_and_worker(tmp_path):
    port = _free_port()
    env = dict(os.environ)
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler",
                               "--host", "127.0.0.1", "--port", str(port),
                               "--dashboard-address", ":0"], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        time.sleep(2.0)
        procs.append(subprocess.Popen(
            [sys.executable, "-m", "distributed.cli.dask_worker", f"tcp://127.0.0.1:{port}",
             "--nthreads", "1", "--nworkers", "1", "--dashboard-address", ":0"], env=env,
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        path = _study(tmp_path, "remote", {"default": [SHORT]})
        m = run_study(path, tmp_path / "out", scheduler=f"tcp://127.0.0.1:{port}",
                      progress=False, log=lambda _: None)
        assert m["ok"] == 1 and not m["failed"]
    finally:
        for p in reversed(procs):
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()


@pytest.mark.parametrize("policy", ["common", "independent"])
def test_common_random_numbers_give_the_same_noise(tmp_path, policy):
    """A tilted sensor changes acc_x only: with common random numbers acc_z (driven by the
    same white noise) is bit-identical between the variants; with independent seeds not."""
    path = _study(tmp_path, policy, {"level": [SHORT], "tilted": [SHORT,
                                                                  "car.sensor_tilt_x=0.01"]},
                  seeds={"policy": policy, "seed": 5}, keep_series=True)
    out = tmp_path / "out"
    m = run_study(path, out, workers=2, progress=False, log=lambda _: None)
    assert m["ok"] == 2
    study = load_study(path)
    a, b = (pd.read_parquet(out / "series" / f"{v.id}.parquet") for v in study.variants())
    same = np.array_equal(a["car.acc_z"].to_numpy(), b["car.acc_z"].to_numpy())
    assert same == (policy == "common")
    assert not np.array_equal(a["car.acc_x"].to_numpy(), b["car.acc_x"].to_numpy())


def test_each_direction_has_its_own_common_seeds(tmp_path):
    """Common random numbers across cases, per direction: three repeats and two noise seeds
    give the down rides seeds 5-7 (the first case also 8-9) and the up rides 10-12 (and
    13-14), the same for every case."""
    path = _study(tmp_path, "dirs", {"level": [SHORT], "tilted": [SHORT]},
                  seeds={"policy": "common", "seed": 5, "repeats": 3, "noise": 2},
                  directions=["down", "up"])
    seeds = {}
    for v in load_study(path).variants():
        seeds.setdefault((v.case, v.direction), []).append(v.seed)
    assert seeds == {("level", "down"): [5, 6, 7, 8, 9], ("level", "up"): [10, 11, 12, 13, 14],
                     ("tilted", "down"): [5, 6, 7], ("tilted", "up"): [10, 11, 12]}


def test_bad_study_specs_name_the_field(tmp_path):
    for doc, field in (({"bases": {}}, "bases"),
                       ({"bases": {"E1": "nowhere.yaml"}}, "bases.E1"),
                       ({"bases": {"E1": str(SPECS / "elevator1.yaml")},
                         "variants": {"grid": {}}}, "variants"),
                       ({"bases": {"E1": str(SPECS / "elevator1.yaml")},
                         "variants": {"one_at_a_time": {"a": []}},
                         "seeds": {"policy": "shared"}}, "seeds.policy")):
        path = tmp_path / "s.yaml"
        path.write_text(yaml.safe_dump(doc))
        with pytest.raises(StudyError, match=field.replace(".", r"\.")):
            load_study(path)


def test_a_study_extends_another_and_sets_every_variant(tmp_path):
    """thesis_table5_stationary.yaml: thesis_table5's bases, cases, directions and seeds, each
    variant with the file's `sets` under its own (a case's own win); its rail file resolves
    beside the study; a bad `sets` entry (no such component, no value) or a missing parent is
    named with the field. (A parameter the FMU lacks is found where a run plans it.)"""
    other = load_study(SPECS / "studies" / "thesis_table5_stationary.yaml")
    plain = load_study(SPECS / "studies" / "thesis_table5.yaml")
    assert other.bases == plain.bases and other.cases == plain.cases
    a, b = other.variants(), plain.variants()
    assert [v.id for v in a] == [v.id for v in b] and len(a) == 432
    rails = str((SPECS / "rails" / "lab_rails.csv").resolve())
    for va, vb in zip(a, b):
        assert va.sets == {**vb.sets, **other.sets} and va.params == vb.params
        assert va.sets["car.rail_file"] == f"path:{rails}" and va.sets["car.noise_speed"] == 0
    child = tmp_path / "child.yaml"
    for doc, field in (({"extends": str(SPECS / "studies" / "thesis_table5.yaml"),
                         "sets": ["cabin.noise_speed=1"]}, "sets"),
                       ({"extends": str(SPECS / "studies" / "thesis_table5.yaml"),
                         "sets": ["car.noise_speed"]}, "sets"),
                       ({"extends": "nowhere.yaml"}, "extends")):
        child.write_text(yaml.safe_dump(doc))
        with pytest.raises(StudyError, match=f"child.yaml: {field}"):
            load_study(child)


def test_a_labelled_dataset_and_its_classifier(tmp_path):
    """Two classes, four runs each: labels and severities in the table, a seed of its own per
    run (independent noise), random directions; the classifier trains on three seed groups
    and scores the fourth."""
    doc = {"name": "faults", "bases": {"E1": str(SPECS / "elevator1.yaml")},
           "variants": {"dataset": {
               "runs_per_class": 4, "seed": 3, "fixed": [SHORT],
               "classes": {"healthy": {},
                           "load_imbalance": {"car.load_offset_x": {"uniform": [0.35, 0.45]}}},
               "nuisance": {"constants.load": {"uniform": [250.0, 400.0]},
                            "direction": {"choice": ["down", "up"]}}}},
           "measures": ["p2p", "kinematics", "bands", "statics"]}
    path = tmp_path / "faults.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    out = tmp_path / "out"
    m = run_study(path, out, workers=2, progress=False, log=lambda _: None, figures=False)
    assert m["ok"] == 8
    table = pd.read_parquet(out / "results.parquet")
    assert sorted(table["label"].unique()) == ["healthy", "load_imbalance"]
    assert table["seed"].nunique() == 8
    faulty = table[table["label"] == "load_imbalance"]
    assert faulty["param car.load_offset_x"].astype(float).between(0.35, 0.45).all()
    assert set(table["direction"]) <= {"down", "up"}
    # 250-400 kg 0.35-0.45 m off centre tilts the car by m g e / (4 k h²): g x tilt is at
    # least 0.55 mg at standstill; the rails' own offsets at the start tilt it by < 0.15 mg
    assert (faulty["stat_acc_x_standstill_mg"].abs() > 0.4).all()
    assert (table[table["label"] == "healthy"]["stat_acc_x_standstill_mg"].abs() < 0.25).all()
    from cosim.studies.dataset import classify

    groups = tuple(int(g) for g in sorted(set(table["seed"] % 4))[:1])
    report = classify(out, held_out_groups=groups)
    held_out = int((table["seed"] % 4).isin(groups).sum())
    assert sum(map(sum, report["confusion"])) == held_out
    assert (out / "classifier.md").is_file() and (out / "confusion.png").is_file()


def test_a_variant_whose_fmu_crashes_fails_alone(tmp_path):
    """Variants run in a forked child of the worker: an FMU that segfaults (a C fixture,
    not isolated) takes down only its variant's process; the worker runs the next."""
    crash = tmp_path / "crash.yaml"
    crash.write_text(yaml.safe_dump({
        "extends": str(SPECS / "elevator1.yaml"), "name": "crash",
        "components": {"probe": {"fmu": str(SPECS.parent / "tests" / "c" / "crash_fmu"),
                                 "parameters": {"crash_time": 1e9}}},
        "connections": {"add": ["car.position -> probe.u"]}}))
    doc = {"name": "crashes", "bases": {"C": str(crash)}, "directions": ["down"],
           "variants": {"one_at_a_time": {"fine": [SHORT], "dies": [SHORT,
                                                                    "probe.crash_time=2.0"]}},
           "measures": ["p2p"]}
    path = tmp_path / "crashes.yaml"
    path.write_text(yaml.safe_dump(doc))
    m = run_study(path, tmp_path / "out", workers=1, progress=False, log=lambda _: None)
    assert m["ok"] == 1 and m["failed"] == ["C__dies__down__s1"]
    rec = json.loads((tmp_path / "out" / "variants" / "C__dies__down__s1.json").read_text())
    assert rec["error"] == "the variant's process died (signal 11)"


def test_a_scheduler_without_workers_is_named_not_waited_on_forever(tmp_path):
    from distributed import LocalCluster

    from cosim.errors import RunError

    path = _study(tmp_path, "lonely", {"default": [SHORT]})
    with LocalCluster(n_workers=0, dashboard_address=None) as cluster:
        t0 = time.perf_counter()
        with pytest.raises(RunError, match=r"no worker joined in 3 s \(start one: dask worker "):
            run_study(path, tmp_path / "out", scheduler=cluster.scheduler_address,
                      progress=False, log=lambda _: None, worker_wait=3.0)
        assert time.perf_counter() - t0 < 30


def test_a_study_reports_the_ride_time_analyze_reports():
    """A study's ride, run on past its stop as a variant is (27 s) with seed 1: its ride
    time is the analysis' and the S-curve's (18 m at 1 m/s, 0.5 m/s², 0.64 m/s³: 20.78 s,
    less the 0.16 s an S-curve spends below the 2 mm/s that counts as moving), not the
    24.8 s a study reported when the car's bounce after the stop still counted."""
    from cosim.master.run import simulate_in_memory
    from cosim.rides.analysis import analyze
    from cosim.rides.recording import ride_of
    from cosim.studies.runner import _plan, measures_of

    plan = _plan(str(SPECS / "elevator1.yaml"), {"sets": [], "stop": 27.0, "seed": 1})
    res, _ = simulate_in_memory(plan)
    ride = ride_of(res)
    study = measures_of(ride, ["kinematics"])["kin_ride_time_s"]
    assert study == pytest.approx(analyze(ride)["kinematics"]["ride_time_s"], abs=1e-9)
    s_curve = 18.0 / 1.0 + 1.0 / 0.5 + 0.5 / 0.64 - 2 * (2 * 0.002 / 0.64) ** 0.5
    assert study == pytest.approx(s_curve, abs=0.1)
