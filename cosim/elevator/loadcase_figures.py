"""Figures of the load cases like the thesis' Fig. 50-53 (matplotlib, written as PNG)."""

from __future__ import annotations

from pathlib import Path

from cosim.elevator.loadcases import buffer_run
from cosim.elevator.loadcases import sampled_column as _col
from cosim.master.results import Results
from cosim.rides.figures import _plt
from cosim.rides.signal import G_MG


def loadcase_figures(results: dict[str, Results], out: Path) -> list[Path]:
    """fig50_sag_bounce.png, fig51_car_buffer_velocities.png, fig52_car_buffer_force.png,
    fig53_cwt_buffer.png in out; the runs present decide which."""
    plt = _plt()
    written = []
    if "sag_bounce" in results:
        r = results["sag_bounce"]
        fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        t, x = _col(r, "car.position")
        a.plot(t, 1e3 * (x - x[0]))
        a.set_ylabel("car floor vs landing (mm)")
        t, z = _col(r, "car.acc_z")
        b.plot(t, z / G_MG, lw=0.6)
        b.set_ylabel("acc_z (mg)")
        b.set_xlabel("time (s)")
        fig.suptitle("Sag and bounce: 89 kg in at 5 s, out at 15 s (like Fig. 50)")
        written.append(_save(plt, fig, out / "fig50_sag_bounce.png"))
    pads = [k for k in ("car_buffer_1pad_0kg", "car_buffer_2pads_0kg") if k in results]
    if pads:
        fig, axes = plt.subplots(len(pads), 1, figsize=(8, 3.2 * len(pads)), squeeze=False)
        for ax, name in zip(axes[:, 0], pads):
            r = results[name]
            for col, label in (("car.velocity", "car (m/s)"),
                               ("hoisting.cwt_velocity", "counterweight (m/s)"),
                               ("hoisting.sheave_speed", "sheave (rad/s)")):
                ax.plot(*_col(r, col), label=label, lw=0.8)
            ax.set_title(name.replace("_", " "))
            ax.legend(fontsize=8)
            _around_impact(ax, r, "car")
        axes[-1, 0].set_xlabel("time (s)")
        fig.suptitle("Car buffer run: velocities (like Fig. 51)")
        written.append(_save(plt, fig, out / "fig51_car_buffer_velocities.png"))
    loads = [k for k in ("car_buffer_2pads_0kg", "car_buffer_2pads_630kg") if k in results]
    if loads:
        fig, ax = plt.subplots(figsize=(8, 4))
        for name in loads:
            ax.plot(*_col(results[name], "safety.car_buffer_force"), label=name[-5:])
        _around_impact(ax, results[loads[0]], "car")
        ax.set_xlabel("time (s)")
        ax.set_ylabel("car buffer force, compression (N)")
        ax.legend()
        fig.suptitle("Car buffer force at 0 and 630 kg (like Fig. 52)")
        written.append(_save(plt, fig, out / "fig52_car_buffer_force.png"))
    cwt = [k for k in ("cwt_buffer_0kg", "cwt_buffer_630kg") if k in results]
    if cwt:
        fig, (a, b) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
        for name in cwt:
            a.plot(*_col(results[name], "hoisting.cwt_velocity"), label=name[-5:])
            b.plot(*_col(results[name], "safety.cwt_buffer_force"), label=name[-5:])
        _around_impact(a, results[cwt[0]], "cwt")
        a.set_ylabel("counterweight velocity (m/s)")
        b.set_ylabel("buffer force (N)")
        b.set_xlabel("time (s)")
        a.legend()
        fig.suptitle("Counterweight buffer run at 0 and 630 kg (like Fig. 53)")
        written.append(_save(plt, fig, out / "fig53_cwt_buffer.png"))
    return written


def _around_impact(ax, res: Results, buffer: str) -> None:
    t0 = buffer_run(res, buffer)["impact_s"]
    ax.set_xlim(t0 - 1.0, t0 + 2.5)


def _save(plt, fig, path: Path) -> Path:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
