"""Figures of a ride analysis (matplotlib, PNG): time signals with the phases shaded and the
largest peak-to-peak marked, spectra with their identified lines, a spectrogram; and the same
for two rides overlaid."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from cosim.errors import UserError
from cosim.rides.analysis import AXES, filtered
from cosim.rides.recording import Ride
from cosim.rides.signal import G_MG

_PHASE_COLOURS = {"jerk_in": "#fde2c8", "constant_acceleration": "#fbc99a",
                  "jerk_out": "#fde2c8", "constant_speed": "#d9ead3", "deceleration": "#cfe2f3",
                  "levelling": "#e6d5f0"}


def _plt():
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        raise UserError("figures need matplotlib: pip install 'elevator-cosim[figures]', or "
                         "pass --no-figures") from None
    return plt


def png_base64(fig, **savefig) -> str:
    """A figure as a base64 PNG (for a self-contained page); the figure is closed."""
    import base64
    import io

    buf = io.BytesIO()
    try:
        fig.savefig(buf, format="png", **savefig)
    finally:
        _plt().close(fig)
    return base64.b64encode(buf.getvalue()).decode()


def time_signals(rides: list[tuple[str, Ride, dict]], out: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(4, 1, figsize=(12, 10), sharex=True)
    for k, (label, ride, m) in enumerate(rides):
        if k == 0:
            for ax in axes:
                for phase, (a, b) in m["phases_s"].items():
                    if phase in _PHASE_COLOURS:
                        ax.axvspan(a, b, color=_PHASE_COLOURS[phase], alpha=0.6, lw=0)
        for ax, axis in zip(axes[:3], AXES):
            y = filtered(ride, axis, "thesis") / G_MG
            ax.plot(ride.t, y, lw=0.6, label=label, alpha=0.9 if k == 0 else 0.7)
            pp = m["vibration"]["thesis"][axis].get("constant_speed")
            if pp:
                ax.axvline(pp["max_p2p_time_s"], color=f"C{k}", ls="--", lw=0.8)
                ax.annotate(f"max p2p {pp['max_p2p_mg']:.1f} mg", (pp["max_p2p_time_s"], 0),
                            xytext=(5, 5 + 12 * k), textcoords="offset points", fontsize=8,
                            color=f"C{k}")
            ax.set_ylabel(f"{axis} [mg]")
        v = ride["velocity"] if ride.has("velocity") else None
        if v is not None:
            axes[3].plot(ride.t, v, lw=0.8, label=f"{label} velocity")
    axes[0].set_title("Accelerations (thesis filter: 12 Hz lateral, 80 Hz vertical); "
                      "phases shaded, max p2p at constant speed marked")
    axes[3].set_ylabel("velocity [m/s]")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
    fig.tight_layout()
    path = out / "time_signals.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def spectra(rides: list[tuple[str, Ride, dict]], out: Path) -> Path:
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(12, 10), sharex=True)
    for k, (label, _, m) in enumerate(rides):
        sp = m["spectra"]
        for ax, axis in zip(axes, AXES):
            if axis not in sp.get("axes", {}):
                continue
            a = sp["axes"][axis]
            if max(a["psd_m2_s4_hz"]) <= 0:  # a channel that is zero (no lateral model yet)
                continue
            ax.semilogy(a["frequency_hz"], a["psd_m2_s4_hz"], lw=0.8, label=label)
            for pk in a["peaks"]:
                if "line" in pk and k == 0:
                    ax.annotate(pk["line"], (pk["frequency_hz"], pk["psd_m2_s4_hz"]),
                                fontsize=7, rotation=60, xytext=(2, 4),
                                textcoords="offset points")
            ax.set_ylabel(f"{axis} PSD [(m/s²)²/Hz]")
        if k == 0:
            for f in sp.get("expected_lines_hz", {}).values():
                for ax in axes:
                    ax.axvline(f, color="grey", lw=0.5, ls=":")
    axes[0].set_title("Welch PSD over the constant-speed window; dotted: lines the spec predicts")
    axes[2].set_xlabel("frequency [Hz]")
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
        ax.set_xlim(0, min(150.0, rides[0][1].fs / 2))
    fig.tight_layout()
    path = out / "spectra.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def spectrogram(ride: Ride, out: Path, name: str = "spectrogram.png") -> Path:
    from scipy.signal import spectrogram as sg

    plt = _plt()
    nper = int(min(len(ride.t) // 4, 2 ** int(np.log2(max(32, ride.fs)))))
    f, t, s = sg(ride["acc_z"], fs=ride.fs, nperseg=nper, noverlap=nper * 3 // 4)
    fig, ax = plt.subplots(figsize=(12, 4.5))
    ax.pcolormesh(t, f, 10 * np.log10(s + 1e-16), shading="auto", cmap="viridis")
    ax.set_ylim(0, min(150.0, ride.fs / 2))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Spectrogram of acc_z [dB re (m/s²)²/Hz]")
    fig.tight_layout()
    path = out / name
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
