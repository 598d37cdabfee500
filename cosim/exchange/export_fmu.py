"""`cosim export-fmu SPEC OUT.fmu`: a whole co-simulation packaged as one FMI 2.0 CS FMU.

The FMU is a pythonfmu FMU (built like ours, with the C front for hosts that are not
Python) whose slave runs `cosim.embedded.EmbeddedSystem`: its resources carry the spec,
flattened (parameters after constants and expressions, data files beside it) and every
component's FMU. Top-level inputs are unconnected inputs of the components; outputs any
real outputs (by default the spec's recorded outputs). The FMU's `seed` parameter is the
experiment's seed. The host's Python needs elevator-cosim (the same version is recorded).
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import sys
import tempfile
from pathlib import Path

import yaml

from cosim import __version__
from cosim.errors import ExportError
from cosim.fmi.build import build
from cosim.master.plan import Plan


def _flat_spec(plan: Plan, system: Path) -> dict:
    """The spec as one self-contained file: FMUs and data files beside it."""
    spec = plan.spec
    (system / "fmus").mkdir(parents=True)
    comps = {}
    for name, comp in spec.components.items():
        shutil.copyfile(plan.infos[name].path, system / "fmus" / f"{name}.fmu")
        params = {}
        for key, value in comp.parameters.items():
            if isinstance(value, str) and os.path.isabs(value) and Path(value).is_file():
                (system / "data").mkdir(exist_ok=True)
                dest = system / "data" / f"{name}.{key}{Path(value).suffix}"
                shutil.copyfile(value, dest)
                value = f"path:data/{dest.name}"
            params[key] = value
        node: dict = {"fmu": f"fmus/{name}.fmu", "parameters": params}
        if comp.interval is not None:
            node["interval"] = comp.interval
        if comp.variables:
            node["variables"] = {
                ours: ({"name": theirs, **{k: v for k, v in comp.scales[ours].items()
                                          if v is not None}} if ours in comp.scales else theirs)
                for ours, theirs in comp.variables.items()}
        if comp.dependencies is not None:
            node["dependencies"] = comp.dependencies
        if comp.isolate:
            node["isolate"] = True
        comps[name] = node
    exp = spec.experiment
    experiment = {"start": exp.start, "stop": exp.stop, "step": exp.step,
                  "algorithm": exp.algorithm, "seed": exp.seed,
                  "loops": {"solve": exp.loops.solve, "tolerance": exp.loops.tolerance,
                            "max_iterations": exp.loops.max_iterations}}
    if exp.order:
        experiment["order"] = list(exp.order)
    conns = [{"from": f"{c.src[0]}.{c.src[1]}", "to": f"{c.dst[0]}.{c.dst[1]}",
              "gain": c.gain, "offset": c.offset, "extrapolate": c.extrapolate}
             for c in spec.connections]
    return {"name": spec.name, "description": f"{spec.description} (from {spec.file})",
            "components": comps, "connections": conns, "experiment": experiment}


def _choose(plan: Plan, inputs: list[str] | None, outputs: list[str] | None
            ) -> tuple[list[tuple], list[tuple]]:
    """(name, unit, start, description) of the inputs; (name, unit, description) of the
    outputs; every problem at once."""
    problems: list[str] = []
    free = {f"{c}.{n}" for c, n, _ in plan.unconnected}
    if inputs is None:
        inputs = sorted(n for n in free if _real(plan, n))
    if outputs is None:
        outputs = [f"{c.component}.{c.name}" for c in plan.columns
                   if c.var.causality == "output" and c.var.type == "Real"]
    ins, outs = [], []
    for name in inputs:
        var = _real(plan, name)
        if name not in free or var is None:
            problems.append(f"--input {name}: not an unconnected real input of a component "
                            f"(valid: {', '.join(sorted(free)) or 'none'})")
            continue
        ins.append((name, var.unit.name if var.unit else "1", float(var.start or 0.0),
                    f"input {name} of the system"))
    for name in outputs:
        var = _real(plan, name)
        if var is None or var.causality != "output":
            problems.append(f"--output {name}: not a real output 'component.variable' of "
                            f"{plan.spec.name} (see `cosim info {plan.spec.file}`)")
            continue
        outs.append((name, var.unit.name if var.unit else "1", f"output {name} of the system"))
    if not outs:
        problems.append("no outputs: name some with --output component.variable")
    if problems:
        raise ExportError("\n".join(problems))
    return ins, outs


def _real(plan: Plan, name: str):
    var = plan.variable(name)
    return var if var is not None and var.type == "Real" else None


_SCRIPT = '''"""{model}: the co-simulation {name} as one FMI 2.0 co-simulation FMU, made by
`cosim export-fmu` (elevator-cosim {version}); the host's Python needs elevator-cosim."""

