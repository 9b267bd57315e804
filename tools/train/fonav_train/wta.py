"""MPC-WTA's predictor (the authors' RA-L 2023 "ze_2023" baseline): a convolutional
multi-hypothesis network trained with the (evolving) winner-takes-all loss. fonav's own
implementation, from these facts of the authors' repository (Woodenonez/DyObAv-MPCnWTA-Warehouse):

- network (`net_module/net.py`, `ConvMultiHypoNet`, lite): a ResNet-34-lite backbone (7×7
  stride-2 stem to 64 channels, 3×3 stride-2 max-pool, basic residual blocks [3, 4, 6, 3] at
  [16, 32, 64, 128] channels, BatchNorm, LeakyReLU, 2×2 average pool), then one 128-unit
  LeakyReLU layer and a linear "swarm" head giving M × 2 numbers;
- M = 20 hypotheses (`config/wsd_1t20_*.yaml`: `num_hypos: 20`, `dim_out: 2`);
- loss (`loss_functions.py`, `meta_loss`): the squared error of every hypothesis, D (B × M);
  the mean over the batch of the mean of the `k_top` smallest D; `k_top` falls over training
  (`main_train.py`, "ewta": 20, 10, 8, 7, 6, 5, 4, 3, 2, 1, ten epochs each), ending in plain
  WTA (k = 1, only the best hypothesis learns);
- Adam (lr 1e-3, weight decay 1e-4, betas 0.99/0.999), ExponentialLR 0.99 (`network_manager.py`).

Where fonav differs, and why:
- input: fonav's agent-centric 64×64 crop at 0.2 m/px (5 distance maps + scene, `tensor.py`, the
  U-Net's input) instead of the whole map with Gaussian position maps and a time-offset channel;
- one call gives all 20 steps: the head writes T × M × 2 world-metre offsets from the person's
  current position, and the WTA winner is chosen per step. The authors ran a one-step network
  (`pred_len: 1`) once per future step with the time offset as a 7th input channel, which made
  every step's hypotheses independent; choosing the winner per step keeps that, at 1/20 of the
  calls (their paper: 58 ms per object);
- one residual block per stage and a 32-channel stem (not [3, 4, 6, 3] and 64): ≤ 2 MB and
  ~15 M multiply-adds per person, trainable in minutes on one CPU thread."""

from __future__ import annotations

import torch
from torch import nn

HYPOTHESES = 20  # num_hypos of the authors' wsd_1t20 configs
STAGES = (16, 32, 64, 128)  # the authors' ResNet34Lite stage widths
STEM = 32


def _bn_conv(cin: int, cout: int, k: int, stride: int) -> list[nn.Module]:
    return [nn.Conv2d(cin, cout, k, stride, k // 2, bias=False), nn.BatchNorm2d(cout)]


class Block(nn.Module):
    """A basic residual block: two 3×3 convolutions, a 1×1 projection where the shape changes."""

    def __init__(self, cin: int, cout: int, stride: int):
        super().__init__()
        self.body = nn.Sequential(*_bn_conv(cin, cout, 3, stride), nn.LeakyReLU(), *_bn_conv(cout, cout, 3, 1))
        self.skip = nn.Identity() if stride == 1 and cin == cout else nn.Sequential(*_bn_conv(cin, cout, 1, stride))
        self.act = nn.LeakyReLU()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.act(self.body(x) + self.skip(x))


class WtaNet(nn.Module):
    """Crop (B × C × 64 × 64) → hypotheses (B × T × M × 2), world-metre offsets (x east, y north)
    from the current position."""

    def __init__(self, channels: int, steps: int, hypotheses: int = HYPOTHESES, crop_px: int = 64):
        super().__init__()
        self.steps, self.hypotheses = steps, hypotheses
        layers: list[nn.Module] = [*_bn_conv(channels, STEM, 7, 2), nn.LeakyReLU(), nn.MaxPool2d(3, 2, 1)]
        cin = STEM
        for i, c in enumerate(STAGES):
            layers.append(Block(cin, c, 1 if i == 0 else 2))
            cin = c
        side = crop_px // 4 // 8  # stem and pool: /4; three stride-2 stages: /8
        layers.append(nn.AvgPool2d(side))
        self.backbone = nn.Sequential(*layers)
        self.fc = nn.Sequential(nn.Flatten(), nn.Linear(cin, 128), nn.LeakyReLU())
        self.head = nn.Linear(128, steps * hypotheses * 2)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.head(self.fc(self.backbone(x))).view(-1, self.steps, self.hypotheses, 2)


def k_top_schedule(epochs: int, hypotheses: int = HYPOTHESES) -> list[int]:
    """k_top per epoch: the authors' evolving sequence (M, 10, 8, 7, 6, 5, 4, 3, 2, 1) stretched
    or squeezed onto `epochs`; the last epoch is always plain WTA (k = 1)."""
    seq = [hypotheses, 10, 8, 7, 6, 5, 4, 3, 2, 1]
    seq = [min(k, hypotheses) for k in seq]
    if epochs <= 1:
        return [1] * epochs
    return [seq[round(e * (len(seq) - 1) / (epochs - 1))] for e in range(epochs)]


def wta_loss(hypotheses: torch.Tensor, future: torch.Tensor, k_top: int) -> torch.Tensor:
    """Evolving WTA: hypotheses B × T × M × 2, future B × T × 2 (metres). Per step, the mean of the
    `k_top` smallest squared errors over the M hypotheses, averaged over steps and batch."""
    d = ((hypotheses - future[:, :, None, :]) ** 2).sum(-1)  # B × T × M
    k = max(1, min(k_top, d.shape[-1]))
    best = torch.topk(d, k, dim=-1, largest=False).values
    return best.mean()


def linear_macs(model: nn.Module) -> int:
    """Multiply-adds of the linear layers (one person)."""
    return sum(m.in_features * m.out_features for m in model.modules() if isinstance(m, nn.Linear))
