"""Dome's training-data format (docs/training.md), read side.

A dataset is a folder:
  manifest.json              {"format": "dome-dataset", "version": 1, "kind": "classifier" | "proposal",
                              "channels": C, "image_size": 60, "outputs": 2 | 196,
                              "chunks": [{"name": ..., "split": ..., "count": N, "positives": P}], ...}
  <chunk>.images.u8          N x 60 x 60 x C uint8, GPD's HWC image layout (the encoders' 8-bit output)
  <chunk>.labels.u8          classifier: N bytes 0/1; proposal: N x 196 bytes 0/1
Splits are named by the generator: "train", "val", "test_instances", "test_family".
"""
import hashlib
import json
import os

import numpy as np

FORMAT = "dome-dataset"
VERSION = 1


def manifest_hash(folder):
    with open(os.path.join(folder, "manifest.json"), "rb") as f:
        return hashlib.sha256(f.read()).hexdigest()


def load_manifest(folder):
    path = os.path.join(folder, "manifest.json")
    with open(path) as f:
        m = json.load(f)
    if m.get("format") != FORMAT or m.get("version") != VERSION:
        raise ValueError("%s: not a version-%d Dome dataset" % (path, VERSION))
    for key in ("kind", "channels", "image_size", "outputs", "chunks"):
        if key not in m:
            raise ValueError("%s: missing '%s'" % (path, key))
    return m


def load_split(folder, split):
    """Returns (images uint8 N x C x S x S, labels uint8 N or N x 196) of one split."""
    m = load_manifest(folder)
    c, s, outputs = m["channels"], m["image_size"], m["outputs"]
    images, labels = [], []
    for chunk in m["chunks"]:
        if chunk["split"] != split:
            continue
        n = chunk["count"]
        img = np.fromfile(os.path.join(folder, chunk["name"] + ".images.u8"), dtype=np.uint8)
        lab = np.fromfile(os.path.join(folder, chunk["name"] + ".labels.u8"), dtype=np.uint8)
        per_label = 1 if m["kind"] == "classifier" else outputs
        if img.size != n * s * s * c or lab.size != n * per_label:
            raise ValueError("%s: chunk %s has the wrong size" % (folder, chunk["name"]))
        images.append(img.reshape(n, s, s, c).transpose(0, 3, 1, 2))
        labels.append(lab.reshape(n) if per_label == 1 else lab.reshape(n, per_label))
    if not images:
        return np.zeros((0, c, s, s), np.uint8), np.zeros((0,) if m["kind"] == "classifier" else (0, outputs), np.uint8)
    return np.concatenate(images), np.concatenate(labels)


def write_chunk(folder, name, split, images_nhwc, labels):
    """Appends one chunk (used by tests and small generators written in Python)."""
    os.makedirs(folder, exist_ok=True)
    np.ascontiguousarray(images_nhwc, dtype=np.uint8).tofile(os.path.join(folder, name + ".images.u8"))
    np.ascontiguousarray(labels, dtype=np.uint8).tofile(os.path.join(folder, name + ".labels.u8"))
    return {"name": name, "split": split, "count": int(images_nhwc.shape[0]), "positives": int(np.asarray(labels).sum())}
