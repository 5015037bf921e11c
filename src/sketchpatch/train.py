"""``python -m sketchpatch.train style=<name> loss=<set>``: run every stage a style needs.

Paired styles: mine patches -> train the ST GAN. Unpaired styles and typefaces: mine styled
and plain patches -> patch CycleGAN -> pair every styled patch -> train the ST GAN. Finished
stages are cached under a key of their inputs and settings and reused on a rerun.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import hydra
import lightning as L
import numpy as np
import torch
from omegaconf import DictConfig

from sketchpatch.cli import exit_on_user_error
from sketchpatch.config_utils import CONFIG_DIR, to_container
from sketchpatch.data.datamodule import PairedPatchDataModule
from sketchpatch.data.exemplars import Exemplars, load_exemplars
from sketchpatch.data.mining import MiningConfig, mine_cached, pick_seed_patch
from sketchpatch.precision import trainer_precision
from sketchpatch.strokes import estimate_stroke_width

logger = logging.getLogger(__name__)


def build_trainer(
    cfg: DictConfig, trainer_cfg: DictConfig | None = None, output_dir: str | None = None
) -> L.Trainer:
    """Instantiate the Lightning Trainer with the configured logger and callbacks."""
    callbacks = [
        hydra.utils.instantiate(c)
        for c in (cfg.get("callbacks") or {}).values()
        if c is not None and "_target_" in c
    ]
    loggers = hydra.utils.instantiate(cfg.logger) if cfg.get("logger") else False
    trainer_cfg = trainer_cfg or cfg.trainer
    precision = trainer_precision(
        trainer_cfg.get("precision", "auto"), str(trainer_cfg.get("accelerator", "cpu"))
    )
    return hydra.utils.instantiate(
        trainer_cfg,
        callbacks=callbacks,
        logger=loggers,
        precision=precision,
        **({"default_root_dir": output_dir} if output_dir else {}),
    )


def mine_paired(exemplars: Exemplars, cfg: DictConfig) -> Path:
    """Mine (styled, plain) patch pairs with identical transforms; cached."""
    assert exemplars.plain is not None
    mining = MiningConfig(**to_container(cfg.data.mining))
    pairs = list(zip(exemplars.styled, exemplars.plain, strict=True))
    return mine_cached(pairs, mining, cfg.paths.cache_dir, tag=f"pairs-{exemplars.name}")


def plain_stroke_width(exemplars: Exemplars) -> float:
    """Median stroke width (px) of the plain exemplars (styled ones when unpaired)."""
    images = exemplars.plain if exemplars.plain is not None else exemplars.styled
    return float(np.median([estimate_stroke_width(im) for im in images]))


def train(cfg: DictConfig) -> dict[str, Any]:
    """Run the stages that ``cfg.style`` needs and train the ST network.

    Returns:
        ``{"checkpoint": path of last.ckpt, "output_dir": run folder, "pairs": patch file,
        "stroke_width": plain-domain stroke width}``.
    """
    L.seed_everything(int(cfg.seed), workers=True)
    output_dir = Path(cfg.paths.output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    exemplars = load_exemplars(
        to_container(cfg.style), int(cfg.data.channels), int(cfg.data.max_pixels)
    )
    if exemplars.paired:
        pairs_path = mine_paired(exemplars, cfg)
        stroke_width = plain_stroke_width(exemplars)
    else:
        from sketchpatch.pairing import pair_unpaired_style

        pairs_path, stroke_width = pair_unpaired_style(exemplars, cfg)
    logger.info("plain-domain stroke width: %.1f px", stroke_width)

    datamodule = PairedPatchDataModule(
        str(pairs_path),
        hybrid_rule=cfg.data.hybrid.rule,
        delta=int(cfg.data.hybrid.delta),
        flip=bool(cfg.data.hybrid.flip),
        batch_size=int(cfg.data.batch_size),
        num_workers=cfg.data.num_workers,
        seed=int(cfg.seed),
    )
    style_info = {"kind": str(cfg.style.kind), "pattern": cfg.style.get("pattern")}
    model = hydra.utils.instantiate(
        cfg.model, exemplar_stroke_width=stroke_width, style=exemplars.name, style_info=style_info
    )
    seed_patch = pick_seed_patch(exemplars.styled[0], int(cfg.data.mining.patch_size))
    model.seed_patch.copy_(torch.from_numpy(seed_patch))
    trainer = build_trainer(cfg, output_dir=str(output_dir))
    trainer.fit(model, datamodule=datamodule, ckpt_path=cfg.get("ckpt_path"))

    checkpoint = output_dir / "checkpoints" / "last.ckpt"
    result = {
        "checkpoint": str(checkpoint),
        "output_dir": str(output_dir),
        "pairs": str(pairs_path),
        "stroke_width": stroke_width,
    }
    if trainer.is_global_zero and cfg.get("preview", {}).get("enabled", False):
        from sketchpatch.stylize import preview_samples

        result["preview"] = preview_samples(checkpoint, output_dir / "preview", cfg)
    if trainer.is_global_zero:
        logger.info("checkpoint: %s", checkpoint)
        logger.info("TensorBoard: tensorboard --logdir %s", output_dir)
    return result


@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="train")
@exit_on_user_error
def main(cfg: DictConfig) -> None:
    """Hydra entry point; see :func:`train`."""
    train(cfg)


if __name__ == "__main__":
    main()
