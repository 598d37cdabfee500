"""Generate guide-rail misalignment profiles like the thesis' lab rails (thesis 3.2, 4.1).

The measured profiles are proprietary; these are synthetic, seeded and documented. Each rail
(left, right) and axis (x: back-to-front, y: between the rails) is built from 5 m segments:
- the bracket positions at the joints, a random walk (each joint 0.35 of the scale from the
  last: rails are aligned bracket by bracket),
- a straight segment between its two brackets, with a bow (half sine, random amplitude and
  sign) and a small step where it meets the next segment (the joint offset),
- fine waviness (white noise low-passed to wavelengths above 0.3 m).
Left and right share part of their shape (plumb lines, a common installation): per axis a
common profile and one of each rail's own are mixed with a weight chosen so that the
left/right average has the peak-to-peak the thesis' scaling implies (0.7 mm / 0.4 = 1.75 mm
in y, 0.75 mm / 0.7 = 1.07 mm in x). Each rail is then scaled so that its maximum
peak-to-peak over the 32 m is the lab's: 1.97 mm in y, 1.46 mm in x (facts). Heights are
rail heights above the lowest landing's floor level. Beyond 32 m the car mirrors and
repeats the profile, as the thesis did.

`--spectrum fra` draws each profile instead as a Gaussian field with the shape of the US
FRA track-alignment spectrum, S(W) ~ Wc^2 / (W^2 (W^2 + Wc^2)), Wc = 0.8245 rad/m: W^-2
for waves longer than 7.6 m, W^-4 for shorter ones (the same mixing and scaling follow).
`--align-length L` takes out waves longer than L (plumb-line alignment bracket by bracket,
a fourth-order high-pass). Not the nominal profile: an experiment for issue #23's lateral
speed trends (docs/studies.md); lab_rails.csv is the default spectrum's.

    python system_specs/rails/generate_rails.py [--seed 2021] [--out lab_rails.csv]
                                                [--spectrum fra [--align-length 10]]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

LENGTH, DZ, SEGMENT = 32.0, 0.005, 5.0
TARGET_P2P_MM = {"x": 1.46, "y": 1.97}
AVERAGE_P2P_MM = {"x": 0.75 / 0.7, "y": 0.7 / 0.4}


def profile(rng: np.random.Generator, z: np.ndarray) -> np.ndarray:
    joints = np.arange(0.0, LENGTH + SEGMENT, SEGMENT)
    brackets = np.cumsum(rng.normal(0.0, 0.35, len(joints)))
    y = np.interp(z, joints, brackets)
    seg = np.minimum((z // SEGMENT).astype(int), len(joints) - 2)
    u = (z - joints[seg]) / SEGMENT
    bow = rng.normal(0.0, 0.25, len(joints))
    y += bow[seg] * np.sin(np.pi * u)
    step = rng.normal(0.0, 0.12, len(joints))  # where a segment meets the next
    y += np.concatenate(([0.0], np.cumsum(step[:-1])))[seg]
    wav = rng.normal(0.0, 1.0, len(z))
    kernel = np.hanning(int(0.3 / DZ))
    y += 0.03 * np.convolve(wav, kernel / kernel.sum() * 6, mode="same")
    return (y - y.mean()) / np.std(y)


FRA_WC = 0.8245  # rad/m: the FRA alignment spectrum's corner (7.6 m)


def profile_fra(rng: np.random.Generator, z: np.ndarray, align: float | None = None
                ) -> np.ndarray:
    """A Gaussian profile with the FRA alignment spectrum's shape (unit sd), its waves
    longer than `align` (m) taken out by a fourth-order high-pass."""
    w = 2 * np.pi * np.fft.rfftfreq(len(z), z[1] - z[0])
    s = np.zeros_like(w)
    s[1:] = FRA_WC ** 2 / (w[1:] ** 2 * (w[1:] ** 2 + FRA_WC ** 2))
    if align:
        s *= w ** 4 / (w ** 4 + (2 * np.pi / align) ** 4)
    y = np.fft.irfft((rng.normal(size=len(w)) + 1j * rng.normal(size=len(w))) * np.sqrt(s),
                     len(z))
    return (y - y.mean()) / np.std(y)


def pair(rng: np.random.Generator, z: np.ndarray, axis: str, draw=profile
         ) -> tuple[np.ndarray, np.ndarray]:
    """Left and right profiles of one axis, mixed to the target average peak-to-peak."""
    common, left, right = draw(rng, z), draw(rng, z), draw(rng, z)

    def mix(w):
        sides = [np.sqrt(w) * common + np.sqrt(1 - w) * own for own in (left, right)]
        sides = [s * TARGET_P2P_MM[axis] / np.ptp(s) for s in sides]
        return sides, np.ptp(0.5 * (sides[0] + sides[1]))

    lo, hi = 0.0, 1.0
    for _ in range(40):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if mix(mid)[1] < AVERAGE_P2P_MM[axis] else (lo, mid)
    return tuple(mix(0.5 * (lo + hi))[0])


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--seed", type=int, default=2021)
    ap.add_argument("--out", default=str(Path(__file__).with_name("lab_rails.csv")))
    ap.add_argument("--spectrum", choices=("segments", "fra"), default="segments")
    ap.add_argument("--align-length", type=float, default=None, metavar="M")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    z = np.round(np.arange(0.0, LENGTH + DZ / 2, DZ), 6)
    draw = profile if args.spectrum == "segments" else \
        (lambda g, h: profile_fra(g, h, args.align_length))
    pairs = {axis: pair(rng, z, axis, draw) for axis in ("x", "y")}
    cols = {f"{side}_{axis}_mm": pairs[axis][k] for k, side in enumerate(("left", "right"))
            for axis in ("x", "y")}
    avg = {a: 0.5 * (cols[f"left_{a}_mm"] + cols[f"right_{a}_mm"]) for a in "xy"}
    with open(args.out, "w", encoding="utf-8") as f:
        how = "" if args.spectrum == "segments" else " --spectrum fra" + (
            f" --align-length {args.align_length:g}" if args.align_length else "")
        f.write(f"# synthetic guide-rail misalignment, generate_rails.py --seed {args.seed}"
                f"{how}\n")
        f.write("# max p2p per rail (mm): " + ", ".join(
            f"{k[:-3]} {np.ptp(v):.2f}" for k, v in cols.items()) + "\n")
        f.write("# left/right average max p2p (mm): " + ", ".join(
            f"{a} {np.ptp(v):.2f}" for a, v in avg.items()) + "\n")
        f.write("height_m," + ",".join(cols) + "\n")
        for i, h in enumerate(z):
            f.write(f"{h:.3f}," + ",".join(f"{cols[c][i]:.5f}" for c in cols) + "\n")
    print(f"wrote {args.out}: {len(z)} heights; average p2p x {np.ptp(avg['x']):.2f} mm, "
          f"y {np.ptp(avg['y']):.2f} mm")


if __name__ == "__main__":
    main()
