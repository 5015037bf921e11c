"""Patch ink and the overlap graph over non-empty patches (paper, Sec. 3.3 "Inference time").

Nodes are patches, indexed ``r * grid.cols + c``. An edge joins two horizontal or vertical grid
neighbours whose shared ``patch x overlap`` strip contains ink; its weight is the number of ink
pixels in that strip (reference behaviour, "Inference (full sketch)"). The graph is held in
numpy arrays (:class:`OverlapGraph`, CSR layout): building and walking it needs no scipy,
whose sparse package costs a plain stylize call a tenth of a second to import.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from sketchpatch.imaging.ink import INK_THRESHOLD, ink_mask
from sketchpatch.quilting.grid import SIDES, Patch, PatchGrid

if TYPE_CHECKING:
    import scipy.sparse as sp


@dataclass(frozen=True, eq=False)
class OverlapGraph:
    """A sparse undirected weighted graph on ``n`` nodes, in CSR layout.

    Attributes:
        indptr: ``(n + 1,)`` int64; node ``u``'s entries are ``indptr[u]:indptr[u + 1]``.
        indices: ``(nnz,)`` int64 neighbour nodes, increasing within each node's entries.
        data: ``(nnz,)`` float64 edge weights (> 0); every edge is stored both ways.
    """

    indptr: np.ndarray
    indices: np.ndarray
    data: np.ndarray

    @classmethod
    def from_edges(
        cls, n: int, src: np.ndarray, dst: np.ndarray, weight: np.ndarray
    ) -> OverlapGraph:
        """The graph of the undirected edges ``src[k] -- dst[k]`` (each given once) with
        weights ``weight[k]``."""
        rows = np.concatenate([src, dst]).astype(np.int64)
        cols = np.concatenate([dst, src]).astype(np.int64)
        data = np.concatenate([weight, weight]).astype(np.float64)
        order = np.lexsort((cols, rows))
        indptr = np.zeros(n + 1, np.int64)
        np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
        return cls(indptr, cols[order], data[order])

    @property
    def n(self) -> int:
        """Number of nodes."""
        return len(self.indptr) - 1

    @property
    def nnz(self) -> int:
        """Stored entries: twice the number of edges."""
        return len(self.indices)

    def neighbours(self, u: int) -> np.ndarray:
        """Neighbours of node ``u``, increasing."""
        return self.indices[self.indptr[u] : self.indptr[u + 1]]

    def __getitem__(self, uv: tuple[int, int]) -> float:
        """Weight of edge ``(u, v)``; 0.0 when there is none."""
        u, v = uv
        lo, hi = self.indptr[u], self.indptr[u + 1]
        k = lo + int(np.searchsorted(self.indices[lo:hi], v))
        return float(self.data[k]) if k < hi and self.indices[k] == v else 0.0

    def toarray(self) -> np.ndarray:
        """``(n, n)`` float64 dense weights."""
        dense = np.zeros((self.n, self.n))
        rows = np.repeat(np.arange(self.n), np.diff(self.indptr))
        dense[rows, self.indices] = self.data
        return dense

    def tocsr(self) -> sp.csr_matrix:
        """The same graph as a ``scipy.sparse.csr_matrix`` (imports scipy)."""
        import scipy.sparse as sp

        shape = (self.n, self.n)
        return sp.csr_matrix((self.data, self.indices, self.indptr), shape=shape, copy=True)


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


def fringe_ink(table: np.ndarray, grid: PatchGrid, fringe: int) -> dict[str, np.ndarray]:
    """Ink pixels in the ``fringe``-px band just outside each side of each patch's window.

    Args:
        table: the canvas's :func:`ink_table`.
        grid: its patch grid.
        fringe: the band's width, px, in ``[0, grid.stride]`` (the band then lies inside
            the neighbour's window on that side).

    Returns:
        side (``"top"``, ``"left"``, ``"right"``, ``"bottom"``) -> ``(rows, cols)`` int
        counts; 0 where the side has no neighbour.
    """
    if not 0 <= fringe <= grid.stride:
        raise ValueError(f"fringe must be in [0, stride={grid.stride}] px, got {fringe}")
    ys, xs = _origins(grid)
    p = grid.patch
    out = {side: np.zeros((grid.rows, grid.cols), dtype=np.int64) for side in SIDES}
    if fringe:
        out["top"][1:] = _boxes(table, ys[1:] - fringe, xs, fringe, p)
        out["bottom"][:-1] = _boxes(table, ys[:-1] + p, xs, fringe, p)
        out["left"][:, 1:] = _boxes(table, ys, xs[1:] - fringe, p, fringe)
        out["right"][:, :-1] = _boxes(table, ys, xs[:-1] + p, p, fringe)
    return out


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
) -> OverlapGraph:
    """The overlap graph of the sketch's patches.

    Args:
        canvas: ``(C, *grid.canvas_shape)`` in ``[0, 1]``, ink = 1.
        grid: its patch grid.
        threshold: a pixel is ink above this (channel maximum).
        table: the canvas's :func:`ink_table` at ``threshold``, when already computed.

    Returns:
        Symmetric graph on ``rows * cols`` nodes (node ``r * cols + c``); entry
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
    weight = np.concatenate([right[right > 0], below[below > 0]])
    return OverlapGraph.from_edges(grid.rows * grid.cols, src, dst, weight)


def component_labels(graph: OverlapGraph) -> np.ndarray:
    """``(n,)`` int64 connected-component label of every node: 0, 1, ... in order of each
    component's lowest node (as ``scipy.sparse.csgraph.connected_components`` numbers them)."""
    labels = [-1] * graph.n
    indptr, indices = graph.indptr.tolist(), graph.indices.tolist()
    label = 0
    for start in range(graph.n):
        if labels[start] >= 0:
            continue
        labels[start] = label
        queue = deque([start])
        while queue:
            u = queue.popleft()
            for v in indices[indptr[u] : indptr[u + 1]]:
                if labels[v] < 0:
                    labels[v] = label
                    queue.append(v)
        label += 1
    return np.array(labels, np.int64)


def components(graph: OverlapGraph, nonempty: np.ndarray, grid: PatchGrid) -> list[list[Patch]]:
    """Connected components of the overlap graph restricted to non-empty patches.

    Args:
        graph: the overlap graph (see :func:`overlap_graph`).
        nonempty: ``(rows, cols)`` bool, True for patches that hold ink.
        grid: the patch grid.

    Returns:
        One list of patches per component (isolated non-empty patches are their own), each in
        raster order; components ordered by their first patch in raster order.
    """
    labels = component_labels(graph)
    groups: dict[int, list[Patch]] = {}
    for rc in grid.positions():
        if nonempty[rc]:
            groups.setdefault(int(labels[node(rc, grid)]), []).append(rc)
    return list(groups.values())
