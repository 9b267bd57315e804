"""`fonav dataset` output (samples.csv + dataset.json, world metres) as training tensors."""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .scene import StaticMap
from .tensor import InputSpec

# The map each dataset scene is drawn on (sim/maps/<name>.toml).
SCENE_MAPS = {"warehouse": "warehouse", "hospital": "hospital", "crossroad": "crossroad"}


@dataclass
class Samples:
    """Histories (n, 5, 2) and futures (n, 20, 2) in world metres, with the manifest."""

    past: np.ndarray
    future: np.ndarray
    manifest: dict

    def __len__(self) -> int:
        return len(self.past)


def read_samples(directory: Path) -> Samples:
    directory = Path(directory)
    manifest = json.loads((directory / "dataset.json").read_text())
    past, future = [], []
    with open(directory / "samples.csv", newline="") as f:
        rows = csv.reader(f)
        header = next(rows)
        ps = [header.index(f"p{k}") for k in range(5)]
        ts = [i for i, h in enumerate(header) if h.startswith("T")]
        for row in rows:
            past.append([[float(v) for v in row[i].split("_")[:2]] for i in ps])
            future.append([[float(v) for v in row[i].split("_")] for i in ts])
    return Samples(np.asarray(past), np.asarray(future), manifest)


def build(samples: Samples, spec: InputSpec, index: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Input tensors (n, C, H, W) and labels (n, T, 2) in continuous crop pixels for the chosen
    samples."""
    scene = StaticMap.load(SCENE_MAPS[samples.manifest["scene"]])
    x = np.empty((len(index), spec.channels, spec.crop_px, spec.crop_px), dtype=np.float32)
    y = np.empty((len(index), samples.future.shape[1], 2), dtype=np.float32)
    for j, i in enumerate(index):
        hist = samples.past[i]
        x[j] = spec.write(scene, hist)
        y[j] = spec.world_to_pixel(hist[-1], samples.future[i])
    return x, y
