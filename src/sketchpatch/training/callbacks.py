"""Training callbacks: never lose a run; fit a learning-rate schedule to a time budget."""

from __future__ import annotations

import json
import logging
import time
from pathlib import Path

import lightning as L
from lightning.pytorch.callbacks import Callback, Timer
from torch.optim.lr_scheduler import LambdaLR

from sketchpatch.models.schedule import fit_to_time, set_schedule

logger = logging.getLogger(__name__)


class LastCheckpoint(Callback):
    """Write ``<dirpath>/last.ckpt`` after every epoch, every ``every_n_steps`` optimiser
    steps (0: never), when training ends and when it is interrupted (Ctrl-C or an exception),
    so ``ckpt_path=.../last.ckpt`` always resumes, losing at most ``every_n_steps`` steps
    even when the process is killed outright."""

    def __init__(self, dirpath: str, filename: str = "last.ckpt", every_n_steps: int = 0) -> None:
        self.path = Path(dirpath) / filename
        self.every_n_steps = every_n_steps
        self._saved_at = -1

    def _save(self, trainer: L.Trainer, why: str) -> None:
        trainer.save_checkpoint(self.path)
        if trainer.is_global_zero:
            logger.info("%s: saved %s (step %d)", why, self.path, trainer.global_step)

    def on_train_batch_end(
        self, trainer: L.Trainer, pl_module: L.LightningModule, *args: object
    ) -> None:
        step = trainer.global_step
        if self.every_n_steps > 0 and step // self.every_n_steps > self._saved_at:
            self._saved_at = step // self.every_n_steps
            if step > 0:
                self._save(trainer, f"step {step}")

    def on_train_epoch_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._save(trainer, f"epoch {trainer.current_epoch}")

    def on_train_end(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._save(trainer, "training finished")

    def on_exception(
        self, trainer: L.Trainer, pl_module: L.LightningModule, exception: BaseException
    ) -> None:
        if trainer.world_size == 1 and trainer.global_step > 0:
            self._save(trainer, f"interrupted ({type(exception).__name__})")


class CheckpointAtSteps(Callback):
    """Save ``<dirpath>/batch<NNNNNN>.ckpt`` when training has seen each of ``batches``
    (GAN batches: Lightning's ``global_step`` counts ``steps_per_batch`` optimiser steps per
    batch), and append ``{"batches", "global_step", "wall_s", "cpu_s", "path"}`` to
    ``<dirpath>/budgets.json`` (wall and process CPU seconds since training started), so
    one run gives a learning curve against batches and CPU time."""

    def __init__(self, dirpath: str, batches: list[int], steps_per_batch: int = 2) -> None:
        self.dirpath = Path(dirpath)
        self.batches = sorted(int(b) for b in batches)
        self.steps_per_batch = steps_per_batch
        self._start: tuple[float, float] | None = None
        self._records: list[dict[str, object]] = []

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        self._start = (time.perf_counter(), time.process_time())

    def on_train_batch_end(
        self, trainer: L.Trainer, pl_module: L.LightningModule, *args: object
    ) -> None:
        seen = trainer.global_step // self.steps_per_batch
        if not self.batches or seen < self.batches[0] or self._start is None:
            return
        self.batches.pop(0)
        path = self.dirpath / f"batch{seen:06d}.ckpt"
        trainer.save_checkpoint(path)
        if trainer.is_global_zero:
            wall0, cpu0 = self._start
            self._records.append(
                {
                    "batches": seen,
                    "global_step": trainer.global_step,
                    "wall_s": round(time.perf_counter() - wall0, 2),
                    "cpu_s": round(time.process_time() - cpu0, 2),
                    "path": str(path),
                }
            )
            (self.dirpath / "budgets.json").write_text(json.dumps(self._records, indent=2))
            logger.info("%d batches: saved %s", seen, path)


class ScheduleToTimeBudget(Callback):
    """Shrink a per-batch learning-rate schedule to what fits in ``trainer.max_time``.

    After ``probe`` batches (the first ``warmup`` of them not timed) the pace of training
    tells how many batches the time left allows; when those are fewer than the schedule's
    ``n_constant + n_decay``, both are scaled by the same share (:func:`fit_to_time`) so the
    decay still runs and ends before the budget, and one INFO line says so. Every
    ``refit`` batches after that the pace of the batches since the last look is measured
    again and the config's schedule fitted anew, as long as the decay has not started (the
    first batches are slower than the rest, so the first fit undercounts; a refit never
    moves the learning rate of a batch already run). Nothing changes without ``max_time``,
    for a schedule in epochs, or when the schedule fits. A resumed run probes again and fits
    its own config's schedule to the time it has left.
    """

    def __init__(
        self, probe: int = 40, warmup: int = 10, margin: float = 0.95, refit: int = 200
    ) -> None:
        if not 0 < warmup < probe:
            raise ValueError(f"need 0 < warmup < probe, got warmup={warmup} probe={probe}")
        if refit < 1:
            raise ValueError(f"need refit >= 1, got {refit}")
        self.probe, self.warmup, self.margin, self.refit = probe, warmup, margin, refit
        self._seen = 0
        self._since: float | None = None
        self._since_batch = 0
        self.fitted: tuple[int, int] | None = None  # the schedule set, when one was

    def on_train_batch_end(
        self, trainer: L.Trainer, pl_module: L.LightningModule, *args: object
    ) -> None:
        self._seen += 1
        if self._seen == self.warmup:
            self._since, self._since_batch = time.perf_counter(), self._seen
        looks = self._seen == self.probe or (
            self._seen > self.probe and (self._seen - self.probe) % self.refit == 0
        )
        if not looks or self._since is None:
            return
        now = time.perf_counter()
        pace = (now - self._since) / (self._seen - self._since_batch)
        self._since, self._since_batch = now, self._seen
        schedule = pl_module.hparams.get("schedule") or {}
        timer = next((c for c in trainer.callbacks if isinstance(c, Timer)), None)
        left = timer.time_remaining("train") if timer is not None else None
        schedulers = [c.scheduler for c in trainer.lr_scheduler_configs]
        if left is None or str(schedule.get("unit", "epoch")) != "step" or not schedulers:
            return
        if not all(isinstance(s, LambdaLR) for s in schedulers):
            return
        n_constant, n_decay = int(schedule["n_constant"]), int(schedule["n_decay"])
        done = schedulers[0].last_epoch
        if self.fitted is not None and done >= self.fitted[0]:
            return  # the decay has begun: its rate stays as it was set
        fitted = fit_to_time(n_constant, n_decay, done, left, pace, self.margin)
        # every process of a multi-process run follows rank 0's pace: one learning rate
        fitted = trainer.strategy.broadcast(fitted, src=0)
        if fitted is None:
            if self.fitted is None:
                return
            fitted = (n_constant, n_decay)  # the whole schedule fits after all
        if fitted == self.fitted:
            return
        for scheduler in schedulers:
            set_schedule(scheduler, *fitted)
        self.fitted = fitted
        logger.info(
            "time budget: %.0f s left at %.3f s a batch, about %d of the schedule's %d batches "
            "fit; learning rate constant for %d batches, then decaying over %d",
            left, pace, sum(fitted), n_constant + n_decay, *fitted,
        )  # fmt: skip
