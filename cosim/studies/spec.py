"""Study specs (`system_specs/studies/*.yaml`): base specs, variants, seeds, measures.

    name: my_study
    extends: other_study.yaml      # optional: its keys, each overridden by this file's
    bases: {E1: ../elevator1.yaml, E3: ../elevator3.yaml}
    sets: ["car.noise_speed=0"]    # optional: overrides of every variant (a model change
                                   # the whole study runs on); a case's own win
    variants:                      # one of:
      one_at_a_time: {default: [], load_315: ["constants.load=315"], ...}
      factorial: {constants.load: [80, 630], constants.speed: [0.63, 1.0]}
      samples: {n: 20, seed: 7, parameters: {constants.load: {uniform: [0, 630]},
                                              car.shoe_mu: {choice: [0.05, 0.2]}}}
      dataset: {runs_per_class: 12, seed: 3,      # labelled fault data: each class draws
                classes: {healthy: {},            # its parameters (severity) per run, over
                          flat_roller: {car.flat_roller_depth: {uniform: [1e-4, 4e-4]}}},
                nuisance: {constants.load: {uniform: [100, 400]},   # random conditions;
                           direction: {choice: [down, up]}}}        # independent seeds
    directions: [down, up]         # top floor -> 1st and back (default: [down])
    seeds: {policy: common, seed: 1, repeats: 1, noise: 0}   # common | independent; noise:
                                   # extra seeds of the first case, for the run-to-run noise
    measures: [p2p, kinematics, bands]
    keep_series: false
    stop_time: null                # default: the ride's own length + 6 s

Each variant is (base, case, direction, seed) with the --set overrides that make it. Common
random numbers (the default) give every variant the same experiment seed, so the white noise
is the same in all of them and differences are the variants'; `independent` gives each
variant its own; `repeats: N` runs each variant with N seeds.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cosim.errors import SpecError, StudyError
from cosim.spec.load import load_spec, parse_sets
from cosim.spec.rides import PROFILE, landings_of, ride_overrides, ride_time
from cosim.spec.yamlsrc import YamlError, load_yaml, plain

KINDS = ("one_at_a_time", "factorial", "samples", "dataset")
MEASURES = ("p2p", "kinematics", "bands", "statics")
POLICIES = ("common", "independent")
DIRECTIONS = ("down", "up")


@dataclass
class Variant:
    id: str
    base: str
    case: str
    direction: str
    seed: int
    sets: dict[str, object]  # the overrides, as values
    stop: float
    params: dict = field(default_factory=dict)
    label: str = ""


@dataclass
class Study:
    name: str
    file: Path
    bases: dict[str, Path]
    cases: dict[str, dict[str, object]]
    directions: list[str]
    policy: str
    seed: int
    repeats: int
    noise: int
    measures: list[str]
    keep_series: bool
    stop_time: float | None
    raw: dict
    labels: dict[str, str] = field(default_factory=dict)        # dataset: case -> class
    case_directions: dict[str, str] = field(default_factory=dict)
    sets: dict[str, object] = field(default_factory=dict)       # every variant's overrides

    def variants(self) -> list[Variant]:
        out = []
        index = 0
        for base, path in self.bases.items():
            spec = load_spec(path, self.sets)
            for case, own in self.cases.items():
                sets = {**self.sets, **own}
                try:
                    spec_case = load_spec(path, sets)
                except ValueError:
                    spec_case = spec  # a bad case fails in its run and is recorded there
                for direction in ([self.case_directions[case]] if case in
                                  self.case_directions else self.directions):
                    ride, stop = ride_sets(spec_case, direction, sets)
                    first = case == next(iter(self.cases))
                    # common: every case's rep-th ride in a direction has one seed; each
                    # direction its own seeds (a down and an up ride on the same noise
                    # share it in time: their paired changes correlated 0.67-0.91 across
                    # seeds, thesis_table5 2026-12-21), so the up rides are new samples
                    shift = (self.directions.index(direction) * (self.repeats + self.noise)
                             if direction in self.directions else 0)
                    for rep in range(self.repeats + (self.noise if first else 0)):
                        seed = (self.seed + shift + rep if self.policy == "common"
                                else int(np.random.SeedSequence([self.seed, index, rep])
                                         .generate_state(1)[0] % 2**31))
                        vid = f"{base}__{case}__{direction}__s{seed}"
                        out.append(Variant(vid, base, case, direction, seed,
                                           {**sets, **ride}, self.stop_time or stop,
                                           dict(own), self.labels.get(case, "")))
                    index += 1
        return out


def ride_sets(spec, direction: str, sets: dict[str, object]
              ) -> tuple[dict[str, object], float]:
    """Overrides for a ride between the lowest and the top landing (those `sets` does not
    give), and its stop time in whole seconds."""
    floors = landings_of(spec) or [0.0, float(spec.constants.get("travel", 18.0))]
    start, target = (len(floors), 1) if direction == "down" else (1, len(floors))
    stop = float(math.ceil(ride_time(spec, abs(floors[-1] - floors[0]), {
        k: spec.constants[k] for k in PROFILE if k in spec.constants})))
    ride = ride_overrides(spec, start, target) if landings_of(spec) else {
        "controller.start_floor": start, "controller.target_floor": target,
        "car.initial_position": floors[start - 1],
        "hoisting.initial_position": floors[start - 1]}
    return {k: v for k, v in ride.items() if k not in sets}, stop


def _draw(rng, dist: dict, where: str):
    (name, arg), = dist.items()
    if name == "uniform":
        return float(rng.uniform(*arg))
    if name == "normal":
        return float(rng.normal(*arg))
    if name == "choice":
        return arg[int(rng.integers(len(arg)))]
    raise StudyError(f"{where}: {name!r} (valid: uniform, normal, choice)")


def _dataset(body, where: str) -> tuple[dict, dict, dict]:
    """Cases, their labels and their directions of a labelled fault dataset."""
    n, classes = body.get("runs_per_class"), body.get("classes") or {}
    if not isinstance(n, int) or n < 1 or not isinstance(classes, dict) or not classes:
        raise StudyError(f"{where}: dataset: runs_per_class (a positive integer) and classes")
    rng = np.random.default_rng(body.get("seed", 0))
    cases, labels, directions = {}, {}, {}
    for label, params in classes.items():
        for i in range(n):
            case = f"{label}__{i:04d}"
            sets = {k: _draw(rng, d, f"{where}: dataset.classes.{label}.{k}")
                    for k, d in (params or {}).items()}
            for k, d in (body.get("nuisance") or {}).items():
                value = _draw(rng, d, f"{where}: dataset.nuisance.{k}")
                if k == "direction":
                    if value not in DIRECTIONS:
                        raise StudyError(f"{where}: dataset.nuisance.direction: {value!r}")
                    directions[case] = value
                else:
                    sets[k] = value
            fixed = _parsed(list(body.get("fixed") or []), f"{where}: dataset.fixed")
            cases[case], labels[case] = {**sets, **fixed}, str(label)
    return cases, labels, directions


def _parsed(texts: list, where: str) -> dict[str, object]:
    """A study file's `--set` strings as overrides (a bad one named with its place)."""
    try:
        return parse_sets([str(s) for s in texts])
    except SpecError as exc:
        raise StudyError(f"{where}: " + "; ".join(exc.problems)) from None


