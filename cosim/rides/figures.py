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


_ISO_KEYS = {"acc_x": "horizontal_x", "acc_y": "horizontal_y", "acc_z": "vertical_z"}


def _velocity(ride: Ride) -> np.ndarray:
    if ride.has("velocity"):
        return ride["velocity"]
    from cosim.rides.analysis import kinematics

    return kinematics(ride)["velocity"]  # integrated, as the analysis does


def time_signals(rides: list[tuple[str, Ride, dict]], out: Path) -> Path:
    """Accelerations (thesis filter, and the ISO weighting of the first ride, lighter), the
    velocity; phases shaded with a legend; the thesis maximum at constant speed (dashed line)
    and the ISO 18738 maximum in its zone (triangle, the zone as a bar under the trace)."""
    plt = _plt()
    from matplotlib.patches import Patch

    fig, axes = plt.subplots(4, 1, figsize=(12, 11), sharex=True)
    for k, (label, ride, m) in enumerate(rides):
        if k == 0:
            for ax in axes:
                for phase, (a, b) in m["phases_s"].items():
                    if phase in _PHASE_COLOURS:
                        ax.axvspan(a, b, color=_PHASE_COLOURS[phase], alpha=0.6, lw=0)
        for ax, axis in zip(axes[:3], AXES):
            y = filtered(ride, axis, "thesis") / G_MG
            ax.plot(ride.t, y, lw=0.6, color=f"C{k}", label=f"{label} (thesis filter)",
                    alpha=0.9 if k == 0 else 0.7)
            if k == 0:
                ax.plot(ride.t, filtered(ride, axis, "iso18738") / G_MG, lw=0.5,
                        color="0.35", alpha=0.6, label=f"{label} (ISO weighted)")
            pp = m["vibration"]["thesis"][axis].get("constant_speed")
            if pp:
                ax.axvline(pp["max_p2p_time_s"], color=f"C{k}", ls="--", lw=0.8)
                ax.annotate(f"thesis max p2p {pp['max_p2p_mg']:.1f} mg",
                            (pp["max_p2p_time_s"], 0), xytext=(5, 5 + 12 * k),
                            textcoords="offset points", fontsize=8, color=f"C{k}")
            iso = m.get("iso18738", {}).get(_ISO_KEYS[axis])
            zones = m.get("iso18738", {}).get("zones_s", {})
            zone = zones.get("motion") if axis != "acc_z" else zones.get(
                "vertical_vibration", zones.get("constant_speed"))
            if iso and zone:
                lo = ax.get_ylim()[0]
                ax.plot(zone, [lo, lo], color=f"C{k}", lw=3, alpha=0.5, solid_capstyle="butt")
                ax.plot([iso["max_time_s"]], [lo], marker="^", color=f"C{k}", ms=8)
                ax.annotate(f"ISO 18738 max {iso['max_mg']:.1f} mg, A95 {iso['a95_mg']:.1f}",
                            (iso["max_time_s"], lo), xytext=(6, 4 + 12 * k),
                            textcoords="offset points", fontsize=8, color=f"C{k}")
            ax.set_ylabel(f"{axis} [mg]")
        axes[3].plot(ride.t, _velocity(ride), lw=0.9, color=f"C{k}", label=f"{label}"
                     + ("" if ride.has("velocity") else " (integrated)"))
    axes[0].set_title("Accelerations: thesis filter (12 Hz lateral, 80 Hz vertical) and ISO "
                      "2631-1 weighting\nbars: the ISO 18738 zones (x, y: the motion; z: "
                      "constant speed), triangles: their maxima", fontsize=10)
    axes[3].set_ylabel("velocity [m/s]")
    axes[3].set_xlabel("time [s]")
    for ax in axes:
        ax.grid(alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="upper right")
    shown = [ph for ph in _PHASE_COLOURS if ph in rides[0][2]["phases_s"]]
    fig.legend([Patch(color=_PHASE_COLOURS[ph], alpha=0.6) for ph in shown],
               [ph.replace("_", " ") for ph in shown], loc="lower center", ncol=len(shown),
               fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.03, 1, 1))
    path = out / "time_signals.png"
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def spectra(rides: list[tuple[str, Ride, dict]], out: Path) -> Path:
    """Welch PSDs on a log frequency axis; the largest peaks labelled with their frequency
    (and the line they match), the lines the spec predicts dotted and named."""
    plt = _plt()
    fig, axes = plt.subplots(3, 1, figsize=(12, 10), sharex=True)
    lo_f = 0.5
    for k, (label, _, m) in enumerate(rides):
        sp = m["spectra"]
        for ax, axis in zip(axes, AXES):
            if axis not in sp.get("axes", {}):
                continue
            a = sp["axes"][axis]
            f, p = np.array(a["frequency_hz"]), np.array(a["psd_m2_s4_hz"])
            if p.max() <= 0:  # a channel that is zero
                continue
            keep = f >= lo_f
            ax.loglog(f[keep], p[keep], lw=0.8, color=f"C{k}", label=label)
            top = sorted(a["peaks"], key=lambda pk: -pk["psd_m2_s4_hz"])[:4]
            for pk in top:
                if pk["frequency_hz"] < lo_f:
                    continue
                text = f"{pk['frequency_hz']:.2f} Hz" + (f" ({pk['line']})" if "line" in pk
                                                         else "")
                ax.annotate(text, (pk["frequency_hz"], pk["psd_m2_s4_hz"]), fontsize=7,
                            color=f"C{k}", xytext=(4, -10 - 9 * k), textcoords="offset points",
                            annotation_clip=True, clip_on=True)
            ax.set_ylabel(f"{axis} PSD [(m/s²)²/Hz]")
        if k == 0:
            nyquist = rides[0][1].fs / 2
            for name, f in sp.get("expected_lines_hz", {}).items():
                if not lo_f <= f <= nyquist:
                    continue  # a line the recording's rate cannot show
                for ax in axes:
                    ax.axvline(f, color="grey", lw=0.6, ls=":")
                    ax.annotate(name, (f, 0.03), xycoords=("data", "axes fraction"),
                                fontsize=6, rotation=90, va="bottom", ha="right", color="0.3")
    axes[0].set_title("Welch PSD over the constant-speed window (log axes); dotted: lines the "
                      "spec predicts")
    axes[2].set_xlabel("frequency [Hz]")
    for ax in axes:
        ax.grid(alpha=0.3, which="both")
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7, loc="lower left")
        ax.set_xlim(lo_f, rides[0][1].fs / 2)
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
    mesh = ax.pcolormesh(t, f, 10 * np.log10(s + 1e-16), shading="auto", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label="PSD [dB re (m/s²)²/Hz]", pad=0.01)
    ax.set_ylim(0, min(150.0, ride.fs / 2))
    ax.set_xlabel("time [s]")
    ax.set_ylabel("frequency [Hz]")
    ax.set_title("Spectrogram of acc_z [dB re (m/s²)²/Hz]")
    fig.tight_layout()
    path = out / name
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
