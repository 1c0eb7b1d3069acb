#!/usr/bin/python3
"""Writes the tiny YOLOv8-layout ONNX fixtures the perception tests load through OpenCV DNN.

yolo_fixture.onnx: input "images" [1, 3, 640, 640] (RGB in [0, 1]), output "output0" [1, 4 + 3, 8]
in the YOLOv8 layout (rows cx, cy, w, h in input pixels, then one score row per class). The eight
candidates are constants except candidate 5, whose score is 0.6 + 0.3 * mean(red channel): a red
image lifts it over the 0.8 threshold, which shows the pixels reach the network in RGB order and
scaled to [0, 1]. The graph is GlobalAveragePool -> Flatten -> Gemm -> Reshape, ops every OpenCV
DNN importer supports.

yolo_wrong_shape.onnx: the same network without the final Reshape, so its output is [1, 56] - a
model the detector must refuse.

Run with Debian's python3-onnx: /usr/bin/python3 make_yolo_fixture.py OUT_DIR
"""
import os
import sys

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

CLASSES = ["bucket", "shovel", "hose"]
# (cx, cy, w, h, class, score) in the 640x640 letterboxed input.
CANDIDATES = [
    (200, 300, 100, 80, 0, 0.95),  # bucket
    (205, 302, 100, 80, 0, 0.90),  # the same bucket again: per-class NMS removes it
    (210, 300, 100, 80, 1, 0.92),  # a shovel overlapping the bucket: another class, kept
    (450, 200, 60, 120, 2, 0.85),  # hose
    (500, 500, 50, 50, 2, 0.50),   # below the 0.8 threshold
    (100, 100, 40, 40, 1, 0.60),   # red-sensitive shovel: 0.6 + 0.3 * mean red
    (600, 100, 30, 30, 0, 0.81),   # bucket just over the threshold
    (0, 0, 0, 0, 0, 0.0),          # empty slot
]
RED_SENSITIVE = 5
BACKGROUND_SCORE = 0.02


def build(with_reshape):
    rows = 4 + len(CLASSES)
    n = len(CANDIDATES)
    bias = np.zeros((rows, n), dtype=np.float32)
    weights = np.zeros((3, rows, n), dtype=np.float32)
    for j, (cx, cy, w, h, cls, score) in enumerate(CANDIDATES):
        bias[0:4, j] = (cx, cy, w, h)
        if w > 0:
            bias[4:, j] = BACKGROUND_SCORE
            bias[4 + cls, j] = score
    weights[0, 4 + CANDIDATES[RED_SENSITIVE][4], RED_SENSITIVE] = 0.3

    nodes = [
        helper.make_node("GlobalAveragePool", ["images"], ["pooled"]),
        helper.make_node("Flatten", ["pooled"], ["flat"], axis=1),
        # transB as PyTorch exports linear layers: the weights are [outputs, inputs].
        helper.make_node("Gemm", ["flat", "weights", "bias"], ["scores" if with_reshape else "output0"],
                         transB=1),
    ]
    initializers = [
        numpy_helper.from_array(weights.reshape(3, rows * n).T.copy(), "weights"),
        numpy_helper.from_array(bias.reshape(rows * n), "bias"),
    ]
    if with_reshape:
        nodes.append(helper.make_node("Reshape", ["scores", "shape"], ["output0"]))
        initializers.append(numpy_helper.from_array(np.array([1, rows, n], dtype=np.int64), "shape"))
        out_shape = [1, rows, n]
    else:
        out_shape = [1, rows * n]
    graph = helper.make_graph(
        nodes, "yolo_fixture",
        [helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, 640, 640])],
        [helper.make_tensor_value_info("output0", TensorProto.FLOAT, out_shape)],
        initializers)
    model = helper.make_model(graph, producer_name="losae-fixture",
                              opset_imports=[helper.make_opsetid("", 13)])
    model.ir_version = 7
    onnx.checker.check_model(model)
    return model


def main():
    out_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    onnx.save(build(True), os.path.join(out_dir, "yolo_fixture.onnx"))
    onnx.save(build(False), os.path.join(out_dir, "yolo_wrong_shape.onnx"))
    with open(os.path.join(out_dir, "yolo_fixture.names"), "w") as f:
        f.write("\n".join(CLASSES) + "\n")


if __name__ == "__main__":
    main()
