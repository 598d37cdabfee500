"""`cosim gap-benchmark`: the diagnosis scored on recordings whose cause is withheld.

The truth (`benchmarks/truth/`: its own FMU sources, `truth.yaml`, `effects.yaml`) is another
model of the same elevators. cosim reads its files as data and runs its FMUs as it would a
vendor's; it never imports its code. Per case: an elevator, one or two effects (or none, or
one outside the catalogue, or one left out of it) at a drawn severity, nuisance no catalogue
entry names (the truth's masses and stiffnesses jittered, sensor noise, a clock offset, a
load, its own noise seeds); a fitting ride down and a held-out ride up, simulated by the
truth (a study on the studies runner: parallel and resumable) and written as unlabelled
recordings; `cosim diagnose` with the nominal spec; the verdict scored against the truth.
Finished cases are kept (DIR/cases/ID/score.json, with the code that scored them): a
rerun resumes, with the seed it started with, and a summary over cases of other code says
so (MIXED CODE).
"""

from __future__ import annotations

import json
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np
import yaml

from cosim.benchmark.cases import TRUTH_DIR, Case, load_book, make_cases, rides_of, truth_specs
from cosim.benchmark.observability import DRAWS
from cosim.benchmark.score import headline, line, markdown, score, summarise
from cosim.diagnosis.catalogue import load_catalogue
from cosim.diagnosis.result import DiagnosisResult
from cosim.diagnosis.runs import plain_value
from cosim.errors import BenchmarkError, CosimError
from cosim.resources import code_fingerprint
from cosim.spec.load import load_spec

# -- the truth's book ------------------------------------------------------------------------


# -- cases -----------------------------------------------------------------------------------


# -- running ---------------------------------------------------------------------------------
def _truth_rides(cases: list[Case], specs: dict[str, Path], book: dict, out: Path,
                 workers: int, seed: int) -> dict[str, dict[str, tuple[Path, int, list]]]:
    """Simulate every case's two rides with the truth: one study per elevator (resumable,
    parallel); per case and role (fit, held), the series file, its seed and its sets."""
    from cosim.studies.runner import run_study
    from cosim.studies.spec import load_study

    found: dict[str, dict] = {}
    for label, spec in specs.items():
        mine = [c for c in cases if c.elevator == label]
        if not mine:
            continue
        e = book["elevators"][label]
        fit, held = rides_of(spec, list(e["floors"]))
        variants = {}
        for c in mine:  # each ride its own seed, whichever cases run with it
            truth = {k: plain_value(v) for k, v in c.truth_sets.items()}
            rides = [("fit", truth, fit, c.seeds[0]), ("held", truth, held, c.seeds[1])]
            if c.kind in ("effect", "pair"):  # the truth-side observability's rides
                bare = {k: plain_value(v) for k, v in c.without_sets.items()}
                rides += [("without", bare, fit, c.seeds[0])]
                rides += [(f"other{k}", bare, fit, _draw_seed(c, k)) for k in range(DRAWS)]
            for name, partial in c.partial_sets.items():  # a pair: each effect beside the other
                part = {k: plain_value(v) for k, v in partial.items()}
                rides += [(f"without_{name}", part, fit, c.seeds[0])]
                rides += [(f"other{k}_{name}", part, fit, _draw_seed(c, k))
                          for k in range(DRAWS)]
            for role, sets, ride, sd in rides:
                variants[f"{c.id}__{role}"] = {**sets, **ride, "car.seed": int(sd),
                                               "hoisting.seed": int(sd) + 1}
        folder = out / "truth_rides" / label
        folder.mkdir(parents=True, exist_ok=True)
        study = {"name": f"gap_benchmark_truth_{label}", "bases": {label: str(spec)},
                 "variants": {"one_at_a_time": variants}, "directions": ["down"],
                 "seeds": {"policy": "common", "seed": seed}, "measures": ["kinematics"],
                 "keep_series": True, "stop_time": float(e["stop"])}
        path = folder / "study.yaml"
        path.write_text(yaml.safe_dump(study, sort_keys=False), encoding="utf-8")
        run_study(path, folder, workers=workers, progress=False, log=lambda m: None,
                  figures=False)
        for v in load_study(path).variants():
            cid, role = v.case.rsplit("__", 1)
            series = folder / "series" / f"{v.id}.parquet"
            if not series.is_file():  # the case fails alone, with the truth's own error
                record = json.loads((folder / "variants" / f"{v.id}.json").read_text())
                found.setdefault(cid, {})["error"] = (f"the truth's {role} ride failed: "
                                                      f"{record.get('error', '?')[:400]}")
                continue
            found.setdefault(cid, {})[role] = (series, v.seed, v.sets)
    return found


