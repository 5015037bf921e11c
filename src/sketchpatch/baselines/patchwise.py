"""Independent, non-overlapping patch translation: the PBCG and patch-pix2pix baselines.

The paper's patch-based CycleGAN baseline (Sec. 4.2, "Baselines") cuts the sketch into
non-overlapping patches and translates each one on its own with the plain-to-styled generator;
the supplementary's pix2pix does the same with a generator trained on (plain, styled) pairs
without hybrids. Nothing links neighbouring patches, so patterns break at the patch borders.

The grid is :func:`sketchpatch.quilting.grid.build_canvas` with ``overlap = 0`` (stride =
patch), so canvas, padding and placing back are those of the ST path. Pure numpy around a
batch ``translate`` function; images are ``float32`` ``(C, H, W)`` in [0, 1], ink = 1.
"""

from __future__ import annotations

import numpy as np

from sketchpatch.imaging.ink import INK_THRESHOLD
from sketchpatch.imaging.strokes import adjust_stroke_weight
from sketchpatch.inference.sketch import StylizeResult, stroke_iterations
from sketchpatch.quilting.cleanup import clean_paper
from sketchpatch.quilting.grid import CANVAS_PAD, PATCH_SIZE, PatchGrid, build_canvas, place_back
from sketchpatch.quilting.quilt import QuiltInfo, Translator


def cut_tiles(canvas: np.ndarray, grid: PatchGrid) -> np.ndarray:
    """All patches of a non-overlapping grid in raster order.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` ink in [0, 1].
        grid: a grid with ``overlap == 0``.

    Returns:
        ``(rows * cols, C, p, p)`` float32 copy, patch ``(r, c)`` at index ``r * cols + c``.
    """
    if grid.overlap != 0:
        raise ValueError(f"cut_tiles needs a non-overlapping grid, got overlap {grid.overlap}")
    c, p = canvas.shape[0], grid.patch
    tiles = canvas.reshape(c, grid.rows, p, grid.cols, p).transpose(1, 3, 0, 2, 4)
    return np.ascontiguousarray(tiles.reshape(-1, c, p, p), dtype=np.float32)


def join_tiles(tiles: np.ndarray, grid: PatchGrid) -> np.ndarray:
    """Inverse of :func:`cut_tiles`: ``(rows * cols, C, p, p)`` -> ``(C, *grid.canvas_shape)``."""
    n, c, p, _ = tiles.shape
    if n != grid.rows * grid.cols or p != grid.patch:
        raise ValueError(f"{n} tiles of {p} px do not fill a {grid.rows}x{grid.cols} grid")
    canvas = tiles.reshape(grid.rows, grid.cols, c, p, p).transpose(2, 0, 3, 1, 4)
    return np.ascontiguousarray(canvas.reshape(c, grid.rows * p, grid.cols * p))


def translate_tiles(
    sketch: np.ndarray,
    translate: Translator,
    patch: int = PATCH_SIZE,
    pad: int = CANVAS_PAD,
    max_batch: int = 64,
    translate_empty: bool = False,
    stroke_adjust: int | str = 0,
    exemplar_width: float = 0.0,
    threshold: float = INK_THRESHOLD,
    blank_empty: bool = False,
    clean_level: float = 0.0,
) -> StylizeResult:
    """Translate every patch of a non-overlapping grid independently (PBCG / pix2pix).

    Args:
        sketch: ``(C, H, W)`` float32 plain sketch in [0, 1], ink = 1.
        translate: batch translator ``(N, C, p, p) -> (N, C, p, p)`` ink in [0, 1] (see
            :func:`sketchpatch.inference.translator.torch_translator`).
        patch: the generator's patch side in px.
        pad: paper px around the ink box before tiling (as the ST canvas, reference 40).
        max_batch: most patches per ``translate`` call.
        translate_empty: also translate patches without ink (default: left as they are).
        stroke_adjust: ``"auto"`` or dilation (> 0) / erosion (< 0) iterations, as for ST.
        exemplar_width: the training plain stroke width (for ``stroke_adjust="auto"``).
        threshold: a patch is non-empty when some pixel exceeds this.
        blank_empty: untranslated patches become paper (their faint ink below ``threshold``
            is dropped) instead of staying as they are.
        clean_level: output ink fainter than this where the sketch is paper becomes paper
            (:func:`sketchpatch.quilting.cleanup.clean_paper`, as after quilting); 0: off.

    Returns:
        A :class:`~sketchpatch.inference.sketch.StylizeResult` with the input's shape; ``grid`` has
        ``overlap == 0`` and ``info.translated`` counts the translated patches. A sketch without
        ink comes back unchanged (``empty``).
    """
    n_iter, widths = stroke_iterations(sketch, stroke_adjust, exemplar_width)
    plain = adjust_stroke_weight(sketch, n_iter) if n_iter else sketch
    try:
        canvas, grid = build_canvas(plain, patch, 0, pad, threshold)
    except ValueError:  # no ink
        return StylizeResult(
            styled=sketch.copy(), stroke_iterations=n_iter, widths=widths, empty=True
        )
    tiles = cut_tiles(canvas, grid)
    todo = np.arange(len(tiles))
    if not translate_empty:
        todo = todo[(tiles.max(axis=(1, 2, 3)) > threshold)]
    out = np.zeros_like(tiles) if blank_empty else tiles.copy()
    calls = 0
    for start in range(0, len(todo), max(1, max_batch)):
        idx = todo[start : start + max_batch]
        out[idx] = translate(tiles[idx])
        calls += 1
    styled_canvas = join_tiles(out, grid)
    level_map = np.full((grid.rows, grid.cols), -1, dtype=np.int64)
    level_map.flat[todo] = 0
    info = QuiltInfo(translated=len(todo), levels=1, calls=calls, level_map=level_map)
    styled = place_back(styled_canvas, grid)
    if clean_level > 0:
        styled = clean_paper(styled, sketch, clean_level)
    return StylizeResult(
        styled=styled,
        grid=grid,
        info=info,
        canvas=canvas,
        stroke_iterations=n_iter,
        widths=widths,
    )
