#!/usr/bin/python3
"""Writes Caffe .prototxt / .caffemodel pairs of Dome's networks with seeded
random weights, plus PyTorch's outputs for the same weights, for the Caffe
import test (tests/importers/caffe_import_test.cpp). Caffe itself is not in
Debian: the .caffemodel is built with Python protobuf from Dome's own schema
subset (weights/proto/dome_caffe.proto, compiled by the caller with
protoc --python_out into PB2_DIR).

usage: /usr/bin/python3 tools/make_caffe_fixtures.py OUT_DIR PB2_DIR [GPD_PROTOTXT]
"""
import json
import os
import sys

import numpy as np
import torch
from torch import nn

LAYER = """layer {{
  name: "{name}"
  type: "{type}"
  bottom: "{bottom}"
  top: "{top}"
{params}}}
"""


def conv_layer(name, bottom, n):
    return LAYER.format(name=name, type="Convolution", bottom=bottom, top=name, params=(
        "  param { lr_mult: 1 }\n  convolution_param {\n    num_output: %d\n    kernel_size: 5\n"
        "    stride: 1\n    weight_filler { type: \"xavier\" }\n  }\n" % n))


def pool_layer(name, bottom):
    return LAYER.format(name=name, type="Pooling", bottom=bottom, top=name, params=(
        "  pooling_param {\n    pool: MAX\n    kernel_size: 2\n    stride: 2\n  }\n"))


def ip_layer(name, bottom, n):
    return LAYER.format(name=name, type="InnerProduct", bottom=bottom, top=name, params=(
        "  inner_product_param {\n    num_output: %d\n  }\n" % n))


def act_layer(name, type_, blob):
    return LAYER.format(name=name, type=type_, bottom=blob, top=blob, params="")


def deploy_prototxt(channels, outputs, relu, head):
    """A deploy net with an Input layer, in-place activations, a TRAIN-only
    layer Dome must skip, and an optional softmax / sigmoid head."""
    s = 'name: "dome-test"\nlayer {\n  name: "data"\n  type: "Input"\n  top: "data"\n'
    s += "  input_param { shape { dim: 1 dim: %d dim: 60 dim: 60 } }\n}\n" % channels
    s += conv_layer("conv1", "data", 20)
    if relu:
        s += act_layer("relu_c1", "ReLU", "conv1")
    s += pool_layer("pool1", "conv1") + conv_layer("conv2", "pool1", 50)
    if relu:
        s += act_layer("relu_c2", "ReLU", "conv2")
    s += pool_layer("pool2", "conv2") + ip_layer("ip1", "pool2", 500)
    s += act_layer("relu1", "ReLU", "ip1") + ip_layer("ip2", "ip1", outputs)
    s += 'layer {\n  name: "drop"\n  type: "Dropout"\n  bottom: "ip2"\n  top: "ip2"\n'
    s += "  dropout_param { dropout_ratio: 0.5 }\n}\n"
    s += 'layer {\n  name: "loss"\n  type: "SoftmaxWithLoss"\n  bottom: "ip2"\n  bottom: "label"\n'
    s += '  top: "loss"\n  include { phase: TRAIN }\n}\n'
    if head:
        s += LAYER.format(name="prob", type=head, bottom="ip2", top="prob", params="")
    return s


class Net(nn.Module):
    def __init__(self, channels, outputs, relu, head):
        super().__init__()
        self.conv1 = nn.Conv2d(channels, 20, 5)
        self.conv2 = nn.Conv2d(20, 50, 5)
        self.ip1 = nn.Linear(7200, 500)
        self.ip2 = nn.Linear(500, outputs)
        self.relu, self.head = relu, head

    def forward(self, x):
        a = torch.relu if self.relu else (lambda t: t)
        x = nn.functional.max_pool2d(a(self.conv1(x)), 2, 2)
        x = nn.functional.max_pool2d(a(self.conv2(x)), 2, 2)
        x = self.ip2(torch.relu(self.ip1(torch.flatten(x, 1))))
        return torch.sigmoid(x) if self.head == "Sigmoid" else x  # Dome keeps logits


def caffemodel(pb, net, legacy_blobs=False):
    """NetParameter with one layer per weighted layer, named as in the
    prototxt, blobs weight (OIHW / OI) then bias."""
    m = pb.NetParameter()
    m.name = "dome-test"
    for name in ("conv1", "conv2", "ip1", "ip2"):
        mod = getattr(net, name)
        layer = m.layer.add()
        layer.name = name
        layer.type = "Convolution" if name.startswith("conv") else "InnerProduct"
        for t in (mod.weight, mod.bias):
            b = layer.blobs.add()
            a = t.detach().numpy().astype(np.float32)
            if legacy_blobs:  # Caffe's old 4-D num / channels / height / width
                dims = [1] * (4 - a.ndim) + list(a.shape)
                b.num, b.channels, b.height, b.width = dims
            else:
                b.shape.dim.extend(a.shape)
            b.data.extend(a.ravel().tolist())
    return m


