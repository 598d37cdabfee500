"""`cosim gap-benchmark`: the diagnosis scored on recordings whose cause is withheld.

The truth (`benchmarks/truth/`: its own FMU sources, `truth.yaml`, `effects.yaml`) is another
model of the same elevators. cosim reads its files as data and runs its FMUs as it would a
vendor's; it never imports its code. Per case: an elevator, one or two effects (or none, or
one outside the catalogue, or one left out of it) at a drawn severity, nuisance no catalogue
entry names (the truth's masses and stiffnesses jittered, sensor noise, a clock offset, a
load, its own noise seeds); a fitting ride down and a held-out ride up, simulated by the
truth (a study on the studies runner: parallel and resumable) and written as unlabelled
recordings; `cosim diagnose` with the nominal spec; the verdict scored against the truth.
Finished cases are kept (DIR/cases/ID/score.json): a rerun resumes, with the seed it
started with.
"""

from __future__ import annotations

import copy
import json
import math
import statistics
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np
import yaml

from cosim.diagnosis.catalogue import load_catalogue
from cosim.errors import BenchmarkError
from cosim.fmi.build import PROJECT_ROOT
from cosim.rides.report import landings_of
from cosim.spec.expr import evaluate
from cosim.spec.model import load_spec
from cosim.spec.yamlsrc import load_yaml, plain

TRUTH_DIR = PROJECT_ROOT / "benchmarks" / "truth"
KINDS = ("effect", "pair", "null", "outside", "leave_one_out")
OBSERVABLE = 3.0  # a case's J before the fit, in units of its floor, to count as observable
TARGETS = {"top1": 0.9, "median_held_shrink": 0.7, "within_2sd": 0.8}


@dataclass
class Case:
    id: str
    kind: str
    elevator: str
    effects: list[str]  # catalogue names (outside: the truth's own name)
    truth_sets: dict[str, float]  # the truth's parameters: effects and nuisance
    equivalent: dict[str, float]  # the catalogue parameters the truth equals
    load: float
    noise_psd: float
    clock_offsets: list[float]
    seeds: list[int] = field(default_factory=list)  # the truth's noise: fitting, held-out ride
    exclude: list[str] = field(default_factory=list)
    where: dict = field(default_factory=dict)


# -- the truth's book ------------------------------------------------------------------------
def load_book(truth_dir: Path = TRUTH_DIR) -> dict:
    path = Path(truth_dir) / "effects.yaml"
    if not path.is_file():
        raise BenchmarkError(f"{path}: no truth here (valid: a folder with truth.yaml and "
                             "effects.yaml, as benchmarks/truth/)")
    book = plain(load_yaml(path))
    catalogue = load_catalogue()
    problems = []
    for key in ("elevators", "effects", "outside", "nuisance"):
        if not isinstance(book.get(key), dict):
            problems.append(f"{path}: {key}: expected a mapping")
    for name in book.get("effects") or {}:
        if name not in catalogue:
            problems.append(f"{path}: effects.{name}: not in the catalogue (valid: "
                            f"{', '.join(sorted(catalogue))})")
    for name, e in {**(book.get("effects") or {}), **(book.get("outside") or {})}.items():
        sev = e.get("severity") if isinstance(e, dict) else None
        if not (isinstance(sev, list) and len(sev) == 2 and isinstance(e.get("truth"), dict)):
            problems.append(f"{path}: {name}: needs severity [low, high] and truth: {{...}}")
    effects, labels = book.get("effects") or {}, book.get("elevators") or {}
    for key, n in (("pairs", 2), ("leave_one_out", 1)):
        for item in book.get(key) or []:
            names = item.get("effects") if isinstance(item, dict) else None
            if not (isinstance(names, list) and len(names) == n and
                    all(x in effects for x in names) and item.get("elevator") in labels):
                problems.append(f"{path}: {key}: {item}: expected {{effects: [{n} of the "
                                f"effects listed here], elevator: one of {', '.join(labels)}}}")
    if not book.get("leave_one_out"):
        problems.append(f"{path}: leave_one_out: expected a list of {{effects: [one effect], "
                        "elevator: a label of elevators}}")
    if problems:
        raise BenchmarkError("\n".join(problems))
    book["_dir"] = Path(truth_dir).resolve()
    return book


