"""The `cosim` commands, one function each: parsed arguments in, an exit code out (errors
raise; `cosim.cli.main` turns them into one line)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from cosim.errors import UserError
from cosim.fmi.build import build, build_all
from cosim.fmi.description import load_fmu_info, resolve
from cosim.master.plan import Plan
from cosim.spec.load import parse_sets


def _progress(fraction: float) -> None:
    sys.stderr.write(f"\r  {100 * fraction:5.1f} %")
    sys.stderr.flush()


def cmd_build(args: argparse.Namespace) -> int:
    results = (build([Path(s) for s in args.sources], args.build_dir, args.force)
               if args.sources else build_all(build_dir=args.build_dir, force=args.force))
    for r in results:
        print(f"{'built' if r.built else 'up to date'}: {r.fmu}")
    return 0


def _plan(args: argparse.Namespace) -> Plan:
    from cosim.master.run import prepare

    return prepare(args.spec, overrides=getattr(args, "set", None),
                   stop_time=getattr(args, "stop_time", None), seed=getattr(args, "seed", None))


def _describe_plan(plan: Plan) -> list[str]:
    exp = plan.spec.experiment
    lines = [f"system {plan.spec.name}: {len(plan.infos)} components, {len(plan.links)} "
             f"connections; {exp.algorithm}, base step {exp.step:g} s, "
             f"{plan.n_ticks} ticks to {exp.stop:g} s"]
    for i, stage in enumerate(plan.stages, 1):
        kind = "loop (iterated)" if len(stage) > 1 else ""
        comps = ", ".join(f"{c} every {plan.decimation[c] * exp.step:g} s "
                          f"({plan.infos[c].path.name})" for c in stage)
        lines.append(f"  stage {i}: {comps} {kind}".rstrip())
    for link in plan.links:
        conv = ""
        if (link.gain, link.offset) != (1.0, 0.0):
            conv = f"  (x {link.gain:g} {'+' if link.offset >= 0 else '-'} {abs(link.offset):g})"
        lines.append(f"  {link.spec}{conv}")
    return lines


def cmd_check(args: argparse.Namespace) -> int:
    from cosim.master.matching import match_report

    plan = _plan(args)
    for line in _describe_plan(plan) + match_report(plan):
        print(line)
    for comp, name, start in plan.unconnected:
        print(f"  unconnected input {comp}.{name} keeps its start value {start!r}")
    for note in plan.notes:
        print(f"  note: {note}")
    print("ok: no problems found")
    return 0


def cmd_run(args: argparse.Namespace) -> int:
    from cosim.master.run import simulate

    plan = _plan(args)
    show = _progress if sys.stderr.isatty() else None
    result = simulate(plan, args.out, progress=show)
    if show:
        sys.stderr.write("\r")
    exp = plan.spec.experiment
    span = exp.stop - exp.start
    print(f"{plan.spec.name}: {plan.n_ticks} steps of {exp.step:g} s ({span:g} s simulated) "
          f"in {result.wall_time:.2f} s wall, {span / result.wall_time:.1f}x real time")
    if result.ended:
        print(f"ended by component {result.ended['ended_by']!r} at "
              f"t = {result.ended['ended_at_s']:g} s (it asked to terminate)")
    print(f"results: {result.csv} ({len(plan.columns)} columns), sidecar {result.sidecar}")
    if args.recording:
        from cosim.rides.synthetic import write_recording

        rec = write_recording(result.csv, Path(args.recording), rate=args.rate,
                              gravity_included=args.gravity, noise_psd=args.sensor_noise,
                              quantum=args.quantum, seed=plan.spec.experiment.seed,
                              spec=plan.spec)
        print(f"recording: {rec} ({args.rate:g} Hz, gravity "
              f"{'included' if args.gravity else 'removed'}), sidecar {rec.with_suffix('.yaml')}")
    summary = _ride_summary(plan, result.csv)
    if summary is not None:
        from cosim.rides.signal import summary_lines

        for line in summary_lines(summary):
            print(line)
    return 0


def _ride_summary(plan: Plan, csv: Path):
    """The ride summary, where the system has the elevator's car (and controller) outputs."""
    import numpy as np

    from cosim.master.results import read_results
    from cosim.rides.signal import ride_summary
    from cosim.spec.rides import landings_of

    res = read_results(csv)
    names = ("car.position", "car.velocity", "car.acc_z")
    if not all(n in res.columns for n in names):
        return None
    rows = ~np.isnan(res["car.acc_z"])
    pos = res["car.position"][rows]
    if rows.sum() < 1000 or np.ptp(pos) < 0.1:  # not a ride: standstill or a short test
        return None
    return ride_summary(res.time[rows], *(res[n][rows] for n in names),
                        landings=landings_of(plan.spec))


