"""Precision-recall figures of a scored test set (thesis section 4.6 / SPEC 8)."""
import numpy as np


def pr_curve(scores, labels):
    """Precision and recall at every threshold, from the highest score down."""
    scores = np.asarray(scores, dtype=np.float64).ravel()
    labels = np.asarray(labels).ravel().astype(bool)
    order = np.argsort(-scores, kind="stable")
    tp = np.cumsum(labels[order])
    fp = np.cumsum(~labels[order])
    positives = max(int(labels.sum()), 1)
    precision = tp / np.maximum(tp + fp, 1)
    recall = tp / positives
    return precision, recall, scores[order]


def recall_at_precision(precision, recall, target):
    ok = precision >= target
    return float(recall[ok].max()) if ok.any() else 0.0


def precision_at_recall(precision, recall, target):
    ok = recall >= target
    return float(precision[ok].max()) if ok.any() else 0.0


def summary(scores, labels, threshold=0.5):
    precision, recall, _ = pr_curve(scores, labels)
    labels = np.asarray(labels).ravel().astype(bool)
    predicted = np.asarray(scores).ravel() >= threshold
    return {
        "count": int(labels.size),
        "positives": int(labels.sum()),
        "accuracy": float((predicted == labels).mean()) if labels.size else 0.0,
        "recall_at_90_precision": recall_at_precision(precision, recall, 0.90),
        "recall_at_99_precision": recall_at_precision(precision, recall, 0.99),
        "precision_at_30_recall": precision_at_recall(precision, recall, 0.30),
        "average_precision": float(np.sum(np.diff(np.concatenate([[0.0], recall])) * precision)) if labels.size else 0.0,
    }
