"""Pair an unpaired style with a plain domain through a patch CycleGAN (paper Sec. 3.6).

Stages, each cached in ``cfg.paths.cache_dir`` under a key of its inputs and settings:

1. stroke width of the styled exemplars (``widths-<key>.json``), which sets the plain
   domain's width when ``plain.stroke_width=auto``;
2. styled patches and plain-domain patches, mined with ``cfg.data.mining`` (``K = 1``; each
   domain's own ink test and crop): ``styled-<style>-<key>.npy``, ``plain-<domain>-<key>.npy``;
3. the patch CycleGAN (:class:`sketchpatch.models.cyclegan.PatchCycleGAN`) in
   ``cyclegan-<style>-<key>/``: ``last.ckpt`` after every epoch and on interruption (a rerun
   resumes from it) and ``done.json`` once finished (a rerun skips the stage). The key leaves
   out the run length (``max_epochs`` / ``max_steps``): a rerun asking for a longer run
   continues the finished one from its ``last.ckpt``;
4. every styled patch through ``g_ab`` (styled -> plain): ``pairs-<style>-<key>.npy``, a
   ``(N, 2, C, p, p)`` uint8 stack (styled, generated plain), ink = 255, that the ST network
   trains on as in the paired case.

``pairing.force=true`` reruns every stage.
"""

from __future__ import annotations

import hashlib
import json
import logging
import os
import shutil
import time
from collections.abc import Sequence
from dataclasses import asdict
from pathlib import Path
from typing import Any

import hydra
import numpy as np
import torch
from omegaconf import DictConfig, OmegaConf
from PIL import Image

from sketchpatch.config_utils import file_tag, to_container
from sketchpatch.data.datamodule import UnpairedPatchDataModule, load_patches
from sketchpatch.data.exemplars import Exemplars
from sketchpatch.data.mining import (
    MiningConfig,
    cache_key,
    mine_exemplars,
    save_atomic,
    temp_path,
)
from sketchpatch.data.plain_domain import (
    build_plain_domain,
    check_widths,
    close_radius,
    styled_stroke_width,
    target_stroke_width,
)
from sketchpatch.ink import from_net, from_uint8, to_net, to_uint8
from sketchpatch.models.checkpoint import load_generator
from sketchpatch.precision import inference_precision
from sketchpatch.strokes import estimate_stroke_width
from sketchpatch.viz import make_grid

logger = logging.getLogger(__name__)

# Settings that change how long a CycleGAN runs, not what it learns per step: left out of the
# stage key so that a longer run continues a shorter finished one.
_LENGTH_KEYS = ("max_epochs", "max_steps")
# Trainer settings that change the trained model (all others, e.g. devices or the progress
# bar, do not enter the stage key).
_TRAINER_KEYS = ("limit_train_batches", "accumulate_grad_batches", "gradient_clip_val")
# Model settings that only change logging or speed.
_COSMETIC_MODEL_KEYS = ("log_images_every_n_steps", "channels_last")


