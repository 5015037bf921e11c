"""Pairing by centre line (``pairing=centerline``): a pairing without a CycleGAN, beyond the
paper, for styles whose decoration follows the stroke.

Each styled exemplar (e.g. a decorative glyph) gets an exactly aligned plain partner: the
centre line of its stroke body redrawn at the plain domain's stroke width
(:func:`sketchpatch.data.centerline.pair_glyphs`). Exemplars that do not fit the assumption
(score below ``min_score``) are dropped; the rest are mined as a paired style, with
identical transforms on both sides (:func:`sketchpatch.stages.mining.mine_paired`).

Stages, cached in the cache folder:

1. the plain width (``plain_width: auto``: the stroke width of the plain domain that the
   ``plain`` node describes, e.g. 22.6 px for Aileron at cap height 200);
2. the plain partners: ``centerline-<style>-<key>.npy``, ``(N, C, H, W)`` uint8, ink = 255,
   one per styled exemplar, with the scores in ``centerline-<style>-<key>.json``;
3. paired mining of the kept exemplars: ``pairs-<style>-...-<key>.npy``.
"""

from __future__ import annotations

import json
import logging
import time
from collections.abc import Mapping
from dataclasses import asdict, dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from omegaconf import DictConfig

from sketchpatch.data.centerline import pair_glyphs
from sketchpatch.data.io import DEFAULT_MAX_PIXELS
from sketchpatch.data.mining import MiningConfig
from sketchpatch.data.plain_domain import build_plain_domain, close_radius, target_stroke_width
from sketchpatch.data.style_source import StyleSource
from sketchpatch.imaging.ink import from_uint8, to_uint8
from sketchpatch.runtime.config_utils import file_tag, to_container
from sketchpatch.runtime.files import save_npy, write_json
from sketchpatch.stages.cache import content_key
from sketchpatch.stages.mining import mine_paired
from sketchpatch.stages.width import styled_width_cached
from sketchpatch.training.orientation import augmentation_for, measured_orientation

logger = logging.getLogger(__name__)


@dataclass(frozen=True)
class CentrelineSettings:
    """How the plain partners are drawn (``conf/pairing/centerline.yaml``).

    Attributes:
        plain_width: plain stroke width in px, or ``"auto"`` (the plain domain's width),
            ``"median_body"`` (the styled strokes' own body width).
        close_radius: closing radius (px) that merges the decoration into a stroke body;
            ``"font"``: one radius for all exemplars, ``"auto"``: one per exemplar.
        min_score: exemplars whose :class:`~sketchpatch.data.centerline.PairScore` is below
            this are dropped (their decoration does not follow the stroke).
        force: redo every stage.
    """

    plain_width: float | str = "auto"
    close_radius: int | str = "font"
    min_score: float = 0.8
    force: bool = False

    @classmethod
    def from_config(cls, cfg: DictConfig) -> CentrelineSettings:
        """From a ``train.yaml``-shaped config (``pairing.*``)."""
        node = cfg.pairing

        def number_or_word(value: Any) -> float | int | str:
            if isinstance(value, str) and not value.replace(".", "", 1).isdigit():
                return value
            return value if isinstance(value, int | float) else float(value)

        return cls(
            plain_width=number_or_word(node.get("plain_width", "auto")),
            close_radius=number_or_word(node.get("close_radius", "font")),
            min_score=float(node.get("min_score", 0.8)),
            force=bool(node.get("force", False)),
        )


def plain_domain_width(
    exemplars: StyleSource,
    plain: Mapping[str, Any],
    style: Mapping[str, Any],
    patch_size: int,
    cache_dir: Path,
    channels: int = 1,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    force: bool = False,
) -> float:
    """Stroke width (px) of the plain domain described by ``plain`` (as the CycleGAN path
    builds it; for ``plain=strokes`` the width follows the styled exemplars' body)."""
    plain = dict(plain)
    if plain.get("kind") == "typeface":
        target = 0.0  # a typeface has its own width
    else:
        measure = str(plain.get("width_measure", "body"))
        radius = close_radius(plain, patch_size)
        styled = styled_width_cached(exemplars.styled, measure, radius, cache_dir, force)
        target = target_stroke_width(plain, styled)
    return build_plain_domain(plain, dict(style), target, channels, max_pixels).stroke_width


def centre_line_partners(
    exemplars: StyleSource,
    plain_width: float | str,
    settings: CentrelineSettings,
    cache_dir: Path,
) -> tuple[list[np.ndarray], list[dict[str, Any]]]:
    """Stage 2: the plain partner of every styled exemplar and its score; cached.

    Returns:
        ``(plains, scores)``: ``(C, H, W)`` float32 ink images in [0, 1] (ink = 1), shaped as
        their styled images, and per exemplar ``{"index", "score", "kept", ...PairScore}``.
    """
    payload = {
        "plain_width": plain_width,
        "close_radius": settings.close_radius,
        "min_score": settings.min_score,
    }
    key = content_key([list(exemplars.styled)], payload, extra="centerline")
    base = Path(cache_dir) / f"centerline-{file_tag(exemplars.name)}-{key}"
    npy, meta = base.with_suffix(".npy"), base.with_suffix(".json")
    if npy.exists() and meta.exists() and not settings.force:
        logger.info("reusing centre-line partners from %s", npy)
        stack = np.load(npy)
        return [from_uint8(p) for p in stack], json.loads(meta.read_text())["scores"]
    start = time.perf_counter()
    plains, scores = pair_glyphs(exemplars.styled, plain_width, settings.close_radius)
    seconds = time.perf_counter() - start
    records = [
        {"index": i, "score": s.score, "kept": s.score >= settings.min_score, **asdict(s)}
        for i, s in enumerate(scores)
    ]
    write_json({"scores": records, "seconds": seconds, **payload}, meta)
    save_npy(np.stack([to_uint8(p) for p in plains]), npy)
    logger.info("centre-line partners of %d exemplars in %.1f s", len(plains), seconds)
    return plains, records


