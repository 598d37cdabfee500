"""`cosim dataset`: a labelled fault dataset (a study with `variants: dataset`) and a
baseline classifier that shows the data carries the faults' signatures.

Features per run: band RMS per axis at constant speed, p2p per axis and phase, the statics
(lateral means at standstill, motor torque at constant speed) and the conditions a real
elevator knows (load from its weighing device, speed, direction); and the motor torque's
residual against a linear model of the healthy training runs' torque (in the load), times
the direction: friction opposes the motion, so it shows there with one
sign in up and down runs, where the load's own torque, hundreds of times larger, hides it.
A random forest (scikit-learn) is trained on the runs of three seed groups and scored on the
fourth (the groups are the runs' seeds modulo 4, so no noise realisation is on both sides),
each group held out in turn; the report pools the held-out predictions into one confusion
matrix and each class's recall, and gives each fold's accuracy.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from cosim.errors import UserError

FEATURE_PREFIXES = ("band_", "p2p_", "stat_")
CONDITIONS = ("param constants.load", "param constants.speed")


TORQUE = "stat_torque_constant_speed_N_m"


def features(table, healthy_train: np.ndarray) -> tuple[np.ndarray, list[str]]:
    """Feature matrix and names; healthy_train marks the runs the torque model is fitted on."""
    cols = [c for c in table.columns if c.startswith(FEATURE_PREFIXES)]
    cols += [c for c in CONDITIONS if c in table.columns]
    x = table[cols].apply(lambda s: s.astype(float)).to_numpy()
    direction = np.where(table["direction"] == "up", 1.0, -1.0)
    extra, names = [direction], ["direction"]
    if TORQUE in table.columns and all(c in table.columns for c in CONDITIONS):
        load = table[CONDITIONS[0]].astype(float).to_numpy()
        # the static torque: linear in the load, the same up and down (speed and direction
        # terms would let a condition missing from the healthy runs extrapolate wildly)
        a = np.column_stack([np.ones(len(table)), load])
        y = table[TORQUE].astype(float).to_numpy()
        fit = healthy_train & np.isfinite(y)
        if fit.sum() > a.shape[1]:
            coef = np.linalg.lstsq(a[fit], y[fit], rcond=None)[0]
            extra.append((y - a @ coef) * direction)
            names.append("torque residual x direction")
    x = np.column_stack([x, *extra])
    med = np.nanmedian(x, axis=0)
    x = np.where(np.isfinite(x), x, np.where(np.isfinite(med), med, 0.0))
    return x, cols + names


def classify(out: Path, held_out_groups: tuple[int, ...] | None = None, seed: int = 0
             ) -> dict:
    """Score the baseline classifier on held-out seed groups (default: each of the 4 in turn,
    pooled); write DIR/classifier.json, DIR/classifier.md and DIR/confusion.png."""
    import pandas as pd
    try:
        from sklearn.ensemble import RandomForestClassifier
        from sklearn.metrics import confusion_matrix, recall_score
    except ImportError:
        raise UserError("the baseline classifier needs scikit-learn: pip install "
                         "'elevator-cosim[studies]'") from None
    table = pd.read_parquet(out / "results.parquet")
    table = table[(table["status"] == "ok") & (table["label"] != "")]
    y = table["label"].to_numpy()
    groups = table["seed"].to_numpy() % 4
    folds = ([tuple(int(g) for g in held_out_groups)] if held_out_groups
             else [(int(g),) for g in sorted(set(groups))])
    truth, pred, accuracy, importance = [], [], {}, None
    for fold in folds:
        test = np.isin(groups, fold)
        if test.all() or not test.any():
            raise UserError(f"held-out seed groups {fold} leave no training or no test runs")
        x, names = features(table, (~test) & (y == "healthy"))
        clf = RandomForestClassifier(n_estimators=400, random_state=seed, n_jobs=1)
        clf.fit(x[~test], y[~test])
        p = clf.predict(x[test])
        truth += list(y[test])
        pred += list(p)
        accuracy[str(list(fold))] = float(np.mean(p == y[test]))
        imp = clf.feature_importances_
        importance = imp if importance is None else importance + imp
    labels = sorted(set(y))
    effect = effect_to_noise(*features(table, y == "healthy"), y)
    cm = confusion_matrix(truth, pred, labels=labels)
    recall = recall_score(truth, pred, labels=labels, average=None, zero_division=0)
    order = np.argsort(importance)[::-1][:10]
    report = {"classes": labels, "runs": int(len(y)), "folds": [list(f) for f in folds],
              "accuracy": float(np.mean(np.array(truth) == np.array(pred))),
              "fold_accuracy": accuracy,
              "recall": {lab: float(r) for lab, r in zip(labels, recall)},
              "confusion": cm.tolist(), "effect_to_noise": effect,
              "top_features": [[names[i], float(importance[i] / len(folds))] for i in order]}
    (out / "classifier.json").write_text(json.dumps(report, indent=1), encoding="utf-8")
    lines = [f"# Baseline classifier: {report['runs']} runs, seed groups held out in turn "
             f"({len(folds)} folds, pooled)", "",
             f"accuracy {report['accuracy']:.2f}; per fold: "
             + ", ".join(f"{k} {v:.2f}" for k, v in accuracy.items()), "",
             "| true \\ predicted | " + " | ".join(labels) + " | recall |",
             "|---" * (len(labels) + 2) + "|"]
    lines += [f"| {lab} | " + " | ".join(str(v) for v in row) + f" | {r:.2f} |"
              for lab, row, r in zip(labels, cm, recall)]
    lines += ["", "effect to noise (the class's most separating feature; its weakest run): "
              + ", ".join(f"{k} {v['feature']} {v['weakest_run']:.1f}x" for k, v in
                          effect.items())]
    lines += ["", "most used features: " + ", ".join(n for n, _ in report["top_features"])]
    (out / "classifier.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    _confusion_figure(cm, labels, out / "confusion.png")
    return report


def effect_to_noise(x: np.ndarray, names: list[str], y: np.ndarray) -> dict:
    """Per fault class: the feature whose class mean lies farthest from the healthy runs'
    (in healthy standard deviations, the run-to-run noise), and the weakest run's distance
    on it."""
    healthy = x[y == "healthy"]
    mu, sd = healthy.mean(axis=0), healthy.std(axis=0, ddof=1)
    ok = sd > 1e-12
    out = {}
    for label in sorted(set(y) - {"healthy"}):
        z = np.abs(x[y == label][:, ok] - mu[ok]) / sd[ok]
        best = int(np.argmax(np.median(z, axis=0)))
        out[label] = {"feature": str(np.array(names)[ok][best]), "median_run": float(
            np.median(z[:, best])), "weakest_run": float(z[:, best].min())}
    return out


def _confusion_figure(cm: np.ndarray, labels: list[str], path: Path) -> None:
    try:
        from cosim.rides.figures import _plt

        plt = _plt()
    except ValueError:
        return
    fig, ax = plt.subplots(figsize=(1.1 * len(labels) + 2, 1.0 * len(labels) + 1.5))
    ax.imshow(cm, cmap="Blues")
    ax.set_xticks(range(len(labels)), labels, rotation=45, ha="right", fontsize=8)
    ax.set_yticks(range(len(labels)), labels, fontsize=8)
    for i in range(len(labels)):
        for j in range(len(labels)):
            ax.text(j, i, str(cm[i, j]), ha="center", va="center", fontsize=8)
    ax.set_xlabel("predicted")
    ax.set_ylabel("true")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