def _digest(payload: Any) -> str:
    """Short hex digest of a JSON-serialisable payload."""
    text = json.dumps(payload, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def _write_json_atomic(data: dict[str, Any], path: Path) -> None:
    """Write ``data`` as JSON via a temp file and rename (never a partial file)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)  # unique across hosts, umask permissions (see save_atomic)
    try:
        with open(tmp, "x") as f:
            json.dump(data, f, indent=2, sort_keys=True)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


# -- stage 1: stroke widths -------------------------------------------------------------------
def styled_width_cached(
    images: Sequence[np.ndarray],
    measure: str,
    radius: float,
    cache_dir: Path,
    force: bool = False,
) -> float:
    """:func:`~sketchpatch.data.plain_domain.styled_stroke_width`, cached on content + settings."""
    key = cache_key([list(images)], MiningConfig(), extra=f"width:{measure}:{radius}")
    path = cache_dir / f"widths-{key}.json"
    if path.exists() and not force:
        width = float(json.loads(path.read_text())["styled_width"])
        logger.info("reusing styled stroke width %.1f px (%s) from %s", width, measure, path)
        return width
    start = time.perf_counter()
    width = styled_stroke_width(images, measure, radius)
    _write_json_atomic({"styled_width": width, "measure": measure, "close_radius": radius}, path)
    logger.info(
        "styled stroke width %.1f px (%s, closing radius %.0f px) in %.1f s",
        width,
        measure,
        radius,
        time.perf_counter() - start,
    )
    return width


# -- stage 2: mining ----------------------------------------------------------------------------
def mine_domain(
    images: Sequence[np.ndarray],
    mining: MiningConfig,
    cache_dir: Path,
    tag: str,
    force: bool = False,
) -> Path:
    """Mine one domain (``K = 1``) into ``<cache_dir>/<tag>-<key>.npy``; cached.

    Args:
        images: ``(C, H, W)`` ink images; each is its own crop box and ink test.
        mining: mining settings.
        cache_dir: cache folder.
        tag: file-name prefix.
        force: mine again even when the file exists.

    Returns:
        Path of the ``(N, 1, C, p, p)`` uint8 stack, ink = 255.
    """
    exemplars = [[im] for im in images]
    path = cache_dir / f"{tag}-{cache_key(exemplars, mining)}.npy"
    if path.exists() and not force:
        n = len(load_patches(path))
        logger.info("reusing %d %s patches from %s", n, tag, path)
        return path
    start = time.perf_counter()
    patches = mine_exemplars(exemplars, mining)
    if len(patches) == 0:
        raise ValueError(
            f"{tag}: no patch passed the ink test (ink fraction in [{mining.ink_min}, "
            f"{mining.ink_max}] of {mining.patch_size} px patches): strokes too thin or sparse"
        )
    save_atomic(patches, path)
    logger.info(
        "mined %d %s patches from %d image(s) in %.1f s -> %s",
        len(patches),
        tag,
        len(images),
        time.perf_counter() - start,
        path,
    )
    return path


# -- stage 3: CycleGAN ---------------------------------------------------------------------------
def cyclegan_trainer_cfg(cfg: DictConfig) -> DictConfig:
    """``cfg.trainer`` with ``cfg.pairing.trainer`` merged over it."""
    return OmegaConf.merge(cfg.trainer, cfg.pairing.get("trainer") or {})


def cyclegan_stage_key(
    styled_path: Path, plain_path: Path, cfg: DictConfig, trainer_cfg: DictConfig
) -> str:
    """Key of the CycleGAN stage: data files, model settings, batching, seed (not length)."""
    model = {
        k: v for k, v in to_container(cfg.pairing.model).items() if k not in _COSMETIC_MODEL_KEYS
    }
    trainer = {k: to_container(trainer_cfg.get(k)) for k in _TRAINER_KEYS}
    return _digest(
        {
            "styled": styled_path.name,
            "plain": plain_path.name,
            "model": model,
            "trainer": trainer,
            "batch_size": int(cfg.pairing.batch_size),
            "flip": bool(cfg.pairing.get("flip", True)),
            "seed": int(cfg.seed),
        }
    )


def _stage_logger_cfg(cfg: DictConfig, output_dir: Path) -> Any:
    """The run's logger config, writing under ``<output_dir>/cyclegan``."""
    if not cfg.get("logger"):
        return None
    node = OmegaConf.to_container(cfg.logger, resolve=True)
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
    cfg: DictConfig,
    stroke_width: float,
    style: str,
    force: bool = False,
) -> tuple[Path, dict[str, Any]]:
    """Train (or reuse, or resume) the patch CycleGAN of a style.

    Args:
        styled_path, plain_path: mined ``(N, 1, C, p, p)`` stacks of domains A and B.
        cfg: the run's config (``pairing``, ``trainer``, ``logger``, ``paths``, ``seed``).
        stroke_width: plain-domain stroke width, stored in the checkpoint metadata.
        style: style name.
        force: delete the stage's checkpoint and marker and train from scratch.

    Returns:
        ``(path of last.ckpt, contents of done.json)``.
    """
    from sketchpatch.train import build_trainer

    trainer_cfg = cyclegan_trainer_cfg(cfg)
    key = cyclegan_stage_key(styled_path, plain_path, cfg, trainer_cfg)
    stage = Path(cfg.paths.cache_dir) / f"cyclegan-{file_tag(style)}-{key}"
    last, done = stage / "last.ckpt", stage / "done.json"
    length = {k: to_container(trainer_cfg.get(k)) for k in _LENGTH_KEYS}
    if force and stage.exists():
        logger.info("pairing.force: training the CycleGAN again in %s", stage)
        shutil.rmtree(stage)
    ckpt_path = None
    if done.exists():
        info = json.loads(done.read_text())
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
            stage,
            info.get("length"),
            length,
        )
        done.unlink()
        ckpt_path = last
    elif last.exists():
        step = int(torch.load(last, map_location="cpu", weights_only=True)["global_step"])
        logger.info("resuming the interrupted CycleGAN stage from %s (step %d)", last, step)
        ckpt_path = last

    output_dir = Path(cfg.paths.output_dir)
    model = hydra.utils.instantiate(
        cfg.pairing.model, exemplar_stroke_width=stroke_width, style=style, seed=int(cfg.seed)
    )
    datamodule = UnpairedPatchDataModule(
        str(styled_path),
        str(plain_path),
        flip=bool(cfg.pairing.get("flip", True)),
        batch_size=int(cfg.pairing.batch_size),
        num_workers=cfg.pairing.get("num_workers", cfg.data.num_workers),
        seed=int(cfg.seed),
    )
    stage_cfg = OmegaConf.create(
        {
            "callbacks": {
                "last_checkpoint": {
                    "_target_": "sketchpatch.callbacks.LastCheckpoint",
                    "dirpath": str(stage),
                    "every_n_steps": int(cfg.pairing.get("checkpoint_every_n_steps", 1000)),
                }
            },
            "logger": _stage_logger_cfg(cfg, output_dir),
        }
    )
    trainer = build_trainer(stage_cfg, trainer_cfg, output_dir=str(output_dir / "cyclegan"))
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
        _write_json_atomic(info, done)
        logger.info(
            "CycleGAN stage done in %.1f s (epoch %d, step %d): %s",
            info["seconds"],
            info["epoch"],
            info["global_step"],
            last,
        )
    return last, info