def truth_specs(book: dict, out: Path) -> dict[str, Path]:
    """DIR/specs/LABEL.yaml: each elevator's spec extended by the truth's components."""
    tdir = book["_dir"]
    comps = plain(load_yaml(tdir / "truth.yaml"))["components"]
    for c in comps.values():
        c["fmu"] = str((tdir / c["fmu"]).resolve())
        for k, v in (c.get("parameters") or {}).items():
            if isinstance(v, str) and v.startswith("path:"):
                c["parameters"][k] = "path:" + str((tdir / v[5:]).resolve())
    out = Path(out) / "specs"
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    for label, e in book["elevators"].items():
        base = (tdir / e["spec"]).resolve()
        mine = copy.deepcopy(comps)
        for key, value in (e.get("truth") or {}).items():  # this elevator's own numbers
            comp, param = key.split(".", 1)
            mine[comp].setdefault("parameters", {})[param] = value
        text = yaml.safe_dump({"extends": str(base), "name": load_spec(base).name,
                               "components": mine}, sort_keys=False)
        paths[label] = out / f"{label}.yaml"
        paths[label].write_text(f"# the truth of {label}: written by cosim gap-benchmark\n"
                                + text, encoding="utf-8")
    return paths


# -- cases -----------------------------------------------------------------------------------
def _plan(book: dict) -> list[tuple[str, list[str], str]]:
    """(kind, effects, elevator) of every case, spread so the first N cover the kinds. Pairs
    and leave-one-out cases sit on the elevator the book names: where their effects are
    observable alone (J 3 x the floor and more in the benchmark's draws)."""
    effects, labels = list(book["effects"]), list(book["elevators"])
    outside, second = list(book["outside"]), labels[1 % len(labels)]
    pairs = [("pair", list(p["effects"]), p["elevator"]) for p in book.get("pairs") or []]
    loo = [("leave_one_out", list(p["effects"]), p["elevator"]) for p in book["leave_one_out"]]
    plan = [("effect", [e], labels[0]) for e in effects]
    plan += [("null", [], labels[0]), ("outside", [outside[0]], labels[0]), loo[0]]
    plan += pairs[:2]
    plan += [("effect", [e], second) for e in effects]
    plan += [("null", [], second), ("null", [], labels[0])]
    plan += [("outside", [o], second) for o in outside]
    return plan + loo[1:] + pairs[2:]


def _draws(rng, e: dict) -> dict[str, float]:
    lo, hi = e["severity"]
    vals = {"s": float(rng.uniform(lo, hi)), "pi": math.pi}
    for name, (a, b) in (e.get("draw") or {}).items():
        vals[name] = float(rng.choice([a, b])) if isinstance(a, int) and isinstance(b, int) \
            else float(rng.uniform(a, b))
    return vals


def _values(exprs: dict, vals: dict) -> dict[str, float]:
    return {k: float(evaluate(str(v).lstrip("= "), vals)) if isinstance(v, str) else float(v)
            for k, v in exprs.items()}


def make_cases(book: dict, specs: dict[str, Path], seed: int) -> list[Case]:
    """The cases of `_plan`, each drawn from its own generator (seed, index). A leave-one-out
    case leaves out the true effect's class: it and the effects the catalogue calls
    confusable with it (the issue scores those as one; with a twin left in, naming the twin
    is the class, not "unexplained")."""
    cases, classes = [], _classes(load_catalogue())
    for i, (kind, effs, label) in enumerate(_plan(book)):
        rng = np.random.default_rng([seed, i])
        sets, equivalent, where = {}, {}, {}
        for name in effs:
            e = book["outside"][name] if kind == "outside" else book["effects"][name]
            vals = _draws(rng, e)
            sets.update(_values(e["truth"], vals))
            equivalent.update(_values(e.get("catalogue") or {}, vals))
            if kind == "outside":
                consts = {**load_spec(specs[label]).constants, **vals}
                w = e.get("where") or {}
                where = {"channels": list(w.get("channels") or []),
                         "frequency": float(evaluate(str(w["frequency"]).lstrip("= "),
                                                     consts)) if "frequency" in w else None}
        nz = book["nuisance"]
        load = float(rng.uniform(*nz["load"]))
        sets["constants.load"] = load
        spec = load_spec(specs[label], [f"{k}={v!r}" for k, v in sets.items()])
        for key, sd in (nz.get("jitter") or {}).items():
            if key in sets:
                continue  # the effect's own value stands
            comp, param = key.split(".", 1)
            nominal = spec.constants[param] if comp == "constants" else \
                spec.components[comp].parameters[param]
            sets[key] = float(nominal) * (1.0 + float(sd) * float(rng.standard_normal()))
        name = "_".join(effs) if effs else "none"
        cases.append(Case(f"{i:02d}_{kind}_{name}_{label}", kind, label, list(effs), sets,
                          equivalent, load, float(rng.uniform(*nz["sensor_noise_psd"])),
                          [float(abs(rng.uniform(*nz["clock_offset"]))) for _ in range(2)],
                          [int(rng.integers(1, 2**31)) for _ in range(2)],
                          sorted(set().union(*(classes.get(e, {e}) for e in effs)))
                          if kind == "leave_one_out" else [], where))
    return cases


