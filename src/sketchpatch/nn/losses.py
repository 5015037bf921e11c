"""GAN objectives and the Gaussian shape loss filter."""

from __future__ import annotations

import torch
import torch.nn.functional as F
from torch import nn


class GANLoss(nn.Module):
    """Adversarial loss against a constant target label.

    ``gan_mode="lsgan"`` (the paper): MSE to 1 for real, 0 for fake.
    ``gan_mode="vanilla"``: binary cross-entropy on logits.
    Labels are buffers so they follow the module's device and dtype.
    """

    def __init__(
        self, gan_mode: str = "lsgan", real_label: float = 1.0, fake_label: float = 0.0
    ) -> None:
        super().__init__()
        if gan_mode not in ("lsgan", "vanilla"):
            raise ValueError(f"unknown gan_mode {gan_mode!r}: choose lsgan or vanilla")
        self.gan_mode = gan_mode
        self.register_buffer("real_label", torch.tensor(real_label))
        self.register_buffer("fake_label", torch.tensor(fake_label))

    def forward(self, prediction: torch.Tensor, target_is_real: bool) -> torch.Tensor:
        """Scalar loss of discriminator scores ``prediction`` (any shape) against the label."""
        label = self.real_label if target_is_real else self.fake_label
        target = label.to(prediction.dtype).expand_as(prediction)
        if self.gan_mode == "lsgan":
            return F.mse_loss(prediction.float(), target.float())
        return F.binary_cross_entropy_with_logits(prediction.float(), target.float())


def gaussian_kernel_1d(size: int, sigma: float) -> torch.Tensor:
    """Normalised 1-D Gaussian ``(size,)`` summing to 1 (even sizes centred between px)."""
    coords = torch.arange(size, dtype=torch.float64) - (size - 1) / 2.0
    g = torch.exp(-(coords**2) / (2.0 * sigma**2))
    return g / g.sum()


def gaussian_kernel(size: int, sigma: float) -> torch.Tensor:
    """Normalised 2-D Gaussian ``(size, size)`` summing to 1: the outer product of the 1-D one."""
    g = gaussian_kernel_1d(size, sigma)
    return torch.outer(g, g).float()


class GaussianBlur(nn.Module):
    """Depthwise Gaussian filter ``g`` of the shape loss, L1(g(G(h)), g(s)) (paper Sec. 3.4).

    Paper: kernel size 10, sigma 10 (so nearly a box filter). The image is reflect-padded so the
    output has the input's size; for even kernels the extra pixel goes to the bottom/right.
    The Gaussian is separable, so it runs as a vertical then a horizontal 1-D pass (2k instead
    of k^2 taps; the same filter up to float rounding). The 2-D kernel stays the ``weight``
    buffer (checkpoints keep their keys).
    """

    def __init__(self, channels: int = 1, kernel_size: int = 10, sigma: float = 10.0) -> None:
        super().__init__()
        self.channels = channels
        self.kernel_size = kernel_size
        kernel = gaussian_kernel(kernel_size, sigma)
        self.register_buffer(
            "weight", kernel.expand(channels, 1, kernel_size, kernel_size).clone()
        )
        g = gaussian_kernel_1d(kernel_size, sigma).float()
        self.register_buffer("column", g.view(1, 1, -1, 1).repeat(channels, 1, 1, 1), False)
        self.register_buffer("row", g.view(1, 1, 1, -1).repeat(channels, 1, 1, 1), False)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        """``(N, C, H, W)`` -> blurred ``(N, C, H, W)``."""
        lo = (self.kernel_size - 1) // 2
        hi = self.kernel_size - 1 - lo
        x = F.pad(x, (lo, hi, lo, hi), mode="reflect")
        x = F.conv2d(x, self.column.to(x.dtype), groups=self.channels)
        return F.conv2d(x, self.row.to(x.dtype), groups=self.channels)
