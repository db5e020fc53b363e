"""Loads a marsnav model.safetensors with numpy and prints the Q-values of one input, given as arguments.

The layout is PyTorch's nn.Sequential(Linear, ReLU, ..., Linear): "0.weight" is [out x in], and so on.
"""
import json
import sys

import numpy as np
from safetensors.numpy import load_file

policy_dir, *inputs = sys.argv[1:]
sizes = json.load(open(f"{policy_dir}/policy.json"))["sizes"]
tensors = load_file(f"{policy_dir}/model.safetensors")
x = np.array([float(v) for v in inputs], dtype=np.float32)
assert x.shape == (sizes[0],), (x.shape, sizes)
for i in range(len(sizes) - 1):
    w, b = tensors[f"{2 * i}.weight"], tensors[f"{2 * i}.bias"]
    assert w.shape == (sizes[i + 1], sizes[i]) and w.dtype == np.float32
    x = w @ x + b
    if i < len(sizes) - 2:
        x = np.maximum(x, 0.0)
print(" ".join(f"{v:.6f}" for v in x))
