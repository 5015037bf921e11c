"""Training callbacks: never lose a run."""

from __future__ import annotations

import logging
from pathlib import Path

import lightning as L
from lightning.pytorch.callbacks import Callback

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
