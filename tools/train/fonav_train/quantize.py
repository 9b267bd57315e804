"""Static int8 quantisation (QDQ, activations U8, weights S8 per channel) of an exported model,
calibrated on dataset samples. Writes <out>.onnx and <out>.json (the source metadata plus
`quantization`).

    python -m fonav_train.quantize --model services/predictor/models/warehouse-enll.onnx \
        --dataset runs/datasets/warehouse --out services/predictor/models/warehouse-enll-int8
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
from pathlib import Path

import numpy as np
from onnxruntime.quantization import CalibrationDataReader, QuantFormat, QuantType, quantize_static
from onnxruntime.quantization.shape_inference import quant_pre_process

from . import data
from .tensor import InputSpec


class Reader(CalibrationDataReader):
    def __init__(self, name: str, x: np.ndarray, batch: int = 8):
        self.name, self.x, self.batch, self.i = name, x, batch, 0

    def get_next(self):
        if self.i >= len(self.x):
            return None
        b = self.x[self.i : self.i + self.batch]
        self.i += self.batch
        return {self.name: b}


def main() -> int:
    p = argparse.ArgumentParser(description="Static int8 (QDQ) quantisation of a fonav model.")
    p.add_argument("--model", type=Path, required=True)
    p.add_argument("--dataset", type=Path, required=True, help="calibration data (`fonav dataset` output)")
    p.add_argument("--out", type=Path, required=True, help="output path without extension")
    p.add_argument("--calibration", type=int, default=200, help="calibration samples")
    p.add_argument("--seed", type=int, default=2)
    args = p.parse_args()
    args.model, args.dataset, args.out = (x.resolve() for x in (args.model, args.dataset, args.out))
    meta = json.loads(args.model.with_suffix(".json").read_text())
    spec = InputSpec(meta["crop_px"], meta["resolution_m_px"], meta["history"])
    samples = data.read_samples(args.dataset)
    idx = np.random.default_rng(args.seed).permutation(len(samples))[: args.calibration]
    x, _ = data.build(samples, spec, idx)
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        # The quantiser leaves scratch files in the working directory.
        os.chdir(tmp)
        pre = Path(tmp) / "pre.onnx"
        quant_pre_process(str(args.model), str(pre), skip_symbolic_shape=True)
        quantize_static(
            str(pre),
            str(args.out.with_suffix(".onnx")),
            Reader(meta["input_name"], x),
            quant_format=QuantFormat.QDQ,
            activation_type=QuantType.QUInt8,
            weight_type=QuantType.QInt8,
            per_channel=True,
        )
        os.chdir(here)
    meta["quantization"] = {"format": "qdq", "activations": "u8", "weights": "s8 per channel",
                            "calibration_samples": len(x), "calibration_dataset": str(args.dataset)}
    args.out.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")
    print(f"quantize: wrote {args.out.with_suffix('.onnx')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
