"""The authors' lite U-Net (reference §6.1): channels 16/32/64/128/128, BatchNorm, LeakyReLU 0.1,
bilinear ×2 up-sampling with align_corners, 1×1 output conv to one map per future step, then
the output layer: PELU = ELU + 1 + 1e-6 (energy-based ENLL models) or none (BCE, KLD, NLL)."""

from __future__ import annotations

import torch
from torch import nn
from torch.nn import functional as F

OUTPUT_LAYERS = ("pelu", "none")


def _conv(cin: int, cout: int) -> list[nn.Module]:
    return [nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.LeakyReLU(0.1, inplace=True)]


class DoubleConv(nn.Sequential):
    def __init__(self, cin: int, cout: int, mid: int | None = None):
        mid = mid or cout
        super().__init__(*_conv(cin, mid), *_conv(mid, cout))


class Down(nn.Sequential):
    def __init__(self, cin: int, cout: int):
        super().__init__(nn.MaxPool2d(2), DoubleConv(cin, cout))


class Up(nn.Module):
    def __init__(self, cin: int, cout: int):
        super().__init__()
        self.conv = DoubleConv(cin, cout, cin // 2)

    def forward(self, x: torch.Tensor, skip: torch.Tensor) -> torch.Tensor:
        x = F.interpolate(x, scale_factor=2, mode="bilinear", align_corners=True)
        dy, dx = skip.shape[2] - x.shape[2], skip.shape[3] - x.shape[3]
        if dy or dx:
            x = F.pad(x, [dx // 2, dx - dx // 2, dy // 2, dy - dy // 2])
        return self.conv(torch.cat([skip, x], dim=1))


class PELU(nn.Module):
    """E' = ELU(x) + 1 + 1e-6: a strictly positive 'energy' map (the paper's PELU)."""

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return F.elu(x) + 1.0 + 1e-6


class UNet(nn.Module):
    def __init__(self, in_channels: int = 6, steps: int = 20, output_layer: str = "pelu"):
        super().__init__()
        if output_layer not in OUTPUT_LAYERS:
            raise ValueError(f"output layer {output_layer!r}: expected one of {OUTPUT_LAYERS}")
        self.inc = DoubleConv(in_channels, 16)
        self.down1, self.down2 = Down(16, 32), Down(32, 64)
        self.down3, self.down4 = Down(64, 128), Down(128, 128)
        self.up1, self.up2 = Up(256, 64), Up(128, 32)
        self.up3, self.up4 = Up(64, 16), Up(32, 16)
        self.outc = nn.Conv2d(16, steps, 1)
        self.out = PELU() if output_layer == "pelu" else nn.Identity()

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        x1 = self.inc(x)
        x2 = self.down1(x1)
        x3 = self.down2(x2)
        x4 = self.down3(x3)
        x5 = self.down4(x4)
        x = self.up1(x5, x4)
        x = self.up2(x, x3)
        x = self.up3(x, x2)
        x = self.up4(x, x1)
        return self.out(self.outc(x))
