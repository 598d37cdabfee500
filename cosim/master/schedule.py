"""Timed overrides (a manipulator, after libcosim's): at a time of the experiment, an
unconnected input or a parameter of a component takes a new value, so a load put in at 5 s
or an effect that starts mid-ride needs no FMU of its own.

In a spec: `experiment: schedule: [{at: 5.0, set: {car.load_in: 169.0}}]`. The FMU must
read the variable while it steps (FMI 2.0: an input, or a tunable parameter); a connected
input would be overwritten by its connection and is refused.
"""

from __future__ import annotations

from dataclasses import dataclass

from cosim.fmi.description import FmuInfo
from cosim.master.ports import check_value, lookup, with_article


@dataclass(frozen=True)
class Scheduled:
    tick: int  # the base-step tick at which it takes effect (before the next step)
    component: str
    variable: str  # the FMU's name
    value: object  # the FMU's number


def plan_schedule(spec, infos: dict[str, FmuInfo], connected: dict[str, set[str]],
                  n_ticks: int, problems: list[str]) -> list[Scheduled]:
    """The spec's timed sets, checked: the component, the variable (an unconnected input
    or a parameter), its type, a time on the base-step grid within the experiment."""
    exp, out = spec.experiment, []
    for item in exp.schedule:
        where = f"{item.where}: experiment.schedule"
        comp_name, _, name = item.target.partition(".")
        comp, info = spec.components.get(comp_name), infos.get(comp_name)
        if comp is None or info is None:
            problems.append(f"{where}: {item.target}: no component {comp_name!r} (components: "
                            f"{', '.join(spec.components)})")
            continue
        var = lookup(comp, info, name, where, item.target, problems, ("input", "parameter"))
        if var is None:
            continue
        if var.causality not in ("input", "parameter") or var.name in connected.get(
                comp_name, set()):
            problems.append(f"{where}: {item.target}: {with_article(var.causality)}"
                            f"{' that a connection sets' if var.causality == 'input' else ''}"
                            " cannot be scheduled (valid: an unconnected input or a parameter)")
            continue
        check_value(comp_name, var, item.value, where, problems)
        k = (item.at - exp.start) / exp.step
        tick = round(k)
        if abs(k - tick) > 1e-9 * max(1.0, abs(k)) or not 0 <= tick <= n_ticks:
            problems.append(f"{where}: at {item.at:g} s: valid is a whole number of base steps "
                            f"({exp.step:g} s) from {exp.start:g} s to {exp.stop:g} s")
            continue
        a, b = var.scale
        raw = item.value if (a, b) == (1.0, 0.0) or not isinstance(item.value, (int, float)) \
            else (item.value - b) / a
        out.append(Scheduled(tick, comp_name, var.name, raw))
    return sorted(out, key=lambda s: s.tick)


class Manipulator:
    """An observer that applies the plan's timed sets at their ticks (before the next
    step); preconditions: the plan's schedule, checked by `plan_schedule`."""

    def __init__(self, plan, execution):
        self.due: dict[int, list[Scheduled]] = {}
        for s in plan.schedule:
            self.due.setdefault(s.tick, []).append(s)
        self.sims, self.start, self.h = execution.simulators, plan.spec.experiment.start, \
            plan.spec.experiment.step

    def started(self) -> None:
        self.step_complete(0)

    def step_complete(self, k: int) -> None:
        for s in self.due.get(k, ()):
            self.sims[s.component].set_parameters({s.variable: s.value}, self.start + k * self.h)

    def finished(self, status: str, **extra: object) -> None:
        pass
