"""Learning-rate schedule of pix2pix / CycleGAN: constant, then linear decay to zero."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

from torch.optim import Optimizer
from torch.optim.lr_scheduler import LambdaLR


@dataclass(frozen=True)
class LinearDecay:
    """``factor(t) = 1`` for ``t < n_constant``, then linear to 0 at ``t = n_constant + n_decay``.

    ``t`` counts epochs or training batches (``unit: epoch | step``: a "step" of the
    schedule is one batch, i.e. one generator and one discriminator update, while
    ``trainer.max_steps`` counts both); paper: 100 + 100 epochs for ST, 50 + 50 for the patch
    CycleGAN.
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
    """A ``LambdaLR`` following :class:`LinearDecay`; step it once per epoch or per batch.

    The factor is held by a plain function, which ``LambdaLR`` leaves out of its state: a
    resumed run restores how far the schedule has come (``last_epoch``) but follows the
    schedule of its own config (e.g. a decay added to extend a finished run), not the one
    saved in the checkpoint."""
    return LambdaLR(optimizer, decay_factor(n_constant, n_decay))


def decay_factor(n_constant: int, n_decay: int) -> Callable[[int], float]:
    """:class:`LinearDecay` as a plain function (what :func:`linear_decay_scheduler` and
    :func:`set_schedule` hand to ``LambdaLR``: left out of its saved state)."""
    decay = LinearDecay(n_constant, n_decay)

    def factor(t: int) -> float:
        return decay(t)

    return factor


def set_schedule(scheduler: LambdaLR, n_constant: int, n_decay: int) -> None:
    """Make a ``LambdaLR`` of :func:`linear_decay_scheduler` follow another
    :class:`LinearDecay` from its next step on (its position, ``last_epoch``, is kept)."""
    scheduler.lr_lambdas = [decay_factor(n_constant, n_decay) for _ in scheduler.lr_lambdas]


def fit_to_time(
    n_constant: int,
    n_decay: int,
    batches_done: int,
    seconds_left: float,
    seconds_per_batch: float,
    margin: float = 0.95,
) -> tuple[int, int] | None:
    """A schedule that ends within a time budget: ``(n_constant, n_decay)`` both scaled by
    the share of the schedule's batches that fit, or None where all of them fit.

    Args:
        n_constant, n_decay: the schedule, in batches.
        batches_done: batches run so far (the schedule's position).
        seconds_left: wall time left in the budget.
        seconds_per_batch: the measured pace.
        margin: share of the left time counted on (the decay should end before the budget).

    Returns:
        ``(n_constant', n_decay')`` with ``n_constant' + n_decay'`` the batches that fit
        (``n_decay' >= 1``), or None.
    """
    if seconds_per_batch <= 0:
        return None
    fit = batches_done + int(margin * max(0.0, seconds_left) / seconds_per_batch)
    total = n_constant + n_decay
    if fit >= total or total <= 0:
        return None
    constant = min(fit - 1, int(n_constant * fit / total))
    return max(0, constant), max(1, fit - max(0, constant))


def schedule_warning(
    schedule: Mapping[str, Any],
    max_steps: int | None,
    updates_per_batch: int = 2,
    key: str = "model.schedule",
) -> str | None:
    """Why a per-batch schedule will not run its decay in a run of ``max_steps`` Trainer steps,
    or None where it does (or counts epochs, or the run has no step limit).

    ``trainer.max_steps`` counts every optimiser update (the generator's and the
    discriminator's: ``updates_per_batch``, 1 for a generator-only loss), the schedule counts
    batches, so a schedule written in Trainer steps decays at twice the intended length, or
    never. ``key``: where the schedule sits in the config (named in the suggested values).
    """
    if str(schedule.get("unit", "epoch")) != "step" or max_steps is None or max_steps < 0:
        return None
    batches = int(max_steps) // updates_per_batch
    n_constant, n_decay = int(schedule["n_constant"]), int(schedule["n_decay"])
    if n_constant + n_decay <= batches:
        return None
    where = "never starts" if n_constant >= batches else "does not finish"
    return (
        f"the learning-rate decay {where}: the schedule counts batches (constant for "
        f"{n_constant}, decay over {n_decay}), but trainer.max_steps={max_steps} stops after "
        f"{batches} batches ({updates_per_batch} optimiser steps each); e.g. "
        f"{key}.n_constant={batches * 3 // 4} {key}.n_decay={batches - batches * 3 // 4}"
    )
