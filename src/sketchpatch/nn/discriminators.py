"""PatchGAN discriminator (pix2pix / CycleGAN "basic": 70x70 receptive field at 3 layers)."""

from __future__ import annotations

import torch
from torch import nn

from sketchpatch.nn.norms import init_weights, norm_layer


class NLayerDiscriminator(nn.Module):
    """Stack of 4x4 convs: stride 2 for ``n_layers`` layers, then two stride-1 layers.

    Input ``(N, in_channels, H, W)`` in [-1, 1]; output ``(N, 1, H', W')`` raw scores, one per
    overlapping receptive field (for 64x64 input and 3 layers: 6x6).
    """

    def __init__(
        self, in_channels: int = 1, ndf: int = 64, n_layers: int = 3, norm: str = "instance"
    ) -> None:
        super().__init__()
        norm_fn = norm_layer(norm)
        use_bias = norm == "instance"
        layers: list[nn.Module] = [
            nn.Conv2d(in_channels, ndf, 4, stride=2, padding=1),
            nn.LeakyReLU(0.2, True),
        ]
        mult = 1
        for n in range(1, n_layers + 1):
            prev, mult = mult, min(2**n, 8)
            stride = 2 if n < n_layers else 1
            layers += [
                nn.Conv2d(ndf * prev, ndf * mult, 4, stride=stride, padding=1, bias=use_bias),
                norm_fn(ndf * mult),
                nn.LeakyReLU(0.2, True),
            ]
        layers.append(nn.Conv2d(ndf * mult, 1, 4, stride=1, padding=1))
        self.model = nn.Sequential(*layers)
        init_weights(self)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return self.model(x)
