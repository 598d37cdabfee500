"""Whether the nominal model leaves a gap: the features tested jointly and in groups, so a gap
in a few features is not averaged away by hundreds of quiet ones.

A group's statistic is the sum of its features' squares in units of their scatter. Under the
null (the recording is the model with other noise and parameters within their tolerances)
the features of a group are correlated: the tolerance draws move them together (a heavier
car moves the motor torque's level in every phase). The group's null is taken as the sum of
squares of correlated unit normals, S ~ c chi2(nu) with the first two moments of the exact
one (Satterthwaite): c = tr(R^2) / tr(R), nu = tr(R)^2 / tr(R^2), R the features'
correlation, the noise part diagonal and the tolerance part the draws' outer products. The
groups, in four families: every feature of a recording together; a channel; a channel in one
phase; one measure of a channel across the phases (a mode at one frequency lifts its band in
every phase); and, with several recordings, a channel and a measure over all of them. Each
group's p is compared with `false_alarm` divided by the number of groups looked at
(Bonferroni: the chance that any group of a null recording passes is at most `false_alarm`).

A measure over several rides (the torque's levels going down and coming back) is tested by
its Mahalanobis distance instead, S = z' R^-1 z ~ chi2(n): the tolerances move it in a few
patterns (a heavier car lifts every level of both rides alike), and a gap across those
patterns (a friction the model lacks: the levels one way going down, the other coming up)
stands out of them, where the sum of squares would count it as one more tolerance. A
roller preload of 2 mm gave the levels' group p = 4e-10 (the sum of squares: 0.014, not
significant among 422 groups); a null recording's, 0.0014 (seed 3789008, cases 07, 11).
R's noise share is at least `NOISE_SHARE_FLOOR`: four draws span the tolerances' patterns
only so far.

Pure: no simulation. Preconditions: the residual, the whitening and the tolerance draws
share keys (`nominal.nominal` makes them so); `joined` puts the fitting and the held-out
recordings' into one, draw by draw.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.stats import chi2

from cosim.diagnosis.residual import Residual

NOISE_SHARE_FLOOR = 0.05  # of a feature's variance, in R of a Mahalanobis test: a direction
# the four tolerance draws do not span keeps at least this (a level's noise share is 0.2-0.4)


@dataclass(frozen=True)
class Test:
    """One group's test: its family and key, its features, S, its null's c and nu, p."""

    family: str
    group: tuple
    n: int
    s: float
    c: float
    nu: float
    p: float

    def row(self) -> dict:
        return {"family": self.family, "group": list(self.group), "features": self.n,
                "sum_z2": self.s, "c": self.c, "nu": self.nu, "p": self.p}


def families(keys: list[tuple]) -> dict[tuple, list[int]]:
    """(family, group) -> the indices of its features; a key is (recording, channel, phase,
    measure); a measure's family joins its phases (`band_3.16Hz`, `p2p`, `level` ...); with
    two recordings or more, a channel and a channel's measure over all of them too (the
    tolerance draws are one elevator's, the same in every ride: a friction the model lacks
    moves the torque's level one way going down and the other going up, across what a mass
    within its tolerance moves alike in both)."""
    out: dict[tuple, list[int]] = {}
    several = len({k[0] for k in keys}) > 1
    for i, (rec, channel, phase, measure) in enumerate(keys):
        groups = [("recording", rec), ("channel", rec, channel),
                  ("phase", rec, channel, phase), ("measure", rec, channel, measure)]
        if several:
            groups += [("rides", channel), ("rides", channel, measure)]
        for group in groups:
            out.setdefault(group, []).append(i)
    return out


def channel_of(test: Test) -> str | None:
    """The channel a group (`families`) is of: a channel, one of its phases or measures, a
    channel over several rides; None for a whole recording's group."""
    if test.family in ("channel", "phase", "measure"):
        return test.group[1]
    if test.family == "rides":
        return test.group[0]
    return None