def _rides(spec_path: Path, floors: list[int]) -> tuple[list[str], list[str]]:
    """The --set overrides of the fitting ride (floors[0] -> floors[1]) and the held-out
    ride back."""
    levels = landings_of(load_spec(spec_path))

    def ride(a: int, b: int) -> list[str]:
        x0 = levels[a - 1]
        return [f"controller.start_floor={a}", f"controller.target_floor={b}",
                f"car.initial_position={x0!r}", f"hoisting.initial_position={x0!r}"]
    return ride(*floors), ride(floors[1], floors[0])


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
        fit, held = _rides(spec, list(e["floors"]))
        variants = {}
        for c in mine:  # each ride its own seed, whichever cases run with it
            truth = [f"{k}={v!r}" for k, v in c.truth_sets.items()]
            for role, ride, sd in (("fit", fit, c.seeds[0]), ("held", held, c.seeds[1])):
                variants[f"{c.id}__{role}"] = truth + ride + [f"car.seed={sd}",
                                                              f"hoisting.seed={sd + 1}"]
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
                           spec=s, clock_offset=offset)


def _classes(catalogue: dict) -> dict[str, frozenset]:
    """Each effect with the effects the catalogue calls confusable with it (both ways)."""
    out = {}
    for name, e in catalogue.items():
        mates = {name, *(e.get("confusable") or {})}
        mates |= {o for o, f in catalogue.items() if name in (f.get("confusable") or {})}
        out[name] = frozenset(m for m in mates if m in catalogue)
    return out


def score(case: Case, r: dict, catalogue: dict) -> dict:
    """The diagnosis' result against the truth of the case."""
    classes = _classes(catalogue)

    def cls(names):
        return {classes.get(n, frozenset([n])) for n in names}

    named = list(r.get("causes") or [])
    chosen = r.get("chosen") or {}
    row = {"case": case.id, "kind": case.kind, "elevator": case.elevator,
           "truth": case.effects, "verdict": r["verdict"], "named": named,
           "J_ratio": r["J_before"] / max(r["J_floor"], 1e-12),
           "simulations": r["simulations"]}
    if case.kind in ("effect", "pair"):
        row["top1"] = _same(named, case.effects, classes)
        order = named + [n for c in r.get("candidates") or [] for n in c["effects"]] + \
            [s["effect"] for s in r.get("ranking") or []]
        top3 = list(dict.fromkeys(order))[:3]
        row["top3"] = all(cls([e]) & cls(top3) for e in case.effects)
        row["held_shrink"] = chosen.get("held_shrink") if row["top1"] else None
        sig = chosen.get("sigma") or {}
        pars = chosen.get("parameters") or {}
        inside = [abs(pars[p] - v) <= 2 * sig[p] for p, v in case.equivalent.items()
                  if p in sig] if row["top1"] else []
        row["within_2sd"] = all(inside) if inside else None
        row["fitted"] = {p: [pars.get(p), sig.get(p), v] for p, v in case.equivalent.items()}
    else:
        want = "no significant gap" if case.kind == "null" else "unexplained"
        row["top1"] = r["verdict"] == want
        row["false_attribution"] = bool(named)
    if case.where:
        row["localised"] = _localised(r.get("where") or [], case.where)
    return row


def _same(named: list[str], truth: list[str], classes: dict[str, frozenset]) -> bool:
    """The named causes are the truth's: each truth effect named (or one confusable with
    it), and nothing named that is not a truth effect or confusable with one."""
    def near(n, t):
        return n in classes.get(t, frozenset([t]))
    return bool(named) and all(any(near(n, t) for n in named) for t in truth) and \
        all(any(near(n, t) for t in truth) for n in named)


