"""`cosim run` from the command line runs in a forked child that the command watches: an FMU
that crashes the process in native code (a segfault, an abort) without `isolate: true`
still gets one line naming the component and the time, its results sidecar says `failed`,
and its extracted FMU folders are removed. SIGINT and SIGTERM sent to the command reach the
run, which ends as interrupted."""

from __future__ import annotations

import os
import signal
import sys
from collections.abc import Callable
from pathlib import Path

import yaml

from cosim.files import write_atomic
from cosim.fmi.unzip import clear, sweep
from cosim.master import beacon, spill


def watched(run: Callable[[], int]) -> int:
    """`run()` in a forked child; its exit code, or 1 with a message where it died."""
    page, area = beacon.open_page(), spill.open_area()
    sys.stdout.flush()
    sys.stderr.flush()
    parent = os.getpid()
    pid = os.fork()
    if pid == 0:  # the child: the run, then leave as the console script does
        _die_with(parent)
        beacon.CURRENT, spill.CURRENT = page, area
        code = 1
        try:
            code = run()
        finally:
            clear()
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(code)

    def forward(signum, frame):
        try:
            os.kill(pid, signum)
        except ProcessLookupError:
            pass
    before = {s: signal.signal(s, forward) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        while True:
            try:
                _, status = os.waitpid(pid, 0)
                break
            except InterruptedError:
                continue
    finally:
        for s, handler in before.items():
            signal.signal(s, handler)
    if not os.WIFSIGNALED(status):
        return os.waitstatus_to_exitcode(status)
    sig = signal.Signals(os.WTERMSIG(status)).name
    component, t, csv = beacon.read(page)
    sweep(pid)
    where = f"in component {component!r} at t = {t:.6g} s" if component else "before any step"
    what = f"the run's process died ({sig}) {where}"
    if csv and Path(csv).with_suffix(".yaml").is_file():
        try:  # the rows the run had computed and not yet written
            spill.rescue(area, Path(csv))
        except OSError as exc:
            what += f"; its last rows could not be appended to {csv} ({exc.strerror or exc})"
        _fix_sidecar(Path(csv).with_suffix(".yaml"), what)
    print(f"error: {what}; the rows it recorded are kept (`isolate: true` on that component "
          "runs it in a process of its own)", file=sys.stderr)
    return 1


def _die_with(parent: int) -> None:
    """The run dies with the command (Linux: PR_SET_PDEATHSIG): a `kill -9` of `cosim run`
    ends its run as it ended a run in one process, not an orphan that runs on."""
    if sys.platform.startswith("linux"):
        import ctypes

        try:
            ctypes.CDLL(None).prctl(1, int(signal.SIGKILL))  # 1: PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            pass
    if os.getppid() != parent:  # the command died before that took hold
        os._exit(1)


def _fix_sidecar(path: Path, what: str) -> None:
    """The sidecar a dead run left `running`: failed, with how."""
    try:
        meta = yaml.safe_load(path.read_text(encoding="utf-8")) or {}
    except (OSError, yaml.YAMLError):
        return
    if meta.get("status") == "running":
        meta.update(status="failed", error=what)
        write_atomic(path, yaml.safe_dump(meta, sort_keys=False))
