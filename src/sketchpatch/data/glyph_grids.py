"""Glyph images for the baselines that see whole sketches (paper Sec. 4.2): the 36 glyphs
A-Z, 0-9 of a built-in style, and the 6x6 grid they are shown in.

Images are ``float32`` ``(C, H, W)`` in [0, 1], ink = 1.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sketchpatch.data.procedural import apply_style, glyph_sheet
from sketchpatch.imaging.ink import INK_THRESHOLD, ink_bbox

# The paper's glyph set: 26 capital letters and 10 digits.
GLYPHS = "ABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"
# Side of the square canvas of one drawn glyph, in stroke widths (glyphs are at most 20 w
# tall, see glyph_sheet; the rest is room for the style's ornaments).
GLYPH_CANVAS_WIDTHS = 28


def procedural_glyphs(
    pattern: str,
    stroke_width: float = 6.0,
    charset: str = GLYPHS,
    canvas: int | None = None,
    seed: int = 0,
) -> tuple[list[np.ndarray], list[np.ndarray]]:
    """Aligned (styled, plain) glyphs of a built-in procedural style.

    Args:
        pattern: a style of :data:`sketchpatch.data.procedural.ALL_STYLE_NAMES`.
        stroke_width: plain stroke width in px.
        charset: the characters, one image each.
        canvas: side of each square image; default ``GLYPH_CANVAS_WIDTHS * stroke_width``.
        seed: the style's phase.

    Returns:
        ``(styled, plain)``: lists of ``(1, canvas, canvas)`` float32 ink, ink = 1.
    """
    side = int(canvas or round(GLYPH_CANVAS_WIDTHS * stroke_width))
    plain = [glyph_sheet(ch, width=side, stroke_width=stroke_width, height=side) for ch in charset]
    styled = [apply_style(p, pattern, stroke_width=stroke_width, seed=seed) for p in plain]
    return styled, plain


def aligned_grid(
    styled: Sequence[np.ndarray],
    plain: Sequence[np.ndarray] | None = None,
    cols: int = 6,
    threshold: float = INK_THRESHOLD,
) -> tuple[np.ndarray, np.ndarray | None]:
    """Tile images into a grid (the paper's 6x6 glyph grid), keeping pairs aligned.

    Each ``styled[i]`` (and ``plain[i]``, of the same size) is cropped to the union of both ink
    boxes and centred in the same cell of equal square cells (largest crop plus an eighth on
    each side), row-major.

    Args:
        styled: ``(C, H, W)`` ink images.
        plain: the aligned plain images, or None.
        cols: cells per row.
        threshold: ink threshold of the crop boxes.

    Returns:
        ``(styled grid, plain grid or None)``, each ``(C, rows * cell, cols * cell)`` float32.
    """
    if not styled:
        raise ValueError("aligned_grid needs at least one image")
    if plain is not None and len(plain) != len(styled):
        raise ValueError(f"{len(styled)} styled but {len(plain)} plain images")
    boxes = []
    for i, image in enumerate(styled):
        box = ink_bbox(image, threshold)
        if plain is not None:
            other = ink_bbox(plain[i], threshold)
            box = other if box is None else box
            if other is not None:
                box = (
                    min(box[0], other[0]),
                    min(box[1], other[1]),
                    max(box[2], other[2]),
                    max(box[3], other[3]),
                )
        boxes.append(box)
    largest = max((max(b[2] - b[0], b[3] - b[1]) for b in boxes if b is not None), default=1)
    cell = largest + 2 * max(1, math.ceil(largest / 8))
    rows = math.ceil(len(styled) / cols)
    c = styled[0].shape[0]
    grids = [np.zeros((c, rows * cell, cols * cell), np.float32) for _ in range(2)]
    sources = [styled] + ([plain] if plain is not None else [])
    for i, box in enumerate(boxes):
        if box is None:
            continue
        top, left, bottom, right = box
        r, k = divmod(i, cols)
        y = r * cell + (cell - (bottom - top)) // 2
        x = k * cell + (cell - (right - left)) // 2
        for grid, images in zip(grids, sources, strict=False):
            grid[:, y : y + bottom - top, x : x + right - left] = images[i][
                :, top:bottom, left:right
            ]
    return grids[0], (grids[1] if plain is not None else None)