# -- stage 4: pairing ---------------------------------------------------------------------------
def _device(cfg: DictConfig) -> torch.device:
    accel = str(cfg.trainer.get("accelerator", "cpu"))
    use_cuda = accel in ("gpu", "cuda", "auto") and torch.cuda.is_available()
    return torch.device("cuda" if use_cuda else "cpu")


def generate_plain(
    ckpt: Path,
    styled: np.ndarray,
    batch_size: int = 256,
    bf16: bool = False,
    device: torch.device | str = "cpu",
    progress: bool = True,
    clean: float = 0.0,
) -> np.ndarray:
    """Map styled patches through the CycleGAN's ``g_ab`` (styled -> plain).

    Args:
        ckpt: CycleGAN checkpoint.
        styled: ``(N, 1, C, p, p)`` uint8 styled patches, ink = 255 (may be a memmap).
        batch_size: patches per forward pass.
        bf16: run the generator under bfloat16 autocast.
        device: where to run it.
        progress: show a progress bar.
        clean: generated plain ink below this becomes paper (0: keep as generated).

    Returns:
        ``(N, 2, C, p, p)`` uint8 (styled, generated plain), ink = 255.
    """
    from tqdm.auto import tqdm

    device = torch.device(device)
    g_ab, _ = load_generator(ckpt, kind="cyclegan", prefix="g_ab.")
    g_ab = g_ab.to(device)
    n = len(styled)
    out = np.empty((n, 2, *styled.shape[2:]), dtype=np.uint8)
    out[:, 0] = styled[:, 0]
    with (
        torch.inference_mode(),
        torch.autocast(device.type, dtype=torch.bfloat16, enabled=bf16),
    ):
        for i in tqdm(range(0, n, batch_size), desc="pairing", unit="batch", disable=not progress):
            x = to_net(torch.from_numpy(np.ascontiguousarray(out[i : i + batch_size, 0])))
            y = g_ab(x.to(device)).float().cpu()
            plain = from_net(y).numpy()
            if clean > 0:  # faint smudges would teach ST to draw strokes from nothing
                plain[plain < clean] = 0.0
            out[i : i + batch_size, 1] = to_uint8(plain)
    return out


