"""CycleGAN stage of the pairing (paper Sec. 3.6): a patch CycleGAN between the styled
patches (domain A) and the plain domain (B), cached as a stage folder.

``cyclegan-<style>-<key>/`` holds ``last.ckpt`` (after every epoch, every
``checkpoint_every_n_steps`` and on interruption: a rerun resumes from it) and ``done.json``
once finished (a rerun skips the stage). The key leaves out the run length (``max_epochs`` /
``max_steps``): a rerun asking for a longer run continues the finished one.
"""

from __future__ import annotations

import logging
import shutil
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import hydra
import torch
from omegaconf import DictConfig, OmegaConf

from sketchpatch.data.datamodule import UnpairedPatchDataModule
from sketchpatch.models.schedule import schedule_warning
from sketchpatch.runtime.config_utils import file_tag, to_container
from sketchpatch.stages.cache import clear_done, mark_done, read_done, stage_key
from sketchpatch.training.trainer import build_trainer

logger = logging.getLogger(__name__)

# Settings that change how long a CycleGAN runs, not what it learns per step: left out of the
# stage key so that a longer run continues a shorter finished one.
LENGTH_KEYS = ("max_epochs", "max_steps")
# Trainer settings that change the trained model (all others, e.g. devices or the progress
# bar, do not enter the stage key).
TRAINER_KEYS = ("limit_train_batches", "accumulate_grad_batches", "gradient_clip_val")
# Model settings that only change logging or speed.
COSMETIC_MODEL_KEYS = ("log_images_every_n_steps", "channels_last")


@dataclass(frozen=True)
class CycleGANStage:
    """How the CycleGAN stage trains.

    Attributes:
        model: the ``PatchCycleGAN`` node (``_target_`` and its keyword arguments).
        trainer: the Lightning Trainer node (``_target_`` and its keyword arguments).
        logger: the logger node, or None for none.
        batch_size: patches per batch (paper: 32).
        flip: random flips of both domains' patches.
        num_workers: data loader workers (``"auto"``: see
            :func:`sketchpatch.data.datamodule.auto_workers`).
        checkpoint_every_n_steps: also write ``last.ckpt`` every N optimiser steps.
        seed: seed of the model's initialisation and of the batches.
    """

    model: dict[str, Any]
    trainer: dict[str, Any]
    logger: dict[str, Any] | None = None
    batch_size: int = 32
    flip: bool = True
    num_workers: int | str = "auto"
    checkpoint_every_n_steps: int = 1000
    seed: int = 0

    @classmethod
    def from_config(cls, cfg: DictConfig) -> CycleGANStage:
        """From a ``train.yaml``-shaped config: ``pairing.*`` over ``trainer``, ``logger``."""
        p = cfg.pairing
        return cls(
            model=to_container(p.model),
            trainer=to_container(OmegaConf.merge(cfg.trainer, p.get("trainer") or {})),
            logger=to_container(cfg.logger) if cfg.get("logger") else None,
            batch_size=int(p.batch_size),
            flip=bool(p.get("flip", True)),
            num_workers=p.get("num_workers", cfg.data.num_workers),
            checkpoint_every_n_steps=int(p.get("checkpoint_every_n_steps", 1000)),
            seed=int(cfg.seed),
        )

    def key(self, styled_path: Path, plain_path: Path) -> str:
        """Key of the stage: data files, model settings, batching, seed (not the length)."""
        model = {k: v for k, v in self.model.items() if k not in COSMETIC_MODEL_KEYS}
        return stage_key(
            {
                "styled": styled_path.name,
                "plain": plain_path.name,
                "model": model,
                "trainer": {k: self.trainer.get(k) for k in TRAINER_KEYS},
                "batch_size": self.batch_size,
                "flip": self.flip,
                "seed": self.seed,
            }
        )

    def length(self) -> dict[str, Any]:
        """The run length settings (left out of the key)."""
        return {k: self.trainer.get(k) for k in LENGTH_KEYS}


