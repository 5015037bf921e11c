"""Turn a ``style`` config node into exemplar images (styled, and plain when paired).

Kinds of style (``style.kind``):

* ``procedural``: a built-in paired style drawn by :mod:`sketchpatch.data.procedural`.
* ``paired``: ``style.styled`` and ``style.plain``, two files or two folders matched by name.
* ``unpaired``: ``style.styled`` only (file or folder); pairs come from the patch CycleGAN.
* ``typeface``: ``style.font`` rendered into glyphs; unpaired as well.
"""

from __future__ import annotations

import logging
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sketchpatch.data import io, typeface
from sketchpatch.data.procedural import paired_exemplar

logger = logging.getLogger(__name__)

STYLE_KINDS = ("procedural", "paired", "unpaired", "typeface")


@dataclass
class Exemplars:
    """Exemplar images of one style: lists of ``(C, H, W)`` float ink arrays (ink = 1).

    ``plain[i]`` is aligned with ``styled[i]``; ``plain`` is None for unpaired styles.
    """

    name: str
    styled: list[np.ndarray]
    plain: list[np.ndarray] | None

    @property
    def paired(self) -> bool:
        return self.plain is not None


def repeat_channels(images: Sequence[np.ndarray], channels: int) -> list[np.ndarray]:
    """Repeat single-channel images to ``channels`` (procedural and glyph images are grey)."""
    return [
        np.repeat(im, channels, axis=0) if im.shape[0] == 1 and channels > 1 else im
        for im in images
    ]


def load_exemplars(
    style: Mapping[str, Any], channels: int = 1, max_pixels: int = io.DEFAULT_MAX_PIXELS
) -> Exemplars:
    """Load the exemplar images that a ``style`` config node describes.

    Raises:
        io.InputError: for bad files (the message names the file and the problem).
        ValueError: for an unknown ``style.kind``.
    """
    kind = style.get("kind")
    name = str(style.get("name", kind))
    if kind == "procedural":
        styled, plain = paired_exemplar(
            style["pattern"],
            size=int(style.get("size", 512)),
            stroke_width=float(style.get("stroke_width", 6)),
            seed=int(style.get("seed", 0)),
        )
        return Exemplars(
            name, repeat_channels([styled], channels), repeat_channels([plain], channels)
        )
    if kind == "paired":
        _require(style, "styled", "plain")
        pairs = io.read_pairs(
            style["styled"], style["plain"], channels=channels, max_pixels=max_pixels
        )
        logger.info("style %s: %d paired exemplar(s)", name, len(pairs))
        return Exemplars(name, [s for _, s, _ in pairs], [p for _, _, p in pairs])
    if kind == "unpaired":
        _require(style, "styled")
        paths = io.list_images(style["styled"])
        styled = [io.read_ink(p, channels=channels, max_pixels=max_pixels) for p in paths]
        return Exemplars(name, styled, None)
    if kind == "typeface":
        _require(style, "font")
        font = typeface.find_font(style["font"], style.get("fonts_dir"))
        glyphs = typeface.render_glyphs(
            font,
            charset=style.get("charset", typeface.DEFAULT_CHARSET),
            canvas=int(style.get("canvas", 400)),
            cap_height=int(style.get("cap_height", 200)),
        )
        return Exemplars(name, repeat_channels(list(glyphs.values()), channels), None)
    raise ValueError(f"unknown style.kind {kind!r}: choose one of {STYLE_KINDS}")


def _require(style: Mapping[str, Any], *keys: str) -> None:
    missing = [k for k in keys if style.get(k) in (None, "", "???")]
    if missing:
        raise io.InputError(
            f"style '{style.get('name', style.get('kind'))}' needs "
            + ", ".join(f"style.{k}=PATH" for k in missing)
        )
