"""The predictor's input tensor: ONE definition, implemented here and in
services/predictor/src/input.rs (a golden test holds them together to 1e-6).

A square crop of `crop_px` pixels at `resolution` m/px centred on the person's current position.
Channel i < history: D(u, v) = ‖c(u, v) − p_i‖ / max_{u,v} ‖c − p_i‖ in pixels, c the pixel
centre, p_i the i-th of the last `history` positions (oldest first; a short history is padded at
the end with its last position). Channel `history`: the scene (free 1, occupied 0). C × H × W,
row 0 at the top (largest y)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .scene import StaticMap


@dataclass(frozen=True)
class InputSpec:
    crop_px: int = 64
    resolution: float = 0.2
    history: int = 5

    @property
    def channels(self) -> int:
        return self.history + 1

    def grid_min(self, centre: np.ndarray) -> np.ndarray:
        half = self.crop_px * self.resolution * 0.5  # Rust's Grid::centred order
        return np.asarray(centre, dtype=np.float64) - half

    def world_to_pixel(self, centre: np.ndarray, p: np.ndarray) -> np.ndarray:
        """Continuous (col, row) of world points `p` (…, 2) in the crop around `centre`."""
        lo = self.grid_min(centre)
        max_y = lo[1] + self.crop_px * self.resolution
        p = np.asarray(p, dtype=np.float64)
        return np.stack([(p[..., 0] - lo[0]) / self.resolution, (max_y - p[..., 1]) / self.resolution], -1)

    def write(self, scene: StaticMap, history: np.ndarray) -> np.ndarray:
        """The C × H × W float32 tensor for `history` ((n, 2) world metres, oldest first)."""
        history = np.asarray(history, dtype=np.float64)
        now = history[-1]
        recent = history[-self.history :]
        if len(recent) < self.history:
            recent = np.concatenate([recent, np.repeat(now[None], self.history - len(recent), 0)])
        n = self.crop_px
        out = np.empty((self.channels, n, n), dtype=np.float32)
        c = np.arange(n, dtype=np.float64) + 0.5
        px = self.world_to_pixel(now, recent)
        for i, (u, v) in enumerate(px):
            # Same arithmetic order as the Rust side: the distance in f64, rounded to f32, then
            # divided by the channel's f32 maximum.
            d = np.sqrt((c[None, :] - u) ** 2 + (c[:, None] - v) ** 2).astype(np.float32)
            m = d.max()
            out[i] = d / m if m > 0 else d
        out[self.history] = scene.rasterise(self.grid_min(now), self.resolution, n, n)
        return out
