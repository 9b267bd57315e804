"""Stores a model's float weights as float16, halving the file, while the graph still computes
in float32: each weight goes through a Cast that ONNX Runtime folds into a float32 constant when
it loads the model, so inference costs what it did. Only the weights are rounded (relative error
≤ 2⁻¹¹); `--check` reports how far the outputs move on random inputs.

    python -m fonav_train.compact MODEL.onnx [...] [--check]

The model's metadata JSON gets `"weights": "float16"`; a model already compact is left alone.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import onnx
from onnx import TensorProto, helper, numpy_helper

# Small tensors (biases, PELU parameters, shapes) are not worth a node each.
MIN_ELEMENTS = 256


def compact(model: onnx.ModelProto) -> tuple[onnx.ModelProto, int]:
    """Returns the model with every large float32 initializer stored as float16 behind a Cast,
    and how many initializers were converted."""
    graph = model.graph
    casts, kept, converted = [], [], 0
    for init in graph.initializer:
        if init.data_type != TensorProto.FLOAT or int(np.prod(init.dims)) < MIN_ELEMENTS:
            kept.append(init)
            continue
        half = numpy_helper.from_array(numpy_helper.to_array(init).astype(np.float16), init.name + "_f16")
        kept.append(half)
        casts.append(helper.make_node("Cast", [half.name], [init.name], to=TensorProto.FLOAT, name=init.name + "_cast"))
        converted += 1
    del graph.initializer[:]
    graph.initializer.extend(kept)
    nodes = casts + list(graph.node)
    del graph.node[:]
    graph.node.extend(nodes)
    onnx.checker.check_model(model)
    return model, converted


def max_output_change(before: Path, after: Path, seed: int = 1) -> float:
    """Largest relative change of the first output over a batch of random inputs."""
    import onnxruntime as ort

    a = ort.InferenceSession(str(before), providers=["CPUExecutionProvider"])
    b = ort.InferenceSession(str(after), providers=["CPUExecutionProvider"])
    inp = a.get_inputs()[0]
    shape = [d if isinstance(d, int) else 4 for d in inp.shape]
    x = np.random.default_rng(seed).random(shape, dtype=np.float32)
    ya = a.run(None, {inp.name: x})[0]
    yb = b.run(None, {inp.name: x})[0]
    return float(np.max(np.abs(ya - yb)) / max(np.max(np.abs(ya)), 1e-12))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("models", nargs="+", type=Path)
    ap.add_argument("--check", action="store_true", help="report the outputs' largest relative change")
    args = ap.parse_args()
    for path in args.models:
        meta_path = path.with_suffix(".json")
        meta = json.loads(meta_path.read_text()) if meta_path.exists() else {}
        if meta.get("weights") == "float16":
            print(f"{path}: already float16, left alone")
            continue
        original = path.with_suffix(".f32.onnx")
        size = path.stat().st_size
        model, n = compact(onnx.load(path))
        path.rename(original)
        onnx.save(model, path)
        change = max_output_change(original, path) if args.check else None
        original.unlink()
        meta["weights"] = "float16"
        if meta_path.exists():
            meta_path.write_text(json.dumps(meta, indent=2) + "\n")
        note = f", outputs moved by ≤ {change:.2e} (relative)" if change is not None else ""
        print(f"{path}: {n} initializers, {size} → {path.stat().st_size} B{note}")


if __name__ == "__main__":
    main()
