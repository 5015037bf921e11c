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


def _integral(canvas: np.ndarray, threshold: float) -> np.ndarray:
    """Summed-area table of the ink mask, shape ``(H + 1, W + 1)``, int64."""
    mask = ink_mask(canvas, threshold).astype(np.int64)
    table = np.zeros((mask.shape[0] + 1, mask.shape[1] + 1), dtype=np.int64)
    table[1:, 1:] = mask.cumsum(axis=0).cumsum(axis=1)
    return table


def _box(table: np.ndarray, y0: int, x0: int, y1: int, x1: int) -> int:
    """Ink pixels in rows ``y0:y1`` and columns ``x0:x1`` from a summed-area table."""
    return int(table[y1, x1] - table[y0, x1] - table[y1, x0] + table[y0, x0])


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


def patch_ink(canvas: np.ndarray, grid: PatchGrid, threshold: float = INK_THRESHOLD) -> np.ndarray:
    """Ink fraction of every patch.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        threshold: a pixel is ink above this (channel maximum).

    Returns:
        ``(rows, cols)`` float64 array in ``[0, 1]``: ink pixels / ``patch ** 2``.
    """
    _check(canvas, grid)
    table = _integral(canvas, threshold)
    s, p = grid.stride, grid.patch
    out = np.zeros((grid.rows, grid.cols), dtype=np.float64)
    for r, c in grid.positions():
        out[r, c] = _box(table, r * s, c * s, r * s + p, c * s + p)
    return out / float(p * p)


def strip_area(grid: PatchGrid) -> int:
    """Pixels in the strip shared by two 4-neighbours: ``patch * overlap``."""
    return grid.patch * grid.overlap


def overlap_graph(
    canvas: np.ndarray, grid: PatchGrid, threshold: float = INK_THRESHOLD
) -> sp.csr_matrix:
    """The overlap graph of the sketch's patches.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        threshold: a pixel is ink above this (channel maximum).

    Returns:
        Symmetric ``(rows * cols, rows * cols)`` CSR matrix (node ``r * cols + c``); entry
        ``(i, j)`` is the number of ink pixels in the strip shared by 4-neighbours ``i`` and
        ``j`` (``>= 1``), absent when that strip holds no ink. Only non-empty patches have
        edges; an empty patch (and an isolated non-empty one) has none.
    """
    _check(canvas, grid)
    table = _integral(canvas, threshold)
    s, p, o = grid.stride, grid.patch, grid.overlap
    src: list[int] = []
    dst: list[int] = []
    weight: list[int] = []
    for r, c in grid.positions():
        y, x = r * s, c * s
        if c + 1 < grid.cols:  # strip shared with the right neighbour: p rows x o columns
            ink = _box(table, y, x + s, y + p, x + s + o)
            if ink:
                src.append(node((r, c), grid))
                dst.append(node((r, c + 1), grid))
                weight.append(ink)
        if r + 1 < grid.rows:  # strip shared with the bottom neighbour: o rows x p columns
            ink = _box(table, y + s, x, y + s + o, x + p)
            if ink:
                src.append(node((r, c), grid))
                dst.append(node((r + 1, c), grid))
                weight.append(ink)
    n = grid.rows * grid.cols
    rows_idx = np.array(src + dst, dtype=np.int64)
    cols_idx = np.array(dst + src, dtype=np.int64)
    data = np.array(weight + weight, dtype=np.float64)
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