def cmd_info(args: argparse.Namespace) -> int:
    target = Path(args.target)
    if target.suffix in (".yaml", ".yml"):
        args.spec = target
        for line in _describe_plan(_plan(args)):
            print(line)
        return 0
    info = load_fmu_info(resolve(target))
    md = info.md
    print(f"{target.name}: {md.modelName} (FMI {md.fmiVersion} co-simulation, "
          f"generated by {md.generationTool}); can roll back: {info.can_roll_back}")
    print(f"  {'variable':28} {'causality':12} {'type':8} {'unit':10} {'start':>12}  depends on")
    for v in info.variables.values():
        deps = info.dependencies.get(v.name, "")
        deps = "(not declared)" if deps is None else " ".join(deps)
        unit = v.unit.name if v.unit else ""
        print(f"  {v.name:28} {v.causality:12} {v.type:8} {unit:10} {str(v.start):>12}  {deps}")
    return 0


def cmd_graph(args: argparse.Namespace) -> int:
    from cosim.master.drawing import draw_graph

    plan = _plan(args)
    draw_graph(plan, Path(args.out))
    print(f"wrote {args.out}")
    return 0


def cmd_analyze(args: argparse.Namespace) -> int:
    from cosim.rides.report import run_analysis, table

    if len(args.inputs) > 2:
        print("error: analyze takes one ride, or two to compare", file=sys.stderr)
        return 2
    metrics = run_analysis([Path(p) for p in args.inputs], Path(args.out),
                           Path(args.spec) if args.spec else None, not args.no_figures)
    for label, m in metrics["inputs"].items():
        for line in table(label, m):
            print(line)
    print(f"wrote {Path(args.out) / 'metrics.json'}" + ("" if args.no_figures else
                                                        " and figures"))
    return 0


def cmd_gap(args: argparse.Namespace) -> int:
    from cosim.gap.report import run_gaps

    result = run_gaps(Path(args.spec), [Path(m) for m in args.measured], Path(args.out),
                      parse_sets(args.set), not args.no_figures)
    print(result["summary"])
    for d in result["locking"]:
        where = (f" at {d['height_m']:.1f} m" if "height_m" in d else
                 f" at {d['time_after_start_s']:.1f} s after the start"
                 if "time_after_start_s" in d else "")
        print(f"  {d.get('axis', 'events')}: {d['verdict']}{where}")
    for w in result["warnings"]:
        print(f"  warning: {w}")
    for d in result["along_shaft_top"][:3]:
        print(f"  along the shaft: {d['axis']} at {d['height_m']:.1f} m, "
              f"ln(measured/simulated RMS) {d['log_rms_ratio']:+.2f}")
    for d in result["lines"][:5]:
        order = f", {d['order']:.2f} x f_rot" if "order" in d else ""
        print(f"  line {d['axis']} {d['frequency_hz']:.2f} Hz only in the {d['in']} ride "
              f"({d['amplitude_ratio']:.1f}x){order}")
    print(f"wrote {Path(args.out) / 'gap.json'}" + ("" if args.no_figures else
                                                    " and report.html"))
    return 0


def cmd_effects(args: argparse.Namespace) -> int:
    from cosim.diagnosis.catalogue import load_catalogue

    effects = load_catalogue(Path(args.catalogue)) if args.catalogue else load_catalogue()
    for name, e in effects.items():
        print(f"{name} [{e['status']}]: {e['what']}")
        for param, d in (e.get("parameters") or {}).items():
            print(f"    {param} [{d['unit']}]: neutral {d['neutral']}, bounds {d['bounds']}")
        print(f"    signature: {e['signature']}")
        print(f"    observability: {e['observability']}")
        for other, why in (e.get("confusable") or {}).items():
            print(f"    confusable with {other}: {why}")
    return 0


def cmd_thesis_check(args: argparse.Namespace) -> int:
    from cosim.elevator.thesis_check import summary, thesis_check

    rows = thesis_check(Path(args.out), figures=not args.no_figures)
    print(summary(rows))
    print(f"wrote {Path(args.out) / 'thesis_check.json'} and thesis_check.md")
    return 0


