"""The patch grid laid over a sketch: canvas building and placing the result back.

A sketch is cropped to its ink, padded with paper, and padded again on the right and bottom so
that a whole number of overlapping patches covers it (paper, Sec. 3.3 "Inference time").
Images are ``float32`` ``(C, H, W)`` arrays in ``[0, 1]`` with ink = 1 and paper = 0.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sketchpatch.imaging.ink import INK_THRESHOLD, ink_bbox

# Paper, Sec. 3.3 "Inference time": patch size p = 64 and overlap extent o = 16 (stride 48).
PATCH_SIZE = 64
OVERLAP = 16
# Reference behaviour ("Inference (full sketch)"): the ink crop is padded by 40 px of paper.
CANVAS_PAD = 40
# Reference behaviour ("Inference (full sketch)"): the output is cropped to its ink plus 4 px.
OUTPUT_MARGIN = 4

# 4-neighbours by side, as (row, col) offsets; the side names the part of *this* patch that
# the neighbour overlaps.
SIDES: dict[str, tuple[int, int]] = {
    "top": (-1, 0),
    "left": (0, -1),
    "right": (0, 1),
    "bottom": (1, 0),
}
# 8-neighbours: diagonal patches share a ``overlap x overlap`` corner.
NEIGHBOURS8: tuple[tuple[int, int], ...] = tuple(
    (dr, dc) for dr in (-1, 0, 1) for dc in (-1, 0, 1) if (dr, dc) != (0, 0)
)

Patch = tuple[int, int]


@dataclass(frozen=True)
class PatchGrid:
    """Geometry of the overlapping patches on a canvas.

    Patch ``(r, c)`` covers canvas rows ``r * stride : r * stride + patch`` and columns
    ``c * stride : c * stride + patch``; the canvas is exactly covered.

    Attributes:
        patch: patch side in px.
        overlap: width in px of the strip shared by two 4-neighbours.
        rows: number of patch rows.
        cols: number of patch columns.
        origin: ``(y, x)`` of canvas pixel ``(0, 0)`` in input-image coordinates (negative
            when the paper padding reaches past the image's top or left edge).
        input_shape: ``(H, W)`` of the input image the canvas was cut from.
    """

    patch: int
    overlap: int
    rows: int
    cols: int
    origin: tuple[int, int] = (0, 0)
    input_shape: tuple[int, int] = (0, 0)

    def __post_init__(self) -> None:
        # overlap 0 is a plain tiling (the PBCG / pix2pix baselines); quilting needs > 0
        if self.patch <= 0 or self.overlap < 0:
            raise ValueError(
                f"patch must be positive and overlap >= 0, got {self.patch}, {self.overlap}"
            )
        # Two patches that are not 8-neighbours must never overlap (wavefront batching relies
        # on it), i.e. 2 * stride >= patch.
        if 2 * self.overlap > self.patch:
            raise ValueError(f"overlap {self.overlap} must be at most half the patch {self.patch}")
        if self.rows < 1 or self.cols < 1:
            raise ValueError(f"grid needs at least one patch, got {self.rows}x{self.cols}")

    @property
    def stride(self) -> int:
        """Distance in px between the corners of two neighbouring patches."""
        return self.patch - self.overlap

    @property
    def canvas_shape(self) -> tuple[int, int]:
        """``(H, W)`` of the canvas: ``rows * stride + overlap`` by ``cols * stride + overlap``."""
        return self.rows * self.stride + self.overlap, self.cols * self.stride + self.overlap

    def window(self, r: int, c: int) -> tuple[slice, slice]:
        """Canvas ``(rows, cols)`` slices of patch ``(r, c)``."""
        if not self.contains((r, c)):
            raise IndexError(f"patch {(r, c)} outside a {self.rows}x{self.cols} grid")
        y, x = r * self.stride, c * self.stride
        return slice(y, y + self.patch), slice(x, x + self.patch)

    def contains(self, rc: Patch) -> bool:
        """Whether ``(r, c)`` is a patch of this grid."""
        return 0 <= rc[0] < self.rows and 0 <= rc[1] < self.cols

    def positions(self) -> list[Patch]:
        """All patches in row-major (raster) order."""
        return [(r, c) for r in range(self.rows) for c in range(self.cols)]

    def neighbours4(self, rc: Patch) -> list[tuple[str, Patch]]:
        """``(side, patch)`` for the 4-neighbours of ``rc`` inside the grid."""
        out = []
        for side, (dr, dc) in SIDES.items():
            nb = (rc[0] + dr, rc[1] + dc)
            if self.contains(nb):
                out.append((side, nb))
        return out

    def neighbours8(self, rc: Patch) -> list[Patch]:
        """The (up to 8) patches whose windows overlap the window of ``rc``."""
        return [
            (rc[0] + dr, rc[1] + dc)
            for dr, dc in NEIGHBOURS8
            if self.contains((rc[0] + dr, rc[1] + dc))
        ]


def _shared_region(grid: PatchGrid) -> tuple[tuple[slice, slice], tuple[slice, slice]]:
    """Slices ``(canvas, input)`` of the region that the canvas and the input image share."""
    h, w = grid.canvas_shape
    oy, ox = grid.origin
    ih, iw = grid.input_shape
    y0, y1 = max(oy, 0), min(oy + h, ih)
    x0, x1 = max(ox, 0), min(ox + w, iw)
    y1, x1 = max(y1, y0), max(x1, x0)
    canvas_sl = (slice(y0 - oy, y1 - oy), slice(x0 - ox, x1 - ox))
    input_sl = (slice(y0, y1), slice(x0, x1))
    return canvas_sl, input_sl


def build_canvas(
    ink: np.ndarray,
    patch: int = PATCH_SIZE,
    overlap: int = OVERLAP,
    pad: int = CANVAS_PAD,
    threshold: float = INK_THRESHOLD,
) -> tuple[np.ndarray, PatchGrid]:
    """Cut the canvas that the patches cover out of a sketch.

    The canvas spans the ink bounding box (pixels above ``threshold``) grown by ``pad`` px on
    every side, then grown on the right and bottom to ``rows * stride + overlap`` by
    ``cols * stride + overlap``. Canvas pixels inside the input image copy the input (faint
    anti-aliasing next to the box is kept); pixels outside it are paper (0).

    Args:
        ink: ``(C, H, W)`` sketch in ``[0, 1]``, ink = 1.
        patch: patch side in px.
        overlap: overlap strip width in px.
        pad: px of paper around the ink bounding box.
        threshold: a pixel is ink above this (channel maximum).

    Returns:
        ``(canvas, grid)``: the ``(C, *grid.canvas_shape)`` float32 canvas (ink = 1) and its grid.

    Raises:
        ValueError: when the sketch holds no ink or is not ``(C, H, W)``.
    """
    if ink.ndim != 3:
        raise ValueError(f"expected a (C, H, W) ink image, got shape {ink.shape}")
    if pad < 0:
        raise ValueError(f"pad must be >= 0, got {pad}")
    box = ink_bbox(ink, threshold)
    if box is None:
        raise ValueError("sketch holds no ink")
    top, left, bottom, right = box
    stride = patch - overlap
    # Smallest grid whose canvas (n * stride + overlap) covers the padded ink box.
    rows = max(1, math.ceil((bottom - top + 2 * pad - overlap) / stride))
    cols = max(1, math.ceil((right - left + 2 * pad - overlap) / stride))
    grid = PatchGrid(
        patch=patch,
        overlap=overlap,
        rows=rows,
        cols=cols,
        origin=(top - pad, left - pad),
        input_shape=(int(ink.shape[1]), int(ink.shape[2])),
    )
    canvas = np.zeros((ink.shape[0], *grid.canvas_shape), dtype=np.float32)
    canvas_sl, input_sl = _shared_region(grid)
    canvas[(slice(None), *canvas_sl)] = ink[(slice(None), *input_sl)]
    return canvas, grid


def place_back(
    canvas: np.ndarray,
    grid: PatchGrid,
    crop: bool = False,
    margin: int = OUTPUT_MARGIN,
    threshold: float = INK_THRESHOLD,
) -> np.ndarray:
    """Turn a (styled) canvas into an output image.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: the grid the canvas was built with.
        crop: False puts the canvas back on the input's own frame, pixel aligned (ink that
            spilled outside the input image is dropped); True crops the canvas to its ink
            bounding box plus ``margin`` px (limited to the canvas), as the reference output.
        margin: px of paper kept around the ink when ``crop`` is True.
        threshold: a pixel is ink above this when ``crop`` is True.

    Returns:
        float32 ``(C, *grid.input_shape)`` when ``crop`` is False, else the cropped
        ``(C, h, w)`` canvas (the whole canvas when it holds no ink). Ink = 1.
    """
    if canvas.shape[1:] != grid.canvas_shape:
        raise ValueError(f"canvas shape {canvas.shape} does not match grid {grid.canvas_shape}")
    if crop:
        box = ink_bbox(canvas, threshold)
        if box is None:
            return canvas.astype(np.float32, copy=True)
        top, left, bottom, right = box
        h, w = grid.canvas_shape
        ys = slice(max(top - margin, 0), min(bottom + margin, h))
        xs = slice(max(left - margin, 0), min(right + margin, w))
        return canvas[:, ys, xs].astype(np.float32, copy=True)
    out = np.zeros((canvas.shape[0], *grid.input_shape), dtype=np.float32)
    canvas_sl, input_sl = _shared_region(grid)
    out[(slice(None), *input_sl)] = canvas[(slice(None), *canvas_sl)]
    return out