OTHER_SEED = 7919  # the observability's noise draws: the fit's seeds + k x this, k = 1, 2, 3


def _draw_seed(case: Case, k: int) -> int:
    """The truth's noise seed of the observability's draw k (its sensor's: this + 2)."""
    return case.seeds[0] + (k + 1) * OTHER_SEED


def _observability(folder: Path, spec: Path, case: Case, rides: dict, effect: str = ""
                   ) -> float | None:
    """The truth-side observability of an effect case (cosim.benchmark.observability), on
    recordings with the case's sensor noise: the fitting ride with and without the effect
    share the sensor's seed too, the other draw has its own. With `effect` (a pair's): that
    effect's, the fitting ride against the truth with the other effect alone."""
    from cosim.benchmark.observability import observability
    from cosim.rides.recording import read_ride

    tail = f"_{effect}" if effect else ""
    bare, others = f"without{tail}", [f"other{k}{tail}" for k in range(DRAWS)]
    if not {"fit", bare, *others} <= set(rides):
        return None
    sub = folder / "observability"
    made = {}
    sensors = [("fit", case.seeds[0] + 2), (bare, case.seeds[0] + 2)] + [
        (role, _draw_seed(case, k) + 2) for k, role in enumerate(others)]
    for role, sensor in sensors:
        path, _, sets = rides[role]
        made[role] = read_ride(_recording(path, spec, sets, sub / f"{role}.csv", case,
                                          sensor, case.clock_offsets[0]))
    return observability(made["fit"], made[bare], [made[o] for o in others])


def _recording(series: Path, spec: Path, sets: list[str], out: Path, case: Case, seed: int,
               offset: float) -> Path:
    import pandas as pd

    from cosim.master.results import Results
    from cosim.rides.synthetic import write_recording

    frame = pd.read_parquet(series)
    s = load_spec(spec, sets)
    res = Results(frame["time"].to_numpy(), {c: frame[c].to_numpy() for c in frame.columns
                                              if c != "time"},
                  {"name": s.name, "spec": "the benchmark's truth"})
    return write_recording(res, out, rate=1000.0, noise_psd=case.noise_psd, seed=seed,
                           spec=s, clock_offset=offset, disclose_noise=False,
                           stated_load=case.stated_load)


def _seed(out: Path, seed: int | None) -> int:
    path = out / "benchmark_seed.json"
    if path.is_file():
        kept = json.loads(path.read_text())["seed"]
        if seed is not None and seed != kept:
            raise BenchmarkError(f"{out}: holds a benchmark with seed {kept}; --seed {seed} "
                                 "needs another --out (or the same seed to resume)")
        return int(kept)
    if seed is None:
        seed = int(np.random.SeedSequence().entropy % 2**31)
    out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"seed": int(seed)}))
    return int(seed)