def _cases(kind: str, body, where: str) -> dict[str, dict[str, object]]:
    if kind == "one_at_a_time":
        if not isinstance(body, dict) or not body:
            raise StudyError(f"{where}: one_at_a_time: a mapping case -> [--set ...] or "
                             "{parameter: value}")
        return {str(k): dict(v) if isinstance(v, dict) else
                _parsed(v or [], f"{where}: one_at_a_time.{k}") for k, v in body.items()}
    if kind == "factorial":
        if not isinstance(body, dict) or not body:
            raise StudyError(f"{where}: factorial: a mapping parameter -> [values]")
        keys = list(body)
        cases = {}
        for combo in itertools.product(*(body[k] for k in keys)):
            sets = dict(zip(keys, combo))
            cases["__".join(f"{k.split('.')[-1]}_{v}" for k, v in zip(keys, combo))] = sets
        return cases
    n, seed, params = body.get("n"), body.get("seed", 0), body.get("parameters") or {}
    if not isinstance(n, int) or n < 1 or not params:
        raise StudyError(f"{where}: samples: n (a positive integer) and parameters needed")
    rng = np.random.default_rng(seed)
    cases = {}
    for i in range(n):
        sets = {key: _draw(rng, dist, f"{where}: samples.parameters.{key}")
                for key, dist in params.items()}
        cases[f"sample_{i:04d}"] = sets
    return cases


