"""`simulate`: spec -> plan -> execution -> master -> results file, in one call."""

from __future__ import annotations

import hashlib
import json
import math
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim import __version__
from cosim.errors import Interrupted, SpecError
from cosim.master import beacon
from cosim.master.algorithm import LoopError, Master
from cosim.master.execution import EndRequested, Execution, SimulationError
from cosim.master.observer import (
    CsvRecorder,
    MemoryRecorder,
    Observer,
    _Sampler,
    check_output,
)
from cosim.master.plan import Plan, build_plan
from cosim.master.results import Results
from cosim.master.schedule import Manipulator
from cosim.spec.load import Overrides, load_spec
from cosim.spec.model import SystemSpec


@dataclass
class RunResult:
    csv: Path
    sidecar: Path
    plan: Plan
    wall_time: float
    startup_time: float
    loop_iterations: int
    ended: dict = field(default_factory=dict)  # who ended the run early, and when


def prepare(spec: SystemSpec | str | Path, *, overrides: Overrides | None = None,
            stop_time: float | None = None, seed: int | None = None) -> Plan:
    """Load (if a path), apply command-line changes and check: the plan of a run."""
    if not isinstance(spec, SystemSpec):
        spec = load_spec(spec, overrides)
    exp = spec.experiment
    if stop_time is not None:
        if isinstance(stop_time, bool) or not isinstance(stop_time, (int, float)) or \
                not math.isfinite(stop_time) or stop_time <= exp.start:
            raise SpecError([f"stop time {stop_time!r}: valid is a finite time after the "
                             f"start ({exp.start:g} s) of {spec.file}"])
        exp.stop = float(stop_time)
    if seed is not None:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise SpecError([f"seed {seed!r}: valid is a whole number >= 0"])
        exp.seed = int(seed)
    return build_plan(spec)


def default_output(spec: SystemSpec) -> Path:
    return Path("results") / f"{spec.name}.csv"


def simulate(spec: SystemSpec | str | Path | Plan, out: str | Path | None = None, *,
             overrides: Overrides | None = None, stop_time: float | None = None,
             seed: int | None = None, progress: Callable[[float], None] | None = None,
             observers: Sequence[Callable[[Plan, Execution], Observer]] = ()) -> RunResult:
    """Run a spec and stream its results to `out` (CSV plus a sidecar YAML); `observers`
    watch the run too (made with the plan and execution: `observe(plan, execution)`)."""
    plan = spec if isinstance(spec, Plan) else prepare(spec, overrides=overrides,
                                                       stop_time=stop_time, seed=seed)
    out = Path(out) if out is not None else default_output(plan.spec)
    check_output(out, plan.spec.file)
    beacon.announce(list(plan.infos), str(out))
    result = execute(plan, lambda ex: CsvRecorder(plan, ex, out, _meta(plan)), progress,
                     observers)
    return RunResult(out, out.with_suffix(".yaml"), plan, *result[1:])


def simulate_in_memory(spec: SystemSpec | str | Path | Plan, *,
                       overrides: Overrides | None = None, stop_time: float | None = None,
                       seed: int | None = None) -> tuple[Results, Plan]:
    """Run a spec and keep its results in memory (no file): what `read_results` of the
    file `simulate` writes would give, bit for bit."""
    plan = spec if isinstance(spec, Plan) else prepare(spec, overrides=overrides,
                                                       stop_time=stop_time, seed=seed)
    recorder, *_ = execute(plan, lambda ex: MemoryRecorder(plan, ex, _meta(plan)))
    return recorder.results(), plan


def fingerprint(plan: Plan) -> str:
    """What a run's results follow from, as one sha256: the spec as merged with its changes,
    the experiment (times, step, algorithm, seed) and each FMU file's hash. Two plans with
    the same fingerprint give the same bits; a kept run whose sidecar carries another is
    stale (the model or the spec changed since)."""
    exp = plan.spec.experiment
    doc = {"spec": plan.spec.raw, "fmus": {c: i.sha256 for c, i in plan.infos.items()},
           "experiment": [exp.start, exp.stop, exp.step, exp.algorithm, exp.seed]}
    return hashlib.sha256(json.dumps(doc, sort_keys=True, default=str).encode()).hexdigest()


