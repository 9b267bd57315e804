"""The four training losses of reference §6.4, on B × T × H × W network outputs and B × T × 2
label positions in continuous crop pixels (col, row; pixel centres at +0.5).

The mask A is the 2-D Gaussian pdf around each label with σ = 10 px at the authors' 0.1 m/px,
i.e. σ = 1 m, scaled to the crop's resolution. Ā = A / max A with Ā < 0.1 set to 0."""

from __future__ import annotations

import math

import torch
from torch.nn import functional as F

LOSSES = ("enll", "nll", "kld", "bce")
SIGMA_M = 1.0  # 10 px at 0.1 m/px
MASK_FLOOR = 0.1


def gaussian_mask(labels: torch.Tensor, h: int, w: int, sigma_px: float, normalised: bool) -> torch.Tensor:
    """A (pdf) or Ā (normalised, floored) for every label: B × T × H × W."""
    cols = torch.arange(w, dtype=labels.dtype, device=labels.device) + 0.5
    rows = torch.arange(h, dtype=labels.dtype, device=labels.device) + 0.5
    dx = cols.view(1, 1, 1, w) - labels[..., 0, None, None]
    dy = rows.view(1, 1, h, 1) - labels[..., 1, None, None]
    a = torch.exp(-(dx**2 + dy**2) / (2 * sigma_px**2)) / (2 * math.pi * sigma_px**2)
    if not normalised:
        return a
    a = a / a.amax(dim=(2, 3), keepdim=True).clamp_min(1e-30)
    return torch.where(a < MASK_FLOOR, torch.zeros_like(a), a)


def loss(kind: str, out: torch.Tensor, labels: torch.Tensor, sigma_px: float) -> torch.Tensor:
    """The batch mean of the summed-over-steps loss `kind` (BCE: mean over all elements)."""
    b, t, h, w = out.shape
    flat = lambda x: x.reshape(b, t, h * w)  # noqa: E731
    if kind == "enll":
        m = flat(gaussian_mask(labels, h, w, sigma_px, True))
        e = flat(out)
        per = -torch.log((e * m).sum(-1)) + torch.log(e.sum(-1))
    elif kind == "nll":
        m = flat(gaussian_mask(labels, h, w, sigma_px, True))
        e = flat(out)
        per = -torch.logsumexp(-e + torch.log(m), -1) + torch.logsumexp(-e, -1)
    elif kind == "kld":
        a = flat(gaussian_mask(labels, h, w, sigma_px, False))
        e = flat(out)
        per = (a * e).sum(-1) + a.sum(-1) * torch.logsumexp(-e, -1)
    elif kind == "bce":
        m = gaussian_mask(labels, h, w, sigma_px, True)
        return F.binary_cross_entropy_with_logits(out, m)
    else:
        raise ValueError(f"loss {kind!r}: expected one of {LOSSES}")
    return per.sum(-1).mean()


def output_layer_for(kind: str) -> str:
    """ENLL models end in PELU; the authors' BCE, KLD and NLL models have no output layer."""
    return "pelu" if kind == "enll" else "none"
