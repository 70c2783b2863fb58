"""Read and write Dome's native weight files from Python (docs/weight-format.md).

Used by the golden-test generator and the training scripts. Needs only the
standard library and numpy.
"""
import json
import struct
import zlib

import numpy as np

MAGIC = b"DOMEWGTS"
VERSION = 1
BYTE_ORDER_MARK = 0x01020304
PREFIX_BYTES = 40
ALIGN = 64


def _align(n):
    return (n + ALIGN - 1) // ALIGN * ALIGN


def conv(name, cin, cout, kernel=5, stride=1, pad=0):
    return {"type": "conv", "name": name, "in": cin, "out": cout,
            "kernel": kernel, "stride": stride, "pad": pad}


def lenet_model(channels, relu_after_conv, outputs=2, name=None, sigmoid=False):
    """The layer list of models/models.cpp (lenet-C[-relu], psn-196[-relu])."""
    layers = [conv("conv1", channels, 20)]
    if relu_after_conv:
        layers.append({"type": "relu", "name": "relu_conv1"})
    layers.append({"type": "maxpool", "name": "pool1", "kernel": 2, "stride": 2, "pad": 0})
    layers.append(conv("conv2", 20, 50))
    if relu_after_conv:
        layers.append({"type": "relu", "name": "relu_conv2"})
    layers.append({"type": "maxpool", "name": "pool2", "kernel": 2, "stride": 2, "pad": 0})
    layers.append({"type": "fc", "name": "fc1", "in": 7200, "out": 500})
    layers.append({"type": "relu", "name": "relu_fc1"})
    layers.append({"type": "fc", "name": "fc2", "in": 500, "out": outputs})
    if sigmoid:
        layers.append({"type": "sigmoid", "name": "sigmoid"})
    return {"name": name, "input": [channels, 60, 60], "layers": layers}


def model_by_name(name):
    relu = name.endswith("-relu")
    base = name[:-5] if relu else name
    if base == "psn-196":
        return lenet_model(3, relu, outputs=196, name=name, sigmoid=True)
    if base.startswith("lenet-"):
        return lenet_model(int(base[6:]), relu, name=name)
    raise ValueError("unknown model " + name)


def write(path, model, tensors, metadata, dtype="f32", half_from=None):
    """tensors: dict name -> numpy array in canonical layout (OIHW / OI).

    half_from: store tensors with at least this many values as f16 (the rest
    as `dtype`): fc1 dominates a file, while small tensors such as conv1 with
    the folded 1/255 scale would fall into f16's subnormal range."""
    entries, chunks, offset = [], [], 0
    for name in sorted(tensors):
        arr = np.ascontiguousarray(tensors[name])
        d = "f32" if name == "orientations" else dtype
        if half_from is not None and name != "orientations" and arr.size >= half_from:
            d = "f16"
        raw = arr.astype("<f4" if d == "f32" else "<f2").tobytes()
        entries.append({"name": name, "shape": list(arr.shape), "dtype": d, "offset": offset,
                        "bytes": len(raw), "crc32": zlib.crc32(raw) & 0xFFFFFFFF})
        padded = raw + b"\0" * (_align(len(raw)) - len(raw))
        chunks.append(padded)
        offset += len(padded)
    header = json.dumps({"format": "dome-weights", "model": model, "metadata": metadata,
                         "tensors": entries}, separators=(",", ":")).encode()
    data = b"".join(chunks)
    pad = _align(PREFIX_BYTES + len(header)) - PREFIX_BYTES - len(header)
    body = header + b"\0" * pad + data
    crc = zlib.crc32(body) & 0xFFFFFFFF
    prefix = MAGIC + struct.pack("<IIQQII", VERSION, BYTE_ORDER_MARK, len(header), len(data), crc, 0)
    with open(path + ".tmp", "wb") as f:
        f.write(prefix + body)
    import os
    os.replace(path + ".tmp", path)


def read(path):
    """Returns (model, tensors, metadata); checks magic, version and checksums."""
    with open(path, "rb") as f:
        blob = f.read()
    if blob[:8] != MAGIC:
        raise ValueError(path + ": not a Dome weight file")
    version, bom, hlen, dlen, crc, _ = struct.unpack("<IIQQII", blob[8:PREFIX_BYTES])
    if version != VERSION or bom != BYTE_ORDER_MARK:
        raise ValueError(path + ": unsupported version or byte order")
    if zlib.crc32(blob[PREFIX_BYTES:]) & 0xFFFFFFFF != crc:
        raise ValueError(path + ": checksum mismatch")
    header = json.loads(blob[PREFIX_BYTES:PREFIX_BYTES + hlen])
    data = blob[_align(PREFIX_BYTES + hlen):]
    tensors = {}
    for e in header["tensors"]:
        raw = data[e["offset"]:e["offset"] + e["bytes"]]
        dt = "<f4" if e["dtype"] == "f32" else "<f2"
        tensors[e["name"]] = np.frombuffer(raw, dtype=dt).astype(np.float32).reshape(e["shape"])
    return header["model"], tensors, header.get("metadata", {})