def _security(args: argparse.Namespace):
    """TLS for a scheduler of one's own (`distributed.security.Security`), or None."""
    files = (args.tls_ca_file, args.tls_cert, args.tls_key)
    if not any(files):
        return None
    if not all(files):
        raise UserError("--tls-ca-file, --tls-cert and --tls-key go together (valid: all "
                        "three PEM files, or none)")
    missing = [f for f in files if not Path(f).is_file()]
    if missing:
        raise UserError(f"{missing[0]}: no such file (a PEM file for TLS)")
    from distributed.security import Security

    return Security(tls_ca_file=args.tls_ca_file, tls_client_cert=args.tls_cert,
                    tls_client_key=args.tls_key, require_encryption=True)


def cmd_study(args: argparse.Namespace) -> int:
    from cosim.studies.runner import run_study

    m = run_study(args.study, Path(args.out), args.workers, args.scheduler,
                  progress=not args.no_progress, figures=not args.no_figures,
                  security=_security(args), worker_wait=args.worker_wait)
    print(f"{m['study']}: {m['ok']} of {m['variants']} variants ok, {len(m['failed'])} "
          f"failed; this run {m['ran_now']} in {m['last_run_wall_s']:.1f} s")
    for vid in m["failed"][:10]:
        print(f"  failed: {vid} (see {Path(args.out) / 'variants' / (vid + '.json')})")
    print(f"wrote {Path(args.out) / 'results.parquet'}, results.csv, manifest.json")
    return 0 if not m["failed"] else 1


def cmd_dataset(args: argparse.Namespace) -> int:
    from cosim.studies.dataset import classify
    from cosim.studies.runner import run_study

    m = run_study(args.study, Path(args.out), args.workers, args.scheduler,
                  progress=not args.no_progress, figures=False, security=_security(args),
                  worker_wait=args.worker_wait)
    print(f"{m['study']}: {m['ok']} of {m['variants']} labelled runs ok, "
          f"{len(m['failed'])} failed")
    r = classify(Path(args.out))
    print(f"baseline classifier: {r['runs']} runs, seed groups held out in turn, accuracy "
          f"{r['accuracy']:.2f}")
    for label, rec in r["recall"].items():
        print(f"  {label:24s} recall {rec:.2f}")
    print(f"wrote {Path(args.out) / 'results.parquet'}, classifier.md, confusion.png")
    return 0


def cmd_export_ssp(args: argparse.Namespace) -> int:
    from cosim.exchange.ssp import export_ssp

    plan = _plan(args)
    out = export_ssp(plan, Path(args.out))
    print(f"wrote {out} (SystemStructure.ssd, {len(plan.infos)} components with their FMUs "
          "and .ssv)")
    coarse = [c for c, d in plan.decimation.items() if d > 1]
    if coarse:
        print(f"note: {', '.join(coarse)} step more coarsely than the base step: libcosim "
              "reads that (osp:StepSizeHint); OMSimulator refuses annotations in a component "
              "and cannot open this package")
    return 0


def cmd_export_fmu(args: argparse.Namespace) -> int:
    from cosim.exchange.export_fmu import export_fmu

    out = export_fmu(args.spec, Path(args.out), args.input or None, args.output or None,
                     args.set)
    print(f"wrote {out}: the co-simulation as one FMI 2.0 co-simulation FMU (check it: "
          f"cosim info {out})")
    return 0


def cmd_diagnose(args: argparse.Namespace) -> int:
    from cosim.diagnosis.report import run_diagnose

    result = run_diagnose(Path(args.spec), [Path(m) for m in args.measured],
                          [Path(h) for h in args.holdout], Path(args.out), parse_sets(args.set),
                          args.workers, args.exclude, figures=not args.no_figures,
                          keep_runs=args.keep_runs)
    print(result.summary)
    print(f"wrote {Path(args.out) / 'diagnosis.json'} and report.html")
    return 0


def cmd_gap_benchmark(args: argparse.Namespace) -> int:
    from cosim.benchmark.gap_benchmark import TRUTH_DIR, gap_benchmark

    if args.sweep:
        from cosim.benchmark.sweep import sweep

        sweep(Path(args.out), Path(args.truth) if args.truth else None)
        print(f"wrote {Path(args.out) / 'sweep.md'} and sweep.json")
        return 0
    gap_benchmark(Path(args.out), args.cases, args.seed, args.workers,
                  Path(args.truth) if args.truth else TRUTH_DIR, args.only or None,
                  rescore=args.rescore)
    print(f"wrote {Path(args.out) / 'benchmark.json'} and benchmark.md")
    return 0


def cmd_import_ssp(args: argparse.Namespace) -> int:
    from cosim.exchange.ssp_import import import_ssp

    out = import_ssp(Path(args.ssp), Path(args.out))
    print(f"wrote {out} and {out.with_name(out.stem + '_fmus')}/ (check it: cosim check {out})")
    return 0
