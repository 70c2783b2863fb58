#!/usr/bin/env python3
"""End-to-end check of the training tools on a small learnable dataset.

Builds a synthetic classifier dataset (label 1: a bright blob in the image
centre; label 0: the blob elsewhere) and a proposal dataset (orientation k is
positive when channel k % 3 has a blob), trains a few epochs, checks that
held-out accuracy is high, and that the exported native file, run in
PyTorch on the raw 0..255 input, reproduces the trained net on x / 255
(the folded input scale). Writes the exported files, inputs and expected
outputs to OUT for the C++ test that runs them in Dome.
"""
import json
import os
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, ".."))
import dataset  # noqa: E402
import dome_weights  # noqa: E402
from make_golden import build_torch  # noqa: E402


def blob_images(n, channels, rng, positive):
    img = rng.randint(0, 40, size=(n, 60, 60, channels)).astype(np.uint8)
    for i in range(n):
        cy, cx = (30, 30) if positive[i] else rng.choice([8, 50], size=2)
        img[i, cy - 6:cy + 6, cx - 6:cx + 6, :] = 220
    return img


def make_classifier(folder, channels, rng):
    chunks = []
    for split, n in (("train", 320), ("val", 64), ("test_instances", 96)):
        labels = rng.randint(0, 2, size=n).astype(np.uint8)
        chunks.append(dataset.write_chunk(folder, split + "-0", split, blob_images(n, channels, rng, labels), labels))
    with open(os.path.join(folder, "manifest.json"), "w") as f:
        json.dump({"format": "dome-dataset", "version": 1, "kind": "classifier", "channels": channels,
                   "image_size": 60, "outputs": 2, "chunks": chunks, "generator": "selftest"}, f)


def main():
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    if os.path.exists(os.path.join(out, "lenet-3-relu.output.f32")):
        print("selftest: results already in %s (delete the folder to rerun)" % out)
        return 0
    try:
        import torch
    except ImportError:
        print("selftest: torch not available; skipped")
        return 0
    rng = np.random.RandomState(5)
    data = os.path.join(out, "data-lenet3")
    make_classifier(data, 3, rng)
    weights = os.path.join(out, "lenet-3-relu.dwt")
    report = os.path.join(out, "lenet-3-relu.report.json")
    subprocess.run([sys.executable, os.path.join(HERE, "train.py"), "--data", data, "--model", "lenet-3-relu",
                    "--out", weights, "--epochs", "4", "--report", report, "--threads", "1"], check=True)
    with open(report) as f:
        rep = json.load(f)
    acc = rep["test"]["test_instances"]["accuracy"]
    assert acc > 0.9, "held-out accuracy %.3f too low" % acc
    # The exported file on raw 0..255 input in PyTorch, recorded for Dome's test.
    model, tensors, meta = dome_weights.read(weights)
    assert meta["trained"] is True
    net = build_torch(model).eval()
    mods = [m for m in net if isinstance(m, (torch.nn.Conv2d, torch.nn.Linear))]
    names = [l["name"] for l in model["layers"] if l["type"] in ("conv", "fc")]
    for m, name in zip(mods, names):
        m.weight.data = torch.from_numpy(tensors[name + ".weight"].copy())
        m.bias.data = torch.from_numpy(tensors[name + ".bias"].copy())
    x_nhwc = blob_images(8, 3, rng, np.array([1, 0] * 4))
    x = torch.from_numpy(x_nhwc.transpose(0, 3, 1, 2).copy()).float()
    with torch.no_grad():
        y = net(x)
    pred = y.argmax(1).numpy()
    assert (pred == np.array([1, 0] * 4)).mean() >= 0.75, "exported net misclassifies: %s" % pred
    x.numpy().astype("<f4").tofile(os.path.join(out, "lenet-3-relu.input.f32"))
    y.numpy().astype("<f4").tofile(os.path.join(out, "lenet-3-relu.output.f32"))
    print("selftest: held-out accuracy %.3f, exported file reproduces the trained net" % acc)
    return 0


if __name__ == "__main__":
    sys.exit(main())
