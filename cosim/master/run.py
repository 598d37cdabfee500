"""`simulate`: spec -> plan -> execution -> master -> results file, in one call."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from cosim import __version__
from cosim.master.algorithm import LoopError, Master
from cosim.master.execution import Execution, SimulationError
from cosim.master.observer import CsvRecorder, check_output
from cosim.master.plan import Plan, build_plan
from cosim.spec.model import SystemSpec, load_spec


@dataclass
class RunResult:
    csv: Path
    sidecar: Path
    plan: Plan
    wall_time: float
    startup_time: float
    loop_iterations: int


def prepare(spec: SystemSpec | str | Path, *, overrides: list[str] | None = None,
            stop_time: float | None = None, seed: int | None = None) -> Plan:
    """Load (if a path), apply command-line changes and check: the plan of a run."""
    if not isinstance(spec, SystemSpec):
        spec = load_spec(spec, overrides)
    if stop_time is not None:
        spec.experiment.stop = float(stop_time)
    if seed is not None:
        spec.experiment.seed = int(seed)
    return build_plan(spec)


def default_output(spec: SystemSpec) -> Path:
    return Path("results") / f"{spec.name}.csv"


def simulate(spec: SystemSpec | str | Path | Plan, out: str | Path | None = None, *,
             overrides: list[str] | None = None, stop_time: float | None = None,
             seed: int | None = None, progress: Callable[[float], None] | None = None
             ) -> RunResult:
    """Run a spec and stream its results to `out` (CSV plus a sidecar YAML)."""
    plan = spec if isinstance(spec, Plan) else prepare(spec, overrides=overrides,
                                                       stop_time=stop_time, seed=seed)
    out = Path(out) if out is not None else default_output(plan.spec)
    check_output(out, plan.spec.file)
    exp = plan.spec.experiment
    meta = {
        "package_version": __version__,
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
    t0 = time.perf_counter()
    with Execution(plan) as ex:
        master = Master(plan, ex)
        recorder = None
        try:
            master.initialise()
            startup = time.perf_counter() - t0
            recorder = CsvRecorder(plan, ex, out, meta)
            recorder.on_tick(0)
            master.run(recorder.on_tick, progress)
        except (SimulationError, LoopError) as exc:
            if recorder is not None:
                recorder.close("failed", error=str(exc),
                               wall_time_s=time.perf_counter() - t0)
            raise
        except BaseException as exc:
            if recorder is not None:
                recorder.close("failed", error=f"{type(exc).__name__}: {exc}",
                               wall_time_s=time.perf_counter() - t0)
            raise
        wall = time.perf_counter() - t0
        recorder.close("completed", wall_time_s=wall, loop_iterations=master.iterations)
    return RunResult(out, recorder.path.with_suffix(".yaml"), plan, wall, startup,
                     master.iterations)
