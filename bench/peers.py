#!/usr/bin/env python3
"""Dome side by side with the frameworks a user would otherwise pick.

Runs the same five networks (lenet-15, lenet-12, lenet-3, lenet-4, psn-196)
on the same inputs through
  * PyTorch CPU (Debian python3-torch): eager NCHW, eager channels_last and
    TorchScript frozen (channels_last); the best of the three is reported,
  * OpenCV DNN (ONNX export of the same PyTorch module),
  * Dome (`dome bench --json --suite networks`),
at the same batch sizes and thread counts, in one run, and prints Dome's ratio
to each. Timing: the median of 5 runs of at least 0.3 s each, after warm-up,
as Dome's own benchmark does.

OpenBLAS (PyTorch's fc1) is 1.7-2x slower with the OPENBLAS_CORETYPE=Haswell
that these machines set, so this script re-runs itself without it (and
without OPENBLAS_L2_SIZE) and with OPENBLAS_NUM_THREADS=1, giving PyTorch its
best configuration.

  /usr/bin/python3 bench/peers.py [--dome build/dome] [--batches 1,64,256] [--threads 1,2] [--json OUT]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tools"))
MODELS = ["lenet-15", "lenet-12", "lenet-3", "lenet-4", "psn-196"]


def clean_env():
    if os.environ.get("DOME_PEERS_CHILD") == "1":
        return
    env = dict(os.environ)
    env.pop("OPENBLAS_CORETYPE", None)
    env.pop("OPENBLAS_L2_SIZE", None)
    env["OPENBLAS_NUM_THREADS"] = "1"
    env["DOME_PEERS_CHILD"] = "1"
    os.execve(sys.executable, [sys.executable] + sys.argv, env)


def median_seconds(fn, min_seconds=0.3, repeats=5):
    fn()
    runs = []
    for _ in range(repeats):
        calls, start = 0, time.perf_counter()
        while True:
            fn()
            calls += 1
            elapsed = time.perf_counter() - start
            if elapsed >= min_seconds:
                break
        runs.append(elapsed / calls)
    return statistics.median(runs)


def torch_variants(net, x):
    import torch
    out = {"torch_eager": (net, x)}
    cl = net.to(memory_format=torch.channels_last)
    xcl = x.contiguous(memory_format=torch.channels_last)
    out["torch_channels_last"] = (cl, xcl)
    with torch.no_grad():
        frozen = torch.jit.freeze(torch.jit.trace(cl, xcl))
    out["torch_script_frozen"] = (frozen, xcl)
    return out


def main():
    clean_env()
    ap = argparse.ArgumentParser()
    ap.add_argument("--dome", default=os.path.join(HERE, "..", "build", "dome"))
    ap.add_argument("--batches", default="1,64,256")
    ap.add_argument("--threads", default="1,2")
    ap.add_argument("--models", default=",".join(MODELS))
    ap.add_argument("--min-seconds", type=float, default=0.3)
    ap.add_argument("--json", help="also write all figures here")
    args = ap.parse_args()
    batches = [int(b) for b in args.batches.split(",")]
    threads = [int(t) for t in args.threads.split(",")]
    models = args.models.split(",")

    import cv2
    import numpy as np
    import torch
    from make_golden import build_torch
    import dome_weights

    results = []
    # Dome first, on the same machine in the same run.
    dome = subprocess.run([args.dome, "bench", "--json", "--suite", "peak,networks",
                           "--threads", args.threads], capture_output=True, text=True, check=True)
    dome_rows = [json.loads(l) for l in dome.stdout.splitlines() if l.startswith("{")]
    peak = {r["threads"]: r["peak_gflops"] for r in dome_rows if r["suite"] == "peak"}
    dome_ips = {(r["model"], r["batch"], r["threads"]): r["images_per_s"]
                for r in dome_rows if r["suite"] == "networks"}

    tmp = tempfile.mkdtemp(prefix="dome-peers-")
    for name in models:
        model = dome_weights.model_by_name(name)
        torch.manual_seed(1)
        net = build_torch(model).eval()
        onnx_path = os.path.join(tmp, name + ".onnx")
        dummy = torch.rand(1, *model["input"])
        torch.onnx.export(net, dummy, onnx_path, input_names=["x"], output_names=["y"],
                          dynamic_axes={"x": {0: "n"}, "y": {0: "n"}}, opset_version=11)
        cvnet = cv2.dnn.readNetFromONNX(onnx_path)
        for t in threads:
            torch.set_num_threads(t)
            cv2.setNumThreads(t)
            for b in batches:
                x = torch.rand(b, *model["input"]) * 255
                best_name, best_ips, row = None, 0.0, {}
                for vname, (m, xi) in torch_variants(net, x).items():
                    with torch.no_grad():
                        s = median_seconds(lambda: m(xi), args.min_seconds)
                    row[vname] = b / s
                    if b / s > best_ips:
                        best_name, best_ips = vname, b / s
                blob = x.numpy()

                def cv_run():
                    cvnet.setInput(blob)
                    cvnet.forward()
                row["opencv_dnn"] = b / median_seconds(cv_run, args.min_seconds)
                d = dome_ips.get((name, b, t), float("nan"))
                rec = {"model": name, "batch": b, "threads": t, "dome": d, "torch_best": best_ips,
                       "torch_best_mode": best_name, **row,
                       "dome_vs_torch": d / best_ips, "dome_vs_opencv": d / row["opencv_dnn"],
                       "peak_gflops": peak.get(t)}
                results.append(rec)
                print("%-9s b%-4d t%d  dome %8.0f  torch %8.0f (%s)  opencv %7.0f   dome/torch %.2fx  dome/opencv %.2fx"
                      % (name, b, t, d, best_ips, best_name, row["opencv_dnn"], rec["dome_vs_torch"],
                         rec["dome_vs_opencv"]), flush=True)
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"peak_gflops": peak, "results": results}, f, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
