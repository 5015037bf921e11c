"""ResNet generator (Johnson et al. 2016, as used by CycleGAN and by SketchPatch's ST network)."""

from __future__ import annotations

import math

import torch
import torch.nn.functional as F
from torch import nn

from sketchpatch.nn.norms import init_weights, norm_layer


class ChannelsLastReflectionPad2d(nn.ReflectionPad2d):
    """Reflection padding that hands on a channels-last tensor (values unchanged).

    Placed before the generator's output convolution (``ngf`` -> 1 or 3 channels, 7x7): oneDNN
    runs that narrow convolution 1.6-1.8x faster (fp32 forward + backward) on channels-last
    input than on NCHW; with one output channel the result is NCHW-contiguous too.
    """

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return super().forward(x.contiguous(memory_format=torch.channels_last))


class PaperSnap(nn.Module):
    """Output head that lets the generator say "paper" exactly: ink below ``level`` becomes 0.

    Takes and returns network-range ``(N, C, H, W)`` in [-1, 1] (ink = +1). In ink terms
    ``ink' = max(ink - level, 0) / (1 - level)``: a tanh output never reaches exact paper, and
    the faint grey it leaves on the paper (ink 0.01-0.1 on about 8 % of it) costs a flat
    region's SSIM far more than its ink suggests. In training the value is the snapped one but
    the gradient passes straight through (as if the head were the identity), so a pixel that
    should turn to ink is never stuck below ``level`` with no gradient.
    """

    def __init__(self, level: float) -> None:
        super().__init__()
        if not 0.0 < level < 1.0:
            raise ValueError(f"paper_snap level must lie in (0, 1), got {level}")
        self.level = float(level)

    def forward(self, y: torch.Tensor) -> torch.Tensor:
        ink = (y + 1.0) * 0.5
        snapped = torch.relu(ink - self.level) * (2.0 / (1.0 - self.level)) - 1.0
        if self.training:
            return y + (snapped - y).detach()
        return snapped


def reach_gate(x: torch.Tensor, y: torch.Tensor, reach: int) -> torch.Tensor:
    """``y`` with paper wherever the input ``x`` has no ink within ``reach`` px.

    Both ``(N, C, H, W)`` in network range [-1, 1] (ink = +1); "within" is the disc of radius
    ``reach`` (Euclidean, between pixel centres: :func:`disc_max`). A translation of a sketch
    puts its decoration near the sketch's strokes; ink far from every input stroke is what the
    style never draws (most of a raw output's stray fragments lie there). (Until 2026-12-18
    the neighbourhood was the square, which reaches 1.41x as far along the diagonals, where a
    hatching's stray ends lay.)
    """
    ink = (x > 0).any(dim=1, keepdim=True).to(y.dtype)
    return torch.where(disc_max(ink, reach) > 0, y, torch.full_like(y, -1.0))


def disc_max(t: torch.Tensor, radius: int) -> torch.Tensor:
    """The maximum of ``t`` over the disc of ``radius`` px around each pixel.

    ``t``: ``(N, C, H, W)`` of values >= 0 (outside the tensor counts as 0); same shape back.
    The disc (offsets ``dy**2 + dx**2 <= radius**2``) is the union of its rows: a running
    maximum along the width for each row half-width, then the rows' results shifted into
    place and combined; pairwise maxima of slices only, as :func:`running_max`.
    """
    if radius <= 0:
        return t
    rows = {}  # half-width -> running maximum along the width
    out = None
    height = t.shape[2]
    for dy in range(-min(radius, height - 1), min(radius, height - 1) + 1):  # rows in reach
        half = math.isqrt(radius * radius - dy * dy)
        if half not in rows:
            rows[half] = running_max(t, half, dim=3)
        row = rows[half]
        # out[i] = row[i + dy]: shift by dy along the height, zeros past the edge
        pad = [0, 0, max(-dy, 0), max(dy, 0)]
        shifted = F.pad(row, pad).narrow(2, max(dy, 0), height)
        out = shifted if out is None else torch.maximum(out, shifted)
    return out


