"""Lightning wiring shared by the training runs (the ST run, the CycleGAN stage, baselines):
a Trainer from its config node, with the run's logger, callbacks and resolved precision."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import hydra
import lightning as L
from omegaconf import DictConfig, open_dict

from sketchpatch.data.style_source import StyleSource, load_exemplars
from sketchpatch.models.checkpoint import CheckpointError, read_checkpoint
from sketchpatch.runtime.config_utils import to_container
from sketchpatch.runtime.precision import trainer_precision
from sketchpatch.training.orientation import augmentation_for, measured_orientation

logger = logging.getLogger(__name__)


def build_trainer(
    cfg: DictConfig, trainer_cfg: DictConfig | None = None, output_dir: str | None = None
) -> L.Trainer:
    """Instantiate the Lightning Trainer with the configured logger and callbacks.

    Args:
        cfg: a node with optional ``callbacks`` (``_target_`` nodes) and ``logger``, and
            ``trainer`` unless ``trainer_cfg`` is given.
        trainer_cfg: the Trainer node (``precision: auto`` is resolved for its accelerator).
        output_dir: the Trainer's ``default_root_dir``.
    """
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


def preview_precision(trainer_precision_setting: str) -> str:
    """The stylization precision matching a training run's (``auto``, ``bf16`` or ``32``)."""
    trained = str(trainer_precision_setting)
    if trained == "auto":
        return "auto"
    return "bf16" if "bf16" in trained else "32"


def check_resume(
    ckpt_path: str | None, kind: str, model_cfg: DictConfig | None = None
) -> str | None:
    """Read a resume checkpoint with the clean loader before any work starts.

    Args:
        ckpt_path: ``ckpt_path=`` of the run (None or empty: no resume).
        kind: the ``sketchpatch.kind`` the run writes (``st``, ``fscg``).
        model_cfg: the run's LightningModule node (``_target_``): its weights must have the
            checkpoint's names and shapes (None: not compared).

    Returns:
        ``ckpt_path`` as a string, or None.

    Raises:
        CheckpointError: missing, unreadable (corrupt, or pickled objects beyond weights),
            not a sketchpatch checkpoint, of another kind, or of another network size.
    """
    if ckpt_path in (None, ""):
        return None
    ckpt = read_checkpoint(str(ckpt_path))
    found = ckpt["sketchpatch"].get("kind")
    if found != kind:
        raise CheckpointError(
            f"ckpt_path={ckpt_path}: a {found!r} checkpoint, this run resumes a {kind!r} one"
        )
    if "loops" not in ckpt or "optimizer_states" not in ckpt:
        raise CheckpointError(
            f"ckpt_path={ckpt_path}: holds no training state (an inference-only copy?); "
            "resume from checkpoints/last.ckpt of a training run"
        )
    if model_cfg is not None:
        _check_same_network(str(ckpt_path), ckpt, model_cfg)
    return str(ckpt_path)


def _check_same_network(ckpt_path: str, ckpt: dict[str, Any], model_cfg: DictConfig) -> None:
    """Refuse a checkpoint whose weights differ in name or shape from those of the module
    ``model_cfg`` builds (built on torch's meta device: no memory, no initialisation)."""
    import torch

    with torch.device("meta"):
        module = hydra.utils.instantiate(model_cfg)
    trained_ema = float(ckpt["sketchpatch"].get("ema", 0.0))
    if (trained_ema > 0) != (float(model_cfg.get("ema", 0.0) or 0.0) > 0):
        raise CheckpointError(
            f"ckpt_path={ckpt_path}: trained with model.ema={trained_ema:g}; resume with the "
            "same model.ema setting"
        )
    view = {**ckpt, "state_dict": dict(ckpt["state_dict"])}
    module.on_load_checkpoint(view)  # e.g. the ST GAN's weight average back in its slot
    here = {k: list(v.shape) for k, v in module.state_dict().items()}
    there = {k: list(v.shape) for k, v in view["state_dict"].items()}
    for key in [*here, *(k for k in there if k not in here)]:
        if here.get(key) == there.get(key):
            continue
        if key not in there:
            where = f"{key} is in this run's network only"
        elif key not in here:
            where = f"{key} is in the checkpoint only"
        else:
            where = f"{key} is {there[key]} there, {here[key]} here"
        trained = ckpt["sketchpatch"].get("generator") or {}
        shown = " ".join(f"{k}={v}" for k, v in trained.items() if not k.endswith("_channels"))
        raise CheckpointError(
            f"ckpt_path={ckpt_path}: holds a network of another size than this run's ({where}; "
            f"its generator: {shown or 'unknown'}); resume with the net.* settings it was "
            "trained with"
        )


def fit_augmentation_to_style(
    cfg: DictConfig, exemplars: StyleSource | None = None, orientation: str | None = None
) -> None:
    """Set ``data.mining.rotation_step`` and ``data.hybrid.flip`` for ``style.orientation``
    (:func:`sketchpatch.training.orientation.augmentation_for`; ``auto``:
    :func:`~sketchpatch.training.orientation.measured_orientation` of ``exemplars``), in place,
    logging the choice. ``orientation``: one already decided (e.g. measured on centre-line
    pairs), instead of ``style.orientation``."""
    orientation = orientation or str(cfg.style.get("orientation", "auto"))
    if orientation == "auto":
        orientation, reason = (
            measured_orientation(exemplars)
            if exemplars is not None
            else ("relative", "no exemplars given")
        )
        logger.info("style.orientation=auto: %s (%s)", orientation, reason)
    given = (float(cfg.data.mining.rotation_step), bool(cfg.data.hybrid.flip))
    step, flip = augmentation_for(orientation, *given)
    if (step, flip) != given:
        logger.info(
            "style.orientation=%s: mining every %g degrees, hybrid flips %s (asked: %g, %s)",
            orientation, step, "on" if flip else "off", *given,
        )  # fmt: skip
        with open_dict(cfg):
            cfg.data.mining.rotation_step = step
            cfg.data.hybrid.flip = flip


def prepare_run(cfg: DictConfig) -> tuple[Path, StyleSource]:
    """The run folder ``cfg.paths.output_dir`` (made) and the exemplars of ``cfg.style``
    (read at ``data.channels``, refused above ``data.max_pixels``), with the rotation and
    flip augmentation fitted to the style (:func:`fit_augmentation_to_style`, in place)."""
    output_dir = Path(cfg.paths.output_dir)
    output_dir.mkdir(parents=True, exist_ok=True)
    exemplars = load_exemplars(
        to_container(cfg.style), int(cfg.data.channels), int(cfg.data.max_pixels)
    )
    fit_augmentation_to_style(cfg, exemplars)
    return output_dir, exemplars
