"""fonav's static maps (sim/maps/<name>.toml, world metres) and their rasterisation.

Mirrors shared-types/src/raster.rs: a pixel is free when its centre lies inside the boundary and
outside every obstacle; polygons are closed, and a centre within EDGE_TOLERANCE_M of an outline
counts as on it (inside). Row 0 is the top row (largest y)."""

from __future__ import annotations

import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

EDGE_TOLERANCE_M = 1e-9
REPO = Path(__file__).resolve().parents[3]


def _ccw(ring: np.ndarray) -> np.ndarray:
    area = 0.5 * np.sum(ring[:, 0] * np.roll(ring[:, 1], -1) - np.roll(ring[:, 0], -1) * ring[:, 1])
    return ring if area > 0 else ring[::-1].copy()


@dataclass
class ConvexPolygon:
    """A convex ring in counter-clockwise order with its edges' outward unit normals."""

    vertices: np.ndarray  # (n, 2)
    normals: np.ndarray  # (n, 2)

    @classmethod
    def from_ring(cls, ring) -> "ConvexPolygon":
        v = _ccw(np.asarray(ring, dtype=np.float64))
        edge = np.roll(v, -1, axis=0) - v
        n = np.stack([edge[:, 1], -edge[:, 0]], axis=1)
        n /= np.linalg.norm(n, axis=1, keepdims=True)
        return cls(v, n)

    def margin(self, px: np.ndarray, py: np.ndarray) -> np.ndarray:
        """Largest signed distance to the edge lines: negative inside, positive outside."""
        m = np.full(px.shape, -np.inf)
        for (vx, vy), (nx, ny) in zip(self.vertices, self.normals):
            m = np.maximum(m, nx * (px - vx) + ny * (py - vy))
        return m


@dataclass
class StaticMap:
    """The boundary and obstacles of one fonav map."""

    name: str
    boundary: ConvexPolygon
    obstacles: list[ConvexPolygon]

    @classmethod
    def load(cls, name: str) -> "StaticMap":
        path = REPO / "sim" / "maps" / f"{name}.toml"
        spec = tomllib.loads(path.read_text())
        return cls(
            spec["name"],
            ConvexPolygon.from_ring(spec["boundary"]),
            [ConvexPolygon.from_ring(o) for o in spec["obstacles"]],
        )

    def rasterise(self, min_xy: np.ndarray, resolution: float, width: int, height: int) -> np.ndarray:
        """Free = 1, occupied = 0 on the grid whose outer bottom-left corner is `min_xy`."""
        cols = np.arange(width, dtype=np.float64) + 0.5
        rows = np.arange(height, dtype=np.float64) + 0.5
        max_y = min_xy[1] + height * resolution
        px = (min_xy[0] + cols * resolution)[None, :].repeat(height, 0)
        py = (max_y - rows * resolution)[:, None].repeat(width, 1)
        free = self.boundary.margin(px, py) <= EDGE_TOLERANCE_M
        for o in self.obstacles:
            free &= ~(o.margin(px, py) <= EDGE_TOLERANCE_M)
        return free.astype(np.float32)
