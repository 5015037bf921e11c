"""``python -m sketchpatch.train_baseline baseline=fscg|pbcg style=<name>``: train a baseline.

* ``fscg``: the full-sketch CycleGAN (paper Sec. 4.2) on whole styled and plain glyphs
  (:mod:`sketchpatch.data.whole_images`), each rotated in ``fscg.rotation_step`` degree steps
  and normalised to ``fscg.resolution`` px (:mod:`sketchpatch.baselines.fscg`); checkpoint in
  ``<output_dir>/checkpoints/last.ckpt`` (kind ``fscg``).
* ``pbcg``: the patch CycleGAN whose plain-to-styled generator is the PBCG baseline. For an
  unpaired style it is the pairing stage's CycleGAN (:mod:`sketchpatch.stages.pairing`); for a
  paired style the styled and plain exemplars are mined as two unaligned domains and the same stage
  trains it. Settings: ``pairing.*`` and ``data.mining.*``; checkpoint cached under
  ``paths.cache_dir`` (kind ``cyclegan``).

The config is ``train.yaml`` plus ``baseline`` and ``fscg`` (``conf/train_baseline.yaml``).
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Any

import hydra
import lightning as L
from omegaconf import DictConfig, OmegaConf

from sketchpatch.baselines.fscg import rotated_stack_cached
from sketchpatch.cli import exit_on_user_error
from sketchpatch.config_utils import CONFIG_DIR, file_tag, to_container
from sketchpatch.data.datamodule import UnpairedPatchDataModule
from sketchpatch.data.exemplars import load_exemplars
from sketchpatch.data.mining import MiningConfig
from sketchpatch.data.whole_images import whole_images
from sketchpatch.stages.mining import mine_domain, plain_stroke_width
from sketchpatch.stages.pairing import pair_unpaired_style, train_cyclegan
from sketchpatch.training import build_trainer

logger = logging.getLogger(__name__)
BASELINES = ("fscg", "pbcg")


def train_fscg(cfg: DictConfig) -> dict[str, Any]:
    """Train the full-sketch CycleGAN of ``cfg.style`` (see the module docstring).

    Returns:
        ``{"checkpoint", "output_dir", "styled", "plain"}`` (paths; the last two are the
        ``(N, 1, C, S, S)`` uint8 image stacks).
    """
    f = cfg.fscg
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
    trainer.fit(model, datamodule=datamodule, ckpt_path=cfg.get("ckpt_path"))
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
    output_dir = Path(cfg.paths.output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    exemplars = load_exemplars(
        to_container(cfg.style), int(cfg.data.channels), int(cfg.data.max_pixels)
    )
    if exemplars.paired:
        assert exemplars.plain is not None
        mining = MiningConfig(**to_container(cfg.data.mining))
        cache = Path(cfg.paths.cache_dir)
        tag = file_tag(exemplars.name)
        styled_path = mine_domain(exemplars.styled, mining, cache, f"styled-{tag}")
        plain_path = mine_domain(exemplars.plain, mining, cache, f"plain-{tag}")
        width = plain_stroke_width(exemplars)
        checkpoint, _ = train_cyclegan(styled_path, plain_path, cfg, width, exemplars.name)
    else:
        pair_unpaired_style(exemplars, cfg)
        info = json.loads((output_dir / "cyclegan" / "pairing.json").read_text())
        checkpoint = Path(info["cyclegan"])
    logger.info("PBCG (patch CycleGAN) checkpoint: %s", checkpoint)
    return {"checkpoint": str(checkpoint), "output_dir": str(output_dir)}


def train_baseline(cfg: DictConfig) -> dict[str, Any]:
    """Train the baseline ``cfg.baseline`` (``fscg`` or ``pbcg``).

    Returns:
        ``{"checkpoint", "output_dir", ...}``; the checkpoint path is also written to
        ``<output_dir>/checkpoint.txt``.
    """
    L.seed_everything(int(cfg.seed), workers=True)
    name = str(cfg.baseline)
    if name not in BASELINES:
        raise ValueError(f"unknown baseline {name!r}: choose one of {', '.join(BASELINES)}")
    result = train_fscg(cfg) if name == "fscg" else train_pbcg(cfg)
    # the PBCG checkpoint lives in the stage cache: name it next to the run's other outputs
    (Path(result["output_dir"]) / "checkpoint.txt").write_text(result["checkpoint"] + "\n")
    return result


@hydra.main(version_base="1.3", config_path=CONFIG_DIR, config_name="train_baseline")
@exit_on_user_error
def main(cfg: DictConfig) -> None:
    """Hydra entry point; see :func:`train_baseline`."""
    print(train_baseline(cfg)["checkpoint"])


if __name__ == "__main__":
    main()