def _stage_logger(node: dict[str, Any] | None, output_dir: Path) -> dict[str, Any] | None:
    """The run's logger node, writing under ``<output_dir>/cyclegan``."""
    if not node:
        return None
    node = dict(node)
    if "save_dir" in node:
        node["save_dir"] = str(output_dir)
    if "name" in node:
        node["name"] = "cyclegan"
    if "version" in node:
        node["version"] = ""
    return node


def train_cyclegan(
    styled_path: Path,
    plain_path: Path,
    stage: CycleGANStage,
    cache_dir: Path,
    output_dir: Path,
    stroke_width: float,
    style: str,
    force: bool = False,
) -> tuple[Path, dict[str, Any]]:
    """Train (or reuse, or resume) the patch CycleGAN of a style.

    Args:
        styled_path, plain_path: mined ``(N, 1, C, p, p)`` stacks of domains A and B.
        stage: how to train.
        cache_dir: where the stage folder lives.
        output_dir: the run folder (TensorBoard logs go to ``<output_dir>/cyclegan``).
        stroke_width: plain-domain stroke width, stored in the checkpoint metadata.
        style: style name.
        force: delete the stage's checkpoint and marker and train from scratch.

    Returns:
        ``(path of last.ckpt, contents of done.json)``.
    """
    folder = Path(cache_dir) / f"cyclegan-{file_tag(style)}-{stage.key(styled_path, plain_path)}"
    last = folder / "last.ckpt"
    length = stage.length()
    if force and folder.exists():
        logger.info("pairing.force: training the CycleGAN again in %s", folder)
        shutil.rmtree(folder)
    ckpt_path = None
    info = read_done(folder)
    if info is not None:
        if info.get("length") == length:
            logger.info(
                "reusing finished CycleGAN stage %s (epoch %d, step %d)",
                last,
                info["epoch"],
                info["global_step"],
            )
            return last, info
        logger.info(
            "CycleGAN stage %s finished with %s; continuing from its last.ckpt to %s",
            folder,
            info.get("length"),
            length,
        )
        clear_done(folder)
        ckpt_path = last
    elif last.exists():
        step = int(torch.load(last, map_location="cpu", weights_only=True)["global_step"])
        logger.info("resuming the interrupted CycleGAN stage from %s (step %d)", last, step)
        ckpt_path = last

    schedule, max_steps = stage.model.get("schedule", {}), stage.trainer.get("max_steps")
    why = schedule_warning(schedule, max_steps, key="pairing.model.schedule")
    if why:
        logger.warning("CycleGAN stage: %s", why)
    model = hydra.utils.instantiate(
        stage.model, exemplar_stroke_width=stroke_width, style=style, seed=stage.seed
    )
    datamodule = UnpairedPatchDataModule(
        str(styled_path),
        str(plain_path),
        flip=stage.flip,
        batch_size=stage.batch_size,
        num_workers=stage.num_workers,
        seed=stage.seed,
    )
    wiring = OmegaConf.create(
        {
            "callbacks": {
                "last_checkpoint": {
                    "_target_": "sketchpatch.training.callbacks.LastCheckpoint",
                    "dirpath": str(folder),
                    "every_n_steps": stage.checkpoint_every_n_steps,
                }
            },
            "logger": _stage_logger(stage.logger, Path(output_dir)),
        }
    )
    trainer = build_trainer(
        wiring, OmegaConf.create(stage.trainer), output_dir=str(Path(output_dir) / "cyclegan")
    )
    start = time.perf_counter()
    trainer.fit(model, datamodule=datamodule, ckpt_path=str(ckpt_path) if ckpt_path else None)
    if trainer.interrupted or not last.exists():
        raise RuntimeError(f"CycleGAN training did not finish; rerun to resume from {last}")
    info = {
        "global_step": int(trainer.global_step),
        "epoch": int(trainer.current_epoch),
        "length": length,
        "seconds": round(time.perf_counter() - start, 1),
        "finished": time.strftime("%Y-%m-%d %H:%M:%S"),
        "styled": styled_path.name,
        "plain": plain_path.name,
    }
    if trainer.is_global_zero:
        mark_done(folder, info)
        logger.info(
            "CycleGAN stage done in %.1f s (epoch %d, step %d): %s",
            info["seconds"],
            info["epoch"],
            info["global_step"],
            last,
        )
    return last, info
