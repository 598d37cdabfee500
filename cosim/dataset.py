"""`cosim dataset`: a labelled fault dataset (a study with `variants: dataset`) and a
baseline classifier that shows the data carries the faults' signatures.

Features per run: band RMS per axis at constant speed, p2p per axis and phase, the statics
(lateral means at standstill, motor torque at constant speed) and the conditions a real
elevator knows (load from its weighing device, speed, direction). A random forest
(scikit-learn) is trained on the runs of some seed groups and scored on the others (the
groups are the runs' seeds modulo 4, so no noise realisation is on both sides); the report
has the confusion matrix and each class's recall on the held-out runs.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

FEATURE_PREFIXES = ("band_", "p2p_", "stat_")
CONDITIONS = ("param constants.load", "param constants.speed")


def features(table) -> tuple[np.ndarray, list[str]]:
    cols = [c for c in table.columns if c.startswith(FEATURE_PREFIXES)]
    cols += [c for c in CONDITIONS if c in table.columns]
    x = table[cols].apply(lambda s: s.astype(float)).to_numpy()
    x = np.column_stack([x, np.where(table["direction"] == "up", 1.0, -1.0)])
    med = np.nanmedian(x, axis=0)
    x = np.where(np.isfinite(x), x, np.where(np.isfinite(med), med, 0.0))
    return x, cols + ["direction"]


def classify(out: Path, held_out_groups: tuple[int, ...] = (0,), seed: int = 0) -> dict:
    """Train on the seed groups not held out, score on the held-out ones; write
    DIR/classifier.json, DIR/classifier.md and DIR/confusion.png."""
    import pandas as pd
    try:
        from sklearn.ensemble import RandomForestClassifier
        from sklearn.metrics import confusion_matrix, recall_score
    except ImportError:
        raise ValueError("the baseline classifier needs scikit-learn: pip install "
                         "'elevator-cosim[studies]'") from None
    table = pd.read_parquet(out / "results.parquet")
    table = table[(table["status"] == "ok") & (table["label"] != "")]
    x, names = features(table)
    y = table["label"].to_numpy()
    groups = table["seed"].to_numpy() % 4
    test = np.isin(groups, held_out_groups)
    if test.all() or not test.any():
        raise ValueError(f"held-out seed groups {held_out_groups} leave no training or no "
                         "test runs")
    clf = RandomForestClassifier(n_estimators=400, random_state=seed, n_jobs=1)
    clf.fit(x[~test], y[~test])
    pred = clf.predict(x[test])
    labels = sorted(set(y))
    cm = confusion_matrix(y[test], pred, labels=labels)
    recall = recall_score(y[test], pred, labels=labels, average=None, zero_division=0)
    order = np.argsort(clf.feature_importances_)[::-1][:10]
    report = {"classes": labels, "train_runs": int((~test).sum()),
              "test_runs": int(test.sum()), "held_out_seed_groups": list(held_out_groups),
              "accuracy": float(np.mean(pred == y[test])),
              "recall": {lab: float(r) for lab, r in zip(labels, recall)},
              "confusion": cm.tolist(),
              "top_features": [[names[i], float(clf.feature_importances_[i])] for i in order]}
    (out / "classifier.json").write_text(json.dumps(report, indent=1), encoding="utf-8")
    lines = [f"# Baseline classifier: {report['train_runs']} training runs, "
             f"{report['test_runs']} held out (seed groups {list(held_out_groups)})", "",
             f"accuracy {report['accuracy']:.2f}", "",
             "| true \\ predicted | " + " | ".join(labels) + " | recall |",
             "|---" * (len(labels) + 2) + "|"]
    lines += [f"| {lab} | " + " | ".join(str(v) for v in row) + f" | {r:.2f} |"
              for lab, row, r in zip(labels, cm, recall)]
    (out / "classifier.md").write_text("\n".join(lines) + "\n", encoding="utf-8")
    _confusion_figure(cm, labels, out / "confusion.png")
    return report


def _confusion_figure(cm: np.ndarray, labels: list[str], path: Path) -> None:
    try:
        from .figures import _plt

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
