#!/usr/bin/env python3
"""Trains one of Dome's networks on a Dome dataset and exports native weights.

The recipe is the thesis': SGD with momentum 0.9, learning rate 0.01 decayed
by 0.96 per epoch, batch 64; cross entropy for the grasp classifiers,
per-orientation binary cross entropy for the proposal net. A fixed seed, a
progress line per epoch (loss, held-out loss and accuracy), early stopping on
the held-out loss (the best epoch's weights are kept).

Inputs are the encoders' 8-bit images. The network trains on x / 255; the
export folds that scale into conv1's weights so that Dome's runtime is fed
the encoders' 0..255 values unchanged, as with GPD's weights.

  /usr/bin/python3 tools/training/train.py --data DIR --model lenet-15-relu --out W.dwt \
      [--epochs 30] [--patience 4] [--seed 1] [--threads 2] [--report REPORT.json]
"""
import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, ".."))

import numpy as np  # noqa: E402

import dataset  # noqa: E402
import dome_weights  # noqa: E402
import metrics  # noqa: E402
from make_golden import build_torch, orientation_table, tensors_of  # noqa: E402


def batches(n, size, rng):
    order = rng.permutation(n)
    for i in range(0, n, size):
        yield order[i:i + size]


def evaluate(net, images, labels, proposal, torch, chunk=512):
    net.eval()
    scores, losses = [], []
    with torch.no_grad():
        for i in range(0, len(images), chunk):
            x = torch.from_numpy(images[i:i + chunk]).float() / 255.0
            y = torch.from_numpy(labels[i:i + chunk])
            out = net(x)
            if proposal:
                losses.append(torch.nn.functional.binary_cross_entropy_with_logits(out, y.float(), reduction="sum").item())
                scores.append(torch.sigmoid(out).numpy())
            else:
                losses.append(torch.nn.functional.cross_entropy(out, y.long(), reduction="sum").item())
                scores.append(torch.softmax(out, dim=1)[:, 1].numpy())
    n = max(len(images) * (labels.shape[1] if proposal else 1), 1)
    s = np.concatenate(scores) if scores else np.zeros(0)
    return sum(losses) / n, s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", required=True)
    ap.add_argument("--model", required=True, help="lenet-15[-relu], lenet-12, lenet-3, lenet-4, psn-196[-relu]")
    ap.add_argument("--out", required=True)
    ap.add_argument("--epochs", type=int, default=30)
    ap.add_argument("--patience", type=int, default=4)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--lr", type=float, default=0.01)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--fp32", action="store_true",
                    help="store every tensor as f32 (default: tensors of >= 65536 values, i.e. fc1, as f16)")
    ap.add_argument("--report", help="write the training report (JSON) here")
    args = ap.parse_args()

    import torch
    torch.manual_seed(args.seed)
    torch.set_num_threads(args.threads)
    rng = np.random.RandomState(args.seed)

    manifest = dataset.load_manifest(args.data)
    model = dome_weights.model_by_name(args.model)
    proposal = args.model.startswith("psn-")
    if model["input"][0] != manifest["channels"]:
        sys.exit("train: model %s takes %d channels, dataset %s has %d"
                 % (args.model, model["input"][0], args.data, manifest["channels"]))
    if (manifest["kind"] == "proposal") != proposal:
        sys.exit("train: dataset kind '%s' does not fit model %s" % (manifest["kind"], args.model))
    xtr, ytr = dataset.load_split(args.data, "train")
    xva, yva = dataset.load_split(args.data, "val")
    if len(xtr) == 0 or len(xva) == 0:
        sys.exit("train: %s needs non-empty 'train' and 'val' splits" % args.data)
    print("train: %s on %d training / %d held-out images (%s)" % (args.model, len(xtr), len(xva), args.data), flush=True)

    net = build_torch(model)
    if proposal:  # train on logits; the exported layer list keeps its sigmoid
        net = torch.nn.Sequential(*list(net)[:-1])
    opt = torch.optim.SGD(net.parameters(), lr=args.lr, momentum=0.9)
    sched = torch.optim.lr_scheduler.ExponentialLR(opt, gamma=0.96)
    best = {"loss": float("inf"), "epoch": -1, "state": None}
    history, started = [], time.time()
    for epoch in range(args.epochs):
        net.train()
        total, count = 0.0, 0
        for idx in batches(len(xtr), args.batch, rng):
            x = torch.from_numpy(xtr[idx]).float() / 255.0
            y = torch.from_numpy(ytr[idx])
            out = net(x)
            if proposal:
                loss = torch.nn.functional.binary_cross_entropy_with_logits(out, y.float())
            else:
                loss = torch.nn.functional.cross_entropy(out, y.long())
            opt.zero_grad()
            loss.backward()
            opt.step()
            total += loss.item() * len(idx)
            count += len(idx)
        sched.step()
        val_loss, val_scores = evaluate(net, xva, yva, proposal, torch)
        val_acc = float(((val_scores >= 0.5) == yva.astype(bool)).mean())
        history.append({"epoch": epoch + 1, "train_loss": total / count, "val_loss": val_loss, "val_accuracy": val_acc})
        print("epoch %3d  loss %.4f  held-out loss %.4f  accuracy %.4f  lr %.5f  %.0f s"
              % (epoch + 1, total / count, val_loss, val_acc, opt.param_groups[0]["lr"], time.time() - started), flush=True)
        if val_loss < best["loss"]:
            best = {"loss": val_loss, "epoch": epoch + 1,
                    "state": {k: v.detach().clone() for k, v in net.state_dict().items()}}
        elif epoch + 1 - best["epoch"] >= args.patience:
            print("train: early stop, no held-out improvement for %d epochs" % args.patience, flush=True)
            break
    net.load_state_dict(best["state"])

    report = {"model": args.model, "dataset": os.path.abspath(args.data),
              "dataset_manifest_sha256": dataset.manifest_hash(args.data),
              "train_images": int(len(xtr)), "val_images": int(len(xva)),
              "epochs_run": len(history), "best_epoch": best["epoch"], "history": history,
              "recipe": {"optimizer": "SGD", "momentum": 0.9, "lr": args.lr, "lr_decay_per_epoch": 0.96,
                         "batch": args.batch, "seed": args.seed, "early_stopping_patience": args.patience,
                         "max_epochs": args.epochs, "threads": args.threads},
              "seconds": time.time() - started, "torch": torch.__version__, "test": {}}
    for split in ("val", "test_instances", "test_family"):
        xs, ys = dataset.load_split(args.data, split)
        if len(xs):
            _, s = evaluate(net, xs, ys, proposal, torch)
            report["test"][split] = metrics.summary(s, ys)

    # Export: fold the 1/255 input scale into conv1 and write Dome's format.
    full = build_torch(model)
    full_state = full.state_dict()
    for k, v in net.state_dict().items():
        full_state[k] = v
    full.load_state_dict(full_state)
    tensors = tensors_of(model, full)
    tensors["conv1.weight"] = tensors["conv1.weight"] / 255.0
    if proposal:
        tensors["orientations"] = orientation_table()
    meta = {"trained": True,
            "source": {"kind": "dome-train", "tool": "tools/training/train.py"},
            "training": {k: report[k] for k in ("dataset_manifest_sha256", "train_images", "val_images",
                                                  "epochs_run", "best_epoch", "recipe", "test")},
            "input": "encoder 8-bit values 0..255 as float (the 1/255 scale is folded into conv1)",
            "encoder": manifest.get("encoder", {}), "hand_geometry": manifest.get("hand_geometry", {})}
    dome_weights.write(args.out, model, tensors, meta, half_from=None if args.fp32 else 65536)
    print("train: wrote %s (best epoch %d, held-out loss %.4f)" % (args.out, best["epoch"], best["loss"]), flush=True)
    if args.report:
        with open(args.report, "w") as f:
            json.dump(report, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
