"""Training of the baselines the paper compares with (Sec. 4.2): the full-sketch CycleGAN
(FSCG) and the patch CycleGAN whose plain-to-styled generator is the PBCG baseline.

Both read a ``train_baseline.yaml``-shaped config (``train.yaml`` plus ``baseline`` and
``fscg``); ``python -m sketchpatch.train_baseline`` calls them.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import hydra
from omegaconf import DictConfig, OmegaConf

from sketchpatch.baselines.fscg import rotated_stack_cached
from sketchpatch.data.datamodule import UnpairedPatchDataModule
from sketchpatch.data.mining import MiningConfig
from sketchpatch.data.style_source import whole_images
from sketchpatch.runtime.config_utils import file_tag, to_container
from sketchpatch.stages.cyclegan import CycleGANStage, train_cyclegan
from sketchpatch.stages.mining import mine_domain, plain_stroke_width
from sketchpatch.stages.pairing import pair_from_config
from sketchpatch.training.trainer import build_trainer, check_resume, prepare_run

logger = logging.getLogger(__name__)


def train_fscg(cfg: DictConfig) -> dict[str, Any]:
    """Train the full-sketch CycleGAN of ``cfg.style`` (see the module docstring).

    Returns:
        ``{"checkpoint", "output_dir", "styled", "plain"}`` (paths; the last two are the
        ``(N, 1, C, S, S)`` uint8 image stacks).
    """
    f = cfg.fscg
    ckpt_path = check_resume(cfg.get("ckpt_path"), "fscg", f.model)
    output_dir = Path(cfg.paths.output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    images = whole_images(
        to_container(cfg.style),
        to_container(cfg.get("plain")),
        int(cfg.data.channels),
        int(cfg.data.max_pixels),
        glyph_canvas=f.get("glyph_canvas"),
    )
    cache = Path(cfg.paths.cache_dir)
    args = (float(f.rotation_step), int(f.resolution), float(f.fill), cache)
    styled_path = rotated_stack_cached(
        images.styled, *args, tag=f"fscg-styled-{file_tag(images.name)}"
    )
    plain_path = rotated_stack_cached(
        images.plain, *args, tag=f"fscg-plain-{file_tag(images.name)}"
    )
    datamodule = UnpairedPatchDataModule(
        str(styled_path),
        str(plain_path),
        flip=bool(f.get("flip", False)),
        batch_size=int(f.batch_size),
        num_workers=f.get("num_workers", cfg.data.num_workers),
        seed=int(cfg.seed),
    )
    model = hydra.utils.instantiate(
        f.model, style=images.name, style_info=images.style_info, seed=int(cfg.seed)
    )
    trainer_cfg = OmegaConf.merge(cfg.trainer, f.get("trainer") or {})
    trainer = build_trainer(cfg, trainer_cfg, output_dir=str(output_dir))
    trainer.fit(model, datamodule=datamodule, ckpt_path=ckpt_path)
    checkpoint = output_dir / "checkpoints" / "last.ckpt"
    logger.info("FSCG checkpoint: %s", checkpoint)
    return {
        "checkpoint": str(checkpoint),
        "output_dir": str(output_dir),
        "styled": str(styled_path),
        "plain": str(plain_path),
    }


def train_pbcg(cfg: DictConfig) -> dict[str, Any]:
    """Train (or reuse) the patch CycleGAN of ``cfg.style`` (see the module docstring).

    Returns:
        ``{"checkpoint", "output_dir"}``.
    """
    output_dir, exemplars = prepare_run(cfg)
    if exemplars.paired:
        assert exemplars.plain is not None
        mining = MiningConfig(**to_container(cfg.data.mining))
        cache = Path(cfg.paths.cache_dir)
        tag = file_tag(exemplars.name)
        styled_path = mine_domain(exemplars.styled, mining, cache, f"styled-{tag}")
        plain_path = mine_domain(exemplars.plain, mining, cache, f"plain-{tag}")
        width = plain_stroke_width(exemplars)
        checkpoint, _ = train_cyclegan(
            styled_path,
            plain_path,
            CycleGANStage.from_config(cfg),
            cache,
            output_dir,
            width,
            exemplars.name,
        )
    else:
        pair_from_config(exemplars, cfg)
        info = json.loads((output_dir / "cyclegan" / "pairing.json").read_text())
        checkpoint = Path(info["cyclegan"])
    logger.info("PBCG (patch CycleGAN) checkpoint: %s", checkpoint)
    return {"checkpoint": str(checkpoint), "output_dir": str(output_dir)}
