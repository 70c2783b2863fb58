#!/usr/bin/env python3
"""Evaluates exported Dome weight files on a run's held-out splits.

For each model, the exported native file (what Dome ships and runs) is loaded
into PyTorch and fed the encoders' raw 0..255 images of test_instances and
test_family. Written to OUT:
  metrics.json            per model and split: accuracy, recall at 90 / 99 %
                          precision, precision at 30 % recall, average precision,
                          and the PR curve (subsampled)
  pr-<split>.png          precision-recall curves of all models on that split
  summary.md              the table of the above (and, if PIPELINES.json exists,
                          the two-stage pipelines' precision and detections/s)

  /usr/bin/python3 tools/training/evaluate.py --run RUN --out RUN/eval \
      [--models lenet-15-relu,...] [--pipelines RUN/eval/pipelines.json]
The dataset of model M is RUN/data/<M without -relu>, its weights RUN/weights/M.dwt.
"""
import argparse
import json
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, ".."))

import numpy as np  # noqa: E402

import dataset  # noqa: E402
import dome_weights  # noqa: E402
import metrics  # noqa: E402
from make_golden import build_torch  # noqa: E402

SPLITS = ("test_instances", "test_family")


def load_exported(path, torch):
    model, tensors, meta = dome_weights.read(path)
    net = build_torch(model).eval()
    mods = [m for m in net if isinstance(m, (torch.nn.Conv2d, torch.nn.Linear))]
    names = [l["name"] for l in model["layers"] if l["type"] in ("conv", "fc")]
    for m, name in zip(mods, names):
        m.weight.data = torch.from_numpy(tensors[name + ".weight"].copy())
        m.bias.data = torch.from_numpy(tensors[name + ".bias"].copy())
    return net, meta


def scores_of(net, images, proposal, torch, chunk=256):
    out = []
    with torch.no_grad():
        for i in range(0, len(images), chunk):
            y = net(torch.from_numpy(images[i:i + chunk]).float())  # raw 0..255: the scale is folded in
            out.append(y.numpy() if proposal else torch.softmax(y, dim=1)[:, 1].numpy())
    return np.concatenate(out) if out else np.zeros(0)


def curve_points(precision, recall, n=200):
    if len(precision) == 0:
        return {"precision": [], "recall": []}
    idx = np.unique(np.linspace(0, len(precision) - 1, min(n, len(precision))).astype(int))
    return {"precision": [round(float(p), 5) for p in precision[idx]],
            "recall": [round(float(r), 5) for r in recall[idx]]}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--run", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--models", default="lenet-15-relu,lenet-12-relu,lenet-3-relu,lenet-4-relu,psn-196-relu")
    ap.add_argument("--pipelines", help="comma-separated JSON files written by `dome pipeline-eval` (optional)")
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    import torch
    torch.set_num_threads(args.threads)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    os.makedirs(args.out, exist_ok=True)
    results = {}
    for name in [m for m in args.models.split(",") if m]:
        weights = os.path.join(args.run, "weights", name + ".dwt")
        data = os.path.join(args.run, "data", name.replace("-relu", ""))
        if not os.path.exists(weights) or not os.path.exists(os.path.join(data, "manifest.json")):
            print("evaluate: %s: no weights or data, skipped" % name)
            continue
        net, meta = load_exported(weights, torch)
        proposal = name.startswith("psn-")
        results[name] = {"weights": weights, "dataset": data,
                         "dataset_manifest_sha256": dataset.manifest_hash(data),
                         "trained_on": meta.get("training", {}).get("train_images"), "splits": {}}
        for split in SPLITS:
            x, y = dataset.load_split(data, split)
            if len(x) == 0:
                continue
            s = scores_of(net, x, proposal, torch)
            summ = metrics.summary(s, y)
            p, r, _ = metrics.pr_curve(s, y)
            summ["pr_curve"] = curve_points(p, r)
            results[name]["splits"][split] = summ
            print("evaluate: %-14s %-15s n=%-6d pos=%-6d acc %.3f  R@90P %.3f  R@99P %.3f  P@30R %.3f  AP %.3f"
                  % (name, split, summ["count"], summ["positives"], summ["accuracy"], summ["recall_at_90_precision"],
                     summ["recall_at_99_precision"], summ["precision_at_30_recall"], summ["average_precision"]))
    pipelines = None
    for path in (args.pipelines or "").split(","):
        if path and os.path.exists(path):
            with open(path) as f:
                part = json.load(f)
            pipelines = pipelines or {"results": []}
            pipelines["results"] += part.get("results", [])
    with open(os.path.join(args.out, "metrics.json"), "w") as f:
        json.dump({"models": results, "pipelines": pipelines}, f, indent=1)

    for split in SPLITS:
        fig, ax = plt.subplots(figsize=(6, 5))
        drawn = 0
        for name, res in results.items():
            if split in res["splits"]:
                c = res["splits"][split]["pr_curve"]
                ax.plot(c["recall"], c["precision"], label="%s (AP %.2f)" % (name, res["splits"][split]["average_precision"]))
                drawn += 1
        if not drawn:
            plt.close(fig)
            continue
        ax.axhline(0.9, color="grey", lw=0.5, ls="--")
        ax.set_xlabel("recall")
        ax.set_ylabel("precision")
        ax.set_xlim(0, 1)
        ax.set_ylim(0, 1.02)
        ax.set_title("Dome models, %s (held-out %s)" % (split, "objects" if split == "test_instances" else "family"))
        ax.legend(loc="lower left", fontsize=8)
        fig.tight_layout()
        fig.savefig(os.path.join(args.out, "pr-%s.png" % split), dpi=110)
        plt.close(fig)

    lines = ["| model | split | images | positives | accuracy | recall@90%P | recall@99%P | precision@30%R | AP |",
             "|---|---|---|---|---|---|---|---|---|"]
    for name, res in results.items():
        for split, s in res["splits"].items():
            lines.append("| %s | %s | %d | %d | %.3f | %.3f | %.3f | %.3f | %.3f |" % (
                name, split, s["count"], s["positives"], s["accuracy"], s["recall_at_90_precision"],
                s["recall_at_99_precision"], s["precision_at_30_recall"], s["average_precision"]))
    if pipelines:
        lines += ["", "| pipeline | split | scenes | detections | precision | detections/s |", "|---|---|---|---|---|---|"]
        for p in pipelines.get("results", []):
            if "error" in p:
                lines.append("| %s | %s | - | - | not run: %s | - |" % (p["name"], p["split"], p["error"]))
                continue
            lines.append("| %s | %s | %d | %d | %.3f | %.1f |" % (p["name"], p["split"], p["scenes"], p["detections"],
                                                               p["precision"], p["detections_per_second"]))
    with open(os.path.join(args.out, "summary.md"), "w") as f:
        f.write("\n".join(lines) + "\n")
    print("evaluate: wrote %s/metrics.json, summary.md and pr-*.png" % args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
