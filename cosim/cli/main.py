"""The `cosim` command line. Exit codes: 0 ok, 1 a problem in the input or the run, 2 usage,
130 / 143 interrupted by SIGINT / SIGTERM (what the run recorded up to then is kept)."""

from __future__ import annotations

import argparse
import math
import os
import sys
import traceback
import zipfile
from pathlib import Path

from cosim.cli.commands import (
    cmd_analyze,
    cmd_build,
    cmd_check,
    cmd_dataset,
    cmd_diagnose,
    cmd_effects,
    cmd_export_fmu,
    cmd_export_ssp,
    cmd_gap,
    cmd_gap_benchmark,
    cmd_graph,
    cmd_import_ssp,
    cmd_info,
    cmd_run,
    cmd_study,
    cmd_thesis_check,
)
from cosim.errors import CosimError, Interrupted, SpecError
from cosim.master.plan import CheckError


def _positive_time(text: str) -> float:
    """A stop time, a rate: a finite number above 0 (argparse names the option)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not math.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"{text}: valid is a finite number above 0")
    return value


def _count(text: str) -> int:
    """A seed, a number of workers: a whole number >= 0."""
    try:
        value = int(text)
    except ValueError:
        value = -1
    if value < 0:
        raise argparse.ArgumentTypeError(f"{text}: valid is a whole number >= 0")
    return value


# help for the options and arguments the commands share; (command, dest) where one differs
HELP = {
    "spec": "a system spec (YAML)",
    "set": "override a value: component.parameter=value or constants.name=value (repeatable)",
    "out": "the output folder (made if missing)",
    "no_figures": "no figures (then matplotlib is not needed)",
    "no_progress": "no progress line",
    "workers": "simulations run in parallel (processes)",
    "scheduler": "a running Dask scheduler's address (default: a local cluster)",
    "build_dir": "where the FMUs go (default: $COSIM_BUILD_DIR, a checkout's build/, or "
                 "~/.cache/elevator-cosim/build)",
    "sources": "FMU sources (.py); default: the ones cosim ships",
    "target": "an FMU (.fmu) or a spec",
    "inputs": "one ride, or two to compare: a results CSV or a measured recording",
    "study": "a study file (YAML)",
    "ssp": "an SSP 1.0 package (.ssp)",
    ("graph", "out"): "the drawing: FILE.png or FILE.dot",
}


def _help_for_all(p: argparse.ArgumentParser) -> None:
    """Every option and argument says what it is (`HELP` where a command gives none)."""
    for action in p._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                for a in sub._actions:
                    if a.help is None and not isinstance(a, argparse._HelpAction):
                        a.help = HELP.get((name, a.dest), HELP.get(a.dest))


def _study_options(p: argparse.ArgumentParser) -> argparse.ArgumentParser:
    """What `study` and `dataset` share: the study, its folder, where it runs."""
    p.add_argument("study")
    p.add_argument("--out", required=True, help="study folder (finished variants are kept)")
    p.add_argument("--workers", type=_count, default=None, help="local worker processes "
                   "(default: one per core)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="a running Dask scheduler, e.g. tcp://10.0.0.5:8786 (default: a "
                        "local cluster)")
    p.add_argument("--no-progress", action="store_true")
    p.add_argument("--tls-ca-file", default=None, metavar="PEM",
                   help="with --scheduler tls://...: the CA that signed the scheduler's and "
                        "workers' certificates")
    p.add_argument("--tls-cert", default=None, metavar="PEM", help="this client's certificate")
    p.add_argument("--tls-key", default=None, metavar="PEM", help="this client's private key")
    p.add_argument("--worker-wait", type=_positive_time, default=60.0, metavar="S",
                   help="seconds to wait for a worker to join --scheduler (default 60)")
    return p


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="cosim", description=__doc__)
    p.add_argument("--debug", action="store_true",
                   help="print the traceback of an error too (a bug always prints one)")
    sub = p.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="build fmus_src/*.py (or the given sources) into FMUs")
    b.add_argument("sources", nargs="*")
    b.add_argument("--build-dir", type=Path, default=None)
    b.add_argument("--force", action="store_true", help="rebuild even if up to date")
    b.set_defaults(fn=cmd_build)
    c = sub.add_parser("check", help="check a spec without running it")
    c.add_argument("spec")
    c.add_argument("--set", action="append", default=[], metavar="C.P=V")
    c.set_defaults(fn=cmd_check)
    r = sub.add_parser("run", help="run a spec")
    r.add_argument("spec")
    r.add_argument("--out", default=None, help="results CSV (default results/NAME.csv)")
    r.add_argument("--stop-time", type=_positive_time, default=None, metavar="S",
                   help="end the run at S seconds (default: the spec's experiment.stop)")
    r.add_argument("--set", action="append", default=[], metavar="C.P=V",
                   help="override a parameter, e.g. --set car.load=630")
    r.add_argument("--seed", type=_count, default=None, metavar="N",
                   help="the experiment seed (default: the spec's experiment.seed)")
    r.add_argument("--recording", default=None, metavar="OUT.csv",
                   help="also write the car's sensor as a measured recording (with sidecar)")
    r.add_argument("--rate", type=_positive_time, default=1000.0,
                   help="recording sample rate, Hz")
    r.add_argument("--gravity", action="store_true", help="recording: include gravity on z")
    r.add_argument("--sensor-noise", type=float, default=0.0, metavar="PSD",
                   help="recording: white sensor noise, one-sided PSD in (m/s²)²/Hz")
    r.add_argument("--quantum", type=float, default=0.0,
                   help="recording: quantisation step, m/s²")
    r.set_defaults(fn=cmd_run)
    i = sub.add_parser("info", help="variables of an FMU, or the plan of a spec")
    i.add_argument("target")
    i.set_defaults(fn=cmd_info)
    a = sub.add_parser("analyze", help="ride quality of a results file or a measured ride "
                                       "(two: compared)")
    a.add_argument("inputs", nargs="+")
    a.add_argument("--spec", default=None, help="the system spec, for expected lines and "
                                                "landings")
    a.add_argument("--out", required=True, help="output folder")
    a.add_argument("--no-figures", action="store_true")
    a.set_defaults(fn=cmd_analyze)
    ef = sub.add_parser("effects", help="the catalogue of unmodelled effects")
    ef.add_argument("--catalogue", default=None, metavar="FILE",
                    help="an effects catalogue (default: the one cosim ships)")
    ef.set_defaults(fn=cmd_effects)
    gp = sub.add_parser("gap", help="where a measured ride and the model disagree")
    gp.add_argument("--spec", required=True)
    gp.add_argument("--measured", required=True, action="append",
                    help="a recording; give two (up and down, or two speeds) to tell events "
                         "locked to the shaft from events locked to time")
    gp.add_argument("--out", required=True)
    gp.add_argument("--set", action="append", default=[], metavar="C.P=V")
    gp.add_argument("--no-figures", action="store_true")
    gp.set_defaults(fn=cmd_gap)
    tc = sub.add_parser("thesis-check", help="the thesis' checkable figures beside ours "
                                             "(runs the load cases and the line rides)")
    tc.add_argument("--out", required=True, help="output folder (finished runs are reused)")
    tc.add_argument("--no-figures", action="store_true")
    tc.set_defaults(fn=cmd_thesis_check)
    st = _study_options(sub.add_parser("study", help="run a study's variants on Dask "
                                                     "(resumable)"))
    st.add_argument("--no-figures", action="store_true")
    st.set_defaults(fn=cmd_study)
    ds = _study_options(sub.add_parser("dataset", help="run a labelled fault dataset and "
                                                       "score a baseline classifier on "
                                                       "held-out seed groups"))
    ds.set_defaults(fn=cmd_dataset)
    es = sub.add_parser("export-ssp", help="a spec as an SSP 1.0 package (.ssp) for other "
                                           "tools (libcosim, OMSimulator)")
    es.add_argument("spec")
    es.add_argument("out", help="OUT.ssp")
    es.add_argument("--set", action="append", default=[], metavar="C.P=V")
    es.add_argument("--stop-time", type=_positive_time, default=None, metavar="S",
                    help="the SSP's stop time (default: the spec's)")
    es.set_defaults(fn=cmd_export_ssp)
    ef = sub.add_parser("export-fmu", help="the whole co-simulation as one FMI 2.0 "
                                           "co-simulation FMU")
    ef.add_argument("spec")
    ef.add_argument("out", help="OUT.fmu")
    ef.add_argument("--input", action="append", default=[], metavar="C.V",
                    help="an unconnected input as a top-level input (default: all)")
    ef.add_argument("--output", action="append", default=[], metavar="C.V",
                    help="a real output as a top-level output (default: those recorded)")
    ef.add_argument("--set", action="append", default=[], metavar="C.P=V")
    ef.set_defaults(fn=cmd_export_fmu)
    dg = sub.add_parser("diagnose", help="which unmodelled effect opens the gap to measured "
                                         "rides, and how far adding it closes it")
    dg.add_argument("--spec", required=True)
    dg.add_argument("--measured", nargs="+", required=True, help="the fitting recording(s)")
    dg.add_argument("--holdout", nargs="*", default=[], help="recordings the fit does not "
                    "see (none: the second part of each ride)")
    dg.add_argument("--out", required=True)
    dg.add_argument("--set", action="append", default=[], metavar="C.P=V")
    dg.add_argument("--workers", type=_count, default=2)
    dg.add_argument("--exclude", action="append", default=[], metavar="EFFECT",
                    help="leave an effect of the catalogue out")
    dg.add_argument("--no-figures", action="store_true")
    dg.add_argument("--keep-runs", action="store_true",
                    help="also write every simulated ride to DIR/runs/ (CSV and sidecar)")
    dg.set_defaults(fn=cmd_diagnose)
    gb = sub.add_parser("gap-benchmark", help="the diagnosis scored on recordings of a truth "
                                              "model whose effects are withheld")
    gb.add_argument("--out", required=True, help="resumable: a rerun goes on where it stopped")
    gb.add_argument("--cases", type=int, default=None, help="the first N cases (default all)")
    gb.add_argument("--seed", type=_count, default=None, help="default: a fresh one (kept in "
                    "DIR for a resume)")
    gb.add_argument("--workers", type=_count, default=2)
    gb.add_argument("--only", nargs="*", default=[], metavar="CASE",
                    help="cases whose id starts with these")
    gb.add_argument("--truth", default=None, help="the truth's folder (default "
                    "benchmarks/truth)")
    gb.add_argument("--rescore", action="store_true", help="score finished cases again "
                    "from their diagnosis")
    gb.add_argument("--sweep", action="store_true", help="no run: the finished cases' "
                    "verdicts again with each decision threshold at 0.8 and 1.2 x "
                    "(DIR/sweep.md)")
    gb.set_defaults(fn=cmd_gap_benchmark)
    ip = sub.add_parser("import-ssp", help="an SSP 1.0 package read back into a spec")
    ip.add_argument("ssp")
    ip.add_argument("out", help="OUT.yaml (the FMUs go into OUT_fmus/)")
    ip.set_defaults(fn=cmd_import_ssp)
    g = sub.add_parser("graph", help="draw the connection graph (.png or .dot)")
    g.add_argument("spec")
    g.add_argument("--out", required=True)
    g.set_defaults(fn=cmd_graph)
    _help_for_all(p)
    return p


def main(argv: list[str] | None = None, watch: bool = False) -> int:
    """Run one command. A user error (bad spec, file, recording, option: `UserError`), a
    run that failed (`RunError`), a file the system refused (OSError) or a broken archive
    print one clear line and return 1 (`--debug`: with the traceback); anything else is a
    bug and raises, traceback and all. `watch`: `cosim run` runs in a child this process
    watches (`cosim.cli.watch`), where the OS can fork."""
    args = parser().parse_args(argv)
    # a line out is a line written, even into a file: no buffered line is left for a forked
    # child to write again when it exits, nor lost if this process is killed
    if hasattr(sys.stdout, "reconfigure"):
        sys.stdout.reconfigure(line_buffering=True)
    if watch and args.fn is cmd_run and hasattr(os, "fork"):
        from cosim.cli.watch import watched

        return watched(lambda: _command(args))
    return _command(args)


def _command(args: argparse.Namespace) -> int:
    try:
        return args.fn(args)
    except (SpecError, CheckError) as exc:
        problems = exc.problems
        print(f"error: {len(problems)} problem{'s' if len(problems) > 1 else ''} in the spec:",
              file=sys.stderr)
        for line in problems:
            print(f"  {line}", file=sys.stderr)
        return _failed(args)
    except Interrupted as exc:  # the run's results up to then are kept
        print(f"{exc}; what it recorded is kept", file=sys.stderr)
        return 128 + exc.signum
    except KeyboardInterrupt:
        print("interrupted (SIGINT)", file=sys.stderr)
        return 130
    except (CosimError, OSError, zipfile.BadZipFile) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return _failed(args)


def _failed(args: argparse.Namespace) -> int:
    if getattr(args, "debug", False):
        traceback.print_exc()
    return 1


def run_and_exit() -> None:
    """The console script: main(), the extracted FMU folders removed, and a normal exit
    (the FMU front's exit handler keeps pythonfmu's teardown from aborting: see
    cosim/fmi/c/fmi2_python_shim.c)."""
    from cosim.fmi.unzip import clear

    try:
        code = main(watch=True)
    finally:
        clear()
    sys.exit(code)


if __name__ == "__main__":
    run_and_exit()