def group_test(z: np.ndarray, tol_white: np.ndarray, noise_share: np.ndarray) -> tuple:
    """S, c, nu and p of one group: z its features in scatters; tol_white (draws x n) the
    tolerance draws' changes in the same units; noise_share the noise's share of each
    feature's variance (1 - the draws' mean square)."""
    s = float(np.sum(z ** 2))
    k = tol_white.shape[0]
    if k:  # R = diag(noise share) + T'T / k, its trace n (each feature's variance 1)
        gram = tol_white @ tol_white.T / k  # k x k: tr(R^2) without forming n x n
        tr_r2 = float(np.sum(noise_share ** 2) + 2 * np.sum(
            noise_share * np.sum(tol_white ** 2, axis=0) / k) + np.sum(gram ** 2))
    else:
        tr_r2 = float(np.sum(noise_share ** 2))
    tr_r = float(len(z))
    c, nu = tr_r2 / tr_r, tr_r ** 2 / tr_r2
    return s, c, nu, float(chi2.sf(s / c, nu))


def mahalanobis(z: np.ndarray, tol_white: np.ndarray, noise_share: np.ndarray) -> tuple:
    """S, c = 1, nu = n and p of a group by its Mahalanobis distance, R = diag(noise share,
    at least NOISE_SHARE_FLOOR) + T'T / k."""
    k = max(tol_white.shape[0], 1)
    r = np.diag(np.maximum(noise_share, NOISE_SHARE_FLOOR)) + tol_white.T @ tol_white / k
    s = float(z @ np.linalg.solve(r, z))
    return s, 1.0, float(len(z)), float(chi2.sf(s, len(z)))


def every_group(r: Residual, white: np.ndarray, tol: list[Residual]) -> list[Test]:
    """Every group's test of a residual (`families`), in scatters of `white`: a measure
    over several rides by its Mahalanobis distance, the others by their sum of squares."""
    root = np.sqrt(white)
    z = root * r.values
    t = np.array([d.values for d in tol]).reshape(len(tol), len(z)) * root[None, :]
    noise = np.clip(1.0 - np.mean(t ** 2, axis=0), 0.0, 1.0) if len(tol) else np.ones(len(z))
    out = []
    for (family, *group), idx in families(r.keys).items():
        test = mahalanobis if family == "rides" and len(group) == 2 else group_test
        s, c, nu, p = test(z[idx], t[:, idx], noise[idx])
        out.append(Test(family, tuple(group), len(idx), s, c, nu, p))
    return out


def joined(parts: list[tuple[Residual, np.ndarray, list[Residual]]]
           ) -> tuple[Residual, np.ndarray, list[Residual]]:
    """Residuals, whitenings and tolerance draws of several sets of recordings as one (the
    draws k of each are one draw of the elevator's parameters)."""
    keys = [k for r, _, _ in parts for k in r.keys]
    values = np.concatenate([r.values for r, _, _ in parts])
    weights = np.concatenate([r.weights for r, _, _ in parts])
    white = np.concatenate([w for _, w, _ in parts])
    draws = min(len(t) for _, _, t in parts)
    tol = [Residual(keys, np.concatenate([t[k].values for _, _, t in parts]), weights)
           for k in range(draws)]
    return Residual(keys, values, weights), white, tol


def group_shrink(before: Test, after: list[Test]) -> float:
    """How far a candidate closes the gap where the nominal's significant group lay: 1 -
    the group's excess over its null mean (S - c nu) after it, over the excess before (1:
    back to what noise and tolerances give; 0 or less: no closer)."""
    same = next((x for x in after if (x.family, x.group) == (before.family, before.group)),
                None)
    if same is None:
        return float("nan")
    excess = before.s - before.c * before.nu
    return 1.0 - max(same.s - same.c * same.nu, 0.0) / excess if excess > 0 else float("nan")


def strongest(found: list[Test], false_alarm: float) -> tuple[bool, Test | None]:
    """Whether any group passes `false_alarm` / (the groups looked at), and the group with
    the least p."""
    if not found:
        return False, None
    best = min(found, key=lambda x: x.p)
    return best.p * len(found) < false_alarm, best
