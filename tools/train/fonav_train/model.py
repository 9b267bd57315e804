"""The authors' lite U-Net (reference §6.1): channels 16/32/64/128/128, BatchNorm, LeakyReLU 0.1,
bilinear ×2 up-sampling with align_corners, 1×1 output conv to one map per future step, then
the output layer: PELU = ELU + 1 + 1e-6 (energy-based ENLL models) or none (BCE, KLD, NLL).
`width` scales every channel count (16 is the authors' network, the teacher; 8 is fonav's
student: about a quarter of the multiply-adds)."""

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
    def __init__(self, in_channels: int = 6, steps: int = 20, output_layer: str = "pelu", width: int = 16):
        super().__init__()
        if output_layer not in OUTPUT_LAYERS:
            raise ValueError(f"output layer {output_layer!r}: expected one of {OUTPUT_LAYERS}")
        if width < 2 or width % 2:
            raise ValueError(f"width {width}: expected an even channel count >= 2")
        w = width
        self.width = w
        self.inc = DoubleConv(in_channels, w)
        self.down1, self.down2 = Down(w, 2 * w), Down(2 * w, 4 * w)
        self.down3, self.down4 = Down(4 * w, 8 * w), Down(8 * w, 8 * w)
        self.up1, self.up2 = Up(16 * w, 4 * w), Up(8 * w, 2 * w)
        self.up3, self.up4 = Up(4 * w, w), Up(2 * w, w)
        self.outc = nn.Conv2d(w, steps, 1)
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


@torch.no_grad()
def macs_per_person(model: nn.Module, in_channels: int, crop_px: int) -> int:
    """Multiply-adds of the convolutions for one input crop (the cost that matters on a CPU;
    pooling, up-sampling and activations are a few per cent on top)."""
    total = 0

    def hook(m: nn.Conv2d, _inp, out: torch.Tensor) -> None:
        nonlocal total
        k = m.kernel_size[0] * m.kernel_size[1]
        total += out.shape[1] * out.shape[2] * out.shape[3] * k * (m.in_channels // m.groups)

    handles = [m.register_forward_hook(hook) for m in model.modules() if isinstance(m, nn.Conv2d)]
    was_training = model.training
    model.eval()
    try:
        model(torch.zeros(1, in_channels, crop_px, crop_px))
    finally:
        model.train(was_training)
        for h in handles:
            h.remove()
    return total
