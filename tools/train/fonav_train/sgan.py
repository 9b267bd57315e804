"""MPC-SGAN's predictor: a Social-GAN-style generator (Gupta et al., CVPR 2018), fonav's own
implementation, sized as in the authors' runs (reference §8: checkpoint `sgan_eth12`):
embedding 16, encoder and decoder LSTM hidden 32, one layer, MLP 64, noise dimension 8 gaussian,
pooling none (so people are independent), bottleneck 8, no dropout or batch norm, 20 samples.

- Generator: relative displacements → Linear(2, 16) → LSTM(16, 32) encoder; its last hidden
  state → MLP(32 → 64 → 24, ReLU) joined with the noise (8) is the decoder's initial hidden
  state (cell state zero); the decoder LSTM(16, 32) is fed the embedding of the last
  displacement, Linear(32, 2) gives the next one, which is fed back; positions are the cumulative
  sum (offsets from the current position, world metres).
- Discriminator: the whole displacement sequence (observed + predicted) → Linear(2, 16) →
  LSTM(16, 32) → MLP(32 → 64 → 1) logit.
- Loss (SGAN paper): generator = BCE(D(fake), 1) + λ·best-of-k L2 ("variety loss", k samples
  per person, only the closest to the truth counts), discriminator = BCE(D(real), 1) +
  BCE(D(fake), 0).

Where fonav differs: the history is fonav's (5 positions at 0.2 s, the tracks' length and the
datasets'), not 8 at 0.4 s, and the generator predicts the full 20 steps × 0.2 s = 4 s at the
tick rate. The authors resampled to 0.4 s and back but kept only 12 points (0.4…2.6 s) padded
with the last to 20 (a quirk); fonav does not. The noise is per person and sample (the
authors' "global" noise is shared by a scene's people; without pooling that only correlates
them) and is an explicit graph input, so Rust draws it from a seeded generator."""

from __future__ import annotations

import torch
from torch import nn

EMBED, HIDDEN, MLP, NOISE = 16, 32, 64, 8
SAMPLES = 20


class Generator(nn.Module):
    """(displacements B × H × 2, noise B × S × 8) → offsets B × S × T × 2."""

    def __init__(self, steps: int):
        super().__init__()
        self.steps = steps
        self.enc_embed = nn.Linear(2, EMBED)
        self.encoder = nn.LSTMCell(EMBED, HIDDEN)
        self.context = nn.Sequential(nn.Linear(HIDDEN, MLP), nn.ReLU(), nn.Linear(MLP, HIDDEN - NOISE), nn.ReLU())
        self.dec_embed = nn.Linear(2, EMBED)
        self.decoder = nn.LSTMCell(EMBED, HIDDEN)
        self.to_step = nn.Linear(HIDDEN, 2)

    def forward(self, displacements: torch.Tensor, noise: torch.Tensor) -> torch.Tensor:
        b, s = noise.shape[0], noise.shape[1]
        h = displacements.new_zeros(b, HIDDEN)
        c = displacements.new_zeros(b, HIDDEN)
        for t in range(displacements.shape[1]):
            h, c = self.encoder(self.enc_embed(displacements[:, t]), (h, c))
        ctx = self.context(h)[:, None, :].expand(b, s, HIDDEN - NOISE)
        h = torch.cat([ctx, noise], -1).reshape(b * s, HIDDEN)
        c = torch.zeros_like(h)
        last = displacements[:, -1][:, None, :].expand(b, s, 2).reshape(b * s, 2)
        out = []
        for _ in range(self.steps):
            h, c = self.decoder(self.dec_embed(last), (h, c))
            last = self.to_step(h)
            out.append(last)
        steps = torch.stack(out, 1).reshape(b, s, self.steps, 2)
        return torch.cumsum(steps, 2)


class Discriminator(nn.Module):
    """Displacement sequences B × L × 2 → realness logits B."""

    def __init__(self):
        super().__init__()
        self.embed = nn.Linear(2, EMBED)
        self.encoder = nn.LSTM(EMBED, HIDDEN, batch_first=True)
        self.classify = nn.Sequential(nn.Linear(HIDDEN, MLP), nn.ReLU(), nn.Linear(MLP, 1))

    def forward(self, seq: torch.Tensor) -> torch.Tensor:
        _, (h, _) = self.encoder(self.embed(seq))
        return self.classify(h[-1])[:, 0]


def displacements(past: torch.Tensor) -> torch.Tensor:
    """Positions B × H × 2 → the H − 1 displacements between them."""
    return past[:, 1:] - past[:, :-1]


def full_sequence(obs: torch.Tensor, offsets: torch.Tensor) -> torch.Tensor:
    """Observed displacements B × (H−1) × 2 and future offsets B × T × 2 → all displacements."""
    future = torch.diff(offsets, dim=1, prepend=torch.zeros_like(offsets[:, :1]))
    return torch.cat([obs, future], 1)


def variety_loss(offsets: torch.Tensor, truth: torch.Tensor) -> torch.Tensor:
    """Best-of-k L2: offsets B × S × T × 2, truth B × T × 2; per person the sample whose whole
    trajectory is closest (mean squared error) is the only one that counts."""
    err = ((offsets - truth[:, None]) ** 2).sum(-1).mean(-1)  # B × S
    return err.min(1).values.mean()
