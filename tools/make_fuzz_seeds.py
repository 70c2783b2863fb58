#!/usr/bin/python3
"""Writes the small seed corpus of the fuzz targets (fuzz/corpus/<target>/),
which is committed. Seeds are well-formed files of toy networks: small
enough to mutate quickly, complete enough that the fuzzer starts deep inside
each parser (they fail only at the final "is this a Dome model" check, or,
for the native format, load).

usage: /usr/bin/python3 tools/make_fuzz_seeds.py   (from the repository root)
"""
import os
import struct
import subprocess
import sys
import tempfile

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "fuzz", "corpus")
sys.path.insert(0, os.path.join(ROOT, "tools"))


def out(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def rng_floats(n, seed):
    return np.random.default_rng(seed).uniform(-1, 1, n).astype("<f4")


def weight_file_seeds():
    import dome_weights
    model = {"name": "toy", "input": [2, 12, 12], "layers": [
        {"type": "conv", "name": "conv1", "in": 2, "out": 3, "kernel": 3, "stride": 1, "pad": 1},
        {"type": "relu", "name": "r1"},
        {"type": "maxpool", "name": "pool1", "kernel": 2, "stride": 2, "pad": 0},
        {"type": "fc", "name": "fc1", "in": 108, "out": 2},
        {"type": "softmax", "name": "prob"}]}
    tensors = {"conv1.weight": rng_floats(54, 1).reshape(3, 2, 3, 3), "conv1.bias": rng_floats(3, 2),
               "fc1.weight": rng_floats(216, 3).reshape(2, 108), "fc1.bias": rng_floats(2, 4)}
    with tempfile.TemporaryDirectory() as tmp:
        for dtype in ("f32", "f16"):
            p = os.path.join(tmp, "w")
            dome_weights.write(p, model, tensors, {"trained": False, "source": {"kind": "seed"}}, dtype)
            out("weight_file", "toy_%s.dwt" % dtype, open(p, "rb").read())


def onnx_seeds():
    import onnx
    from onnx import helper, numpy_helper, TensorProto

    def init(name, arr):
        return numpy_helper.from_array(np.asarray(arr), name)

    for opset, fc in ((9, "gemm"), (17, "matmul")):
        nodes = [helper.make_node("Conv", ["x", "w1", "b1"], ["c1"], name="conv1", kernel_shape=[5, 5],
                                  strides=[1, 1], pads=[0, 0, 0, 0]),
                 helper.make_node("Relu", ["c1"], ["r1"], name="relu1"),
                 helper.make_node("MaxPool", ["r1"], ["p1"], name="pool1", kernel_shape=[2, 2], strides=[2, 2])]
        inits = [init("w1", rng_floats(2 * 3 * 25, 5).reshape(2, 3, 5, 5)), init("b1", rng_floats(2, 6))]
        if fc == "gemm":
            nodes.append(helper.make_node("Flatten", ["p1"], ["f"], name="flatten", axis=1))
            nodes.append(helper.make_node("Gemm", ["f", "w2", "b2"], ["g"], name="fc", transB=1))
            inits += [init("w2", rng_floats(2 * 1568, 7).reshape(2, 1568)), init("b2", rng_floats(2, 8))]
            nodes.append(helper.make_node("Softmax", ["g"], ["y"], name="prob", axis=1))
        else:
            nodes.append(helper.make_node("Reshape", ["p1", "shape"], ["f"], name="reshape"))
            nodes.append(helper.make_node("MatMul", ["f", "w2"], ["m"], name="fc"))
            nodes.append(helper.make_node("Add", ["m", "b2"], ["a"], name="bias"))
            nodes.append(helper.make_node("Sigmoid", ["a"], ["y"], name="sig"))
            inits += [init("shape", np.array([-1, 1568], dtype=np.int64)),
                      init("w2", rng_floats(1568 * 2, 9).reshape(1568, 2)), init("b2", rng_floats(2, 10))]
        g = helper.make_graph(nodes, "toy", [helper.make_tensor_value_info("x", TensorProto.FLOAT, ["N", 3, 60, 60])],
                              [helper.make_tensor_value_info("y", TensorProto.FLOAT, ["N", 2])], inits)
        m = helper.make_model(g, opset_imports=[helper.make_opsetid("", opset)])
        out("onnx", "toy_opset%d.onnx" % opset, m.SerializeToString())


CAFFE_NET = """name: "toy"
layer { name: "data" type: "%s" top: "data" top: "label" %s }
layer { name: "conv1" type: "Convolution" bottom: "data" top: "conv1"
  param { lr_mult: 1 } convolution_param { num_output: 2 kernel_size: 5 weight_filler { type: "xavier" } } }
layer { name: "relu_c1" type: "ReLU" bottom: "conv1" top: "conv1" }
layer { name: "pool1" type: "Pooling" bottom: "conv1" top: "pool1" pooling_param { pool: MAX kernel_size: 2 stride: 2 } }
layer { name: "ip1" type: "InnerProduct" bottom: "pool1" top: "ip1" inner_product_param { num_output: 2 } }
layer { name: "loss" type: "SoftmaxWithLoss" bottom: "ip1" bottom: "label" top: "loss" include { phase: TRAIN } }
layer { name: "prob" type: "Softmax" bottom: "ip1" top: "prob" }
"""


def caffe_seeds():
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.check_call(["protoc", "--python_out=" + tmp, "-I", os.path.join(ROOT, "weights", "proto"),
                               os.path.join(ROOT, "weights", "proto", "dome_caffe.proto")])
        sys.path.insert(0, tmp)
        import dome_caffe_pb2 as pb
        m = pb.NetParameter()
        for name, shapes in (("conv1", [(2, 3, 5, 5), (2,)]), ("ip1", [(2, 1568), (2,)])):
            layer = m.layer.add()
            layer.name = name
            for k, s in enumerate(shapes):
                b = layer.blobs.add()
                b.shape.dim.extend(s)
                b.data.extend(rng_floats(int(np.prod(s)), 20 + k).tolist())
        model = m.SerializeToString()
    memory = "memory_data_param { batch_size: 1 channels: 3 height: 60 width: 60 }"
    inp = "input_param { shape { dim: 1 dim: 3 dim: 60 dim: 60 } }"
    out("caffe", "toy_memorydata", (CAFFE_NET % ("MemoryData", memory)).encode() + b"\0" + model)
    out("caffe", "toy_input", (CAFFE_NET % ("Input", inp)).encode().replace(b' top: "label"', b"", 1)
        + b"\0" + model)


IR = """<?xml version="1.0" ?>
<net batch="1" name="toy" version="%d">
 <layers>
  <layer id="0" name="data" precision="FP32" type="Input">
   <output><port id="0"><dim>1</dim><dim>3</dim><dim>12</dim><dim>12</dim></port></output>
  </layer>
  <layer id="1" name="conv1" precision="FP32" type="Convolution">
   <data %s output="2"/>
   <input><port id="0"><dim>1</dim><dim>3</dim><dim>12</dim><dim>12</dim></port></input>
   <output><port id="3"><dim>1</dim><dim>2</dim><dim>8</dim><dim>8</dim></port></output>
   <blobs><weights offset="0" size="600"/><biases offset="600" size="8"/></blobs>
  </layer>
  <layer id="2" name="relu1" precision="FP32" type="ReLU">
   <input><port id="0"><dim>1</dim><dim>2</dim><dim>8</dim><dim>8</dim></port></input>
   <output><port id="1"><dim>1</dim><dim>2</dim><dim>8</dim><dim>8</dim></port></output>
  </layer>
  <layer id="3" name="pool1" precision="FP32" type="Pooling">
   <data %s pool-method="max" rounding_type="ceil"/>
   <input><port id="0"><dim>1</dim><dim>2</dim><dim>8</dim><dim>8</dim></port></input>
   <output><port id="1"><dim>1</dim><dim>2</dim><dim>4</dim><dim>4</dim></port></output>
  </layer>
  <layer id="4" name="flat" precision="FP32" type="Reshape">
   <data dim="1,32"/>
   <input><port id="0"><dim>1</dim><dim>2</dim><dim>4</dim><dim>4</dim></port></input>
   <output><port id="1"><dim>1</dim><dim>32</dim></port></output>
  </layer>
  <layer id="5" name="ip1" precision="FP32" type="FullyConnected">
   <data out-size="2"/>
   <input><port id="0"><dim>1</dim><dim>32</dim></port></input>
   <output><port id="3"><dim>1</dim><dim>2</dim></port></output>
   <blobs><weights offset="608" size="256"/><biases offset="864" size="8"/></blobs>
  </layer>
  <layer id="6" name="prob" precision="FP32" type="SoftMax">
   <data axis="1"/>
   <input><port id="0"><dim>1</dim><dim>2</dim></port></input>
   <output><port id="1"><dim>1</dim><dim>2</dim></port></output>
  </layer>
 </layers>
 <edges>
  <edge from-layer="0" from-port="0" to-layer="1" to-port="0"/>
  <edge from-layer="1" from-port="3" to-layer="2" to-port="0"/>
  <edge from-layer="2" from-port="1" to-layer="3" to-port="0"/>
  <edge from-layer="3" from-port="1" to-layer="4" to-port="0"/>
  <edge from-layer="4" from-port="1" to-layer="5" to-port="0"/>
  <edge from-layer="5" from-port="3" to-layer="6" to-port="0"/>
 </edges>
</net>
"""


def openvino_seeds():
    weights = rng_floats(872 // 4, 30).tobytes()
    v2_conv = 'kernel-x="5" kernel-y="5" stride-x="1" stride-y="1" pad-x="0" pad-y="0" group="1" stride="1,1,1,1"'
    v2_pool = 'kernel-x="2" kernel-y="2" stride-x="2" stride-y="2" pad-x="0" pad-y="0" exclude-pad="false"'
    v4_conv = 'kernel="5,5" strides="1,1" pads_begin="0,0" pads_end="0,0" dilations="1,1" group="1"'
    v4_pool = 'kernel="2,2" strides="2,2" pads_begin="0,0" pads_end="0,0" exclude-pad="true"'
    out("openvino", "toy_v2", (IR % (2, v2_conv, v2_pool)).encode() + b"\0" + weights)
    out("openvino", "toy_v4", (IR % (4, v4_conv, v4_pool)).encode() + b"\0" + weights)


def gpd_seeds():
    # Byte 0: model index (255 = infer); 8 little-endian 16-bit file lengths.
    lengths = [20 * 3 * 25 * 4, 80, 64, 16, 64, 16, 32, 8]
    body = rng_floats(sum(lengths) // 4, 40).tobytes()
    out("gpd", "lenet3_short_files", bytes([255]) + struct.pack("<8H", *lengths) + body)
    out("gpd", "model_lenet15", bytes([0]) + struct.pack("<8H", *[16] * 8) + rng_floats(32, 41).tobytes())


if __name__ == "__main__":
    weight_file_seeds()
    onnx_seeds()
    caffe_seeds()
    openvino_seeds()
    gpd_seeds()