def _localised(where: list[dict], truth: dict) -> bool:
    """One of the top three places of the gap in a right channel (and, for a band, within a
    factor 1.5 of the right frequency)."""
    for w in where[:3]:
        channel, measure = w["where"][1], w["where"][3]
        if channel not in truth["channels"]:
            continue
        if measure.startswith("band_") and truth.get("frequency"):
            f = float(measure[5:].rstrip("Hz"))
            if not 1 / 1.5 <= f / truth["frequency"] <= 1.5:
                continue
        return True
    return False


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
    log(f"gap benchmark: {len(cases)} cases, seed {seed}, truth {book['_dir']}")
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
                r = json.loads((folder / "diagnosis" / "diagnosis.json").read_text())
                row = {**score(c, r, catalogue), "seconds": row["seconds"]}
                done.write_text(json.dumps(row, indent=1, default=str))
            rows.append(row)
            continue
        folder.mkdir(parents=True, exist_ok=True)
        if "error" in rides[c.id]:  # not scored, not kept: a rerun tries it again
            rows.append({"case": c.id, "kind": c.kind, "failed": rides[c.id]["error"]})
            log(f"{c.id}: FAILED: {rides[c.id]['error']}")
            continue
        recs = {role: _recording(path, specs[c.elevator], sets, folder / f"{role}.csv", c,
                                 c.seeds[k] + 2, c.clock_offsets[k])  # the sensor's own seed
                for k, (role, (path, _, sets)) in enumerate(sorted(rides[c.id].items()))}
        (folder / "truth.json").write_text(json.dumps(asdict(c), indent=1))
        t1 = time.perf_counter()
        try:
            r = run_diagnose(_nominal(book, c), [recs["fit"]], [recs["held"]],
                             folder / "diagnosis", workers=workers, exclude=c.exclude,
                             figures=False)
        except ValueError as exc:  # the case fails alone (not kept: a rerun tries again)
            rows.append({"case": c.id, "kind": c.kind, "failed": f"the diagnosis: {exc}"})
            log(f"{c.id}: FAILED: the diagnosis: {exc}")
            continue
        row = {**score(c, r, catalogue), "seconds": time.perf_counter() - t1}
        done.write_text(json.dumps(row, indent=1, default=str))
        rows.append(row)
        log(_line(row))
    summary = summarise(rows)
    summary.update(seed=seed, truth_seconds=truth_s, cases=rows)
    (out / "benchmark.json").write_text(json.dumps(summary, indent=1, default=str))
    (out / "benchmark.md").write_text(markdown(summary), encoding="utf-8")
    log(headline(summary))
    return summary


def _nominal(book: dict, case: Case) -> Path:
    """The spec the diagnosis is given: the elevator's own (nominal) spec."""
    return (book["_dir"] / book["elevators"][case.elevator]["spec"]).resolve()


# -- scores ----------------------------------------------------------------------------------
def summarise(rows: list[dict]) -> dict:
    failed = [r["case"] for r in rows if "failed" in r]
    rows = [r for r in rows if "failed" not in r]

    def share(xs):
        xs = [bool(x) for x in xs if x is not None]
        return sum(xs) / len(xs) if xs else math.nan

    # the issue's cases: an effect at a severity whose gap is 3 x the floor or more (below
    # it, a case is reported, not scored); null, outside, leave-one-out cases all count
    scored = [r for r in rows if _scored(r)]
    eff = [r for r in rows if _effect(r)]
    eff_scored = [r for r in eff if _scored(r)]

    def held(rs):
        xs = [r["held_shrink"] for r in rs if r.get("held_shrink") is not None]
        return statistics.median(xs) if xs else math.nan
    return {
        "n": len(rows), "kinds": {k: sum(r["kind"] == k for r in rows) for k in KINDS},
        "n_scored": len(scored),
        "top1": share(r["top1"] for r in scored),
        "top1_all": share(r["top1"] for r in rows),
        "top1_effects": share(r["top1"] for r in eff_scored),
        "top1_effects_all": share(r["top1"] for r in eff),
        "top3_effects": share(r.get("top3") for r in eff_scored),
        "median_held_shrink": held(eff_scored), "median_held_shrink_all": held(eff),
        "within_2sd": share(r.get("within_2sd") for r in eff_scored),
        "within_2sd_all": share(r.get("within_2sd") for r in eff),
        "effects_covered": _covered(scored),
        "localised": share(r.get("localised") for r in rows if "localised" in r),
        "false_attributions": {k: sum(bool(r.get("false_attribution")) for r in rows
                                      if r["kind"] == k) for k in ("null", "outside",
                                                                   "leave_one_out")},
        "observable": share(r["J_ratio"] >= OBSERVABLE for r in rows if r["kind"] != "null"),
        "median_simulations": statistics.median(r["simulations"] for r in rows) if rows
        else math.nan,
        "max_simulations": max((r["simulations"] for r in rows), default=0),
        "median_seconds": statistics.median(r["seconds"] for r in rows) if rows else math.nan,
        "max_seconds": max((r["seconds"] for r in rows), default=0.0), "failed": failed}


