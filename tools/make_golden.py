#!/usr/bin/env python3
"""Golden fixtures for the network tests, computed by PyTorch.

For each built-in model (both LeNet variants for 15, 12, 3 and 4 channels,
and both proposal-net variants) this builds the network in PyTorch with seeded
random weights, writes the weights in Dome's native format, and records a
small batch of inputs and PyTorch's outputs:

  OUT/<model>.dwt           native weights
  OUT/<model>.input.f32     N x C x 60 x 60 float32
  OUT/<model>.output.f32    N x outputs float32 (logits; sigmoid for psn)
  OUT/manifest.json         models, batch size, seeds

The fixtures are regenerated at test time (ctest runs this first), so the
repository carries no large weight tensors. Without torch it says so and
writes nothing; the C++ golden tests then skip.
"""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import dome_weights  # noqa: E402

MODELS = ["lenet-15", "lenet-15-relu", "lenet-12", "lenet-12-relu", "lenet-3", "lenet-3-relu",
          "lenet-4", "lenet-4-relu", "psn-196", "psn-196-relu"]
BATCH = 4


def build_torch(model):
    import torch.nn as nn
    mods = []
    for layer in model["layers"]:
        t = layer["type"]
        if t == "conv":
            mods.append(nn.Conv2d(layer["in"], layer["out"], layer["kernel"], layer["stride"], layer["pad"]))
        elif t == "maxpool":
            mods.append(nn.MaxPool2d(layer["kernel"], layer["stride"]))
        elif t == "fc":
            if not any(isinstance(m, nn.Flatten) for m in mods):
                mods.append(nn.Flatten())
            mods.append(nn.Linear(layer["in"], layer["out"]))
        elif t == "relu":
            mods.append(nn.ReLU())
        elif t == "sigmoid":
            mods.append(nn.Sigmoid())
        elif t == "softmax":
            mods.append(nn.Softmax(dim=1))
    return nn.Sequential(*mods)


def tensors_of(model, net):
    import torch.nn as nn
    out, it = {}, iter(m for m in net if isinstance(m, (nn.Conv2d, nn.Linear)))
    for layer in model["layers"]:
        if layer["type"] in ("conv", "fc"):
            m = next(it)
            out[layer["name"] + ".weight"] = m.weight.detach().numpy()
            out[layer["name"] + ".bias"] = m.bias.detach().numpy()
    return out


def orientation_table():
    """Dome's quarter-dome table, recomputed independently (models/orientations.hpp)."""
    import numpy as np
    golden = np.pi * (3 - np.sqrt(5))
    rows = []
    for i in range(49):
        z = 1 - (i + 0.5) / 49
        r = np.sqrt(1 - z * z)
        a = np.array([r * np.cos(i * golden), r * np.sin(i * golden), z])
        y = np.array([0.0, 1.0, 0.0])
        b0 = y - y.dot(a) * a
        b0 /= np.linalg.norm(b0)
        b90 = np.cross(a, b0)
        for k in range(4):
            t = k * np.pi / 4
            b = np.cos(t) * b0 + np.sin(t) * b90
            rows.append(np.stack([a, b, np.cross(a, b)], axis=1))
    return np.array(rows, dtype=np.float32)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args()
    try:
        import torch
    except ImportError:
        print("make_golden: torch is not available; golden fixtures not written (tests will skip)")
        return 0
    torch.set_num_threads(1)
    os.makedirs(args.out, exist_ok=True)
    for k, name in enumerate(MODELS):
        model = dome_weights.model_by_name(name)
        torch.manual_seed(args.seed + k)
        net = build_torch(model).eval()
        tensors = tensors_of(model, net)
        if name.startswith("psn-"):
            tensors["orientations"] = orientation_table()
        meta = {"trained": False, "source": {"kind": "random", "tool": "tools/make_golden.py",
                                             "seed": args.seed + k, "framework": "torch " + torch.__version__}}
        dome_weights.write(os.path.join(args.out, name + ".dwt"), model, tensors, meta)
        x = torch.rand(BATCH, *model["input"], generator=torch.Generator().manual_seed(args.seed + 100 + k))
        with torch.no_grad():
            y = net(x)
        x.numpy().astype("<f4").tofile(os.path.join(args.out, name + ".input.f32"))
        y.numpy().astype("<f4").tofile(os.path.join(args.out, name + ".output.f32"))
        print("make_golden: %s: %d images, %d outputs each" % (name, BATCH, y.shape[1]))
    with open(os.path.join(args.out, "manifest.json"), "w") as f:
        json.dump({"models": MODELS, "batch": BATCH, "seed": args.seed,
                   "torch": torch.__version__}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
