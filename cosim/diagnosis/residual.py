"""The gap's features as one vector per set of recordings (a `Residual`), their whitening
by the replicas' scatter, and what a residual says: J, G, the features that carry it.

Pure: no simulation here. Preconditions: residuals compared with each other share keys
(`residual(..., keys)` puts a run on the nominal's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from cosim.diagnosis.thresholds import THRESHOLDS
from cosim.gap.metric import Gap


@dataclass
class Residual:
    """The gap features of every fitting (or held-out) recording, in one vector."""

    keys: list[tuple]
    values: np.ndarray
    weights: np.ndarray

    def total(self) -> float:
        """The gap metric G (weighted RMS of the features)."""
        return float(math.sqrt(np.sum(self.weights * self.values ** 2) / np.sum(self.weights)))

    def chi(self, white: np.ndarray) -> float:
        """J: the mean square of the features in units of their replicate-seed scatter
        (about 1 for two rides that differ only in noise)."""
        return float(np.mean(white * self.values ** 2))


def whitening(floors: list[Residual], tolerance: list[Residual] | None = None,
              least_scatter: dict | None = None, default: float | None = None) -> np.ndarray:
    """1 / scatter^2 per feature. The noise part: the scatter of a feature's kind (recording,
    channel, measure; pooled over phases and bands) between runs that differ only in their
    noise seed, at least `least_scatter` (two replicas may agree by chance on one
    feature; its key "channel/measure", else the channel, else the measure). The
    tolerance part, per feature: its RMS change between the nominal run and runs with the
    tolerances jittered (the same noise), added in quadrature."""
    least_scatter = THRESHOLDS.min_scatter if least_scatter is None else least_scatter
    default = THRESHOLDS.default_scatter if default is None else default
    keys = floors[0].keys
    kinds: dict[tuple, list[int]] = {}
    for i, k in enumerate(keys):
        kinds.setdefault(feature_kind(k), []).append(i)
    both = np.concatenate([f.values[None, :] for f in floors])
    scale = np.empty(len(keys))
    for kind, idx in kinds.items():
        least = least_scatter.get(f"{kind[1]}/{kind[2]}") or least_scatter.get(kind[1]) or \
            least_scatter.get(kind[2].rstrip("0123456789"), default)
        scale[idx] = max(float(np.sqrt(np.mean(both[:, idx] ** 2))), least)
    if tolerance:
        tol = np.concatenate([f.values[None, :] for f in tolerance])
        scale = np.sqrt(scale ** 2 + np.mean(tol ** 2, axis=0))
    return 1.0 / scale ** 2


def feature_kind(key: tuple) -> tuple:
    """The kind a feature's noise scatter is pooled over: recording, channel, measure; the
    travel bands per octave (their width in bins, so their scatter, grows with frequency)."""
    measure = key[3].split("_")[0]
    if measure == "travel":
        measure += str(int(math.log2(float(key[3][7:].split("/")[0]))))
    return key[0], key[1], measure


def floor_of(noise: list[Residual], tol: list[Residual], white: np.ndarray
              ) -> tuple[float, float]:
    """J and G of a null recording: the noise replicas' and the tolerance replicas' parts,
    added (J) and added in quadrature (G)."""
    j = float(np.mean([f.chi(white) for f in noise]))
    g2 = float(np.mean([f.total() ** 2 for f in noise]))
    if tol:
        j += float(np.mean([f.chi(white) for f in tol]))
        g2 += float(np.mean([f.total() ** 2 for f in tol]))
    return j, math.sqrt(g2)


def residual(gaps: list[Gap], labels: list[str], keys: list[tuple] | None = None,
             fill: np.ndarray | None = None) -> Residual:
    vals, ws, ks = [], [], []
    for g, lab in zip(gaps, labels):
        for k, v in g.features.items():
            ks.append((lab, *k))
            vals.append(v)
            ws.append(g.weights[k])
    r = Residual(ks, np.array(vals), np.array(ws))
    return r if keys is None else on_keys(r, keys, fill)


def on_keys(r: Residual, keys: list[tuple], fill: np.ndarray | None = None) -> Residual:
    """The residual on another's keys; a feature this run lacks takes its value in `fill`
    (the reference's: a run that loses a feature does not explain it), else 0."""
    index = {k: i for i, k in enumerate(r.keys)}
    vals = np.array([r.values[index[k]] if k in index else (0.0 if fill is None else
                                                             fill[j])
                     for j, k in enumerate(keys)])
    ws = np.array([r.weights[index[k]] if k in index else 0.0 for k in keys])
    return Residual(list(keys), vals, ws)


def best_scale(r0: np.ndarray, d: np.ndarray, w: np.ndarray, lo: float, hi: float) -> float:
    """The a in [lo, hi] minimising the weighted |r0 + a d|^2."""
    den = float(np.sum(w * d * d))
    if den <= 0:
        return 0.0
    return float(np.clip(-np.sum(w * r0 * d) / den, lo, hi))


def left_z(before: Residual, after: Residual, white: np.ndarray) -> float:
    """The largest feature a candidate leaves, in scatters, among those it moved by a
    scatter or more: where it acts but does not explain (a feature it leaves as it was is a
    gap elsewhere, reported with the verdict, not held against it)."""
    za = np.sqrt(white) * np.abs(after.values)
    moved = np.abs(np.sqrt(white) * (after.values - before.values)) >= 1.0
    return float(za[moved].max()) if moved.any() else 0.0


def where(r: Residual, white: np.ndarray, n: int = 5) -> list[dict]:
    """The features that carry the most of J, with their value and z (in scatters)."""
    share = white * r.values ** 2
    total = float(share.sum()) or 1.0
    idx = np.argsort(-share)[:n]
    return [{"where": list(r.keys[i]), "value": float(r.values[i]),
             "z": float(np.sqrt(white[i]) * abs(r.values[i])), "share": float(share[i] / total)}
            for i in idx]
