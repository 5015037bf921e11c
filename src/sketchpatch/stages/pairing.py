"""Pairing of an unpaired style (paper Sec. 3.6): every styled patch gets a generated plain
partner from a patch CycleGAN, and the ST network trains on the pairs as in the paired case.

Stages, each cached in the cache folder under a key of its inputs and settings:

1. stroke width of the styled exemplars (:mod:`sketchpatch.stages.width`), which sets the
   plain domain's width when ``plain.stroke_width=auto``;
2. styled patches and plain-domain patches (:func:`sketchpatch.stages.mining.mine_domain`,
   ``K = 1``; each domain's own ink test and crop);
3. the patch CycleGAN (:mod:`sketchpatch.stages.cyclegan`);
4. every styled patch through ``g_ab`` (styled -> plain): ``pairs-<style>-<key>.npy``, a
   ``(N, 2, C, p, p)`` uint8 stack (styled, generated plain), ink = 255.

``pairing.force=true`` reruns every stage.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from omegaconf import DictConfig
from PIL import Image
from tqdm.auto import tqdm

from sketchpatch.data.io import DEFAULT_MAX_PIXELS
from sketchpatch.data.mining import MiningConfig, load_patches
from sketchpatch.data.plain_domain import (
    build_plain_domain,
    check_widths,
    close_radius,
    target_stroke_width,
)
from sketchpatch.data.style_source import StyleSource
from sketchpatch.imaging.ink import from_net, from_uint8, to_net, to_uint8
from sketchpatch.imaging.strokes import estimate_stroke_width
from sketchpatch.imaging.viz import make_grid
from sketchpatch.models.checkpoint import load_generator
from sketchpatch.runtime.config_utils import file_tag, to_container
from sketchpatch.runtime.files import save_npy, write_json
from sketchpatch.runtime.precision import inference_precision
from sketchpatch.stages.cache import stage_key
from sketchpatch.stages.centerline import pair_by_centre_line_from_config
from sketchpatch.stages.cyclegan import CycleGANStage, train_cyclegan
from sketchpatch.stages.mining import mine_domain
from sketchpatch.stages.width import styled_width_cached

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class PairingSettings:
    """How stage 4 translates the styled patches, and whether to rerun the stages.

    Attributes:
        batch_size: patches per forward pass.
        precision: ``"auto"`` (bf16 where native), ``"bf16"`` or ``"32"``.
        clean: generated plain ink below this becomes paper (faint smudges; 0: keep).
        accelerator: the training run's accelerator (``"gpu"``/``"cuda"``/``"auto"`` use
            CUDA when there is one).
        progress: show a progress bar.
        force: rerun every stage.
    """

    batch_size: int = 256
    precision: str = "auto"
    clean: float = 0.0
    accelerator: str = "cpu"
    progress: bool = True
    force: bool = False

    @classmethod
    def from_config(cls, cfg: DictConfig) -> PairingSettings:
        """From a ``train.yaml``-shaped config (``pairing.infer``, ``pairing.force``,
        ``trainer``)."""
        infer = cfg.pairing.get("infer") or {}
        return cls(
            batch_size=int(infer.get("batch_size", 256)),
            precision=str(infer.get("precision", "auto")),
            clean=float(infer.get("clean", 0.0)),
            accelerator=str(cfg.trainer.get("accelerator", "cpu")),
            progress=bool(cfg.trainer.get("enable_progress_bar", True)),
            force=bool(cfg.pairing.get("force", False)),
        )

    def device(self) -> torch.device:
        """Where stage 4 runs."""
        use_cuda = self.accelerator in ("gpu", "cuda", "auto") and torch.cuda.is_available()
        return torch.device("cuda" if use_cuda else "cpu")


# -- stage 4: generated plain partners ------------------------------------------------------------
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
    cyclegan_key: str,
    style: str,
    settings: PairingSettings,
    cache_dir: Path,
) -> Path:
    """Stage 4: the paired stack ``pairs-<style>-<key>.npy`` (styled, generated plain).

    Args:
        ckpt: the CycleGAN checkpoint.
        styled_path: the mined ``(N, 1, C, p, p)`` styled stack.
        cyclegan_key: names the CycleGAN's stage and step (enters the key).
        style: style name.
        settings: translation settings.
        cache_dir: cache folder.
    """
    device = settings.device()
    bf16 = inference_precision(settings.precision, device) == "bf16"
    key = stage_key(
        {
            "styled": styled_path.name,
            "cyclegan": cyclegan_key,
            "bf16": bf16,
            "clean": settings.clean,
        }
    )
    path = Path(cache_dir) / f"pairs-{file_tag(style)}-{key}.npy"
    if path.exists() and not settings.force:
        logger.info("reusing %d paired patches from %s", len(load_patches(path)), path)
        return path
    styled = load_patches(styled_path)
    start = time.perf_counter()
    pairs = generate_plain(
        ckpt,
        styled,
        batch_size=settings.batch_size,
        bf16=bf16,
        device=device,
        progress=settings.progress,
        clean=settings.clean,
    )
    save_npy(pairs, path)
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
def pair_unpaired_style(
    exemplars: StyleSource,
    plain: Mapping[str, Any],
    style: Mapping[str, Any],
    mining: MiningConfig,
    stage: CycleGANStage,
    settings: PairingSettings,
    cache_dir: Path,
    output_dir: Path,
    channels: int = 1,
    max_pixels: int = DEFAULT_MAX_PIXELS,
) -> tuple[Path, float]:
    """Run the pairing stages for an unpaired style (see the module docstring).

    Args:
        exemplars: the styled exemplars (``exemplars.plain`` is None).
        plain: the plain domain's node (``conf/plain/``).
        style: the style's node (``conf/style/``).
        mining: mining settings of both domains.
        stage: how the CycleGAN trains.
        settings: stage 4 settings and ``force``.
        cache_dir: cache folder of every stage.
        output_dir: the run folder (``cyclegan/pairing.json``, ``cyclegan/pairs.png``).
        channels, max_pixels: how the plain domain's images are read.

    Returns:
        ``(path of the (N, 2, C, p, p) uint8 pairs, stroke width in px of the generated plain
        patches)``: what the ST network is trained on, so what ``stroke.adjust=auto``
        matches a sketch to (the plain domain's width when it cannot be measured).
    """
    cache_dir, output_dir, force = Path(cache_dir), Path(output_dir), settings.force
    plain_cfg, style_cfg = dict(plain), dict(style)
    name = exemplars.name
    seed = stage.seed

    measure = str(plain_cfg.get("width_measure", "body"))
    radius = close_radius(plain_cfg, mining.patch_size)
    styled_width = styled_width_cached(exemplars.styled, measure, radius, cache_dir, force)
    target = target_stroke_width(plain_cfg, styled_width)
    domain = build_plain_domain(plain_cfg, style_cfg, target, channels, max_pixels)
    check_widths(target, domain.stroke_width, float(plain_cfg.get("max_width_ratio", 1.5)))

    styled_path = mine_domain(
        exemplars.styled, mining, cache_dir, f"styled-{file_tag(name)}", force
    )
    plain_path = mine_domain(
        domain.images, mining, cache_dir, f"plain-{file_tag(domain.name)}", force
    )
    ckpt, info = train_cyclegan(
        styled_path, plain_path, stage, cache_dir, output_dir, domain.stroke_width, name, force
    )
    cyclegan_key = f"{ckpt.parent.name}:{info['global_step']}"
    pairs_path = pair_patches(ckpt, styled_path, cyclegan_key, name, settings, cache_dir)

    pairs = load_patches(pairs_path)
    stats = pair_statistics(pairs, seed=seed)
    logger.info(
        "pairs: %d; ink fraction styled %.3f, generated plain %.3f; generated plain stroke "
        "width %.1f px (plain domain %.1f px)",
        len(pairs),
        stats["ink_styled"],
        stats["ink_plain"],
        stats["width_plain"],
        domain.stroke_width,
    )
    preview = save_pairs_preview(pairs, output_dir / "cyclegan" / "pairs.png", seed=seed)
    logger.info("pair preview (styled | generated plain): %s", preview)
    write_json(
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


def pair_from_config(exemplars: StyleSource, cfg: DictConfig) -> tuple[Path, float, str | None]:
    """:func:`pair_unpaired_style` with its arguments read from a ``train.yaml``-shaped config
    (``plain``, ``style``, ``data``, ``pairing``, ``trainer``, ``logger``, ``paths``, ``seed``);
    ``pairing.method=centerline``: :func:`~sketchpatch.stages.centerline.pair_by_centre_line`
    instead (no CycleGAN), which also returns the style orientation it measured on its pairs
    (CycleGAN pairing: None)."""
    method = str(cfg.pairing.get("method", "cyclegan"))
    if method == "centerline":
        return pair_by_centre_line_from_config(exemplars, cfg)
    if method != "cyclegan":
        raise ValueError(f"pairing.method must be cyclegan or centerline, got {method!r}")
    pairs, width = pair_unpaired_style(
        exemplars,
        to_container(cfg.plain),
        to_container(cfg.style),
        MiningConfig(**to_container(cfg.data.mining)),
        CycleGANStage.from_config(cfg),
        PairingSettings.from_config(cfg),
        Path(cfg.paths.cache_dir),
        Path(cfg.paths.output_dir),
        channels=int(cfg.data.channels),
        max_pixels=int(cfg.data.max_pixels),
    )
    return pairs, width, None