def _meta(plan: Plan) -> dict:
    exp = plan.spec.experiment
    return {
        "package_version": __version__,
        "fingerprint": fingerprint(plan),
        "spec": str(plan.spec.file),
        "name": plan.spec.name,
        "experiment": {"start": exp.start, "stop": exp.stop, "step": exp.step,
                       "algorithm": exp.algorithm, "seed": exp.seed},
        "seeds": dict(plan.seeds),
        "intervals": {c: d * exp.step for c, d in plan.decimation.items()},
        "fmus": {c: {"file": str(i.path), "sha256": i.sha256, "guid": i.md.guid}
                 for c, i in plan.infos.items()},
        "spec_content": plan.spec.raw,
    }


def execute(plan: Plan, recorder_for: Callable[[Execution], Observer],
            progress: Callable[[float], None] | None = None,
            observers: Sequence[Callable[[Plan, Execution], Observer]] = ()
            ) -> tuple[Observer, float, float, int, dict]:
    """The plan's execution from initialisation to its stop, watched by the recorder and
    the observers (each told `finished` however the run ends); the recorder, wall time,
    start-up time and loop iterations."""
    t0 = time.perf_counter()
    with Execution(plan) as ex, _signals() as stop:
        master = Master(plan, ex)
        watching: list[Observer] = []
        ended: dict = {}
        try:
            master.initialise()
            startup = time.perf_counter() - t0
            if plan.schedule:  # timed sets first: the sample at their time shows them
                watching.append(Manipulator(plan, ex))
            recorder = recorder_for(ex)
            watching.append(recorder)
            watching.extend(make(plan, ex) for make in observers)
            for o in watching:
                o.started()
            steps = [o.step_complete for o in watching]
            exp = plan.spec.experiment

            done = [0]  # the last tick recorded

            def tick(k: int) -> None:
                done[0] = k
                for step in steps:
                    step(k)
                if stop:  # a signal arrived during the step: end between two steps
                    raise Interrupted(exp.start + k * exp.step, stop[0])
            try:
                master.run(tick, progress)
            except EndRequested as end:  # a normal end, before the stop: its last row
                ended = _last_row(plan, ex, watching, end, done[0])
        except Interrupted as exc:
            for o in watching:
                o.finished("interrupted", error=str(exc), wall_time_s=time.perf_counter() - t0)
            raise
        except (SimulationError, LoopError) as exc:
            for o in watching:
                o.finished("failed", error=str(exc), wall_time_s=time.perf_counter() - t0)
            raise
        except BaseException as exc:
            for o in watching:
                o.finished("failed", error=f"{type(exc).__name__}: {exc}",
                           wall_time_s=time.perf_counter() - t0)
            raise
        wall = time.perf_counter() - t0
        for o in watching:
            o.finished("completed", wall_time_s=wall, loop_iterations=master.iterations,
                       **ended)
    return recorder, wall, startup, master.iterations, ended


def _last_row(plan: Plan, ex: Execution, watching: list, end: EndRequested, done: int
              ) -> dict:
    """A component ended the run (fmi2Discard with terminateSimulation): its outputs at its
    last successful time make the last row, where that time is a tick past the last one
    recorded (as fmpy samples it); the sidecar says who ended it and when."""
    exp = plan.spec.experiment
    k = round((end.time - exp.start) / exp.step)
    if k > done and abs(exp.start + k * exp.step - end.time) <= 1e-9 * max(1.0, abs(end.time)):
        ex.simulators[end.component].get_outputs(end.time)
        for o in watching:
            if isinstance(o, _Sampler):
                o.step_complete(k, force=True)
    return {"ended_by": end.component, "ended_at_s": end.time}


@contextmanager
def _signals() -> Iterator[list[int]]:
    """While a run steps, SIGINT and SIGTERM only note themselves (a list that holds the
    signal): the run ends between two steps, not inside an FMU's step (where Python's own
    KeyboardInterrupt would surface as the FMU's failure). The handlers before are restored.
    Off the main thread (a worker's thread) signals stay as they are."""
    got: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield got
        return

    def note(signum, frame):
        if not got:
            got.append(signum)
    before = {s: signal.signal(s, note) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield got
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)