def pair_by_centre_line(
    exemplars: StyleSource,
    plain: Mapping[str, Any],
    style: Mapping[str, Any],
    mining: MiningConfig,
    settings: CentrelineSettings,
    cache_dir: Path,
    output_dir: Path,
    channels: int = 1,
    max_pixels: int = DEFAULT_MAX_PIXELS,
    orientation: str = "relative",
) -> tuple[Path, float, str]:
    """Run the centre-line pairing stages (see the module docstring).

    Args:
        exemplars: the styled exemplars (``exemplars.plain`` is None).
        plain: the plain domain's node (``conf/plain/``), for ``plain_width: auto``.
        style: the style's node (``conf/style/``).
        mining: mining settings.
        settings: centre-line settings.
        cache_dir: cache folder of every stage.
        output_dir: the run folder (``centerline/pairing.json``).
        channels, max_pixels: how the plain domain's images are read.
        orientation: the style's (:mod:`sketchpatch.training.orientation`); ``auto`` measures it
            on the centre-line pairs, and ``fixed`` mines them with the half turn only.

    Returns:
        ``(path of the (N, 2, C, p, p) uint8 pairs, plain stroke width in px, orientation:
        relative or fixed)``.

    Raises:
        ValueError: no exemplar reaches ``min_score``.
    """
    cache_dir, output_dir = Path(cache_dir), Path(output_dir)
    start = time.perf_counter()
    width: float | str = settings.plain_width
    if width == "auto":
        width = plain_domain_width(
            exemplars,
            plain,
            style,
            mining.patch_size,
            cache_dir,
            channels,
            max_pixels,
            settings.force,
        )
    plains, scores = centre_line_partners(exemplars, width, settings, cache_dir)
    kept = [r["index"] for r in scores if r["kept"]]
    dropped = [r["index"] for r in scores if not r["kept"]]
    charset = str(style.get("charset", "")) if style.get("kind") == "typeface" else ""

    def names(idx: list[int]) -> list[str]:
        return [charset[i] if i < len(charset) else str(i) for i in idx]

    logger.info(
        "centre-line pairing: kept %d of %d exemplars (score >= %.2f); dropped %s",
        len(kept),
        len(scores),
        settings.min_score,
        " ".join(names(dropped)) or "none",
    )
    if not kept:
        raise ValueError(
            f"centre-line pairing: no exemplar of {exemplars.name!r} scores >= "
            f"{settings.min_score} (its decoration does not follow the stroke); use "
            "pairing=default (CycleGAN) or lower pairing.min_score"
        )
    paired = StyleSource(
        name=f"{exemplars.name}-centerline",
        styled=[exemplars.styled[i] for i in kept],
        plain=[plains[i] for i in kept],
        aligned=True,
        style_info=exemplars.style_info,
        source=exemplars.source,
    )
    if orientation == "auto":
        orientation, reason = measured_orientation(paired)
        logger.info(
            "style.orientation=auto: %s on the centre-line pairs (%s)", orientation, reason
        )
    mining = replace(
        mining, rotation_step=augmentation_for(orientation, mining.rotation_step, True)[0]
    )
    pairs_path = mine_paired(paired, mining, cache_dir)
    n_pairs = int(len(np.load(pairs_path, mmap_mode="r")))
    plain_width = float(width) if not isinstance(width, str) else float("nan")
    if isinstance(width, str):  # median_body: read back from the drawn partners
        plain_width = 2.0 * float(np.median([r["body_half_width"] for r in scores]))
    write_json(
        {
            "method": "centerline",
            "pairs": str(pairs_path),
            "n_pairs": n_pairs,
            "n_exemplars": len(scores),
            "kept": names(kept),
            "dropped": names(dropped),
            "plain_width": plain_width,
            "close_radius": scores[0]["close_radius"] if scores else None,
            "min_score": settings.min_score,
            "scores": scores,
            "mining": asdict(mining),
            "orientation": orientation,
            "seconds": time.perf_counter() - start,
        },
        output_dir / "centerline" / "pairing.json",
    )
    return pairs_path, plain_width, orientation


def pair_by_centre_line_from_config(
    exemplars: StyleSource, cfg: DictConfig
) -> tuple[Path, float, str]:
    """:func:`pair_by_centre_line` with its arguments read from a ``train.yaml``-shaped
    config; returns its ``(pairs, plain width, orientation)``."""
    return pair_by_centre_line(
        exemplars,
        to_container(cfg.plain),
        to_container(cfg.style),
        MiningConfig(**to_container(cfg.data.mining)),
        CentrelineSettings.from_config(cfg),
        Path(cfg.paths.cache_dir),
        Path(cfg.paths.output_dir),
        channels=int(cfg.data.channels),
        max_pixels=int(cfg.data.max_pixels),
        orientation=str(cfg.style.get("orientation", "auto")),
    )