def _effect(r: dict) -> bool:
    return r["kind"] in ("effect", "pair")


def _scored(r: dict) -> bool:
    """A case the targets count: every null, outside, leave-one-out case; an effect case
    whose gap before the fit is OBSERVABLE x its floor or more."""
    return not _effect(r) or r["J_ratio"] >= OBSERVABLE


def _covered(scored: list[dict]) -> dict[str, int]:
    """How many scored (observable) cases each effect has."""
    out: dict[str, int] = {}
    for r in scored:
        for e in r["truth"] if _effect(r) else ():
            out[e] = out.get(e, 0) + 1
    return dict(sorted(out.items()))


def _line(r: dict) -> str:
    shrink = "" if r.get("held_shrink") is None else f", held-out shrink {r['held_shrink']:.2f}"
    return (f"{r['case']:48} {'right' if r['top1'] else 'WRONG'}: {r['verdict']!r} "
            f"(J {r['J_ratio']:.1f}x floor{shrink}), {r['simulations']} sims, "
            f"{r['seconds']:.0f} s")


def headline(s: dict) -> str:
    def pct(x):
        return "-" if x != x else f"{100 * x:.0f} %"
    return (f"{s['n']} cases, {s['n_scored']} scored (the effect cases whose gap is "
            f"{OBSERVABLE:g} x the floor or more, and every null, outside and leave-one-out "
            f"case): top-1 {pct(s['top1'])} (effects {pct(s['top1_effects'])}, top-3 "
            f"{pct(s['top3_effects'])}; all {s['n']} cases {pct(s['top1_all'])}, their effects "
            f"{pct(s['top1_effects_all'])}), median held-out shrink "
            f"{pct(s['median_held_shrink'])} (all {pct(s['median_held_shrink_all'])}), truth "
            f"within 2 sd {pct(s['within_2sd'])} (all {pct(s['within_2sd_all'])}), "
            f"localised {pct(s['localised'])}, false attributions {s['false_attributions']}, "
            f"median {s['median_simulations']} simulations and {s['median_seconds']:.0f} s a "
            f"case (at most {s['max_simulations']} and {s['max_seconds']:.0f} s)"
            + (f"; {len(s['failed'])} failed: {', '.join(s['failed'])}" if s["failed"] else ""))


def markdown(s: dict) -> str:
    lines = ["# Gap benchmark", "", f"seed {s['seed']}; {headline(s)}", "",
             "| target | met |", "|---|---|"]
    for k, v in TARGETS.items():
        lines.append(f"| {k} >= {v} | {s[k]:.2f}: {'yes' if s[k] >= v else 'no'} |")
    lines += ["", "Scored cases per effect: " + (", ".join(
        f"{k} {v}" for k, v in s["effects_covered"].items()) or "none"), ""]
    lines += ["| case | truth | verdict | right | J / floor | held-out shrink | 2 sd | "
              "sims | s |", "|---|---|---|---|---|---|---|---|---|"]
    for r in s["cases"]:
        if "failed" in r:
            lines.append(f"| {r['case']} | - | failed: {r['failed'][:80]} | - | - | - | - | - "
                         "| - |")
            continue
        hs = "-" if r.get("held_shrink") is None else f"{r['held_shrink']:.2f}"
        weak = not _scored(r)
        lines.append(f"| {r['case']} | {' + '.join(r['truth']) or '-'} | {r['verdict']} | "
                     f"{'yes' if r['top1'] else 'no'} | {r['J_ratio']:.1f}"
                     f"{' (not scored)' if weak else ''} | {hs} | "
                     f"{r.get('within_2sd', '-')} | {r['simulations']} | {r['seconds']:.0f} |")
    return "\n".join(lines) + "\n"
