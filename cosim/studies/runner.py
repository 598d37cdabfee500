"""`cosim study`: a study's variants on Dask (`dask.distributed`), resumable, into one table.

Without a scheduler address a local cluster of worker processes (one thread each: our FMUs
run Python) starts by itself; with `--scheduler tcp://HOST:PORT` the same study runs on an
existing cluster. The client builds the FMUs once; each worker process extracts them once
(`cosim.unzip`) and instantiates them per variant, in a fresh simulation that shares nothing
with the one before. Each finished variant is written atomically to
DIR/variants/ID.json (and its time series to DIR/series/ID.parquet when kept); a rerun skips
them. A variant that fails is recorded with its error and its overrides; the rest go on.
At the end DIR/results.parquet and results.csv hold one row per variant, DIR/manifest.json
the FMUs' hashes, the package version and the study; DIR/trends.md and the bar charts
(`cosim.study_report`) what the study shows.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import time
from collections.abc import Callable
from dataclasses import asdict
from pathlib import Path

import numpy as np
from scipy.signal import welch

from cosim import __version__
from cosim.errors import RunError, UserError
from cosim.files import atomic, write_atomic
from cosim.resources import code_hash
from cosim.studies.spec import Study, Variant, load_study

BANDS = ((0.5, 1.5), (1.5, 3.0), (3.0, 6.0), (6.0, 10.0), (10.0, 20.0), (20.0, 40.0),
         (40.0, 80.0), (80.0, 160.0))
ACCEL_LEAD_S = 0.5  # s of standstill before the acceleration phase's p2p (measures_of)
SERIES = ("car.acc_x", "car.acc_y", "car.acc_z", "car.position", "car.velocity")
RECORD = [(list(SERIES), 0.001), (["drive.torque"], 0.01)]  # what the measures need
KEPT = SERIES + ("drive.torque",)  # the series kept (keep_series): a recording's channels


# the measuring code a variant's measures come from (this module, the ride analysis): a
# record measured by other code is run again on resume, not mixed into the table
MEASURED_BY = code_hash(Path(__file__), Path(__file__).parents[1] / "rides")


def measures_of(ride, wanted: list[str]) -> dict[str, float]:
    """The study's measures of one ride: p2p per axis and phase (thesis filters, mg), the
    kinematics, band RMS per axis at constant speed (mg), and statics: the lateral means at
    standstill before the ride (mg: a tilt) and the motor torque's mean and its spread at
    constant speed (N.m), where recorded."""
    from cosim.rides.analysis import AXES, PHASES, kinematics, vibration
    from cosim.rides.signal import G_MG

    kin = kinematics(ride)
    out: dict[str, float] = {}
    if "kinematics" in wanted:
        out.update({f"kin_{k}": float(v) for k, v in kin["figures"].items()})
    if "p2p" in wanted:
        vib = vibration(ride, kin["phases"], kin["position"])["thesis"]
        for axis in AXES:  # every phase's column, NaN where a ride lacks the phase: a
            for phase in PHASES:  # study's columns follow from its spec, not from its rides
                m = vib[axis].get(phase)
                out[f"p2p_{axis}_{phase}_mg"] = m["max_p2p_mg"] if m else float("nan")
            out[f"p2p_{axis}_acceleration_mg"] = _acceleration_span(ride, kin, axis)
    if "statics" in wanted:
        a, b = kin["phases"]["standstill_before"]
        still = (ride.t >= a) & (ride.t <= max(b - 0.2, a + 0.1))
        for axis in ("acc_x", "acc_y"):
            out[f"stat_{axis}_standstill_mg"] = float(np.mean(ride[axis][still]) / G_MG)
        if ride.has("motor_torque"):
            a, b = kin["phases"].get("constant_speed", (ride.t[0], ride.t[-1]))
            w = (ride.t >= a) & (ride.t <= b) & np.isfinite(ride["motor_torque"])
            out["stat_torque_constant_speed_N_m"] = float(np.mean(ride["motor_torque"][w]))
            out["stat_torque_spread_N_m"] = float(np.std(ride["motor_torque"][w]))
    if "bands" in wanted:
        a, b = kin["phases"].get("constant_speed", (ride.t[0], ride.t[-1]))
        w = (ride.t >= a) & (ride.t <= b)
        for axis in AXES:
            f, p = welch(ride[axis][w], fs=ride.fs, nperseg=min(2048, int(w.sum()))) \
                if w.sum() >= 256 else (None, None)
            for lo, hi in BANDS:
                key = f"band_{axis}_{lo:g}_{hi:g}Hz_rms_mg"
                if f is None:
                    out[key] = float("nan")  # too short a constant speed: the column stays
                    continue
                sel = (f >= lo) & (f < hi)
                out[key] = float(np.sqrt(np.sum(p[sel]) * (f[1] - f[0])) / G_MG)
    return out


def _acceleration_span(ride, kin: dict, axis: str) -> float:
    """The acceleration phase's peak-to-peak as the thesis' Fig. 42 shows it: the span (max
    - min, mg) of the thesis-filtered signal from ACCEL_LEAD_S of rest before the first jerk
    to the end of jerk-out, so it holds the profile's own acceleration (51 mg at 0.5 m/s²)
    with the vibration on it. The half-cycle p2p of that window follows the noise: a
    crossing of the window's mean by the noise mid-ramp splits the swing (Elevator 1, seed
    2: 46.5 mg for a 51 mg swing; from the jerk's start, 38.4 mg), and it moved with the
    seed by more than the change the thesis reports."""
    from cosim.rides.analysis import filtered
    from cosim.rides.signal import G_MG

    ph = kin["phases"]
    if "jerk_in" not in ph or "jerk_out" not in ph:
        return float("nan")
    a0, a1 = max(float(ride.t[0]), ph["jerk_in"][0] - ACCEL_LEAD_S), ph["jerk_out"][1]
    w = (ride.t >= a0) & (ride.t <= a1)
    return float(np.ptp(filtered(ride, axis, "thesis")[w]) / G_MG) if w.sum() > 10 \
        else float("nan")


def run_variant(v: dict, base: str, out: str, measures: list[str], keep_series: bool
                ) -> str:
    """Run one variant (in a worker): simulate, measure, write DIR/variants/ID.json; returns
    its status (the record is on disk).

    Where the OS can fork, the variant runs in a child of the worker that exits when it is
    done: whatever a run leaves behind (pythonfmu 0.7 executes each FMU's script again for
    every instance and its C++ host keeps the class) dies with the child, so the worker's
    memory stays flat, and a crash in an FMU fails only that variant."""
    rss = _rss_mb()
    if not hasattr(os, "fork"):
        return _run_here(v, base, out, measures, keep_series, os.getpid(), rss)
    _extract_once(base)
    sys.stdout.flush()
    sys.stderr.flush()
    worker, pid = os.getpid(), os.fork()
    if pid == 0:  # the child: run, record, leave without the parent's exit handlers
        code = 1
        try:
            code = 0 if _run_here(v, base, out, measures, keep_series, worker,
                                  rss) == "ok" else 3
        finally:
            os._exit(code)
    _, status = os.waitpid(pid, 0)
    code = os.waitstatus_to_exitcode(status)
    if code in (0, 3):
        return "ok" if code == 0 else "failed"
    died = f"signal {-code}" if code < 0 else f"exit code {code}"
    record = _record_head(v, os.getpid())
    record.update(status="failed", error=f"the variant's process died ({died})",
                  worker_rss_mb=rss, finished_at=time.time())
    write_atomic(Path(out) / "variants" / f"{v['id']}.json", json.dumps(record, indent=1))
    return "failed"


def _record_head(v: dict, worker: int) -> dict:
    """What every variant record starts with: the variant, what it ran on (its base's
    fingerprint, the measuring code's hash) and the worker that ran it."""
    return {**{k: v[k] for k in ("id", "base", "case", "direction", "seed", "label", "stop")},
            "sets": v["sets"], "params": v["params"],
            "base_fingerprint": v.get("base_fingerprint"), "measured_by": MEASURED_BY,
            "worker_pid": worker}


_EXTRACTED: set[str] = set()


def _extract_once(base: str) -> None:
    """Extract a base's FMUs in the worker itself, so that its forked children find them."""
    if base in _EXTRACTED:
        return
    from cosim.fmi.unzip import extracted
    from cosim.master.run import prepare

    for info in prepare(base).infos.values():
        extracted(info.path, info.sha256)
    _EXTRACTED.add(base)


def _run_here(v: dict, base: str, out: str, measures: list[str], keep_series: bool,
              worker: int, rss: float) -> str:
    """The variant itself; `worker` and `rss` are the worker's pid and memory (MiB) as the
    variant started."""
    from cosim.master.run import simulate_in_memory
    from cosim.rides.recording import ride_of

    out_dir = Path(out)
    record = _record_head(v, worker)
    t0 = time.perf_counter()
    try:  # the run kept in memory: no results file to write and read back
        plan = _plan(base, v)
        t1 = time.perf_counter()
        res, _ = simulate_in_memory(plan)
        t_sim = time.perf_counter() - t0
        record["measures"] = measures_of(ride_of(res, v["id"]), measures)
        if keep_series:
            import pandas as pd

            frame = pd.DataFrame({"time": res.time, **{c: res[c] for c in KEPT
                                                       if c in res.columns}})
            _frame_atomic(frame, out_dir / "series" / f"{v['id']}.parquet", "parquet")
        record.update(status="ok", simulation_s=t_sim, sim_wall_s=time.perf_counter() - t1,
                      fmus={c: i.sha256 for c, i in plan.infos.items()})
    except Exception as exc:  # the variant is recorded as failed; the study goes on
        record.update(status="failed", error=f"{type(exc).__name__}: {exc}")
    record["variant_s"] = time.perf_counter() - t0
    record["worker_rss_mb"], record["finished_at"] = rss, time.time()
    write_atomic(out_dir / "variants" / f"{v['id']}.json", json.dumps(record, indent=1))
    return record["status"]


def _rss_mb() -> float:
    """This process's resident memory now (MiB)."""
    try:
        import psutil

        return psutil.Process().memory_info().rss / 2**20
    except ImportError:
        return float("nan")


def _plan(base: str, v: dict):
    """The variant's plan, recording only what the measures and the series need (the
    spec's own record lists are for a person looking at one run)."""
    from cosim.master.run import prepare
    from cosim.spec.load import load_spec
    from cosim.spec.model import RecordGroup

    spec = load_spec(base, v["sets"])
    spec.experiment.record = [RecordGroup(names, interval) for names, interval in RECORD]
    return prepare(spec, stop_time=v["stop"], seed=v["seed"])


def finished(out: Path, v: Variant, base_fingerprint: str) -> bool:
    """Whether a kept record is this variant's result: it ran ok, on this base (the same
    merged spec and FMUs: `base_fingerprint`), with this variant's changes, stop and seed,
    and its measures came from this package's measuring code."""
    path = out / "variants" / f"{v.id}.json"
    if not path.is_file():
        return False
    try:
        rec = json.loads(path.read_text(encoding="utf-8"))
    except ValueError:
        return False
    return (rec.get("status") == "ok" and rec.get("base_fingerprint") == base_fingerprint
            and rec.get("measured_by") == MEASURED_BY and rec.get("stop") == v.stop
            and rec.get("seed") == v.seed
            and json.dumps(rec.get("sets"), sort_keys=True, default=str)
            == json.dumps(v.sets, sort_keys=True, default=str))


class Progress:
    """One line on stderr: done / failed / remaining and the time left."""

    def __init__(self, total: int, skipped: int, stream=sys.stderr):
        self.total, self.done, self.failed, self.skipped = total, 0, 0, skipped
        self.t0, self.stream = time.perf_counter(), stream

    def update(self, ok: bool) -> None:
        self.done += ok
        self.failed += not ok
        n = self.done + self.failed
        left = self.total - n
        rate = (time.perf_counter() - self.t0) / n
        bar = "#" * int(30 * n / max(self.total, 1))
        self.stream.write(f"\r[{bar:30}] done {self.done + self.skipped}, failed "
                          f"{self.failed}, remaining {left}, about {rate * left:.0f} s left ")
        self.stream.flush()

    def close(self) -> None:
        self.stream.write("\n")
        self.stream.flush()


WORKER_WAIT_S = 60.0  # how long a study waits for a worker to join a scheduler of its own


def _client(workers: int | None, scheduler: str | None, security=None,
            wait: float = WORKER_WAIT_S):
    """A Dask client: on `scheduler` (with `security`: TLS, a
    `distributed.security.Security`) once a worker is there, or on a local cluster."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        raise UserError("studies run on Dask: pip install 'elevator-cosim[studies]'") from None

    if scheduler:
        try:
            client = Client(scheduler, security=security, timeout=wait)
        except (OSError, TimeoutError) as exc:
            raise RunError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
        try:
            client.wait_for_workers(1, timeout=wait)
        except TimeoutError:
            client.close()
            raise RunError(f"--scheduler {scheduler}: no worker joined in {wait:g} s (start one:"
                           f" dask worker {scheduler} --nthreads 1)") from None
        return client, None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1,
                           processes=True, dashboard_address=None)
    return Client(cluster), cluster


def _prebuild(study: Study) -> tuple[dict[str, dict[str, str]], dict[str, str]]:
    """Build every base's FMUs once, on the client: their hashes for the manifest, and each
    base's fingerprint (its merged spec and FMUs: `cosim.master.run.fingerprint`)."""
    from cosim.master.run import fingerprint, prepare

    plans = {label: prepare(path) for label, path in study.bases.items()}
    return ({label: {c: i.sha256 for c, i in p.infos.items()} for label, p in plans.items()},
            {label: fingerprint(p) for label, p in plans.items()})


def run_study(path: str | Path, out: str | Path, workers: int | None = None,
              scheduler: str | None = None, progress: bool = True,
              log: Callable[[str], None] = print, figures: bool = True, security=None,
              worker_wait: float = WORKER_WAIT_S) -> dict:
    """Run (or resume) a study; returns the summary written to DIR/manifest.json.
    `scheduler`: a running Dask scheduler (TLS: `security`, a
    `distributed.security.Security`), given `worker_wait` s for a worker to join."""
    study = load_study(path)
    out = Path(out)
    (out / "variants").mkdir(parents=True, exist_ok=True)
    if study.keep_series:
        (out / "series").mkdir(exist_ok=True)
    variants = study.variants()
    fmus, prints = _prebuild(study)
    todo = [v for v in variants if not finished(out, v, prints[v.base])]
    stale = sum((out / "variants" / f"{v.id}.json").is_file() for v in todo)
    log(f"{study.name}: {len(variants)} variants, {len(variants) - len(todo)} finished "
        f"before, {len(todo)} to run"
        + (f" ({stale} of them kept from a failed run or another model, spec, changes or "
           f"measuring code)" if stale else ""))
    t0 = time.perf_counter()
    if todo:
        _dispatch(study, todo, out, workers, (scheduler, security, worker_wait), progress,
                  len(variants) - len(todo), prints)
    wall = time.perf_counter() - t0
    table = collect(out, variants)
    manifest = {"study": study.name, "file": str(study.file),
                "study_sha256": hashlib.sha256(study.file.read_bytes()).hexdigest(),
                "study_content": study.raw, "package_version": __version__, "fmus": fmus,
                "variants": len(variants), "ok": int(sum(r["status"] == "ok" for r in table)),
                "failed": [r["id"] for r in table if r["status"] != "ok"],
                "last_run_wall_s": wall, "ran_now": len(todo)}
    write_atomic(out / "manifest.json", json.dumps(manifest, indent=1, default=str))
    if manifest["ok"]:
        from cosim.studies.report import study_report

        study_report(out, figures)
    return manifest


def _dispatch(study: Study, todo: list[Variant], out: Path, workers, where: tuple, progress,
              skipped: int, prints: dict[str, str]) -> None:
    from distributed import as_completed

    client, cluster = _client(workers, *where)
    try:
        futures = [client.submit(run_variant, {**asdict(v), "base_fingerprint": prints[v.base]},
                                 str(study.bases[v.base]), str(out),
                                 study.measures, study.keep_series, key=f"variant-{v.id}",
                                 pure=False) for v in todo]
        bar = Progress(len(todo) + skipped, skipped) if progress else None
        for fut in as_completed(futures):
            try:
                ok = fut.result() == "ok"
            except Exception as exc:  # the worker died: record it, go on
                vid = fut.key.removeprefix("variant-")
                write_atomic(out / "variants" / f"{vid}.json", json.dumps(
                    {"id": vid, "status": "failed", "error": f"worker lost: {exc}"}))
                ok = False
            fut.release()  # the record is on disk: the worker need not hold it
            if bar:
                bar.update(ok)
        if bar:
            bar.close()
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def collect(out: Path, variants: list[Variant]) -> list[dict]:
    """One row per variant (parameters, seed, measures, status) into results.parquet/.csv."""
    import pandas as pd

    rows = []
    for v in variants:
        path = out / "variants" / f"{v.id}.json"
        rec = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {
            "status": "not run"}
        row = {"id": v.id, "base": v.base, "case": v.case, "direction": v.direction,
               "seed": v.seed, "label": v.label, "status": rec.get("status"),
               "error": rec.get("error", ""),
               "sets": " ".join(f"{k}={val}" for k, val in v.sets.items()),
               **{f"param {k}": val for k, val in v.params.items()},
               **rec.get("measures", {}), "variant_s": rec.get("variant_s", np.nan),
               "simulation_s": rec.get("simulation_s", np.nan),
               "worker_pid": rec.get("worker_pid", -1),
               "worker_rss_mb": rec.get("worker_rss_mb", np.nan),
               "finished_at": rec.get("finished_at", np.nan)}
        rows.append(row)
    frame = pd.DataFrame(rows)
    for col in frame.columns:  # mixed parameter columns (numbers and strings): as text
        if frame[col].dtype == object and col not in ("id", "base", "case", "direction",
                                                       "status", "error", "sets", "label"):
            frame[col] = frame[col].astype(str)
    _frame_atomic(frame, out / "results.parquet", "parquet")
    _frame_atomic(frame, out / "results.csv", "csv")
    return rows


def _frame_atomic(frame, path: Path, kind: str) -> None:
    with atomic(path) as tmp:
        if kind == "parquet":
            frame.to_parquet(tmp, index=False)
        else:
            frame.to_csv(tmp, index=False)
