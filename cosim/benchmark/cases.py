"""The gap benchmark's cases: the truth's book (its elevators, effects, outside effects and
nuisance), the truth's specs, and the cases drawn from a seed."""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from cosim.diagnosis.catalogue import confusable_classes, load_catalogue
from cosim.diagnosis.runs import plain_value
from cosim.errors import BenchmarkError
from cosim.resources import TRUTH
from cosim.spec.expr import evaluate
from cosim.spec.load import load_spec
from cosim.spec.rides import ride_overrides
from cosim.spec.yamlsrc import load_yaml, plain

TRUTH_DIR = TRUTH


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
    # the truth's parameters without the case's effects, its nuisance drawn alike: a mass
    # derived from an effect (the counterweight's from the balance) derived without it
    without_sets: dict[str, float] = field(default_factory=dict)
    # a pair's: per effect, the truth's parameters without that effect (the other one kept,
    # the nuisance alike): what the truth shows of each effect beside the other
    partial_sets: dict[str, dict[str, float]] = field(default_factory=dict)
    stated_load: float | None = None  # kg, what the recordings' sidecars say (None: load)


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
    plan += loo[1:] + pairs[2:]
    # a third case of each effect named fewer than three times so far, on the first
    # elevator (new draws): an effect scored on two cases says little of its sd's coverage
    named = [e for kind, effs, _ in plan if kind in ("effect", "pair") for e in effs]
    return plan + [("effect", [e], labels[0]) for e in effects if named.count(e) < 3]


def _draws(rng, e: dict) -> dict[str, float]:
    lo, hi = e["severity"]
    vals = {"s": float(rng.uniform(lo, hi)), "pi": math.pi}
    for name, (a, b) in (e.get("draw") or {}).items():
        vals[name] = int(rng.choice([a, b])) if isinstance(a, int) and isinstance(b, int) \
            else float(rng.uniform(a, b))
    return vals


def _values(exprs: dict, vals: dict) -> dict[str, float]:
    """The expressions' values: an integer (a drawn choice, an FMU's Integer) stays one."""
    out = {}
    for k, v in exprs.items():
        x = evaluate(str(v).lstrip("= "), vals) if isinstance(v, str) else v
        out[k] = x if isinstance(x, int) and not isinstance(x, bool) else float(x)
    return out


def make_cases(book: dict, specs: dict[str, Path], seed: int) -> list[Case]:
    """The cases of `_plan`, each drawn from its own generator (seed, index). A leave-one-out
    case leaves out the true effect's class: it and the effects the catalogue calls
    confusable with it (the issue scores those as one; with a twin left in, naming the twin
    is the class, not "unexplained")."""
    cases, classes = [], confusable_classes(load_catalogue())
    for i, (kind, effs, label) in enumerate(_plan(book)):
        rng = np.random.default_rng([seed, i])
        sets, equivalent, where, own = {}, {}, {}, {}
        for name in effs:
            e = book["outside"][name] if kind == "outside" else book["effects"][name]
            vals = _draws(rng, e)
            own[name] = _values(e["truth"], vals)
            sets.update(own[name])
            equivalent.update(_values(e.get("catalogue") or {}, vals))
            if kind == "outside":
                consts = {**load_spec(specs[label]).constants, **vals}
                w = e.get("where") or {}
                where = {"channels": list(w.get("channels") or []),
                         "frequency": float(evaluate(str(w["frequency"]).lstrip("= "),
                                                     consts)) if "frequency" in w else None}
        nz = book["nuisance"]
        load = float(rng.uniform(*nz["load"]))
        # a parameter an effect sets keeps the effect's value: no jitter drawn for it (the
        # draws that follow stand as they were)
        factors = {key: 1.0 + float(sd) * float(rng.standard_normal())
                   for key, sd in (nz.get("jitter") or {}).items() if key not in sets}

        sets, without = _jittered(specs[label], sets, load, factors), _jittered(
            specs[label], {}, load, factors)
        partial = {e: _jittered(specs[label], {k: v for o in effs if o != e
                                               for k, v in own[o].items()}, load, factors)
                   for e in effs} if kind == "pair" else {}
        name = "_".join(effs) if effs else "none"
        case = Case(f"{i:02d}_{kind}_{name}_{label}", kind, label, list(effs), sets,
                    equivalent, load, float(rng.uniform(*nz["sensor_noise_psd"])),
                    [float(abs(rng.uniform(*nz["clock_offset"]))) for _ in range(2)],
                    [int(rng.integers(1, 2**31)) for _ in range(2)],
                    sorted(set().union(*(classes.get(e, {e}) for e in effs)))
                    if kind == "leave_one_out" else [], where, without, partial)
        step = nz.get("load_stated_to")
        if step:  # the load as a technician states it, not the truth's (drawn last, so
            case.stated_load = float(step * round(load / step))  # the draws above stand)
        cases.append(case)
    return cases


def _jittered(spec_path: Path, effect_sets: dict, load: float, factors: dict
              ) -> dict[str, float]:
    """The truth's parameters of these effects' values, the load and the nuisance (one
    derived from an effect, the counterweight's mass from the balance, derived with it; one
    the case's effects set and these do not: nominal)."""
    out = {**effect_sets, "constants.load": load}
    spec = load_spec(spec_path, {k: plain_value(v) for k, v in out.items()})
    out.update({key: _nominal(spec, key) * f for key, f in factors.items()
                if key not in effect_sets})
    return out


def _nominal(spec, key: str) -> float:
    comp, param = key.split(".", 1)
    return float(spec.constants[param] if comp == "constants" else
                 spec.components[comp].parameters[param])


def rides_of(spec_path: Path, floors: list[int]) -> tuple[dict, dict]:
    """The overrides of the fitting ride (floors[0] -> floors[1]) and the held-out ride
    back."""
    spec = load_spec(spec_path)
    return ride_overrides(spec, *floors), ride_overrides(spec, floors[1], floors[0])
