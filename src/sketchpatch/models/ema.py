"""An exponential moving average (EMA) of a network's weights, the standard GAN practice of
evaluating a smoothed copy of the generator instead of its last, jittery iterate.

``shadow <- d * shadow + (1 - d) * weights`` after every optimiser step, with the decay
ramped up as ``d_t = min(decay, (1 + t) / (10 + t))`` so that a short run does not average in
its first, untrained weights (at step 100 the window is about 10 steps, at 1000 about 100).
Buffers (e.g. norm statistics) are copied, not averaged.
"""

from __future__ import annotations

import copy

import torch
from torch import nn


def ema_decay(step: int, decay: float) -> float:
    """The decay used for update number ``step`` (0-based): ``min(decay, (1+t)/(10+t))``."""
    return min(float(decay), (1.0 + step) / (10.0 + step))


def make_shadow(net: nn.Module) -> nn.Module:
    """A frozen deep copy of ``net`` (no gradients, eval mode) to hold its average."""
    shadow = copy.deepcopy(net).eval()
    for p in shadow.parameters():
        p.requires_grad_(False)
    return shadow


@torch.no_grad()
def ema_update(shadow: nn.Module, net: nn.Module, decay: float) -> None:
    """Move ``shadow``'s parameters towards ``net``'s by ``1 - decay`` and copy its buffers.

    Both modules must have the same architecture (same parameter and buffer names)."""
    params = dict(net.named_parameters())
    for name, p in shadow.named_parameters():
        p.lerp_(params[name].detach().to(p.dtype), 1.0 - float(decay))
    buffers = dict(net.named_buffers())
    for name, b in shadow.named_buffers():
        b.copy_(buffers[name])
