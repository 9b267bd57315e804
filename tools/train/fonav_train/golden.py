"""Writes the input-tensor golden file that the Rust side is tested against
(tests/data/predictor-input-golden.{json,f32}): a few histories on fonav's maps and the tensors
this package builds for them. The Rust test (tests/tests/predictor_input.rs) rebuilds each
tensor with services/predictor's InputSpec and requires agreement to 1e-6.

    python -m fonav_train.golden [--check]
"""

from __future__ import annotations

import argparse
import json

import numpy as np

from .scene import REPO, StaticMap
from .tensor import InputSpec

OUT = REPO / "tests" / "data" / "predictor-input-golden"

# (map, crop_px, resolution, history): close to obstacles, a short (padded) history, a crop
# hanging over the boundary, a person standing still, and other maps and crop sizes.
CASES = [
    ("warehouse", 64, 0.2, [[-3.1, 11.2], [-2.95, 11.05], [-2.7, 10.93], [-2.5, 10.8], [-2.26, 10.71]]),
    ("warehouse", 64, 0.2, [[5.5, 6.0], [5.62, 6.4]]),
    ("warehouse", 64, 0.2, [[-14.0, -13.1], [-14.1, -13.4], [-14.2, -13.8], [-14.3, -14.1], [-14.4, -14.5]]),
    ("warehouse", 32, 0.1, [[-2.8, 9.0]] * 5),
    ("crossroad", 64, 0.2, [[5.0, 2.0], [5.02, 2.2], [4.97, 2.41], [5.01, 2.6], [5.0, 2.8]]),
    ("hospital", 48, 0.25, [[-11.9, 1.8], [-11.7, 1.85], [-11.5, 1.9], [-11.3, 1.95], [-11.1, 2.0]]),
]


def build() -> tuple[list[dict], np.ndarray]:
    manifest, tensors = [], []
    for name, crop, res, hist in CASES:
        t = InputSpec(crop, res, 5).write(StaticMap.load(name), np.asarray(hist))
        manifest.append({"map": name, "crop_px": crop, "resolution_m_px": res, "history": hist, "values": t.size})
        tensors.append(t.ravel())
    return manifest, np.concatenate(tensors).astype("<f4")


def main() -> int:
    p = argparse.ArgumentParser(description="Write (or --check) the predictor-input golden file.")
    p.add_argument("--check", action="store_true", help="fail if the committed file differs")
    args = p.parse_args()
    manifest, values = build()
    if args.check:
        old = np.fromfile(OUT.with_suffix(".f32"), dtype="<f4")
        same = json.loads(OUT.with_suffix(".json").read_text())["cases"] == manifest and np.array_equal(old, values)
        print("golden: up to date" if same else "golden: differs from the committed file")
        return 0 if same else 1
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.with_suffix(".json").write_text(json.dumps({"layout": "C x H x W per case, little-endian f32, cases in order",
                                                    "cases": manifest}, indent=1) + "\n")
    values.tofile(OUT.with_suffix(".f32"))
    print(f"golden: {len(manifest)} cases, {values.size} values in {OUT.with_suffix('.f32')}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
