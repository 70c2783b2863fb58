#!/usr/bin/python3
"""Builds Dome's networks in PyTorch with seeded random weights, exports them
to ONNX at several opsets and records PyTorch's outputs, for the ONNX
round-trip test (tests/importers/onnx_import_test.cpp).

usage: /usr/bin/python3 tools/make_onnx_fixtures.py OUT_DIR [SEED]

Writes OUT_DIR/manifest.json and, per case, CASE.onnx, CASE.input.f32
(N x C x 60 x 60 little-endian float32) and CASE.output.f32 (N x outputs).
"""
import json
import os
import sys

import numpy as np
import torch
from torch import nn


class Net(nn.Module):
    """LeNet trunk of models/models.hpp: conv(C->20) pool conv(20->50) pool
    fc(7200->500) relu fc(500->outputs), optional ReLU after the convs, and an
    optional head (softmax / sigmoid). `flatten` picks how the export
    flattens, `linear` how the fc layers are written."""

    def __init__(self, channels, outputs, relu, head=None, flatten="module", linear="linear"):
        super().__init__()
        self.conv1 = nn.Conv2d(channels, 20, 5)
        self.conv2 = nn.Conv2d(20, 50, 5)
        self.relu_conv = relu
        self.flatten_kind = flatten
        self.linear_kind = linear
        self.fc1 = nn.Linear(7200, 500)
        self.fc2 = nn.Linear(500, outputs)
        self.head = head

    def fc(self, layer, x):
        if self.linear_kind == "matmul":  # exports MatMul + Add
            return torch.matmul(x, layer.weight.t()) + layer.bias
        return layer(x)  # exports Gemm

    def forward(self, x):
        x = self.conv1(x)
        if self.relu_conv:
            x = torch.relu(x)
        x = nn.functional.max_pool2d(x, 2, 2)
        x = self.conv2(x)
        if self.relu_conv:
            x = torch.relu(x)
        x = nn.functional.max_pool2d(x, 2, 2)
        if self.flatten_kind == "module":
            x = torch.flatten(x, 1)  # Flatten
        else:
            x = x.reshape(-1, 7200)  # Reshape with a constant shape
        x = torch.relu(self.fc(self.fc1, x))
        x = self.fc(self.fc2, x)
        if self.head == "softmax":
            x = torch.softmax(x, dim=1)
        elif self.head == "sigmoid":
            x = torch.sigmoid(x)
        return x


# name, Dome model, channels, outputs, relu after conv, head, flatten, linear, opsets
CASES = [
    ("lenet15", "lenet-15", 15, 2, False, None, "module", "linear", [9, 11, 13, 17]),
    ("lenet15relu", "lenet-15-relu", 15, 2, True, None, "reshape", "linear", [9, 13]),
    ("lenet12relu_softmax", "lenet-12-relu", 12, 2, True, "softmax", "module", "linear", [11, 17]),
    ("lenet3_matmul", "lenet-3", 3, 2, False, None, "reshape", "matmul", [9, 17]),
    ("psn196", "psn-196", 3, 196, False, "sigmoid", "module", "linear", [13]),
    ("psn196relu", "psn-196-relu", 3, 196, True, "sigmoid", "module", "matmul", [17]),
]