def main():
    out, pb2_dir = sys.argv[1], sys.argv[2]
    gpd_prototxt = sys.argv[3] if len(sys.argv) > 3 else ""
    sys.path.insert(0, pb2_dir)
    import dome_caffe_pb2 as pb

    os.makedirs(out, exist_ok=True)
    cases = []
    # name, Dome model, channels, outputs, relu, head, prototxt source, legacy blobs
    specs = [("lenet3relu", "lenet-3-relu", 3, 2, True, "Softmax", "deploy", False),
             ("lenet12", "lenet-12", 12, 2, False, None, "deploy", True),
             ("psn196", "psn-196", 3, 196, False, "Sigmoid", "deploy", False)]
    if gpd_prototxt and os.path.exists(gpd_prototxt):
        specs.insert(0, ("gpd15", "lenet-15", 15, 2, False, None, gpd_prototxt, False))
    for k, (name, model, c, outputs, relu, head, proto, legacy) in enumerate(specs):
        torch.manual_seed(100 + k)
        net = Net(c, outputs, relu, head).eval()
        x = torch.randint(0, 256, (2, c, 60, 60)).float()
        with torch.no_grad():
            y = net(x)
        text = open(proto).read() if proto != "deploy" else deploy_prototxt(c, outputs, relu, head)
        open(os.path.join(out, name + ".prototxt"), "w").write(text)
        open(os.path.join(out, name + ".caffemodel"), "wb").write(
            caffemodel(pb, net, legacy).SerializeToString())
        x.numpy().astype("<f4").tofile(os.path.join(out, name + ".input.f32"))
        y.numpy().astype("<f4").tofile(os.path.join(out, name + ".output.f32"))
        cases.append({"name": name, "model": model, "channels": c, "outputs": outputs, "batch": 2,
                      "softmax_dropped": head == "Softmax"})

    # Refusals: (file stem, prototxt text, caffemodel bytes, words the error must contain)
    base = deploy_prototxt(3, 2, True, None)
    good = open(os.path.join(out, "lenet3relu.caffemodel"), "rb").read()
    hostile = []

    def bad(stem, text, model_bytes, expect):
        open(os.path.join(out, stem + ".prototxt"), "w").write(text)
        open(os.path.join(out, stem + ".caffemodel"), "wb").write(model_bytes)
        hostile.append({"name": stem, "expect": expect})

    bad("ave_pool", base.replace("pool: MAX", "pool: AVE", 1), good, ["pool1", "MAX", "AVE"])
    bad("unknown_field", base.replace("stride: 1", "frobnicate: 1", 1), good, ["frobnicate"])
    bad("unknown_type", base.replace('"ReLU"', '"PReLU"', 1), good, ["relu_c1", "PReLU"])
    bad("v1_layers", "name: \"old\"\nlayers {\n  name: \"conv1\"\n  type: CONVOLUTION\n}\n", good, ["V1"])
    bad("group", base.replace("kernel_size: 5", "kernel_size: 5\n    group: 2", 1), good, ["conv1", "group"])
    bad("branch", base.replace('bottom: "pool1"', 'bottom: "conv1"', 1), good, ["conv2", "chain"])
    m = pb.NetParameter()
    m.ParseFromString(good)
    del m.layer[2]  # ip1's weights
    bad("missing_weights", base, m.SerializeToString(), ["ip1", "no weights"])
    m = pb.NetParameter()
    m.ParseFromString(good)
    del m.layer[0].blobs[0].data[-1]
    bad("short_blob", base, m.SerializeToString(), ["conv1", "values"])
    m = pb.NetParameter()
    m.ParseFromString(good)
    del m.layer[0].blobs[0].shape.dim[:]
    m.layer[0].blobs[0].shape.dim.extend([1000000, 1000000])
    bad("absurd_blob", base, m.SerializeToString(), ["conv1", "elements"])
    m = pb.NetParameter()
    m.ParseFromString(good)
    m.layer.add().CopyFrom(m.layer[0])
    bad("duplicate_layers", base, m.SerializeToString(), ["two layers", "conv1"])
    bad("duplicate_prototxt", base + conv_layer("conv1", "ip2", 20), good, ["two layers", "conv1"])
    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump({"cases": cases, "hostile": hostile}, f, indent=1)


if __name__ == "__main__":
    main()
