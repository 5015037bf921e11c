"""Patch ink and the overlap graph over non-empty patches (paper, Sec. 3.3 "Inference time").

Nodes are patches, indexed ``r * grid.cols + c``. An edge joins two horizontal or vertical grid
neighbours whose shared ``patch x overlap`` strip contains ink; its weight is the number of ink
pixels in that strip (reference behaviour, "Inference (full sketch)").
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

from sketchpatch.ink import INK_THRESHOLD, ink_mask
from sketchpatch.quilting.grid import Patch, PatchGrid


def ink_table(canvas: np.ndarray, threshold: float = INK_THRESHOLD) -> np.ndarray:
    """Summed-area table of the ink mask of a ``(C, H, W)`` canvas (ink = 1).

    Returns:
        ``(H + 1, W + 1)`` integer array (int32 unless the canvas has 2**31 pixels or more);
        entry ``(y, x)`` counts the ink pixels above and left of it.
    """
    mask = ink_mask(canvas, threshold)
    dtype = np.int32 if mask.size < 2**31 else np.int64
    table = np.zeros((mask.shape[0] + 1, mask.shape[1] + 1), dtype=dtype)
    # numpy sums along the last axis several times faster than down columns: both passes
    # run along rows, the second one on the transpose
    rows = mask.cumsum(axis=1, dtype=dtype)
    table[1:, 1:] = np.ascontiguousarray(rows.T).cumsum(axis=1).T
    return table


def _origins(grid: PatchGrid) -> tuple[np.ndarray, np.ndarray]:
    """Top rows and left columns (canvas px) of the patches: ``(rows,)`` and ``(cols,)``."""
    return np.arange(grid.rows) * grid.stride, np.arange(grid.cols) * grid.stride


def _boxes(table: np.ndarray, ys: np.ndarray, xs: np.ndarray, h: int, w: int) -> np.ndarray:
    """``(len(ys), len(xs))`` ink pixel counts of the ``h x w`` boxes with top-left corners
    ``(y, x)`` for every ``y`` in ``ys`` and ``x`` in ``xs``, from a summed-area table."""
    top, bottom = ys[:, None], ys[:, None] + h
    left, right = xs[None, :], xs[None, :] + w
    return table[bottom, right] - table[top, right] - table[bottom, left] + table[top, left]


def _check(canvas: np.ndarray, grid: PatchGrid) -> None:
    if canvas.ndim != 3 or canvas.shape[1:] != grid.canvas_shape:
        raise ValueError(f"canvas shape {canvas.shape} does not match grid {grid.canvas_shape}")


def node(rc: Patch, grid: PatchGrid) -> int:
    """Graph node index of patch ``rc``."""
    return rc[0] * grid.cols + rc[1]


def patch_of(index: int, grid: PatchGrid) -> Patch:
    """Patch ``(r, c)`` of graph node ``index``."""
    r, c = divmod(int(index), grid.cols)
    return r, c


def patch_ink(
    canvas: np.ndarray,
    grid: PatchGrid,
    threshold: float = INK_THRESHOLD,
    table: np.ndarray | None = None,
) -> np.ndarray:
    """Ink fraction of every patch.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        threshold: a pixel is ink above this (channel maximum).
        table: the canvas's :func:`ink_table` at ``threshold``, when already computed.

    Returns:
        ``(rows, cols)`` float64 array in ``[0, 1]``: ink pixels / ``patch ** 2``.
    """
    _check(canvas, grid)
    table = ink_table(canvas, threshold) if table is None else table
    ys, xs = _origins(grid)
    return _boxes(table, ys, xs, grid.patch, grid.patch) / float(grid.patch**2)


def strip_area(grid: PatchGrid) -> int:
    """Pixels in the strip shared by two 4-neighbours: ``patch * overlap``."""
    return grid.patch * grid.overlap


def overlap_graph(
    canvas: np.ndarray,
    grid: PatchGrid,
    threshold: float = INK_THRESHOLD,
    table: np.ndarray | None = None,
) -> sp.csr_matrix:
    """The overlap graph of the sketch's patches.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        threshold: a pixel is ink above this (channel maximum).
        table: the canvas's :func:`ink_table` at ``threshold``, when already computed.

    Returns:
        Symmetric ``(rows * cols, rows * cols)`` CSR matrix (node ``r * cols + c``); entry
        ``(i, j)`` is the number of ink pixels in the strip shared by 4-neighbours ``i`` and
        ``j`` (``>= 1``), absent when that strip holds no ink. Only non-empty patches have
        edges; an empty patch (and an isolated non-empty one) has none.
    """
    _check(canvas, grid)
    table = ink_table(canvas, threshold) if table is None else table
    s, p, o = grid.stride, grid.patch, grid.overlap
    ys, xs = _origins(grid)
    ids = np.arange(grid.rows * grid.cols).reshape(grid.rows, grid.cols)
    # strip shared with the right neighbour: p rows x o columns; with the bottom one: o x p
    right = _boxes(table, ys, xs[:-1] + s, p, o)
    below = _boxes(table, ys[:-1] + s, xs, o, p)
    src = np.concatenate([ids[:, :-1][right > 0], ids[:-1][below > 0]])
    dst = np.concatenate([ids[:, 1:][right > 0], ids[1:][below > 0]])
    weight = np.concatenate([right[right > 0], below[below > 0]]).astype(np.float64)
    n = grid.rows * grid.cols
    rows_idx = np.concatenate([src, dst])
    cols_idx = np.concatenate([dst, src])
    data = np.concatenate([weight, weight])
    return sp.csr_matrix((data, (rows_idx, cols_idx)), shape=(n, n))


def components(graph: sp.csr_matrix, nonempty: np.ndarray, grid: PatchGrid) -> list[list[Patch]]:
    """Connected components of the overlap graph restricted to non-empty patches.

    Args:
        graph: the overlap graph (see :func:`overlap_graph`).
        nonempty: ``(rows, cols)`` bool, True for patches that hold ink.
        grid: the patch grid.

    Returns:
        One list of patches per component (isolated non-empty patches are their own), each in
        raster order; components ordered by their first patch in raster order.
    """
    _, labels = connected_components(graph, directed=False)
    groups: dict[int, list[Patch]] = {}
    for rc in grid.positions():
        if nonempty[rc]:
            groups.setdefault(int(labels[node(rc, grid)]), []).append(rc)
    return list(groups.values())