def main():
    out = sys.argv[1]
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 7
    os.makedirs(out, exist_ok=True)
    manifest = []
    batch = 3
    for k, (name, model, c, outputs, relu, head, flatten, linear, opsets) in enumerate(CASES):
        torch.manual_seed(seed + k)
        net = Net(c, outputs, relu, head, flatten, linear).eval()
        # Image-like inputs: whole numbers 0..255, as GPD feeds its nets.
        x = torch.randint(0, 256, (batch, c, 60, 60)).float()
        with torch.no_grad():
            # Dome drops a classifier's trailing softmax and outputs the logits.
            net.head = None if head == "softmax" else head
            y = net(x)
            net.head = head
        x.numpy().astype("<f4").tofile(os.path.join(out, name + ".input.f32"))
        y.numpy().astype("<f4").tofile(os.path.join(out, name + ".output.f32"))
        for opset in opsets:
            fname = "%s_opset%d.onnx" % (name, opset)
            dynamic = {"x": {0: "batch"}, "y": {0: "batch"}} if opset == 13 else None
            torch.onnx.export(net, x, os.path.join(out, fname), opset_version=opset,
                              input_names=["x"], output_names=["y"], dynamic_axes=dynamic,
                              do_constant_folding=True)
            manifest.append({"file": fname, "model": model, "opset": opset, "batch": batch,
                             "channels": c, "outputs": outputs, "input": name + ".input.f32",
                             "output": name + ".output.f32", "head": head or ""})
    hostile = make_hostile(out, os.path.join(out, "lenet15_opset11.onnx"))
    with open(os.path.join(out, "manifest.json"), "w") as f:
        json.dump({"cases": manifest, "hostile": hostile}, f, indent=1)


def make_hostile(out, base_file):
    """Variants of a valid export that Dome must refuse, each with the words
    its error message must contain."""
    import onnx
    from onnx import helper, numpy_helper

    cases = []

    def save(name, model, expect):
        onnx.save(model, os.path.join(out, name))
        cases.append({"file": name, "expect": expect})

    def fresh():
        return onnx.load(base_file)

    m = fresh()  # an operator Dome has no layer for
    m.graph.node[1].op_type = "AveragePool"
    save("bad_op.onnx", m, ["AveragePool", "not supported", m.graph.node[1].name])
    m = fresh()  # an attribute value Dome does not implement
    for a in m.graph.node[0].attribute:
        if a.name == "group":
            a.i = 5
    save("bad_group.onnx", m, ["grouped", m.graph.node[0].name])
    m = fresh()  # an attribute Dome does not know
    m.graph.node[1].attribute.append(helper.make_attribute("frobnicate", 1))
    save("bad_attr.onnx", m, ["frobnicate", m.graph.node[1].name])
    m = fresh()  # a weight stored as float64
    w = m.graph.initializer[0]
    arr = numpy_helper.to_array(w).astype(np.float64)
    m.graph.initializer[0].CopyFrom(numpy_helper.from_array(arr, w.name))
    save("bad_dtype.onnx", m, ["DOUBLE", w.name])
    m = fresh()  # a tensor claiming 10^12 elements
    t = m.graph.initializer[0]
    del t.dims[:]
    t.dims.extend([1000000, 1000000])
    save("absurd_dims.onnx", m, ["elements", t.name])
    m = fresh()  # two initializers with one name
    dup = m.graph.initializer.add()
    dup.CopyFrom(m.graph.initializer[1])
    dup.name = m.graph.initializer[0].name
    save("duplicate_names.onnx", m, ["duplicate", m.graph.initializer[0].name])
    m = fresh()  # a cycle: the second conv feeds back into the first pool
    n = m.graph.node
    n[1].input[0] = n[3].output[0]
    save("cycle.onnx", m, [])
    m = fresh()  # conv weight of the wrong shape for the model
    t = m.graph.initializer[0]
    arr = numpy_helper.to_array(t)[:10]
    m.graph.initializer[0].CopyFrom(numpy_helper.from_array(arr, t.name))
    save("wrong_shape.onnx", m, ["10 filters", m.graph.node[0].name])
    m = fresh()  # weights in an external file
    t = m.graph.initializer[0]
    t.data_location = onnx.TensorProto.EXTERNAL
    e = t.external_data.add()
    e.key, e.value = "location", "weights.bin"
    t.ClearField("raw_data")
    save("external.onnx", m, ["external", t.name])
    m = fresh()  # an opset Dome does not claim
    m.opset_import[0].version = 8
    save("old_opset.onnx", m, ["opset 8"])
    return cases


if __name__ == "__main__":
    main()
