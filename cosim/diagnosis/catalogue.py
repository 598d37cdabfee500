"""The catalogue of unmodelled effects (`system_specs/effects.yaml`), read and checked."""

from __future__ import annotations

from pathlib import Path

from cosim.spec.yamlsrc import YamlError, load_yaml, plain

CATALOGUE = Path(__file__).resolve().parents[2] / "system_specs" / "effects.yaml"
_KEYS = {"what", "status", "parameters", "signature", "observability", "confusable"}
STATUS = ("in the FMUs", "to build")
RIDES = ("normal ride", "buffer run", "emergency stop", "brake test")  # `rides:`, optional


def load_catalogue(path: Path = CATALOGUE) -> dict[str, dict]:
    """Effects by name; every problem (file, line, key) at once."""
    try:
        data = load_yaml(path)
    except YamlError as exc:
        raise ValueError(str(exc)) from None
    if not isinstance(data, dict) or not isinstance(data.get("effects"), dict):
        raise ValueError(f"{path}: expected a mapping with `effects:`")
    problems = []
    effects = data["effects"]
    for name, e in effects.items():
        where = effects.where(name)
        if not isinstance(e, dict):
            problems.append(f"{where}: effects.{name}: expected a mapping")
            continue
        missing = _KEYS - set(e)
        if missing:
            problems.append(f"{where}: effects.{name}: missing {', '.join(sorted(missing))}")
        if e.get("status") not in STATUS:
            problems.append(f"{where}: effects.{name}.status: {e.get('status')!r} (valid: "
                            f"{', '.join(STATUS)})")
        bad = [r for r in e.get("rides") or RIDES if r not in RIDES]
        if bad:
            problems.append(f"{where}: effects.{name}.rides: {bad} (valid: "
                            f"{', '.join(RIDES)}; left out: all of them)")
        for other in e.get("confusable") or {}:
            if other not in effects and other != "guide_shoe_stiffness":
                problems.append(f"{where}: effects.{name}.confusable: no effect {other!r}")
    if problems:
        raise ValueError("\n".join(problems))
    return plain(effects)


def load_tolerances(path: Path = CATALOGUE) -> dict[str, float]:
    """The nominal model's parameter tolerances (relative, 1 sd) by spec parameter."""
    data = plain(load_yaml(path)).get("tolerances") or {}
    bad = [f"{path}: tolerances.{k}: {v!r} (valid: a number in (0, 0.5), a relative sd)"
           for k, v in data.items() if not isinstance(v, (int, float)) or not 0 < v < 0.5]
    if bad:
        raise ValueError("\n".join(bad))
    return {k: float(v) for k, v in data.items()}
