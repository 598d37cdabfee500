"""ISO 2631-1 frequency weightings Wk (vertical) and Wd (horizontal), as digital filters.

Built from the standard's analogue definitions (Annex A): band limiting (2nd-order high pass
at f1, low pass at f2, Q = 1/sqrt 2), acceleration-velocity transition Ht and upward step Hs:
    Hh = s² / (s² + w1 s / Q1 + w1²)          Hl = w2² / (s² + w2 s / Q1 + w2²)
    Ht = (1 + s / w3) / (1 + s / (Q4 w4) + s² / w4²)
    Hs = (1 + s / (Q5 w5) + s² / w5²) / (1 + s / (Q6 w6) + s² / w6²) * (w5 / w6)²

`weight` applies it in the frequency domain: the signal (its mean removed, zero-padded so
the filter's response dies out before it wraps) is multiplied by the analogue H(j 2 pi f) at
every FFT bin, magnitude and phase, so the weighting is the standard's at every frequency up
to Nyquist and at any sample rate (a phone's 100 Hz included): the analogue filter applied
to the band-limited signal the samples stand for (an impulse, which has content up to
Nyquist, shows a small precursor: at 100 Hz Wk is still 0.25 at Nyquist). The bilinear
transform (`sos`, kept for comparison) bends the response near Nyquist: Wk at 256 Hz was
25 % low at 80 Hz, at 100 Hz 23 % high at 31.5 Hz, even pre-warped.
"""

from __future__ import annotations

import numpy as np
from scipy.signal import bilinear_zpk, zpk2sos

# (f1, f2, f3, f4, Q4, f5, Q5, f6, Q6): ISO 2631-1 Table A.2
PARAMETERS = {
    "Wk": (0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91),
    "Wd": (0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None),
}
_Q1 = 1.0 / np.sqrt(2.0)


def analog_response(name: str, f: np.ndarray) -> np.ndarray:
    """|H(j 2 pi f)| of the analogue weighting."""
    return np.abs(analog_h(name, f))


def analog_h(name: str, f: np.ndarray) -> np.ndarray:
    """H(j 2 pi f) of the analogue weighting (complex)."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = PARAMETERS[name]
    s = 2j * np.pi * np.asarray(f, float)
    w = 2 * np.pi
    h = s ** 2 / (s ** 2 + w * f1 * s / _Q1 + (w * f1) ** 2)
    h = h * (w * f2) ** 2 / (s ** 2 + w * f2 * s / _Q1 + (w * f2) ** 2)
    h = h * (1 + s / (w * f3)) / (1 + s / (q4 * w * f4) + s ** 2 / (w * f4) ** 2)
    if f5 is not None:
        h = h * (1 + s / (q5 * w * f5) + s ** 2 / (w * f5) ** 2) \
            / (1 + s / (q6 * w * f6) + s ** 2 / (w * f6) ** 2) * (f5 / f6) ** 2
    return h


def _pair(f0: float, q: float, fs: float) -> np.ndarray:
    """Roots of s² + w s / q + w² with w pre-warped so the digital corner lands on f0."""
    w = 2 * fs * np.tan(np.pi * f0 / fs)
    return np.roots([1.0, w / q, w * w])


def sos(name: str, fs: float) -> np.ndarray:
    """Second-order sections of the digital weighting at sample rate fs. Below 2.5 f2 (a
    phone's 100 Hz) the upper band limit is left out: the signal holds nothing above it."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6 = PARAMETERS[name]
    band_limit = f2 < fs / 2.5
    warp = lambda f0: 2 * fs * np.tan(np.pi * f0 / fs)  # noqa: E731
    zeros = [0.0, 0.0, -warp(f3)]
    poles = list(_pair(f1, _Q1, fs)) + list(_pair(f4, q4, fs))
    if band_limit:
        poles += list(_pair(f2, _Q1, fs))
    if f5 is not None:
        zeros += list(_pair(f5, q5, fs))
        poles += list(_pair(f6, q6, fs))
    z, p, _ = bilinear_zpk(np.array(zeros), np.array(poles), 1.0, fs)
    if not band_limit:  # without the low pass the bilinear map adds zeros at -1: drop them
        z = z[np.abs(z + 1) > 1e-9]
    sections = zpk2sos(z, p, 1.0)
    # set the gain where the analogue response is flat enough to compare: 5 Hz (Wk), 1 Hz (Wd)
    from scipy.signal import sosfreqz

    f_ref = 5.0 if name == "Wk" else 1.0
    _, h = sosfreqz(sections, worN=[f_ref], fs=fs)
    sections[0, :3] *= analog_response(name, np.array([f_ref]))[0] / abs(h[0])
    return sections


SETTLE_S = 20.0  # s of zero padding: the 0.4 Hz band limit (Q 0.71) decays as
# exp(-1.78 t): below 1e-15 of its peak after 20 s, so nothing wraps round into the start


def weight(x: np.ndarray, name: str, fs: float) -> np.ndarray:
    """Apply the weighting (causal, as a ride analyser does), in the frequency domain."""
    x = np.asarray(x, float)
    n = len(x)
    if n == 0:
        return x.copy()
    from scipy.fft import irfft, next_fast_len, rfft, rfftfreq

    m = next_fast_len(n + int(SETTLE_S * fs), real=True)
    spectrum = rfft(x - np.mean(x), m)
    spectrum *= analog_h(name, rfftfreq(m, 1.0 / fs))
    return irfft(spectrum, m)[:n]
