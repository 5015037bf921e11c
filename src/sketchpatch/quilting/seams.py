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
    return min_cut_paths(cost[None], bias)[0]


def min_cut_paths(costs: np.ndarray, bias: float = CENTRE_BIAS) -> np.ndarray:
    """:func:`min_cut_path` of ``S`` strips at once: ``(S, L, W)`` costs -> ``(S, L)`` paths.

    One dynamic-programming sweep down the ``L`` steps for all strips together (the
    per-step work is a few numpy calls on ``(S, W)`` arrays, so batching the strips of a
    patch costs about as much as one). Ties between predecessors go to the lowest position
    (``j - 1``, then ``j``, then ``j + 1``), as ``np.argmin`` would pick them.
    """
    s, n, w = costs.shape
    c = costs + bias * np.abs(np.arange(w) - (w - 1) / 2)
    # totals[i, :, 1:-1]: cheapest cost of a path reaching each position of step i, padded
    # with +inf on both sides so that every position has three predecessors
    totals = np.full((n, s, w + 2), np.inf)
    totals[0, :, 1:-1] = c[:, 0]
    for i in range(1, n):
        prev = totals[i - 1]
        best = np.minimum(prev[:, :-2], prev[:, 1:-1])
        np.minimum(best, prev[:, 2:], out=best)
        np.add(best, c[:, i], out=totals[i, :, 1:-1])
    # walk back: at each step the predecessor is the first minimum among j-1, j, j+1
    path = np.empty((s, n), dtype=np.int64)
    path[:, -1] = np.argmin(totals[-1, :, 1:-1], axis=1)
    rows = np.arange(s)[:, None]
    offsets = np.arange(3)[None, :]
    for i in range(n - 1, 0, -1):
        options = totals[i - 1][rows, path[:, i : i + 1] + offsets]  # padded j-1, j, j+1
        path[:, i - 1] = path[:, i] + np.argmin(options, axis=1) - 1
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
    sides = list(sides)
    if not sides:
        return keep
    paths = min_cut_paths(np.stack([_band(error, side, overlap) for side in sides]))
    for side, path in zip(sides, paths, strict=True):
        keep |= _keep_from_path(path, side, p)
    return keep
