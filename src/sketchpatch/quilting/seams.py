"""Minimum-error boundary cuts through the overlap strips (image quilting's seam).

Where a new patch is pasted over strips that finished neighbours already styled, a straight
cut (the reference keeps the outer 8 of 16 px) shows as a knot wherever the new output and
the canvas disagree at that line. A minimum-error cut (Efros and Freeman, "Image Quilting",
SIGGRAPH 2001) instead runs, inside each finished strip, along the path where the two agree
best: the canvas is kept on the outer side of the path, the new output on the inner side.

Arrays are ``float32`` ``(C, p, p)`` ink in ``[0, 1]``; masks are ``(p, p)`` bool.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

# Ties (e.g. empty paper, where old and new agree everywhere) go to the middle of the strip,
# the reference cut; this weight per px of distance from it is far below any visible error.
CENTRE_BIAS = 1e-4


def min_cut_path(cost: np.ndarray, bias: float = CENTRE_BIAS) -> np.ndarray:
    """Cheapest 8-connected path down the rows of ``cost``.

    Args:
        cost: ``(L, W)`` non-negative error along a strip: ``L`` steps along the seam, ``W``
            positions across it (0 = the strip's outer edge).
        bias: extra cost per px of distance from the strip's middle (ties go there).

    Returns:
        ``(L,)`` int64: for each step the first position taking the new output (the path
        moves by at most one position per step).
    """
    n, w = cost.shape
    c = cost + bias * np.abs(np.arange(w) - (w - 1) / 2)
    total = c[0].copy()
    back = np.zeros((n, w), dtype=np.int64)
    idx = np.arange(w)
    for i in range(1, n):
        # best predecessor among j-1, j, j+1 (edges padded with +inf)
        padded = np.concatenate(([np.inf], total, [np.inf]))
        options = np.stack([padded[:-2], padded[1:-1], padded[2:]])  # (3, W)
        k = np.argmin(options, axis=0)
        back[i] = idx + k - 1
        total = options[k, idx] + c[i]
    path = np.empty(n, dtype=np.int64)
    path[-1] = int(np.argmin(total))
    for i in range(n - 1, 0, -1):
        path[i - 1] = back[i, path[i]]
    return path


def _band(error: np.ndarray, side: str, width: int) -> np.ndarray:
    """The ``(p, width)`` error of ``side``'s strip, oriented with column 0 at the outer edge."""
    if side == "top":
        return error[:width, :].T
    if side == "bottom":
        return error[::-1][:width, :].T
    if side == "left":
        return error[:, :width]
    return error[:, ::-1][:, :width]


def _keep_from_path(path: np.ndarray, side: str, p: int) -> np.ndarray:
    """``(p, p)`` mask of the pixels on the outer side of ``path`` in ``side``'s strip."""
    across = np.arange(p)[None, :] < path[:, None]  # (p along, p across), outer = low index
    if side == "top":
        return across.T
    if side == "bottom":
        return across.T[::-1]
    if side == "left":
        return across
    return across[:, ::-1]


def min_cut_keep_mask(
    canvas: np.ndarray, new: np.ndarray, sides: Iterable[str], overlap: int
) -> np.ndarray:
    """Pixels of a patch window that keep the canvas: the outer side of a minimum-error cut
    through the strip of every finished side (``top``, ``bottom``, ``left``, ``right``).

    Args:
        canvas: ``(C, p, p)`` current styled canvas in the patch's window.
        new: ``(C, p, p)`` the patch's translation.
        sides: sides whose 4-neighbour was translated before (their strips hold its pixels).
        overlap: strip width in px.

    Returns:
        ``(p, p)`` bool, True where the canvas is kept (the union over sides: at a corner with
        two finished sides both cuts apply).
    """
    p = new.shape[-1]
    error = np.abs(new - canvas).sum(axis=0)  # (p, p)
    keep = np.zeros((p, p), dtype=bool)
    for side in sides:
        path = min_cut_path(_band(error, side, overlap))
        keep |= _keep_from_path(path, side, p)
    return keep
