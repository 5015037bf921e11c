"""Learning-rate schedule of pix2pix / CycleGAN: constant, then linear decay to zero."""

from __future__ import annotations

from dataclasses import dataclass

from torch.optim import Optimizer
from torch.optim.lr_scheduler import LambdaLR


@dataclass(frozen=True)
class LinearDecay:
    """``factor(t) = 1`` for ``t < n_constant``, then linear to 0 at ``t = n_constant + n_decay``.

    ``t`` counts epochs or optimiser steps (``unit``); paper: 100 + 100 epochs for ST,
    50 + 50 for the patch CycleGAN. A picklable callable, so scheduler state checkpoints.
    """

    n_constant: int
    n_decay: int

    def __call__(self, t: int) -> float:
        if t < self.n_constant:
            return 1.0
        if self.n_decay <= 0:
            return 0.0
        return max(0.0, 1.0 - (t - self.n_constant) / self.n_decay)


def linear_decay_scheduler(optimizer: Optimizer, n_constant: int, n_decay: int) -> LambdaLR:
    """A ``LambdaLR`` following :class:`LinearDecay`; step it once per epoch or per step."""
    return LambdaLR(optimizer, LinearDecay(n_constant, n_decay))