def pair_patches(
    ckpt: Path,
    styled_path: Path,
    cfg: DictConfig,
    stage_key: str,
    style: str,
    force: bool = False,
) -> Path:
    """Stage 4: the paired stack ``pairs-<style>-<key>.npy`` (styled, generated plain)."""
    infer = cfg.pairing.get("infer") or {}
    device = _device(cfg)
    bf16 = inference_precision(str(infer.get("precision", "auto")), device) == "bf16"
    clean = float(infer.get("clean", 0.0))
    key = _digest(
        {"styled": styled_path.name, "cyclegan": stage_key, "bf16": bf16, "clean": clean}
    )
    path = Path(cfg.paths.cache_dir) / f"pairs-{file_tag(style)}-{key}.npy"
    if path.exists() and not force:
        logger.info("reusing %d paired patches from %s", len(load_patches(path)), path)
        return path
    styled = load_patches(styled_path)
    start = time.perf_counter()
    pairs = generate_plain(
        ckpt,
        styled,
        batch_size=int(infer.get("batch_size", 256)),
        bf16=bf16,
        device=device,
        progress=bool(cfg.trainer.get("enable_progress_bar", True)),
        clean=clean,
    )
    save_atomic(pairs, path)
    logger.info(
        "paired %d styled patches in %.1f s -> %s", len(pairs), time.perf_counter() - start, path
    )
    return path


def pair_statistics(pairs: np.ndarray, n: int = 256, seed: int = 0) -> dict[str, float]:
    """Ink fraction and stroke width of a seeded sample of (styled, generated plain) pairs.

    Returns:
        ``{"ink_styled", "ink_plain", "width_plain"}``: mean ink fractions (ink above 0.5)
        and the median estimated stroke width (px) of the generated plain patches.
    """
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(len(pairs), min(n, len(pairs)), replace=False))
    sample = from_uint8(np.asarray(pairs[idx]))
    widths = [estimate_stroke_width(p) for p in sample[:, 1] if (p > 0.5).any()]
    return {
        "ink_styled": float((sample[:, 0] > 0.5).mean()),
        "ink_plain": float((sample[:, 1] > 0.5).mean()),
        "width_plain": float(np.median(widths)) if widths else 0.0,
    }


def save_pairs_preview(pairs: np.ndarray, path: Path, n: int = 32, seed: int = 0) -> Path:
    """PNG of ``n`` seeded random pairs, black on white: each tile pair is styled | plain.

    Args:
        pairs: ``(N, 2, C, p, p)`` uint8, ink = 255.
        path: PNG to write.
        n: number of pairs (4 pairs per row).
        seed: seed of the sample.
    """
    rng = np.random.default_rng(seed)
    idx = np.sort(rng.choice(len(pairs), min(n, len(pairs)), replace=False))
    sample = from_uint8(np.asarray(pairs[idx]))  # (n, 2, C, p, p)
    tiles = sample.reshape(-1, *sample.shape[2:])
    grid = 1.0 - make_grid(tiles, nrow=8, padding=2, pad_value=0.5)
    image = np.rint(np.moveaxis(grid, 0, -1) * 255).astype(np.uint8)
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.fromarray(image[..., 0] if image.shape[-1] == 1 else image).save(path)
    return path