def gap_benchmark(out: Path, n_cases: int | None = None, seed: int | None = None,
                  workers: int = 2, truth_dir: Path = TRUTH_DIR, only: list[str] | None = None,
                  log=print, rescore: bool = False) -> dict:
    """Run (or resume) the benchmark into DIR; returns the summary (DIR/benchmark.json).
    rescore: finished cases are scored again from their diagnosis (the scoring changed)."""
    from cosim.diagnosis.report import run_diagnose

    out = Path(out)
    book = load_book(truth_dir)
    seed = _seed(out, seed)
    specs = truth_specs(book, out)
    cases = make_cases(book, specs, seed)
    if only:
        unknown = [o for o in only if not any(c.id.startswith(o) for c in cases)]
        if unknown:
            raise BenchmarkError(f"--only {', '.join(unknown)}: no such case (valid: "
                                 f"{', '.join(c.id for c in cases)})")
        cases = [c for c in cases if any(c.id.startswith(o) for o in only)]
    cases = cases[:n_cases] if n_cases else cases
    code = code_fingerprint()  # each case's row says which code scored it
    log(f"gap benchmark: {len(cases)} cases, seed {seed}, truth {book['_dir']}, code {code}")
    t0 = time.perf_counter()
    todo = [c for c in cases if not (out / "cases" / c.id / "score.json").is_file()]
    rides = _truth_rides(todo, specs, book, out, workers, seed) if todo else {}
    truth_s = time.perf_counter() - t0
    catalogue = load_catalogue()
    rows = []
    for c in cases:
        folder = out / "cases" / c.id
        done = folder / "score.json"
        if done.is_file():
            row = json.loads(done.read_text())
            if rescore:  # the scoring again, from the diagnosis kept
                r = DiagnosisResult.from_json(json.loads(
                    (folder / "diagnosis" / "diagnosis.json").read_text()))
                each = row.get("truth_observability_each") or {}
                row = {**score(c, r, catalogue, each), "seconds": row["seconds"],
                       "truth_observability": row.get("truth_observability"),
                       **({"truth_observability_each": each} if each else {}),
                       "code": row.get("code")}  # the diagnosis' code, not the scoring's
                done.write_text(json.dumps(row, indent=1, default=str))
            rows.append(row)
            continue
        folder.mkdir(parents=True, exist_ok=True)
        if "error" in rides[c.id]:  # not scored, not kept: a rerun tries it again
            rows.append({"case": c.id, "kind": c.kind, "failed": rides[c.id]["error"]})
            log(f"{c.id}: FAILED: {rides[c.id]['error']}")
            continue
        recs = {role: _recording(rides[c.id][role][0], specs[c.elevator],
                                 rides[c.id][role][2], folder / f"{role}.csv", c,
                                 c.seeds[k] + 2, c.clock_offsets[k])  # the sensor's own seed
                for k, role in enumerate(("fit", "held"))}
        seen = _observability(folder, specs[c.elevator], c, rides[c.id])
        each = {e: _observability(folder, specs[c.elevator], c, rides[c.id], e)
                for e in c.partial_sets}
        t1 = time.perf_counter()
        try:
            r = run_diagnose(_nominal(book, c), [recs["fit"]], [recs["held"]],
                             folder / "diagnosis", workers=workers, exclude=c.exclude,
                             figures=False)
        except CosimError as exc:  # the case fails alone (not kept: a rerun tries again)
            rows.append({"case": c.id, "kind": c.kind, "failed": f"the diagnosis: {exc}"})
            log(f"{c.id}: FAILED: the diagnosis: {exc}")
            continue
        finally:  # the truth beside the recordings only once the diagnosis has run
            (folder / "truth.json").write_text(json.dumps(asdict(c), indent=1))
        row = {**score(c, r, catalogue, each), "seconds": time.perf_counter() - t1,
               "truth_observability": seen, "code": code}
        if each:
            row["truth_observability_each"] = each
        done.write_text(json.dumps(row, indent=1, default=str))
        rows.append(row)
        log(line(row))
    summary = summarise(rows)
    summary.update(seed=seed, truth_seconds=truth_s, cases=rows, code=code)
    (out / "benchmark.json").write_text(json.dumps(summary, indent=1, default=str))
    (out / "benchmark.md").write_text(markdown(summary), encoding="utf-8")
    log(headline(summary))
    return summary


def _nominal(book: dict, case: Case) -> Path:
    """The spec the diagnosis is given: the elevator's own (nominal) spec."""
    return (book["_dir"] / book["elevators"][case.elevator]["spec"]).resolve()


# -- scores ----------------------------------------------------------------------------------


