"""Normalisation layer factory and weight init shared by generators and discriminators."""

from __future__ import annotations

import functools
from collections.abc import Callable

from torch import nn


def norm_layer(kind: str) -> Callable[[int], nn.Module]:
    """Return a factory ``channels -> nn.Module`` for ``"instance"``, ``"batch"`` or ``"none"``.

    Instance norm is the paper's choice (CycleGAN defaults: no affine, no running stats).
    """
    if kind == "instance":
        return functools.partial(nn.InstanceNorm2d, affine=False, track_running_stats=False)
    if kind == "batch":
        return functools.partial(nn.BatchNorm2d, affine=True)
    if kind == "none":
        return lambda channels: nn.Identity()
    raise ValueError(f"unknown norm {kind!r}: choose instance, batch or none")


def init_weights(module: nn.Module, gain: float = 0.02) -> None:
    """Initialise conv / linear weights from N(0, gain) and biases to 0 (CycleGAN 'normal')."""
    for m in module.modules():
        if isinstance(m, nn.Conv2d | nn.ConvTranspose2d | nn.Linear):
            nn.init.normal_(m.weight, 0.0, gain)
            if m.bias is not None:
                nn.init.zeros_(m.bias)
        elif isinstance(m, nn.BatchNorm2d):
            nn.init.normal_(m.weight, 1.0, gain)
            nn.init.zeros_(m.bias)
