"""``python -m sketchpatch.train style=<name> loss=<set>``: run every stage a style needs.

Paired styles: mine patches -> train the ST GAN. Unpaired styles and typefaces: mine styled
and plain patches -> patch CycleGAN -> pair every styled patch -> train the ST GAN. Finished
stages are cached under a key of their inputs and settings and reused on a rerun.
"""

from __future__ import annotations

import logging
from typing import Any

import hydra
import lightning as L
import torch
from omegaconf import DictConfig

from sketchpatch.app.cli import command, exit_on_user_error
from sketchpatch.app.methods import st
from sketchpatch.data.datamodule import PairedPatchDataModule
from sketchpatch.data.mining import MiningConfig, load_patches, pick_seed_patch
from sketchpatch.inference.run import preview_samples
from sketchpatch.models.checkpoint import read_checkpoint
from sketchpatch.models.schedule import schedule_warning
from sketchpatch.runtime.config_utils import CONFIG_DIR, ConfigError, to_container
from sketchpatch.stages.mining import mine_paired, plain_stroke_width
from sketchpatch.stages.pairing import pair_from_config
from sketchpatch.stages.reach import style_reach
from sketchpatch.training.trainer import (
    build_trainer,
    check_resume,
    fit_augmentation_to_style,
    prepare_run,
    preview_precision,
)

logger = logging.getLogger(__name__)


def _reach_is_auto(cfg: DictConfig) -> bool:
    """Whether the generator's reach is still ``auto`` (``net.generator.reach=auto``), to be
    measured on the training pairs."""
    return str(cfg.model.generator.get("reach", 0)) == "auto"


def train(cfg: DictConfig) -> dict[str, Any]:
    """Run the stages that ``cfg.style`` needs and train the ST network.

    Returns:
        ``{"checkpoint": path of last.ckpt, "output_dir": run folder, "pairs": patch file,
        "stroke_width": plain-domain stroke width}``.
    """
    if cfg.get("ckpt_path") and _reach_is_auto(cfg):
        # a resumed run keeps the reach it was trained with (the gate has no weights)
        trained = read_checkpoint(str(cfg.ckpt_path))["sketchpatch"].get("generator", {})
        cfg.model.generator.reach = int(trained.get("reach", 0))
    ckpt_path = check_resume(cfg.get("ckpt_path"), "st", cfg.model)
    L.seed_everything(int(cfg.seed), workers=True)
    output_dir, exemplars = prepare_run(cfg)
    context = int(cfg.data.hybrid.get("context", 0))
    if exemplars.paired:
        # a ring of context px around each window: the crops are mined that much larger
        side = int(cfg.model.patch_size) + 2 * context
        mining = MiningConfig(**{**to_container(cfg.data.mining), "patch_size": side})
        pairs_path = mine_paired(exemplars, mining, cfg.paths.cache_dir)
        stroke_width = plain_stroke_width(exemplars)
    elif context:
        raise ConfigError("data.hybrid.context: only paired exemplars train with a ring (set 0)")
    else:
        pairs_path, stroke_width, orientation = pair_from_config(exemplars, cfg)
        if orientation is not None:  # measured on the pairs: hybrid flips follow it
            fit_augmentation_to_style(cfg, orientation=orientation)
    logger.info("plain-domain stroke width: %.1f px", stroke_width)
    if _reach_is_auto(cfg):
        cfg.model.generator.reach = style_reach(load_patches(pairs_path), seed=int(cfg.seed))
        logger.info("style reach (paper beyond it): %d px", cfg.model.generator.reach)

    datamodule = PairedPatchDataModule(
        str(pairs_path),
        hybrid_rule=cfg.data.hybrid.rule,
        delta=int(cfg.data.hybrid.delta),
        flip=bool(cfg.data.hybrid.flip),
        spill=float(cfg.data.hybrid.get("spill", 0.0)),
        context=context,
        batch_size=int(cfg.data.batch_size),
        num_workers=cfg.data.num_workers,
        seed=int(cfg.seed),
    )
    style_info = {"kind": str(cfg.style.kind), "pattern": cfg.style.get("pattern")}
    model = hydra.utils.instantiate(
        cfg.model, exemplar_stroke_width=stroke_width, style=exemplars.name, style_info=style_info
    )
    seed_patch = pick_seed_patch(exemplars.styled[0], int(cfg.model.patch_size))
    model.seed_patch.copy_(torch.from_numpy(seed_patch))
    trainer = build_trainer(cfg, output_dir=str(output_dir))
    updates = 2 if model.use_disc else 1  # optimiser steps per batch (recon losses: G only)
    why = schedule_warning(
        to_container(cfg.model.schedule), cfg.trainer.get("max_steps"), updates_per_batch=updates
    )
    if why:
        logger.warning(why)
    trainer.fit(model, datamodule=datamodule, ckpt_path=ckpt_path)

    checkpoint = output_dir / "checkpoints" / "last.ckpt"
    result = {
        "checkpoint": str(checkpoint),
        "output_dir": str(output_dir),
        "pairs": str(pairs_path),
        "stroke_width": stroke_width,
    }
    if trainer.is_global_zero and cfg.get("preview", {}).get("enabled", False):
        result["preview"] = preview_samples(
            # eager: an AOT package (about a minute to build) never pays off for a few samples
            lambda settings: st(checkpoint, settings, backend="eager"),
            output_dir / "preview",
            order=str(cfg.order.name),
            seed=int(cfg.order.seed),
            gif=bool(cfg.preview.get("gif", False)),
            precision=preview_precision(cfg.trainer.get("precision", "auto")),
        )
    if trainer.is_global_zero:
        logger.info("checkpoint: %s", checkpoint)
        logger.info("TensorBoard: tensorboard --logdir %s", output_dir)
    return result


@command("train")
@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="train")
@exit_on_user_error
def main(cfg: DictConfig) -> None:
    """Hydra entry point; see :func:`train`."""
    train(cfg)


if __name__ == "__main__":
    main()