from pathlib import Path
from types import SimpleNamespace

from elevator_fmu_kit import CosimSlave

INPUTS = {inputs!r}
OUTPUTS = {outputs!r}
SEED = {seed!r}
SYSTEM = {system!r}


class {model}(CosimSlave):
    description = {description!r}
    can_roll_back = False

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.integer("seed", "parameter", SEED, "the experiment's seed (each component's "
                     "seed follows from it)")
        # pythonfmu reads "car.acc_z" as self.car.acc_z
        for comp in {{n.split(".")[0] for n, *_ in INPUTS + OUTPUTS}}:
            setattr(self, comp, SimpleNamespace())
        for name, unit, start, text in INPUTS:
            self._put(name, start)
            self.real(name, "input", unit, start, text)
        for name, unit, text in OUTPUTS:
            self._put(name, 0.0)
            self.real(name, "output", unit, 0.0, text)
        self._system = None
        self._start, self._stop = 0.0, None

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        self._start, self._stop = start_time, stop_time

    def exit_initialization_mode(self):
        from cosim.exchange.embedded import EmbeddedSystem

        self._system = EmbeddedSystem(Path(self.resources) / SYSTEM / "spec.yaml",
                                      [n for n, *_ in INPUTS], [n for n, *_ in OUTPUTS],
                                      self._start, self._stop, self.seed)
        self._publish()

    def do_step(self, current_time, step_size):
        for name, *_ in INPUTS:
            comp, var = name.split(".", 1)
            self._system.set_input(name, getattr(getattr(self, comp), var))
        self._system.advance(current_time + step_size)
        self._publish()
        return True

    def _put(self, name, value):
        comp, var = name.split(".", 1)
        setattr(getattr(self, comp), var, value)

    def _publish(self):
        for name, value in self._system.values.items():
            self._put(name, value)

    def terminate(self):
        if self._system is not None:
            self._system.close()
            self._system = None
'''


def export_fmu(spec: str | Path, out: str | Path, inputs: list[str] | None = None,
               outputs: list[str] | None = None, overrides: list[str] | None = None) -> Path:
    """Write OUT.fmu: the spec's co-simulation as one FMU; returns its path."""
    from cosim.master.run import prepare

    out = Path(out)
    if out.suffix != ".fmu":
        raise ExportError(f"{out}: the output must be a .fmu file")
    model = re.sub(r"\W", "_", out.stem)
    if not re.match(r"[A-Za-z_]", model):
        model = f"fmu_{model}"
    if model in sys.stdlib_module_names or importlib.util.find_spec(model) is not None:
        raise ExportError(f"{out}: its name would make {model!r} the FMU's model identifier "
                          f"and the name of its Python script, which would hide the module "
                          f"{model!r} that Python already has; choose another file name "
                          f"(e.g. {model}_system.fmu)")
    plan = prepare(spec, overrides=overrides)
    ins, outs = _choose(plan, inputs, outputs)
    with tempfile.TemporaryDirectory(prefix="cosim_export_") as tmp:
        work = Path(tmp)
        system = work / f"{model}_system"
        flat = _flat_spec(plan, system)
        (system / "__init__.py").write_text('"""The system of an exported FMU."""\n')
        (system / "spec.yaml").write_text(yaml.safe_dump(flat, sort_keys=False),
                                          encoding="utf-8")
        script = work / f"{model}.py"
        script.write_text(_SCRIPT.format(
            model=model, name=plan.spec.name, version=__version__, inputs=ins, outputs=outs,
            seed=plan.spec.experiment.seed, system=system.name,
            description=f"{plan.spec.name} as one FMU: {plan.spec.description}"[:200]),
            encoding="utf-8")
        built = build([script], work / "build", force=True)[0].fmu
        out.parent.mkdir(parents=True, exist_ok=True)
        part = out.with_name(f".{out.name}.{os.getpid()}.tmp")
        shutil.copyfile(built, part)
        os.replace(part, out)
    return out