def load_study(path: str | Path) -> Study:
    """Read and check a study; every error names the file and the field."""
    path = Path(path)
    try:
        raw = plain(load_yaml(path))
    except YamlError as exc:
        raise StudyError(str(exc)) from None
    where = str(path)
    if not isinstance(raw, dict):
        raise StudyError(f"{where}: a study is a mapping")
    raw = _extended(raw, path, [path.resolve()])
    bases = raw.get("bases")
    if not isinstance(bases, dict) or not bases:
        raise StudyError(f"{where}: bases: a mapping label -> system spec")
    base_paths = {}
    for label, rel in bases.items():
        p = (path.parent / str(rel)).resolve()
        if not p.is_file():
            raise StudyError(f"{where}: bases.{label}: no file {p}")
        base_paths[str(label)] = p
    variants = raw.get("variants")
    if not isinstance(variants, dict) or len(variants) != 1 or next(iter(variants)) not in KINDS:
        raise StudyError(f"{where}: variants: one of {', '.join(KINDS)}")
    kind, body = next(iter(variants.items()))
    labels: dict = {}
    case_dirs: dict = {}
    if kind == "dataset":
        if not isinstance(body, dict):
            raise StudyError(f"{where}: variants.dataset: a mapping")
        cases, labels, case_dirs = _dataset(body, f"{where}: variants")
    else:
        cases = _cases(kind, body, f"{where}: variants")
    directions = raw.get("directions", ["down"])
    if not directions or any(d not in DIRECTIONS for d in directions):
        raise StudyError(f"{where}: directions: {directions!r} (valid: down, up)")
    seeds = raw.get("seeds") or {}
    policy = seeds.get("policy", "independent" if kind == "dataset" else "common")
    if kind == "dataset" and policy != "independent":
        raise StudyError(f"{where}: seeds.policy: a dataset needs independent seeds (shared "
                         "noise would let healthy and faulty runs separate trivially)")
    if policy not in POLICIES:
        raise StudyError(f"{where}: seeds.policy: {policy!r} (valid: {', '.join(POLICIES)})")
    measures = raw.get("measures", ["p2p", "kinematics", "bands"])
    bad = [m for m in measures if m not in MEASURES]
    if bad:
        raise StudyError(f"{where}: measures: {bad} (valid: {', '.join(MEASURES)})")
    every = raw.get("sets") or []
    if not isinstance(every, list):
        raise StudyError(f"{where}: sets: a list of component.parameter=value")
    every = {k: f"path:{(path.parent / v[5:].strip()).resolve()}" if isinstance(v, str)
             and v.startswith("path:") else v
             for k, v in _parsed(every, f"{where}: sets").items()}  # beside this file
    for label, p in base_paths.items():
        try:
            load_spec(p, every)
        except (SpecError, ValueError) as exc:
            raise StudyError(f"{where}: sets: on base {label}: {exc}") from None
    repeats = int(seeds.get("repeats", 1))
    if repeats < 1:
        raise StudyError(f"{where}: seeds.repeats: {repeats} (at least 1)")
    return Study(str(raw.get("name", path.stem)), path, base_paths, cases, list(directions),
                 policy, int(seeds.get("seed", 1)), repeats, int(seeds.get("noise", 0)),
                 list(measures),
                 bool(raw.get("keep_series", False)), raw.get("stop_time"), raw, labels,
                 case_dirs, every)


def _extended(raw: dict, path: Path, chain: list[Path]) -> dict:
    """A study with `extends: other.yaml`: the other's keys, each one this file gives
    replaced whole. The bases resolve against the file that names them."""
    parent = raw.get("extends")
    if parent is None:
        return raw
    where = str(path)
    other = (path.parent / str(parent)).resolve()
    if other in chain:
        raise StudyError(f"{where}: extends: a cycle through {other}")
    if not other.is_file():
        raise StudyError(f"{where}: extends: no file {other}")
    try:
        up = plain(load_yaml(other))
    except YamlError as exc:
        raise StudyError(str(exc)) from None
    if not isinstance(up, dict):
        raise StudyError(f"{other}: a study is a mapping")
    up = _extended(up, other, [*chain, other])
    if isinstance(up.get("bases"), dict):  # as absolute paths: they came from the other file
        up["bases"] = {k: str((other.parent / str(v)).resolve()) for k, v in up["bases"].items()}
    out = {k: v for k, v in up.items() if k != "extends"}
    out.update((k, v) for k, v in raw.items() if k != "extends")
    return out