# -- all stages ---------------------------------------------------------------------------------
def pair_unpaired_style(exemplars: Exemplars, cfg: DictConfig) -> tuple[Path, float]:
    """Run the pairing stages for an unpaired style (see the module docstring).

    Args:
        exemplars: the styled exemplars (``exemplars.plain`` is None).
        cfg: the training config (``plain``, ``pairing``, ``data``, ``trainer``, ``paths``).

    Returns:
        ``(path of the (N, 2, C, p, p) uint8 pairs, stroke width in px of the generated plain
        patches)``: what the ST network is trained on, so what ``stroke.adjust=auto``
        matches a sketch to (the plain domain's width when it cannot be measured).
    """
    cache_dir = Path(cfg.paths.cache_dir)
    output_dir = Path(cfg.paths.output_dir)
    force = bool(cfg.pairing.get("force", False))
    plain_cfg, style_cfg = to_container(cfg.plain), to_container(cfg.style)
    mining = MiningConfig(**to_container(cfg.data.mining))
    style = exemplars.name

    measure = str(plain_cfg.get("width_measure", "body"))
    radius = close_radius(plain_cfg, mining.patch_size)
    styled_width = styled_width_cached(exemplars.styled, measure, radius, cache_dir, force)
    target = target_stroke_width(plain_cfg, styled_width)
    domain = build_plain_domain(
        plain_cfg, style_cfg, target, int(cfg.data.channels), int(cfg.data.max_pixels)
    )
    check_widths(target, domain.stroke_width, float(plain_cfg.get("max_width_ratio", 1.5)))

    styled_path = mine_domain(
        exemplars.styled, mining, cache_dir, f"styled-{file_tag(style)}", force
    )
    plain_path = mine_domain(
        domain.images, mining, cache_dir, f"plain-{file_tag(domain.name)}", force
    )
    ckpt, info = train_cyclegan(styled_path, plain_path, cfg, domain.stroke_width, style, force)
    stage_key = f"{ckpt.parent.name}:{info['global_step']}"
    pairs_path = pair_patches(ckpt, styled_path, cfg, stage_key, style, force)

    pairs = load_patches(pairs_path)
    stats = pair_statistics(pairs, seed=int(cfg.seed))
    logger.info(
        "pairs: %d; ink fraction styled %.3f, generated plain %.3f; generated plain stroke "
        "width %.1f px (plain domain %.1f px)",
        len(pairs),
        stats["ink_styled"],
        stats["ink_plain"],
        stats["width_plain"],
        domain.stroke_width,
    )
    preview = save_pairs_preview(pairs, output_dir / "cyclegan" / "pairs.png", seed=int(cfg.seed))
    logger.info("pair preview (styled | generated plain): %s", preview)
    _write_json_atomic(
        {
            "pairs": str(pairs_path),
            "n_pairs": int(len(pairs)),
            "styled_patches": str(styled_path),
            "plain_patches": str(plain_path),
            "n_plain_patches": int(len(load_patches(plain_path))),
            "cyclegan": str(ckpt),
            "cyclegan_stage": info,
            "styled_width": styled_width,
            "width_measure": measure,
            "target_width": target,
            "plain_domain": domain.name,
            "plain_width": domain.stroke_width,
            "mining": asdict(mining),
            **stats,
        },
        output_dir / "cyclegan" / "pairing.json",
    )
    return pairs_path, stats["width_plain"] or domain.stroke_width


__all__ = [
    "cyclegan_stage_key",
    "cyclegan_trainer_cfg",
    "generate_plain",
    "mine_domain",
    "pair_patches",
    "pair_statistics",
    "pair_unpaired_style",
    "save_pairs_preview",
    "styled_width_cached",
    "train_cyclegan",
]
