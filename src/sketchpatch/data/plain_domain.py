"""Plain domains for unpaired styles: the CycleGAN's domain B (paper Sec. 3.6 and 4.3).

Kinds (``plain.kind``):

* ``strokes``: procedural stroke-library images (lines, junctions, corners, arcs, circles,
  spirals, waves, polygons) of one stroke width, ``plain.stroke_width`` px; ``auto`` matches
  the styled exemplar (see :func:`styled_stroke_width`).
* ``typeface``: the glyphs of ``plain.font`` (None = Pillow's bundled Aileron Regular, 22.6 px
  strokes at cap height 200, i.e. 0.113 of the cap height) rendered by
  :func:`sketchpatch.data.typeface.render_glyphs` at the styled typeface's cap height.
* ``folder``: your own plain sketches, ``plain.images`` (a file or a folder of images).

Stroke weight matters most when matching the domains (the CycleGAN keeps shapes, so a plain
domain much thinner or bolder than the styled strokes gives poor pairs); a warning names both
widths when they differ by more than ``plain.max_width_ratio``.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from scipy import ndimage as ndi
from skimage.morphology import disk

from sketchpatch.data import io, typeface
from sketchpatch.data.procedural import stroke_library
from sketchpatch.imaging.ink import crop_to_ink, repeat_channels
from sketchpatch.imaging.strokes import estimate_stroke_width

logger = logging.getLogger(__name__)

PLAIN_KINDS = ("strokes", "typeface", "folder")
WIDTH_MEASURES = ("body", "lines")


@dataclass
class PlainDomain:
    """Images of the plain domain and their stroke width.

    Attributes:
        name: short tag for cache files and logs, e.g. ``"strokes"`` or ``"typeface-Foo"``.
        images: ``(C, H, W)`` float32 ink arrays in [0, 1], ink = 1.
        stroke_width: median estimated stroke width of ``images`` (px).
    """

    name: str
    images: list[np.ndarray]
    stroke_width: float


def _closed(ink: np.ndarray, radius: float) -> np.ndarray:
    """Binary closing (disk of ``radius`` px) of an ink image, cropped to its ink: ``(H, W)``."""
    mask = crop_to_ink(ink, pad=int(np.ceil(radius)) + 2, threshold=0.5).max(axis=0) > 0.5
    if radius <= 0:
        return mask.astype(np.float32)
    return ndi.binary_closing(mask, structure=disk(radius)).astype(np.float32)


def styled_stroke_width(
    images: Sequence[np.ndarray], measure: str = "body", close_radius: float = 12.0
) -> float:
    """Stroke width of styled exemplars, as the plain domain should match it (px).

    Decorated strokes are made of thin lines (outlines, hatching, threads, cracks), so the
    width of the drawn lines says little about the stroke they decorate. ``"body"`` measures
    the stroke body instead: the ink is closed with a disk of ``close_radius`` px, which fills
    gaps narrower than ``2 * close_radius`` (cracks, hatching, outline interiors, the thread
    between beads) and keeps wider ones (letter counters at cap height 200 are 50-90 px), then
    :func:`estimate_stroke_width` is taken. ``"lines"`` measures the ink as it is.

    Measured on the built-in styles (plain width w = 6 px, ``close_radius`` 12; lines / body):
    hatched 1.4 / 20, double 2.0 / 15, beads 5.0 / 11.7, barbed 5.0 / 14.3; on glyphs at cap
    height 200 the body of plain fonts equals their width (Aileron 22.8, DejaVu Sans 24.3,
    DejaVu Sans Bold 44.2), of an outline font with lines 12 px off the centre 26.2 (lines
    3.6). Spiky decorations (barbs) read wider as body than the stroke they sit on: use
    ``"lines"``, ``plain.width_ratio`` or an explicit ``plain.stroke_width`` there.

    Args:
        images: ``(C, H, W)`` ink arrays, ink = 1.
        measure: ``"body"`` or ``"lines"``.
        close_radius: closing radius of ``"body"`` in px.

    Returns:
        Median over the images of the estimated width (px).
    """
    if measure not in WIDTH_MEASURES:
        raise ValueError(f"unknown plain.width_measure {measure!r}: choose body or lines")
    widths = []
    for im in images:
        if measure == "lines" or close_radius <= 0:
            widths.append(estimate_stroke_width(im))
        else:
            widths.append(estimate_stroke_width(_closed(im, close_radius)))
    return float(np.median(widths))


def domain_stroke_width(images: Sequence[np.ndarray]) -> float:
    """Median :func:`estimate_stroke_width` of plain images (px)."""
    return float(np.median([estimate_stroke_width(im) for im in images]))


def _auto(value: Any) -> bool:
    return value is None or (isinstance(value, str) and value.lower() == "auto")


def close_radius(plain: Mapping[str, Any], patch_size: int = 64) -> float:
    """``plain.close_radius`` in px; ``auto`` = 3/16 of the patch size (12 px at 64)."""
    value = plain.get("close_radius", "auto")
    return 3.0 * patch_size / 16.0 if _auto(value) else float(value)


def target_stroke_width(plain: Mapping[str, Any], styled_width: float) -> float:
    """The plain stroke width to aim for: ``plain.stroke_width`` or, when ``auto``,
    ``plain.width_ratio * styled_width``."""
    value = plain.get("stroke_width", "auto")
    if _auto(value):
        return float(plain.get("width_ratio", 1.0)) * styled_width
    return float(value)


def build_plain_domain(
    plain: Mapping[str, Any],
    style: Mapping[str, Any],
    target_width: float,
    channels: int = 1,
    max_pixels: int = io.DEFAULT_MAX_PIXELS,
) -> PlainDomain:
    """Make the plain-domain images that a ``plain`` config node describes.

    Args:
        plain: the ``plain`` node (``kind`` and its keys, see the module docstring).
        style: the ``style`` node; a typeface style lends its ``cap_height``, ``canvas`` and
            ``charset`` to a plain typeface whose own values are ``auto`` / null.
        target_width: stroke width (px) for ``strokes`` (see :func:`target_stroke_width`).
        channels: channels of the returned images (grey ones are repeated).
        max_pixels: largest image read from ``plain.images``.

    Returns:
        The :class:`PlainDomain`.

    Raises:
        io.InputError: missing ``plain.images``, unreadable files or fonts.
        ValueError: an unknown ``plain.kind``.
    """
    kind = plain.get("kind")
    if kind == "strokes":
        if not target_width > 0:
            raise ValueError(f"plain stroke width must be positive, got {target_width}")
        seed, n = int(plain.get("seed", 0)), int(plain.get("n_images", 4))
        images = [
            stroke_library(int(plain.get("size", 512)), target_width, seed=seed + i)
            for i in range(n)
        ]
        name = "strokes"
    elif kind == "typeface":
        font = plain.get("font")
        is_typeface = style.get("kind") == "typeface"

        def inherit(key: str, default: Any) -> Any:
            own = plain.get(key)
            if not _auto(own):
                return own
            return style.get(key, default) if is_typeface else default

        glyphs = typeface.render_glyphs(
            None if font in (None, "") else typeface.find_font(font, plain.get("fonts_dir")),
            charset=str(inherit("charset", typeface.DEFAULT_CHARSET)),
            canvas=int(inherit("canvas", 400)),
            cap_height=int(inherit("cap_height", 200)),
        )
        images = list(glyphs.values())
        name = "typeface-" + ("aileron" if font in (None, "") else Path(str(font)).stem)
    elif kind == "folder":
        if plain.get("images") in (None, "", "???"):
            raise io.InputError("plain domain 'folder' needs plain.images=PATH")
        paths = io.list_images(plain["images"])
        images = [io.read_ink(p, channels=channels, max_pixels=max_pixels) for p in paths]
        name = "folder-" + Path(str(plain["images"])).stem
    else:
        raise ValueError(f"unknown plain.kind {kind!r}: choose one of {PLAIN_KINDS}")
    images = repeat_channels(images, channels)
    width = domain_stroke_width(images)
    logger.info("plain domain %s: %d image(s), stroke width %.1f px", name, len(images), width)
    return PlainDomain(name, images, width)


def check_widths(styled_width: float, plain_width: float, max_ratio: float = 1.5) -> bool:
    """Log one WARNING line when the two stroke widths differ by more than ``max_ratio``.

    Returns:
        True when they match (ratio within ``max_ratio``), False after warning.
    """
    ratio = max(styled_width, plain_width) / max(min(styled_width, plain_width), 1e-6)
    if ratio <= max_ratio:
        return True
    logger.warning(
        "stroke widths differ by %.2fx (> plain.max_width_ratio=%.2f): styled %.1f px, plain "
        "domain %.1f px; the CycleGAN keeps stroke weight, so pick a plain domain of similar "
        "weight (plain.font / plain.stroke_width) or set plain.width_ratio",
        ratio,
        max_ratio,
        styled_width,
        plain_width,
    )
    return False


__all__ = [
    "PLAIN_KINDS",
    "PlainDomain",
    "build_plain_domain",
    "check_widths",
    "close_radius",
    "domain_stroke_width",
    "styled_stroke_width",
    "target_stroke_width",
]