def running_max(t: torch.Tensor, radius: int, dim: int) -> torch.Tensor:
    """The maximum of ``t`` over a window of ``2 * radius + 1`` centred along ``dim``.

    ``t``: ``(N, C, H, W)`` of values >= 0 (outside the tensor counts as 0); same shape back.
    Built from about ``2 log2(radius)`` pairwise maxima of shifted slices (window 1, 2, 4, ...,
    then the remainder), not a max-pool: on a CPU ``F.max_pool2d`` with a 17-px window on a
    one-channel batch took 40-60x longer (the demo batch: 39 ms against 0.7 ms, one thread,
    AMD EPYC). Exports to ONNX as Pad, Slice and Max.
    """
    width = 2 * radius + 1
    pad = [0, 0, 0, 0]
    pad[2 * (3 - dim) : 2 * (3 - dim) + 2] = [radius, radius]  # F.pad lists the last dim first
    out = F.pad(t, pad)
    covered = 1  # out[i] holds the maximum over the ``covered`` entries from i on
    while covered < width:
        step = min(covered, width - covered)
        size = out.shape[dim] - step
        out = torch.maximum(out.narrow(dim, 0, size), out.narrow(dim, step, size))
        covered += step
    return out


class ResnetBlock(nn.Module):
    """``x + F(x)`` with F = [reflect-pad, 3x3 conv, norm, ReLU] x 2 (second without ReLU)."""

    def __init__(self, channels: int, norm: str = "instance", dropout: float = 0.0) -> None:
        super().__init__()
        norm_fn = norm_layer(norm)
        use_bias = norm == "instance"  # an affine-free norm leaves the conv its bias
        layers: list[nn.Module] = [
            nn.ReflectionPad2d(1),
            nn.Conv2d(channels, channels, 3, bias=use_bias),
            norm_fn(channels),
            nn.ReLU(True),
        ]
        if dropout > 0:
            layers.append(nn.Dropout(dropout))
        layers += [
            nn.ReflectionPad2d(1),
            nn.Conv2d(channels, channels, 3, bias=use_bias),
            norm_fn(channels),
        ]
        self.block = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return x + self.block(x)


class ResnetGenerator(nn.Module):
    """Encoder (7x7 conv, two stride-2 convs), ``n_blocks`` residual blocks, decoder, tanh.

    Paper / reference sizes: ``ngf=64``, ``n_blocks=9``, instance norm, no dropout,
    reflection padding, weights from N(0, 0.02).

    Input and output: ``(N, in_channels, H, W)`` in [-1, 1] (ink = +1), H and W multiples of 4.
    ``paper_snap`` > 0 adds a :class:`PaperSnap` head after the tanh (0: the plain tanh);
    ``reach`` > 0 outputs paper wherever the input has no ink within that many px
    (:func:`reach_gate`; 0: off).
    """

    def __init__(
        self,
        in_channels: int = 1,
        out_channels: int = 1,
        ngf: int = 64,
        n_blocks: int = 9,
        norm: str = "instance",
        dropout: float = 0.0,
        n_downsampling: int = 2,
        paper_snap: float = 0.0,
        reach: int = 0,
    ) -> None:
        super().__init__()
        norm_fn = norm_layer(norm)
        use_bias = norm == "instance"
        layers: list[nn.Module] = [
            nn.ReflectionPad2d(3),
            nn.Conv2d(in_channels, ngf, 7, bias=use_bias),
            norm_fn(ngf),
            nn.ReLU(True),
        ]
        for i in range(n_downsampling):
            c = ngf * 2**i
            layers += [
                nn.Conv2d(c, c * 2, 3, stride=2, padding=1, bias=use_bias),
                norm_fn(c * 2),
                nn.ReLU(True),
            ]
        width = ngf * 2**n_downsampling
        layers += [ResnetBlock(width, norm, dropout) for _ in range(n_blocks)]
        for i in range(n_downsampling, 0, -1):
            c = ngf * 2**i
            layers += [
                nn.ConvTranspose2d(
                    c, c // 2, 3, stride=2, padding=1, output_padding=1, bias=use_bias
                ),
                norm_fn(c // 2),
                nn.ReLU(True),
            ]
        layers += [
            ChannelsLastReflectionPad2d(3),
            nn.Conv2d(ngf, out_channels, 7),
            nn.Tanh(),
        ]
        if paper_snap > 0:
            layers.append(PaperSnap(paper_snap))
        self.model = nn.Sequential(*layers)
        self.reach = int(reach)
        init_weights(self)

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        y = self.model(x)
        return reach_gate(x, y, self.reach) if self.reach > 0 else y
